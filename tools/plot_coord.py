#!/usr/bin/python3
"""Coordination slices (the paper's Figs. 2, 4a, 5): the particles of a slab of a `jampack coord`
CSV (columns id,x,y,z,n_W<W>,c_W<W>,..., optionally frame,step first) coloured by c_W on a
diverging scale centred on 1.

Usage: /usr/bin/python3 tools/plot_coord.py COORD.csv --W 16 -o SLICE.png
           [--axis z] [--center C] [--thickness 4] [--range 0.01] [--frame K]
The slab holds the centres with |r_axis - C| < thickness / 2 (C: the middle of the box along the
axis by default); the colours span 1 - range .. 1 + range on a diverging map centred on 1 (the
paper: +-1 %), values beyond are clipped to the end colours (arrows on the colour bar). Every sphere
of the slab is drawn as a disc of its radius (the table's radius column), at its centre wrapped into
the periodic cell, with equal aspect and the outline of the cell's face (the "# box:" line of
jampack coord).
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.collections
import matplotlib.colors
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    if not lines:
        sys.exit(f"{path}: no table (expected the CSV of jampack coord)")
    return np.genfromtxt(lines, delimiter=",", names=True)


def read_boxes(path):
    """The "# [frame K (step S): ]box: xlo xhi ylo yhi zlo zhi xy xz yz = ..." lines, by frame (None: single)."""
    boxes = {}
    for line in open(path):
        if not line.startswith("#"):
            break
        if "box: xlo xhi ylo yhi zlo zhi xy xz yz = " in line:
            frame = int(line.split("frame ")[1].split(" ")[0]) if line.startswith("# frame ") else None
            boxes[frame] = [float(x) for x in line.split(" = ")[1].split()]
    return boxes


def cell(box):
    """Origin and cell matrix H (columns a, b, c) of LAMMPS bounds and tilts."""
    xlo, xhi, ylo, yhi, zlo, zhi, xy, xz, yz = box
    H = np.array([[xhi - xlo, xy, xz], [0.0, yhi - ylo, yz], [0.0, 0.0, zhi - zlo]])
    return np.array([xlo, ylo, zlo]), H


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
    ia = axes.index(a.axis)
    iu, iv = [k for k in range(3) if k != ia]
    u, v = axes[iu], axes[iv]
    boxes = read_boxes(a.csv)
    box = boxes.get(None if "frame" not in d.dtype.names else int(k)) if boxes else None
    r = np.column_stack([d["x"], d["y"], d["z"]])
    if box is not None:  # centres wrapped into the cell
        origin, H = cell(box)
        f = np.linalg.solve(H, (r - origin).T).T
        r = origin + (f - np.floor(f)) @ H.T
    radius = d["radius"] if "radius" in d.dtype.names else np.full(len(d), 0.5)
    depth = r[:, ia]
    if a.center is not None:
        center = a.center
    elif box is not None:
        center = origin[ia] + 0.5 * H[ia, ia]
    else:
        center = 0.5 * (depth.min() + depth.max())
    sel = np.abs(depth - center) < 0.5 * a.thickness
    if not sel.any():
        sys.exit(f"{a.csv}: no centre within {a.thickness / 2} of {a.axis} = {center}")
    fig, ax = plt.subplots(figsize=(6, 5.2))
    norm = matplotlib.colors.Normalize(vmin=1 - a.range, vmax=1 + a.range)
    discs = matplotlib.collections.EllipseCollection(
        2 * radius[sel], 2 * radius[sel], np.zeros(sel.sum()), units="xy", offsets=r[sel][:, [iu, iv]],
        offset_transform=ax.transData, cmap="RdBu_r", norm=norm, linewidths=0)
    discs.set_array(d[column][sel])
    ax.add_collection(discs)
    if box is not None:  # the cell's face in the slab's plane: the two cell vectors spanning it
        p, q = [k for k in range(3) if k != ia][:2]
        corner = origin[[iu, iv]]
        A, B = H[[iu, iv], p], H[[iu, iv], q]
        poly = np.array([corner, corner + A, corner + A + B, corner + B, corner])
        ax.plot(poly[:, 0], poly[:, 1], color="k", lw=0.8)
    ax.autoscale_view()
    sc = discs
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
