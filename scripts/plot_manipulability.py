#!/usr/bin/env python3
"""Manipulability map over two joint coordinates, with the singular set marked.

Reads a `dhsolve scan ... --grid N --format csv` stream (standard input or FILE) in which
exactly two coordinates vary, and writes a PNG:

    dhsolve scan robots/ur5.dh home --range q2=-3.141592653589793:3.141592653589793 --range q3=-3.141592653589793:3.141592653589793 \
        --grid 241 --tol 1e-3 --format csv | scripts/plot_manipulability.py --robot ur5 -o map.png

(q in radians: without --deg, which would print q in degrees)

The colour is the manipulability |det J| (log scale); the samples that scan classified
singular at its --tol are drawn over it, one colour per class (wrist, elbow, shoulder).

A closed form belongs to one robot, and the csv does not name it: --robot NAME (a name or
a robot file) says which.  For a robot whose det J scripts/closed_forms.py has derived
(ur5: a2 a3 s3 s5 (a2 c2 + a3 c23 + d5 s234); arm6: l2 l3 s3 s5 (l2 c2 + l3 c23)), with q2
and q3 varying, its closed-form curves are drawn as thin black lines: elbow sin q3 = 0 and
the shoulder factor = 0 (q4 from the stream), and sin q5 = 0 when the stream's q5 puts the
wrist there.  They come from the formula, the points from dhsolve's geometry, so where they
lie on each other the two agree.  Any other robot, or no --robot, gets the outline of the
scan's own rank-drop set (rank < full on the grid) instead.
"""
import argparse
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from dhcsv import columns, read_csv  # noqa: E402

CLASSES = [(1, "wrist", "tab:orange"), (2, "elbow", "tab:red"), (4, "shoulder", "tab:cyan")]


def robot_name(arg):
    """robots/ur5.dh, ur5.dh, ur5 -> ur5"""
    base = os.path.basename(arg or "")
    return base[:-3] if base.endswith(".dh") else base


def closed_form_for(robot, qnames, varying):
    """the robot whose closed-form det J applies to this scan, or None"""
    import closed_forms as cf
    name = robot_name(robot)
    if name in cf.SHOULDER_TEXT and len(qnames) == 6 and tuple(varying) == ("q2", "q3"):
        return name
    return None


def draw_closed_form(ax, name, xs, ys, cols, deg):
    import closed_forms as cf
    X, Y = np.meshgrid(np.linspace(xs[0], xs[-1], 721), np.linspace(ys[0], ys[-1], 721))
    q4, q5 = cols["q4"][0], cols["q5"][0]
    sh = np.vectorize(lambda q2, q3: cf.shoulder_factor(name, [0, q2, q3, q4, q5, 0]))(X, Y)
    ax.contour(X * deg, Y * deg, sh, levels=[0], colors="k", linewidths=0.6)
    ax.contour(X * deg, Y * deg, np.sin(Y), levels=[0], colors="k", linewidths=0.6, linestyles="--")
    ax.plot([], [], "k-", lw=0.6, label="closed form (%s): shoulder %s = 0" % (name, cf.SHOULDER_TEXT[name]))
    ax.plot([], [], "k--", lw=0.6, label="closed form (%s): elbow sin q3 = 0" % name)
    if abs(np.sin(q5)) < 1e-9:
        ax.text(0.5, 0.02, "q5 = %g: wrist singular everywhere" % (q5 * deg), transform=ax.transAxes, ha="center")


def draw_rank_drop(ax, xs, ys, cols, deg):
    """the scan's own singular set: the outline of rank < full on the grid"""
    R = cols["rank"].reshape(len(xs), len(ys)).T
    drop = (R < R.max()).astype(float)
    if 0 < drop.sum() < drop.size:
        ax.contour(xs * deg, ys * deg, drop, levels=[0.5], colors="k", linewidths=0.5)
        ax.plot([], [], "k-", lw=0.5, label="scan: outline of rank < %d" % R.max())


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("file", nargs="?", help="scan csv (default: standard input)")
    ap.add_argument("-o", "--output", default="manipulability.png")
    ap.add_argument("--title", default=None)
    ap.add_argument("--robot", help="the scanned robot (name or file): its closed form, if one is known")
    ap.add_argument("--no-closed-form", action="store_true", help="only the scan's own rank-drop set")
    a = ap.parse_args()
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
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
    closed = None if a.no_closed_form else closed_form_for(a.robot, qnames, vary)
    if closed:
        draw_closed_form(ax, closed, xs, ys, cols, deg)
    else:
        draw_rank_drop(ax, xs, ys, cols, deg)
    ax.set_xlabel("%s (deg)" % qa)
    ax.set_ylabel("%s (deg)" % qb)
    fixed = ", ".join("%s = %.4g" % (k, cols[k][0] * deg) for k in qnames if k not in vary)
    who = robot_name(a.robot) + ": " if a.robot else ""
    ax.set_title(a.title or "%smanipulability over (%s, %s); %s (deg)" % (who, qa, qb, fixed), fontsize=10)
    ax.legend(loc="upper center", bbox_to_anchor=(0.5, -0.1), ncol=2, fontsize=7, markerscale=2)
    fig.tight_layout()
    fig.savefig(a.output)
    print("wrote %s (%s)" % (a.output, "closed form of " + closed if closed else "the scan's rank-drop outline"),
          file=sys.stderr)


if __name__ == "__main__":
    main()
