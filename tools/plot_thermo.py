#!/usr/bin/python3
"""Plot the thermo.csv of `jampack run` against the step counted over all stages: packing
fraction phi, pressure P = (pxx + pyy + pzz) / 3, translational kinetic energy per particle and
the mean contact number, with the stage boundaries as vertical lines.

Usage: /usr/bin/python3 tools/plot_thermo.py DIR/thermo.csv -o THERMO.png [--pressure P]
`step` counts within each stage (thermo.csv's contract); the run step is the stage's step plus the
last step of every earlier stage. --pressure draws the target pressure as a horizontal line.
P and KE are drawn on logarithmic axes (non-positive values, and values below 1e-20 of the
panel's largest -- the residue of a zeroed state -- left out).
"""
import argparse
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

COLUMNS = ("stage", "step", "ke_trans", "pxx", "pyy", "pzz", "phi", "z_mean")


def read(path):
    lines = [l for l in open(path) if not l.startswith("#")]
    if len(lines) < 2:
        sys.exit(f"{path}: no rows (expected the thermo.csv of jampack run)")
    d = np.atleast_1d(np.genfromtxt(lines, delimiter=",", names=True))
    missing = [c for c in COLUMNS if d.dtype.names is None or c not in d.dtype.names]
    if missing:
        sys.exit(f"{path}: missing column(s) {', '.join(missing)} (expected the thermo.csv of jampack run)")
    return d


def run_steps(d):
    """The step over all stages, and the run step at which each stage after the first begins."""
    total = np.empty(len(d))
    offset, boundaries, last_stage, last_step = 0.0, [], d["stage"][0], 0.0
    for i, (stage, step) in enumerate(zip(d["stage"], d["step"])):
        if stage != last_stage:
            offset += last_step
            boundaries.append(offset)
            last_stage = stage
        total[i] = offset + step
        last_step = step
    return total, boundaries


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("thermo")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--pressure", type=float, default=None, help="target pressure (a horizontal line)")
    ap.add_argument("--title", default=None)
    a = ap.parse_args()
    d = read(a.thermo)
    step, boundaries = run_steps(d)
    p = (d["pxx"] + d["pyy"] + d["pzz"]) / 3
    fig, axes = plt.subplots(4, 1, figsize=(6, 7.5), sharex=True)
    panels = [("phi", d["phi"], False), ("P", p, True), ("KE_trans / N", d["ke_trans"], True), ("Z (mean)", d["z_mean"], False)]
    for ax, (name, y, log) in zip(axes, panels):
        # Log axes skip zeros and the rounding residue of a zeroed state (a relax stage that sets
        # v = 0 leaves KE ~1e-46): values below 1e-20 of the panel's largest are not drawn.
        keep = (y > 1e-20 * np.nanmax(y)) & (y > 0) if log else np.isfinite(y)
        ax.plot(step[keep], y[keep], ".-", ms=2.5, lw=0.8)
        if log:
            ax.set_yscale("log")
        ax.set_ylabel(name)
        for b in boundaries:
            ax.axvline(b, color="0.6", lw=0.6, ls=":")
    if a.pressure:
        axes[1].axhline(a.pressure, color="k", lw=0.6, ls="--")
    axes[-1].set_xlabel("step (all stages)")
    if a.title:
        axes[0].set_title(a.title, fontsize=9)
    fig.tight_layout()
    fig.savefig(a.output, dpi=150)


if __name__ == "__main__":
    main()
