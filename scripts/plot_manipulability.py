#!/usr/bin/env python3
"""Manipulability map over two joint coordinates, with the singular curves marked.

Reads a `dhsolve scan ... --grid N --format csv` stream (standard input or FILE) in which
exactly two coordinates vary, and writes a PNG:

    dhsolve scan robots/ur5.dh home --range q2=-3.141592653589793:3.141592653589793 --range q3=-3.141592653589793:3.141592653589793 \
        --grid 241 --tol 1e-3 --format csv | scripts/plot_manipulability.py -o map.png

(q in radians: without --deg, which would print q in degrees)

The colour is the manipulability |det J| (log scale); the samples that scan classified
singular at its --tol are drawn over it, one colour per class (wrist, elbow, shoulder).
With --ur5 (the default when the two coordinates are q2 and q3 of a six-joint arm) the
closed-form singular curves of the UR5 are drawn as thin black lines,
    elbow  sin q3 = 0,   shoulder  a2 cos q2 + a3 cos(q2 + q3) + d5 sin(q2 + q3 + q4) = 0
(a2 = -0.425, a3 = -0.39225, d5 = 0.09465; q4 from the stream), and sin q5 = 0 when the
stream's q5 puts the wrist there: they come from the formula, the points from dhsolve's
geometry, so where they lie on each other the two agree.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dhcsv import columns, read_csv  # noqa: E402

CLASSES = [(1, "wrist", "tab:orange"), (2, "elbow", "tab:red"), (4, "shoulder", "tab:cyan")]
UR5 = dict(a2=-0.425, a3=-0.39225, d5=0.09465)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", help="scan csv (default: standard input)")
    ap.add_argument("-o", "--output", default="manipulability.png")
    ap.add_argument("--title", default=None)
    ap.add_argument("--no-ur5", action="store_true", help="leave out the UR5 closed-form curves")
    a = ap.parse_args()
    cols = columns(*read_csv(open(a.file) if a.file else sys.stdin, "plot_manipulability"))
    qnames = sorted((k for k in cols if k[0] == "q" and k[1:].isdigit()), key=lambda k: int(k[1:]))
    vary = [k for k in qnames if np.ptp(cols[k]) > 0]
    if len(vary) != 2:
        sys.exit("plot_manipulability: need exactly two varying coordinates, got %s" % (vary or "none"))
    qa, qb = vary
    xs, ys = np.unique(cols[qa]), np.unique(cols[qb])
    if len(xs) * len(ys) != len(cols[qa]):
        sys.exit("plot_manipulability: not a full grid (use scan --grid)")
    # scan's grid: the first varying coordinate slowest
    M = cols["manipulability"].reshape(len(xs), len(ys)).T
    deg = 180 / np.pi
    fig, ax = plt.subplots(figsize=(8, 7.4), dpi=110)
    floor = max(M[M > 0].min() if (M > 0).any() else 1e-12, M.max() * 1e-6)
    im = ax.pcolormesh(xs * deg, ys * deg, np.log10(np.maximum(M, floor)), shading="auto", cmap="viridis")
    cb = fig.colorbar(im, ax=ax)
    cb.set_label("log10 manipulability |det J|")
    cls = cols["class"].astype(int)
    for bit, name, colour in CLASSES:
        s = (cls & bit) != 0
        if s.any():
            ax.scatter(cols[qa][s] * deg, cols[qb][s] * deg, s=10, c=colour, label="scan: %s (%d)" % (name, s.sum()),
                       linewidths=0)
    other = (cls & 8) != 0
    if other.any():
        ax.scatter(cols[qa][other] * deg, cols[qb][other] * deg, s=4, c="white", label="scan: other", linewidths=0)
    six = len(qnames) == 6 and (qa, qb) == ("q2", "q3")
    if six and not a.no_ur5:
        X, Y = np.meshgrid(np.linspace(xs[0], xs[-1], 721), np.linspace(ys[0], ys[-1], 721))
        q4, q5 = cols["q4"][0], cols["q5"][0]
        sh = UR5["a2"] * np.cos(X) + UR5["a3"] * np.cos(X + Y) + UR5["d5"] * np.sin(X + Y + q4)
        ax.contour(X * deg, Y * deg, sh, levels=[0], colors="k", linewidths=0.6)
        ax.contour(X * deg, Y * deg, np.sin(Y), levels=[0], colors="k", linewidths=0.6, linestyles="--")
        ax.plot([], [], "k-", lw=0.6, label="closed form: shoulder a2 c2 + a3 c23 + d5 s234 = 0")
        ax.plot([], [], "k--", lw=0.6, label="closed form: elbow sin q3 = 0")
        if abs(np.sin(q5)) < 1e-9:
            ax.text(0.5, 0.02, "q5 = %g: wrist singular everywhere" % (q5 * deg), transform=ax.transAxes, ha="center")
    ax.set_xlabel("%s (deg)" % qa)
    ax.set_ylabel("%s (deg)" % qb)
    fixed = ", ".join("%s = %.4g" % (k, cols[k][0] * deg) for k in qnames if k not in vary)
    ax.set_title(a.title or "manipulability over (%s, %s); %s (deg)" % (qa, qb, fixed), fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=7, markerscale=2)
    fig.tight_layout()
    fig.savefig(a.output)
    print("wrote", a.output, file=sys.stderr)


if __name__ == "__main__":
    main()
