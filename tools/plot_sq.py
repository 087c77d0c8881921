#!/usr/bin/python3
"""Plot binned S(q) CSV files written by `jampack sq` (columns q_mean,S_mean,S_sem,n_vectors).

Usage: /usr/bin/python3 tools/plot_sq.py A.csv [B.csv ...] -o OUT.png [--logy] [--qmax Q]
Error bars are the standard error over the independent vectors of each bin.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    data = np.genfromtxt(lines, delimiter=",", names=True)
    return data["q_mean"], data["S_mean"], data["S_sem"]


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--format", default=None,
                    help="image format (png, pdf, svg; default: from the output's extension)")
    ap.add_argument("--label", action="append", default=None,
                    help="legend entry of each CSV, in order (default: the file names)")
    ap.add_argument("--logy", action="store_true", help="logarithmic S axis")
    ap.add_argument("--qmax", type=float, default=None)
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(6, 4))
    labels = a.label if a.label else a.csv
    for path, label in zip(a.csv, labels):
        q, s, e = read(path)
        ax.errorbar(q, s, yerr=e, marker="o", ms=2.5, lw=0.8, capsize=0, label=label)
    ax.set_xlabel("q (inverse input length)")
    ax.set_ylabel("S(q)")
    if a.logy:
        ax.set_yscale("log")
    if a.qmax:
        ax.set_xlim(0, a.qmax)
    ax.axhline(1.0, color="0.7", lw=0.5)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150, format=a.format)


if __name__ == "__main__":
    main()
