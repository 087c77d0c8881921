#!/usr/bin/python3
"""Profiles of a poured bed at rest (issue 34's hydrostatic and layering checks), through the
jampack Python module.

Usage: PYTHONPATH=build/python /usr/bin/python3 tools/bed_profile.py CASE.toml BED.h5
           [--slab 48:52] [--dz 0.02] [--stress-width 2] [--csv PROFILE.csv] [--png PROFILE.png]

* phi(z): the exact local packing fraction of the plane at height z, the area the spheres cut
  from it over the box's cross-section A = lx ly:  phi(z) = sum_i pi (R_i^2 - (z - z_i)^2)_+ / A.
  Next to the flat floor it oscillates with period ~ the diameter (wall layering); its first
  maxima are reported.
* sigma_zz(z): the contact stress of horizontal slabs [z0, z0 + w): the per-particle pair virial
  W_i = 1/2 sum_j r_ij F_ij^T of the spheres centred in the slab (jampack.Forces with the bed's
  own springs, springs='state') over the slab's volume A w, compressive positive. A bed at rest
  carries the weight of what lies above: sigma_zz(z) ~ sum_{z_i > z} m_i |g| / A (hydrostatic in
  the sense of the load, not of an isotropic pressure), away from the floor (where the floor's
  contacts, not the pairs', carry the load) and the free surface.
* The floor force (sum of the floor contacts' z forces) against the bed's weight N m |g|.
* phi_s: the mean of phi(z) over --slab, the paper's normalisation for `jampack coord --phi`.
"""
import argparse
import sys
import tomllib

import numpy as np

try:
    import jampack
except ImportError:
    sys.exit("bed_profile.py: cannot import jampack; build it (README) and set PYTHONPATH=build/python")


def phi_profile(z_grid, z, r, area):
    """Area fraction cut from the plane at each z_grid by spheres of centres z and radii r."""
    out = np.zeros_like(z_grid)
    order = np.argsort(z)
    zs, rs = z[order], r[order]
    r_max = rs.max()
    for k, zk in enumerate(z_grid):
        lo, hi = np.searchsorted(zs, [zk - r_max, zk + r_max])
        d2 = rs[lo:hi] ** 2 - (zk - zs[lo:hi]) ** 2
        out[k] = np.pi * d2[d2 > 0].sum() / area
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("case")
    ap.add_argument("bed")
    ap.add_argument("--slab", default=None, help="z0:z1 for phi_s (default: the middle 4 sigma of the bed)")
    ap.add_argument("--dz", type=float, default=0.02, help="phi(z) grid step")
    ap.add_argument("--stress-width", type=float, default=2.0, help="slab width for sigma_zz(z)")
    ap.add_argument("--csv", default=None, help="write z, phi(z) and the stress slabs here")
    ap.add_argument("--png", default=None, help="plot phi(z) and sigma_zz(z) against the weight above")
    a = ap.parse_args()

    with open(a.case, "rb") as f:
        case = tomllib.load(f)
    g = np.asarray(case.get("gravity", {}).get("acceleration", [0, 0, 0]), float)
    if not (g[2] < 0 and g[0] == 0 and g[1] == 0):
        sys.exit(f"{a.case}: [gravity] acceleration: expected [0, 0, -g] with g > 0 (a bed on a floor)")
    z_floor = float(case.get("walls", {}).get("zlo", np.nan))
    if not np.isfinite(z_floor):
        sys.exit(f"{a.case}: [walls] zlo: a bed needs a floor")
    density = float(case["particles"].get("density", 1.909859317102744))

    snap = jampack.read(a.bed)
    x, r = np.asarray(snap.positions), np.asarray(snap.radii)
    z = x[:, 2] - z_floor
    mass = density * 4.0 / 3.0 * np.pi * r ** 3
    H = snap.box.matrix
    area = H[0, 0] * H[1, 1]
    weight = mass.sum() * -g[2]
    top = (z + r).max()
    f = jampack.Forces(a.case, springs="state").compute(snap)
    W = np.asarray(f.particle_virial).reshape(len(z), 3, 3)
    # The floor force: every sphere's total force is pairs + floor + gravity; at rest the pair
    # forces sum to zero, so the floor's z force is sum(F_z) - sum(m g_z).
    floor_z = np.asarray(f.force)[:, 2].sum() - mass.sum() * g[2]

    zg = np.arange(0.0, top + a.dz, a.dz)
    phi = phi_profile(zg, z, r, area)
    if a.slab:
        z0, z1 = (float(v) for v in a.slab.split(":"))
    else:
        mid = 0.5 * top
        z0, z1 = mid - 2.0, mid + 2.0
    sel = (zg >= z0) & (zg <= z1)
    phi_s = phi[sel].mean()
    # Layering: the maxima of phi(z) within 5 diameters of the floor.
    d = 2 * r.mean()
    near = zg < 5 * d
    peaks = [k for k in range(1, len(zg) - 1) if near[k] and phi[k] > phi[k - 1] and phi[k] >= phi[k + 1]
             and phi[k] > 0.3]

    w = a.stress_width
    edges = np.arange(0.0, top, w)
    rows = []
    for lo in edges:
        inside = (z >= lo) & (z < lo + w)
        if not inside.any():
            continue
        sigma = W[inside, 2, 2].sum() / (area * w)
        mid = lo + 0.5 * w
        above = mass[z > mid].sum() * -g[2] / area
        rows.append((lo, lo + w, sigma, above))

    print(f"bed: N = {len(z)}, A = {area:.6g}, top {top:.4f} above the floor, weight {weight:.10g}")
    print(f"floor force {floor_z:.10g} (weight {weight:.10g}, ratio {floor_z / weight:.8f})")
    print(f"phi_s over {z0:g} <= z <= {z1:g}: {phi_s:.4f}")
    print("wall layering, phi(z) maxima within 5 diameters of the floor (z/d: phi): "
          + ", ".join(f"{zg[k] / d:.3f}: {phi[k]:.3f}" for k in peaks))
    print("sigma_zz of slabs [z0, z1) against the weight above their middle per area:")
    for lo, hi, sigma, above in rows:
        ratio = sigma / above if above > 0 else float("nan")
        print(f"  {lo:7.2f} {hi:7.2f}  sigma_zz {sigma:.6e}  weight above / A {above:.6e}  ratio {ratio:.4f}")
    if a.csv:
        with open(a.csv, "w") as out:
            out.write(f"# bed_profile.py {a.case} {a.bed}: phi_s({z0:g}:{z1:g}) = {phi_s:.6f}; floor force / weight = "
                      f"{floor_z / weight:.8f}\n")
            out.write("# kind,z0,z1,value,weight_above_per_area\n")
            for zk, p in zip(zg, phi):
                out.write(f"phi,{zk:.6g},{zk:.6g},{p:.6g},\n")
            for lo, hi, sigma, above in rows:
                out.write(f"sigma_zz,{lo:.6g},{hi:.6g},{sigma:.6g},{above:.6g}\n")
    if a.png:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, (ax1, ax2) = plt.subplots(1, 2, figsize=(9, 4), sharey=True)
        ax1.plot(phi, zg / d, lw=0.8)
        ax1.axhspan(z0 / d, z1 / d, color="0.9")
        ax1.set_xlabel(r"$\phi(z)$")
        ax1.set_ylabel(r"$z/\sigma$ above the floor")
        mids = np.array([0.5 * (lo + hi) for lo, hi, _, _ in rows]) / d
        ax2.plot([s for _, _, s, _ in rows], mids, "o", label=r"$\sigma_{zz}$ of slabs (pair virial)")
        ax2.plot([ab for _, _, _, ab in rows], mids, "-", label="weight above / A")
        ax2.set_xlabel(r"$\sigma_{zz}$ (k/$\sigma$)")
        ax2.legend(fontsize=8)
        fig.tight_layout()
        fig.savefig(a.png, dpi=120)


if __name__ == "__main__":
    main()
