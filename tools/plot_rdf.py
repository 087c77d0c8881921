#!/usr/bin/python3
"""Plot g(r) CSV files written by `jampack rdf` (columns r,g,pair_count).

Usage: /usr/bin/python3 tools/plot_rdf.py A.csv [B.csv ...] -o OUT.png [--label L ...] [--rmax R]
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    d = np.genfromtxt(lines, delimiter=",", names=True)
    if d.dtype.names is None or "g" not in d.dtype.names:
        sys.exit(f"{path}: expected the CSV of jampack rdf (r,g,pair_count)")
    return d["r"], d["g"]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--label", action="append", default=None, help="legend entry of each CSV, in order")
    ap.add_argument("--rmax", type=float, default=None)
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(6, 4))
    for path, label in zip(a.csv, a.label if a.label else a.csv):
        r, g = read(path)
        ax.plot(r, g, lw=0.8, label=label)
    ax.axhline(1.0, color="0.7", lw=0.5)
    ax.set_xlabel("r (input length)")
    ax.set_ylabel("g(r)")
    if a.rmax:
        ax.set_xlim(0, a.rmax)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)


if __name__ == "__main__":
    main()
