#!/usr/bin/python3
"""Coordination slices (the paper's Figs. 2, 4a, 5): the particles of a slab of a `jampack coord`
CSV (columns id,x,y,z,n_W<W>,c_W<W>,..., optionally frame,step first) coloured by c_W on a
diverging scale centred on 1.

Usage: /usr/bin/python3 tools/plot_coord.py COORD.csv --W 16 -o SLICE.png
           [--axis z] [--center C] [--thickness 4] [--range 0.01] [--frame K]
The slab holds the centres with |r_axis - C| < thickness / 2 (C: the middle of the centres by
default); the colours span 1 - range .. 1 + range (the paper: +-1 %), values beyond are clipped to
the end colours (arrows on the colour bar). Particles are drawn as points at their centres.
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    if not lines:
        sys.exit(f"{path}: no table (expected the CSV of jampack coord)")
    return np.genfromtxt(lines, delimiter=",", names=True)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv")
    ap.add_argument("--W", required=True, help="the window whose c_W colours the slice (e.g. 16)")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--axis", choices=["x", "y", "z"], default="z")
    ap.add_argument("--center", type=float, default=None)
    ap.add_argument("--thickness", type=float, default=4.0)
    ap.add_argument("--range", type=float, default=0.01, help="half width of the colour scale (default 0.01)")
    ap.add_argument("--frame", type=int, default=None, help="with --frame all tables: the frame to show")
    a = ap.parse_args()
    d = read(a.csv)
    column = f"c_W{a.W}"
    if column not in d.dtype.names:
        sys.exit(f"{a.csv}: no column {column}; the table has {', '.join(n for n in d.dtype.names if n.startswith('c_W'))}")
    if "frame" in d.dtype.names:
        frames = np.unique(d["frame"]).astype(int)
        k = frames[-1] if a.frame is None else a.frame
        if k not in frames:
            sys.exit(f"{a.csv}: no frame {k}; frames {frames.min()}..{frames.max()}")
        d = d[d["frame"] == k]
    axes = ["x", "y", "z"]
    u, v = [c for c in axes if c != a.axis]
    depth = d[a.axis]
    center = a.center if a.center is not None else 0.5 * (depth.min() + depth.max())
    sel = np.abs(depth - center) < 0.5 * a.thickness
    if not sel.any():
        sys.exit(f"{a.csv}: no centre within {a.thickness / 2} of {a.axis} = {center}")
    fig, ax = plt.subplots(figsize=(6, 5.2))
    sc = ax.scatter(d[u][sel], d[v][sel], c=d[column][sel], cmap="RdBu_r", vmin=1 - a.range, vmax=1 + a.range,
                    s=6, linewidths=0)
    ax.set_aspect("equal")
    ax.set_xlabel(u)
    ax.set_ylabel(v)
    ax.set_title(f"c(W = {a.W}), {a.axis} = {center:.4g} +- {a.thickness / 2:g}, {sel.sum()} particles", fontsize=9)
    cb = fig.colorbar(sc, ax=ax, shrink=0.85, extend="both")
    cb.set_label(f"c_W{a.W} = n / (phi W^3)")
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)


if __name__ == "__main__":
    main()
