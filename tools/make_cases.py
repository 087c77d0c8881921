#!/usr/bin/env python3
"""Writes the protocol case files of the paper's isotropic packings (cases/paper/) and a small
variant of each that runs on a laptop in minutes (cases/small/), the N = 1e5 time sequence of
Fig. 4 (cases/timeline/) and the End Matter's poured beds (cases/pour/), so that every case
shares one set of defaults. Run from the repository root: /usr/bin/python3 tools/make_cases.py

Defaults (the paper states neither its damping nor its barostat): the protocol search of RESULTS.md
("The protocol search for the paper's intermediate-range order", tools/iro_search.py) --
gamma_n = 0.3 (mass_velocity), Pdamp = 12, ptemp = 0.08, drag = 0, pchain = 0. Without drag (the
LAMMPS default) the barostat's box has inertia: it collapses onto the dilute gas and bounces, the
collapse packs clusters that friction keeps (the paper's early low-q peak), and gamma_n = 0.3 lets
the frictionless gas follow the box (the paper's frictionless time line). The earlier defaults
(gamma_n 0.2, ptemp 0.01, drag 0.2: the LAMMPS study of ../shared/lammps/README.md) matched phi(t)
but left almost no early structure (R = 0.11) and a frictionless phi(1e5) of 0.45.
ptemp is scaled with the target pressure (ptemp = 0.08 P / 1e-5: the same barostat drive of the
dilute start at any P; at P = 1e-3 with an unscaled ptemp the compression drives collisions of
speed ~1 sigma/tau and the run stops at an overlap of half a radius within a few hundred steps).
RESULTS.md records how close each case comes. Rolling and twisting follow Luding 2008 as in
the paper's deck (in.jam): k_r = k_t, gamma_r = x_gt gamma_n m_eff(=0.5), mu_tw = mu_t R_eff.
The sliding-friction legend of Fig. 1 is not in the text: mu_s = 0, 0.1, 0.2, 0.3, 1.0 was the first
assumption (the paper gives phi = 0.639, 0.624, 0.611, 0.594, 0.590 for its five values); the End
Matter's sweep uses 0, 0.03, 0.1, 0.3, so mu_s = 0.03 is here too (Fig. 1b is then most likely
0, 0.03, 0.1, 0.3 and one value above 0.3).
"""
import os
import re

KN, GN, XGT, REFF = 1.0, 0.3, 0.5, 0.25
DRAG, PTEMP, PDAMP = 0.0, 0.08, 12.0   # the barostat at P = 1e-5 (ptemp scales with P)
KT = 2.0 / 7.0 * KN


def interaction(mus, mur=0.0, mut=0.0, gn=GN, damping='mass_velocity', xgt=XGT):
    lines = ['[interaction]', f'kn = {KN}', f'damping = "{damping}"', f'gamma_n = {gn}']
    if mus > 0 or mur > 0 or mut > 0:
        lines += ['tangential = "linear_history"', f'kt = {KT!r}', f'xgamma_t = {xgt}', f'mu_s = {mus}']
    if mur > 0:
        gr = xgt * gn * 0.5
        lines += ['rolling = "sds"', f'k_roll = {KT!r}', f'gamma_roll = {gr!r}', f'mu_roll = {mur}']
    if mut > 0:
        gr = xgt * gn * 0.5
        lines += ['twisting = "sds"', f'k_twist = {KT * REFF**2!r}', f'gamma_twist = {gr * REFF**2!r}',
                  f'mu_twist = {mut * REFF!r}']
    return '\n'.join(lines)


def case(name, comment, n, mus=0.3, mur=0.0, mut=0.0, phi0=0.01, barostat='nose_hoover',
         pressures=(1e-5,), pdamp=PDAMP, drag=DRAG, gn=GN, max_steps=100_000_000, seed=12345,
         thermo_every=10000, snapshots=(100000, 200000), ptemp=PTEMP, ke_tol=1e-12, ke_of='all',
         pchain=0, ploop=1, damping='mass_velocity', xgt=XGT, dt=0.03, relax_gamma=1.0, relax_steps=2000,
         zero_velocities=True, scale_ptemp=True, shear_rate=None):
    out = [f'# {comment}', '# Written by tools/make_cases.py; edit that script, not this file.', '',
           interaction(mus, mur, mut, gn, damping, xgt), '',
           '[particles]', 'diameter = 1.0', 'density = 1.909859317102744   # unit mass', '',
           '[run]', f'dt = {dt}', f'seed = {seed}', '',
           '[initial]', 'kind = "random"', f'n = {n}', f'phi0 = {phi0}', '',
           '[[stage]]', 'kind = "relax"', f'gamma = {relax_gamma}', f'steps = {relax_steps}',
           f'zero_velocities = {"true" if zero_velocities else "false"}']
    for p in pressures:
        out += ['', '[[stage]]', 'kind = "compress"', f'barostat = "{barostat}"']
        if barostat == 'nose_hoover':
            # ptemp scales with the stage's pressure (ptemp is its value at P = 1e-5): the barostat's
            # drive of the dilute gas, (P - sigma) V / W with W = (N+1) ptemp Pdamp^2, is then that
            # of the paper's P = 1e-5 whatever the target (not the whole compression: once contacts
            # carry stress the target matters).
            pt = float(f'{ptemp * p / 1e-5:.6g}') if scale_ptemp else ptemp
            out += ['couple = "tri"', f'pressure = {p}', f'pdamp = {pdamp}', f'ptemp = {pt}', f'pchain = {pchain}']
            if ploop != 1:
                out += [f'ploop = {ploop}']
            out += [f'drag = {drag}']
        else:
            out += ['couple = "aniso"', f'pressure = {p}', f'pdamp = {pdamp}', 'modulus = 0.001']
        out += [f'ke_tol = {ke_tol}']
        if ke_of != 'all':
            out += [f'ke_of = "{ke_of}"']
        out += ['p_tol = 1e-3', 'check_every = 1000', f'max_steps = {max_steps}']
    if shear_rate:
        # The paper's shear of the jammed packing: strain 1 in xz at the inertial number
        # I = rate d / sqrt(P / rho) ~ 1e-3 (rate 2.3e-6 at P = 1e-5, rho = 6/pi), the height held at
        # the last stage's pressure by fix nph/sphere z beside fix deform (sim/shear.hpp).
        p = pressures[-1]
        out += ['', '[[stage]]', 'kind = "shear"', 'plane = "xz"', f'rate = {shear_rate}', 'strain = 1.0',
                'remap = "x"', 'normal = "pressure"', f'pressure = {p}', f'pdamp = {pdamp}',
                f'ptemp = {float(f"{ptemp * p / 1e-5:.6g}")}', f'drag = {drag}']
    snaps = ', '.join(str(s) for s in snapshots)
    out += ['', '[output]', f'thermo_every = {thermo_every}', f'snapshots = [{snaps}]',
            'checkpoint_every_minutes = 30', '']
    return name, '\n'.join(out)


def paper_cases():
    c = []
    for mus in (0.0, 0.03, 0.1, 0.2, 0.3, 1.0):
        for n, tag in ((1_000_000, '1e6'), (10_000_000, '1e7')):
            c.append(case(f'jam_mus{mus}_N{tag}', f'Fig. 1 sliding-friction sweep, mu_s = {mus}, N = {tag}', n, mus))
    for n, tag in ((1_000_000, '1e6'), (10_000_000, '1e7'), (80_000_000, '8e7')):
        c.append(case(f'jam_all0.3_N{tag}', f'mu_s = mu_r = mu_t = 0.3, N = {tag}', n, 0.3, 0.3, 0.3))
    c.append(case('jam_mus0_N8e7', 'frictionless, N = 8e7', 80_000_000, 0.0))
    # The paper's shear: the jammed all-friction packing sheared to strain 1 (phi drops by ~0.01);
    # frames entering each stage, at half the strain and at its end (14 492 754 shear steps).
    c.append(case('jam_all0.3_shear_N1e7', 'jam, then simple shear to strain 1 at I = 1e-3, mu_s = mu_r = mu_t = 0.3, '
                  'N = 1e7', 10_000_000, 0.3, 0.3, 0.3, shear_rate=2.3e-6, snapshots=(0, 7246377, 14492754)))
    for phi0 in (0.001, 0.1, 0.3):
        c.append(case(f'jam_mus0.3_phi0_{phi0}_N1e6', f'initial packing fraction phi0 = {phi0}', 1_000_000, phi0=phi0))
    c.append(case('jam_mus0.3_berendsen_N1e6', 'Berendsen barostat (suppresses the IRO in the paper)',
                  1_000_000, barostat='berendsen', pdamp=30.0))
    c.append(case('jam_mus0.3_drag2_N1e6', 'strong barostat drag (drag 2.0)', 1_000_000, drag=2.0))
    c.append(case('jam_mus0.3_overcompress_N1e6', 'over-compression: P = 1e-3, then 1e-5', 1_000_000,
                  pressures=(1e-3, 1e-5)))
    # "maintaining our original packing strategy": P x 10 keeps the default barostat (ptemp 0.08);
    # P x 100 cannot -- its drive of the dilute gas, (P - sigma) V / W, is 100 times the default's and
    # the run stops at an overlap of half a radius after ~1000 compress steps (N = 1000; RESULTS.md) --
    # so it scales ptemp with P as every other stage does.
    c.append(case('jam_mus0.3_P10x_N1e6', 'target pressure x 10, the default barostat', 1_000_000,
                  pressures=(1e-4,), scale_ptemp=False))
    c.append(case('jam_mus0.3_P100x_N1e6', 'target pressure x 100, ptemp x 100 (the default blows up)', 1_000_000,
                  pressures=(1e-3,)))
    return c


def extreme_cases():
    # Stiff and extreme variants that exist only at small N (RESULTS.md, "Stiff and extreme").
    # P = 1e-7: overlaps 100 times smaller than at 1e-5. The barostat's drive is
    # (P - sigma) V / W with W = (N+1) ptemp Pdamp^2, so ptemp falls with P (8e-4, as every
    # stage's ptemp scales with its pressure: case()), and the stop
    # rule's kinetic energy with P^2 (elastic energy ~ k delta^2, delta ~ P sigma / k). The rule
    # measures the non-rattlers: at 1e-7 the rattlers in free flight hold KE_trans/N ~ 1e-15 for
    # millions of steps after the backbone has come to rest. Its tolerance: the deck's rule at
    # 1e-5 (all particles, 1e-12) stopped the LAMMPS packing of tests/data with 2.4e-15 per
    # non-rattler, i.e. it asks the backbone for ~1e-14; times (1e-7 / 1e-5)^2: 1e-18 (RESULTS.md).
    return [case('jam_mus0.3_P1e-7_N1000', 'target pressure 1e-7 from the dilute start (stiff limit)', 1000,
                 pressures=(1e-7,), ke_tol=1e-18, ke_of='non_rattlers', max_steps=30_000_000)]


def timeline_cases():
    # The time sequence of the paper's Fig. 4 at N = 1e5 (box ~47 sigma, q sigma >= 0.14): the
    # frictional and the frictionless packing from the same dilute start, snapshots during the
    # compression, stopped at 2e5 / 4e5 steps (~10 / 15 minutes on 2 cores; RESULTS.md,
    # "Intermediate-range order at N = 10^5").
    return [case('jam_mus0.3_timeline_N1e5', 'Fig. 4 time sequence, mu_s = 0.3, N = 1e5', 100_000,
                 max_steps=200_000, thermo_every=5000, snapshots=(50000, 100000, 200000)),
            case('jam_mus0.0_timeline_N1e5', 'Fig. 4 time sequence, frictionless, N = 1e5', 100_000, mus=0.0,
                 max_steps=400_000, thermo_every=5000, snapshots=(50000, 100000, 200000, 400000))]


def iro_cases():
    # Issue 32 section 2: the jammed prepeak at the largest N this machine can jam (N = 3e5, L ~ 67
    # sigma, q_min sigma ~ 0.094), the three frictions from the same start, frames where the paper
    # shows them (1e5, 2e5 steps) and checkpoints every 30 minutes (runs longer than a session).
    return [case(f'jam_{tag}_iro_N3e5', f'the jammed prepeak at N = 3e5, {label}', 300_000, mus, mur, mut,
                 snapshots=(100000, 200000))
            for tag, label, mus, mur, mut in (('mus0.3', 'mu_s = 0.3', 0.3, 0.0, 0.0),
                                              ('all0.3', 'mu_s = mu_r = mu_t = 0.3', 0.3, 0.3, 0.3),
                                              ('mus0.0', 'frictionless', 0.0, 0.0, 0.0))]


def shear_cases():
    # Issue 34's shear validation at N = 1000 (cases/shear): jam from the dilute start, then shear
    # to strain 1 at I = 1e-3 with the height barostatted: ~15-25 minutes on one core each.
    return [case(f'jam_{tag}_shear_N1000', f'jam, then simple shear to strain 1 at I = 1e-3, {label}, N = 1000', 1000,
                 mus, mur, mut, max_steps=2_000_000, shear_rate=2.3e-6, snapshots=(0, 7246377, 14492754),
                 thermo_every=100000)
            for tag, label, mus, mur, mut in (('mus0.3', 'mu_s = 0.3', 0.3, 0.0, 0.0),
                                              ('all0.3', 'mu_s = mu_r = mu_t = 0.3', 0.3, 0.3, 0.3))]


def pour_case(name, comment, n, mus, box, batch, layer=None, g=1e-7, drop=10.0, settle_ke=1e-18,
              max_steps=50_000_000, thermo_every=100000):
    # The End Matter's beds: spheres released at rest drop_height above the bed onto a flat
    # frictionless floor under g = 1e-7 k sigma / m, periodic laterally (sim/pour.hpp).
    out = [f'# {comment}', '# Written by tools/make_cases.py; edit that script, not this file.', '',
           interaction(mus), '',
           '[particles]', 'diameter = 1.0', 'density = 1.909859317102744   # unit mass', '',
           '[run]', 'dt = 0.03', 'seed = 12345', '',
           '[walls]', 'zlo = 0.0', 'tangential = "none"   # the frictionless floor', '',
           '[gravity]', f'acceleration = [0.0, 0.0, {-g}]', '',
           '[initial]', 'kind = "empty"', f'box_xy = [{box}, {box}]', '',
           '[[stage]]', 'kind = "pour"', f'n = {n}', f'batch = {batch}', f'drop_height = {drop}']
    if layer:
        out += [f'layer = {layer}']
    out += [f'settle_ke = {settle_ke}', f'max_steps = {max_steps}', '',
            '[output]', f'thermo_every = {thermo_every}', 'checkpoint_every_minutes = 30', '']
    return name, '\n'.join(out)


def pour_cases():
    # The four beds of the End Matter (phi_s in 48 <= z <= 52 sigma: 0.641, 0.637, 0.630, 0.616)
    # and a small variant of each that runs here in minutes (10 x 10 sigma, 2000 spheres, a bed
    # ~17 sigma deep: too shallow for the 48-52 sigma slab, a check of the protocol only), and a deep
    # one (20 x 20 sigma, 32000 spheres, ~67 sigma) whose 48-52 sigma slab is the paper's.
    c = []
    for mus in (0.0, 0.03, 0.1, 0.3):
        c.append(pour_case(f'pour_mus{mus}_N2e6', f'End Matter pour, mu_s = {mus}, 160 x 160 sigma, N = 2e6',
                           2_000_000, mus, 160.0, 20000))
        c.append(pour_case(f'pour_mus{mus}_N2000', f'Small variant of pour_mus{mus}_N2e6 (10 x 10 sigma, N = 2000)',
                           2000, mus, 10.0, 500, layer=12.0, max_steps=20_000_000, thermo_every=20000))
        c.append(pour_case(f'pour_mus{mus}_N3.2e4', f'Deep variant of pour_mus{mus}_N2e6 (20 x 20 sigma, N = 32000: a bed '
                           '~67 sigma deep, for phi_s in 48-52 sigma; ~6 core-hours here)',
                           32000, mus, 20.0, 2000, layer=12.0, max_steps=50_000_000, thermo_every=50000))
    return c


def small(name, text):
    # The same protocol at N = 1000 (4000 for the 1e7/8e7 rows), capped at 2e6 steps.
    n = 4000 if ('1e7' in name or '8e7' in name) else 1000
    text = re.sub(r'^n = [0-9]+$', f'n = {n}', text, flags=re.M)
    text = text.replace('max_steps = 100000000', 'max_steps = 2000000')
    tag = name.rsplit('_N', 1)[0]
    return f'{tag}_N{n}', text.replace('# Written by', f'# Small variant (N = {n}) of cases/paper/{name}.toml.\n# Written by')


def main():
    os.makedirs('cases/paper', exist_ok=True)
    os.makedirs('cases/small', exist_ok=True)
    for name, text in paper_cases():
        with open(f'cases/paper/{name}.toml', 'w') as f:
            f.write(text)
        sname, stext = small(name, text)
        with open(f'cases/small/{sname}.toml', 'w') as f:
            f.write(stext)
    for name, text in extreme_cases():
        with open(f'cases/small/{name}.toml', 'w') as f:
            f.write(text)
    os.makedirs('cases/iro', exist_ok=True)
    for name, text in iro_cases():
        with open(f'cases/iro/{name}.toml', 'w') as f:
            f.write(text)
    os.makedirs('cases/pour', exist_ok=True)
    for name, text in pour_cases():
        with open(f'cases/pour/{name}.toml', 'w') as f:
            f.write(text)
    for name, text in shear_cases():
        with open(f'cases/shear/{name}.toml', 'w') as f:
            f.write(text)
    os.makedirs('cases/timeline', exist_ok=True)
    for name, text in timeline_cases():
        with open(f'cases/timeline/{name}.toml', 'w') as f:
            f.write(text)


if __name__ == '__main__':
    main()
