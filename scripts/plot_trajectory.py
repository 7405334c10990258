#!/usr/bin/env python3
"""A simulated trajectory and its energy, from `dhsolve sim ... --format csv`.

    dhsolve sim robots/planar2.dh 1 0.5 0 0 --time 10 --every 10 --format csv \
        | scripts/plot_trajectory.py --robot robots/planar2.dh -o trajectory.png

The stream is dhsolve(1)'s sim record: t, q1..qn, qd1..qdn, energy, drift (a column
missing from it is left out of the plot). Panels: the joint angles, the joint rates, the
total energy T + V and its drift from t = 0 (unforced and without friction it is the
integration error), and with --robot the tool path, computed by piping q through
`dhsolve fk ROBOT` (the DHSOLVE variable names the binary, default dhsolve on PATH, else
./dhsolve).
"""
import argparse
import os
import shutil
import subprocess
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dhcsv import read_csv  # noqa: E402


def dhsolve():
    b = os.environ.get("DHSOLVE")
    if b:
        return b
    return shutil.which("dhsolve") or "./dhsolve"


def tool_path(robot, q):
    text = "\n".join(" ".join(repr(float(v)) for v in row) for row in q) + "\n"
    r = subprocess.run([dhsolve(), "fk", robot, "--format", "plain"], input=text, capture_output=True, text=True)
    if r.returncode:
        sys.exit("plot_trajectory: dhsolve fk failed: " + r.stderr.strip())
    T = np.loadtxt(r.stdout.splitlines(), ndmin=2)
    return T[:, 3], T[:, 7], T[:, 11]


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", help="sim csv (default: standard input)")
    ap.add_argument("-o", "--output", default="trajectory.png")
    ap.add_argument("--robot", help="robot file: add the tool path (dhsolve fk)")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    header, d = read_csv(open(a.file) if a.file else sys.stdin, "plot_trajectory", "steps")
    col = {h: i for i, h in enumerate(header)}
    t = d[:, col["t"]]
    qn = sorted((h for h in header if h[0] == "q" and h[1:].isdigit()), key=lambda h: int(h[1:]))
    qdn = sorted((h for h in header if h.startswith("qd") and h[2:].isdigit()), key=lambda h: int(h[2:]))
    q = d[:, [col[h] for h in qn]]
    fig, axs = plt.subplots(2, 2, figsize=(11, 8.5), dpi=110)
    axs = axs.ravel()
    if not a.robot:
        axs[3].set_visible(False)
    ax = axs[0]
    for i, h in enumerate(qn):
        ax.plot(t, q[:, i], lw=1, label=h)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("q (rad, m)")
    ax.set_title("joint coordinates", fontsize=10)
    ax.legend(fontsize=7)
    ax = axs[1]
    for h in qdn:
        ax.plot(t, d[:, col[h]], lw=1, label=h)
    ax.set_xlabel("t (s)")
    ax.set_ylabel("qd (rad/s, m/s)")
    ax.set_title("joint rates", fontsize=10)
    ax.legend(fontsize=7)
    ax = axs[2]
    if "energy" in col:
        E = d[:, col["energy"]]
        drift = d[:, col["drift"]] if "drift" in col else E - E[0]
        ax.plot(t, drift, lw=1, color="tab:red")
        ax.set_ylabel("energy drift E(t) - E(0) (J)", color="tab:red")
        ax.ticklabel_format(axis="y", style="sci", scilimits=(-3, 3))
        ax.set_title("total energy T + V = %.10g J at t = 0\nmax |drift| %.3g J (relative %.2g)" %
                     (E[0], np.abs(drift).max(), np.abs(drift).max() / max(abs(E[0]), 1e-300)), fontsize=9)
    else:
        ax.set_title("no energy column on the input", fontsize=10)
    ax.set_xlabel("t (s)")
    if a.robot:
        x, y, z = tool_path(a.robot, q)
        ax = axs[3]
        sc = ax.scatter(x, y, c=t, s=2, cmap="plasma", linewidths=0)
        ax.plot(x[0], y[0], "ko", ms=4, label="t = 0")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.set_title("tool path (dhsolve fk)", fontsize=10)
        ax.legend(fontsize=7)
        fig.colorbar(sc, ax=ax, label="t (s)")
    fig.suptitle(a.title or "simulated trajectory, %d steps to t = %g s" % (len(t), t[-1]))
    fig.tight_layout()
    fig.savefig(a.output)
    print("wrote", a.output, file=sys.stderr)


if __name__ == "__main__":
    main()
