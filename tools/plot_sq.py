#!/usr/bin/python3
"""Plot binned S(q) CSV files written by `jampack sq` (columns q_mean,S_mean,S_sem,n_vectors; with
--frame all also frame,step first: each frame is its own curve, labelled by its step).

Usage: /usr/bin/python3 tools/plot_sq.py A.csv [B.csv ...] -o OUT.png [--label L ...]
           [--logx] [--logy] [--qmin Q] [--qmax Q] [--fit FIT.json ...] [--prepeak PREPEAK.json ...]
Error bars are the standard error over the independent vectors of each bin. --fit draws the line
S = A + B q of `jampack fit` over its fitted q range (dashed beyond it, within the plotted range);
--prepeak marks q_peak of `jampack prepeak` (a vertical line) and its FWHM (a shaded band). The
i-th --fit / --prepeak belongs to the i-th CSV (pass '-' to skip one).
"""
import argparse
import json
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    if not lines:
        sys.exit(f"{path}: no table (expected the CSV of jampack sq)")
    data = np.atleast_1d(np.genfromtxt(lines, delimiter=",", names=True))
    if data.dtype.names is None or "S_mean" not in data.dtype.names:
        sys.exit(f"{path}: expected the CSV of jampack sq (q_mean,S_mean,S_sem,n_vectors)")
    return data


def curves(path, label):
    """(label, q, S, S_sem) for each frame of the table (one curve without a frame column)."""
    d = read(path)
    if "frame" not in d.dtype.names:
        return [(label, d["q_mean"], d["S_mean"], d["S_sem"])]
    out = []
    for f in np.unique(d["frame"]):
        r = d[d["frame"] == f]
        out.append((f"{label}, step {int(r['step'][0])}", r["q_mean"], r["S_mean"], r["S_sem"]))
    return out


def load_json(path, keys):
    with open(path) as fh:
        j = json.load(fh)
    missing = [k for k in keys if k not in j]
    if missing:
        sys.exit(f"{path}: missing key(s) {', '.join(missing)}")
    return j


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("csv", nargs="+")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--format", default=None,
                    help="image format (png, pdf, svg; default: from the output's extension)")
    ap.add_argument("--label", action="append", default=None,
                    help="legend entry of each CSV, in order (default: the file names)")
    ap.add_argument("--logx", action="store_true", help="logarithmic q axis")
    ap.add_argument("--logy", action="store_true", help="logarithmic S axis")
    ap.add_argument("--qmin", type=float, default=None)
    ap.add_argument("--qmax", type=float, default=None)
    ap.add_argument("--fit", action="append", default=[], help="FIT.json of jampack fit (per CSV; '-' for none)")
    ap.add_argument("--prepeak", action="append", default=[], help="PREPEAK.json of jampack prepeak (per CSV; '-')")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    labels = a.label if a.label else a.csv
    if len(labels) != len(a.csv):
        sys.exit(f"{len(labels)} --label for {len(a.csv)} CSV files")
    for name, given in (("--fit", a.fit), ("--prepeak", a.prepeak)):
        if len(given) > len(a.csv):
            sys.exit(f"{len(given)} {name} for {len(a.csv)} CSV files")
    fig, ax = plt.subplots(figsize=(6, 4))
    for i, (path, label) in enumerate(zip(a.csv, labels)):
        color = None
        for name, q, s, e in curves(path, label):
            keep = np.ones(len(q), bool)
            if a.qmin is not None:
                keep &= q >= a.qmin
            if a.qmax is not None:
                keep &= q <= a.qmax
            if a.logy:
                keep &= s > 0
            line = ax.errorbar(q[keep], s[keep], yerr=e[keep], marker="o", ms=2.5, lw=0.8, capsize=0, label=name)
            color = line[0].get_color()
        if i < len(a.fit) and a.fit[i] != "-":
            f = load_json(a.fit[i], ["A", "B", "q_min", "q_max"])
            lo = a.qmin if a.qmin is not None else f["q_min"]
            hi = a.qmax if a.qmax is not None else f["q_max"]
            qq = np.linspace(max(lo, 1e-12), hi, 200)
            ax.plot(qq, f["A"] + f["B"] * qq, "--", color=color, lw=0.7)
            qf = np.linspace(f["q_min"], f["q_max"], 100)
            ax.plot(qf, f["A"] + f["B"] * qf, "-", color="k", lw=1.0,
                    label=f"A + B q: A = {f['A']:.3g} +- {f.get('A_err', float('nan')):.1g}")
        if i < len(a.prepeak) and a.prepeak[i] != "-":
            p = load_json(a.prepeak[i], ["q_peak", "fwhm"])
            ax.axvline(p["q_peak"], color=color, lw=0.8, ls=":",
                       label=f"prepeak q = {p['q_peak']:.3g} +- {p.get('q_peak_err', float('nan')):.1g}")
            ax.axvspan(p["q_peak"] - p["fwhm"] / 2, p["q_peak"] + p["fwhm"] / 2, color=color or "0.5", alpha=0.12)
    ax.set_xlabel("q (inverse input length)")
    ax.set_ylabel("S(q)")
    if a.logx:
        ax.set_xscale("log")
    if a.logy:
        ax.set_yscale("log")
    if a.qmin is not None or a.qmax is not None:
        ax.set_xlim(left=a.qmin, right=a.qmax)
    if not a.logy:
        ax.axhline(1.0, color="0.7", lw=0.5)
    if a.title:
        ax.set_title(a.title, fontsize=9)
    ax.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150, format=a.format)


if __name__ == "__main__":
    main()
