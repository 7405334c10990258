#!/usr/bin/env python3
"""Workspace cloud: the tool positions of a `dhsolve scan --format csv` stream.

    dhsolve scan robots/ur5.dh --samples 30000 --tol 1e-3 --format csv \
        | scripts/plot_workspace.py -o workspace.png

Left: the cloud in 3-D, coloured by manipulability. Right: the same points in the plane of
the distance from the base axis r = sqrt(x^2 + y^2) and the height z, where the outer
boundary of the workspace shows; the samples scan called singular (at its --tol) are drawn
in the colour of their class: the outer boundary is made of elbow singularities (the
arm stretched), the inner column of shoulder singularities (the wrist over axis 1).
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from dhcsv import columns, read_csv  # noqa: E402


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", help="scan csv (default: standard input)")
    ap.add_argument("-o", "--output", default="workspace.png")
    ap.add_argument("--title", default="workspace")
    a = ap.parse_args()
    c = columns(*read_csv(open(a.file) if a.file else sys.stdin, "plot_workspace"))
    x, y, z, m = c["p1"], c["p2"], c["p3"], c["manipulability"]
    sing = c["class"].astype(int) != 0
    r = np.hypot(x, y)
    colour = np.log10(np.maximum(m, m.max() * 1e-6 if m.max() > 0 else 1e-12))
    fig = plt.figure(figsize=(13, 6), dpi=110)
    ax = fig.add_subplot(1, 2, 1, projection="3d")
    sc = ax.scatter(x, y, z, c=colour, s=0.8, cmap="viridis", linewidths=0, alpha=0.9, depthshade=False)
    ax.view_init(elev=18, azim=-60)
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_zlabel("z (m)")
    span = max(np.ptp(x), np.ptp(y), np.ptp(z)) / 2
    mid = [(v.max() + v.min()) / 2 for v in (x, y, z)]
    ax.set_xlim(mid[0] - span, mid[0] + span)
    ax.set_ylim(mid[1] - span, mid[1] + span)
    ax.set_zlim(mid[2] - span, mid[2] + span)
    ax.set_title("%d tool positions" % len(x), fontsize=10)
    ax2 = fig.add_subplot(1, 2, 2)
    ax2.scatter(r[~sing], z[~sing], c=colour[~sing], s=1, cmap="viridis", linewidths=0)
    cls = c["class"].astype(int)
    for bit, name, col in ((2, "elbow", "tab:red"), (4, "shoulder", "tab:cyan"), (1, "wrist", "tab:orange"), (8, "other", "k")):
        s = (cls & bit) != 0
        if s.any():
            ax2.scatter(r[s], z[s], c=col, s=4, linewidths=0, label="singular (scan --tol): %s (%d)" % (name, s.sum()))
    if sing.any():
        ax2.legend(loc="lower left", fontsize=7, markerscale=3)
    ax2.set_xlabel("r = sqrt(x^2 + y^2) (m)")
    ax2.set_ylabel("z (m)")
    ax2.set_aspect("equal")
    ax2.set_title("side view: distance from axis 1 against height", fontsize=10)
    fig.colorbar(sc, ax=ax2, shrink=0.8, label="log10 manipulability |det J|")
    fig.suptitle(a.title)
    fig.tight_layout()
    fig.savefig(a.output)
    print("wrote", a.output, file=sys.stderr)


if __name__ == "__main__":
    main()
