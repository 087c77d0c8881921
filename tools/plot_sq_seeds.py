#!/usr/bin/python3
"""S(q) of groups of packings (e.g. the seeds of one friction), each group's vectors pooled, on one
plot: the paper's Figs. 1 and 3 from packings made here. Uses the jampack Python module (build it
with the README's build; run with PYTHONPATH=build/python).

Usage: PYTHONPATH=build/python /usr/bin/python3 tools/plot_sq_seeds.py \\
           --group "mu_s = 0.3" 'runs/mus0.3_*/final.data' [--group LABEL GLOB ...] \\
           --qmax 8 --dq 0.1 -o FIG.png [--csv TABLE.csv] [--logy] [--xmax 3]
For each packing: jampack.StructureFactor(qmax, dq) (the gated NUFFT of `jampack sq`); the
half-space vectors of every packing of a group are pooled by |q| bin (bins centred on multiples of
dq, as `jampack sq`): S_mean over the pooled vectors, S_sem their standard deviation / sqrt(count).
The legend gives each group's mean phi (of the packings' radii and boxes) and its count. The CSV:
group,phi,q_mean,S_mean,S_sem,n_vectors (n_vectors counts q and -q, as jampack sq).
"""
import argparse
import glob
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

try:
    import jampack
except ImportError:
    sys.exit("plot_sq_seeds.py: cannot import jampack; build it (README) and set PYTHONPATH=build/python")


def pooled(paths, qmax, dq):
    qs, Ss, phis = [], [], []
    for path in paths:
        snap = jampack.read(path)
        per = jampack.StructureFactor(qmax=qmax, dq=dq).compute(snap).per_vector()
        qs.append(per["q"][::2])  # each half-space vector once (its negative follows it)
        Ss.append(per["S"][::2])
        phis.append(np.sum(4 / 3 * np.pi * snap.radii ** 3) / snap.box.volume)
    q, S = np.concatenate(qs), np.concatenate(Ss)
    k = np.floor(q / dq + 0.5).astype(np.int64)
    rows = []
    for b in np.unique(k):
        m = k == b
        n = int(m.sum())
        sem = float(np.std(S[m], ddof=1) / np.sqrt(n)) if n > 1 else 0.0
        rows.append((float(q[m].mean()), float(S[m].mean()), sem, 2 * n))
    return float(np.mean(phis)), rows


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--group", nargs=2, action="append", metavar=("LABEL", "GLOB"), required=True)
    ap.add_argument("--qmax", type=float, default=8.0)
    ap.add_argument("--dq", type=float, default=0.1)
    ap.add_argument("--xmax", type=float, default=None, help="largest q plotted (default qmax)")
    ap.add_argument("--logy", action="store_true")
    ap.add_argument("--csv", default=None)
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    fig, ax = plt.subplots(figsize=(6.4, 4.2))
    table = ["group,phi,q_mean,S_mean,S_sem,n_vectors"]
    for label, pattern in a.group:
        paths = sorted(glob.glob(pattern))
        if not paths:
            sys.exit(f"plot_sq_seeds.py: --group {label!r}: no file matches {pattern}")
        phi, rows = pooled(paths, a.qmax, a.dq)
        q, S, e = (np.array([r[i] for r in rows]) for i in range(3))
        keep = q <= (a.xmax or a.qmax)
        ax.errorbar(q[keep], S[keep], yerr=e[keep], marker="o", ms=3, lw=1, capsize=1.5,
                    label=f"{label} (phi {phi:.4f}, {len(paths)} packing{'s' if len(paths) > 1 else ''})")
        table += [f"{label},{phi:.6f},{r[0]:.17g},{r[1]:.17g},{r[2]:.17g},{r[3]}" for r in rows]
    ax.set_xlabel("q sigma")
    ax.set_ylabel("S(q)")
    if a.logy:
        ax.set_yscale("log")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(a.output, dpi=130)
    if a.csv:
        with open(a.csv, "w") as f:
            f.write("\n".join(table) + "\n")


if __name__ == "__main__":
    main()
