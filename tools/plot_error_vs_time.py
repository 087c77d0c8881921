#!/usr/bin/python3
"""Plot the error-vs-run-time table of `jampack compare sq --sweep OUT.csv`.

Usage: /usr/bin/python3 tools/plot_error_vs_time.py SWEEP.csv -o OUT.png
Left: max |S_fast - S_ref| against requested tol (the diagonal is the bound).
Right: max error against fast run time, one curve per (N, upsampling); the direct sum's time
for all vectors is marked on the time axis.
"""
import argparse

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main():
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("csv")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--format", default=None,
                    help="image format (png, pdf, svg; default: from the output's extension)")
    a = ap.parse_args()
    lines = [l for l in open(a.csv) if not l.startswith("#")]
    d = np.genfromtxt(lines, delimiter=",", names=True)
    fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(10, 4))
    for n in np.unique(d["n"]):
        for up in np.unique(d["upsampling"]):
            m = (d["n"] == n) & (d["upsampling"] == up)
            if not m.any():
                continue
            lab = f"N={int(n):.0e}, sigma={up:g}" if up > 0 else f"N={int(n):.0e}, sigma auto"
            err = np.maximum(d["max_error"][m], 1e-17)
            ax1.loglog(d["tol"][m], err, "o-", ms=3, label=lab)
            l = ax2.loglog(d["t_fast"][m], err, "o-", ms=3, label=lab)[0]
            ax2.axvline(d["t_ref_all"][m][0], color=l.get_color(), ls=":", lw=0.8)
    t = np.array([1e-13, 1])
    ax1.loglog(t, t, "k--", lw=0.8, label="error = tol")
    ax1.set_xlabel("requested tol (absolute, per S value)")
    ax1.set_ylabel("max |S_fast - S_direct|")
    ax2.set_xlabel("fast run time (s); dotted: direct sum, all vectors")
    ax2.set_ylabel("max |S_fast - S_direct|")
    ax1.legend(fontsize=7)
    ax2.legend(fontsize=7)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150, format=a.format)


if __name__ == "__main__":
    main()
