#!/usr/bin/env python3
"""Writes the protocol case files of the paper's isotropic packings (cases/paper/) and a small
variant of each that runs on a laptop in minutes (cases/small/), and the N = 1e5 time sequence of
Fig. 4 (cases/timeline/), so that every case shares one set of defaults. Run from the repository root: /usr/bin/python3 tools/make_cases.py

Defaults (the paper states neither its damping nor its barostat): the LAMMPS study of
../shared/lammps/README.md (last sections) -- gamma_n = 0.2 (mass_velocity), Pdamp = 12,
ptemp = 0.01, drag = 0.2 -- matched the paper's early time line and jammed phi within ~0.005.
ptemp is scaled with the target pressure (ptemp = 0.01 P / 1e-5: the same barostat drive of the
dilute start at any P; at P = 1e-3 with ptemp 0.01 the compression drives collisions of speed ~1
sigma/tau and the run stops at an overlap of half a radius within 400 steps).
RESULTS.md records how close each case comes. Rolling and twisting follow Luding 2008 as in
the paper's deck (in.jam): k_r = k_t, gamma_r = x_gt gamma_n m_eff(=0.5), mu_tw = mu_t R_eff.
The sliding-friction legend of Fig. 1 is not in the text: mu_s = 0, 0.1, 0.2, 0.3, 1.0 was the first
assumption (the paper gives phi = 0.639, 0.624, 0.611, 0.594, 0.590 for its five values); the End
Matter's sweep uses 0, 0.03, 0.1, 0.3, so mu_s = 0.03 is here too (Fig. 1b is then most likely
0, 0.03, 0.1, 0.3 and one value above 0.3).
"""
import os
import re

KN, GN, XGT, REFF = 1.0, 0.2, 0.5, 0.25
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
         pressures=(1e-5,), pdamp=12.0, drag=0.2, gn=GN, max_steps=100_000_000, seed=12345,
         thermo_every=10000, snapshots=(100000, 200000), ptemp=0.01, ke_tol=1e-12, ke_of='all',
         pchain=0, ploop=1, damping='mass_velocity', xgt=XGT, dt=0.03, relax_gamma=1.0, relax_steps=2000,
         zero_velocities=True):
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
            pt = float(f'{ptemp * p / 1e-5:.6g}')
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
    for phi0 in (0.001, 0.1, 0.3):
        c.append(case(f'jam_mus0.3_phi0_{phi0}_N1e6', f'initial packing fraction phi0 = {phi0}', 1_000_000, phi0=phi0))
    c.append(case('jam_mus0.3_berendsen_N1e6', 'Berendsen barostat (suppresses the IRO in the paper)',
                  1_000_000, barostat='berendsen', pdamp=30.0))
    c.append(case('jam_mus0.3_drag2_N1e6', 'strong barostat drag (drag 2.0)', 1_000_000, drag=2.0))
    c.append(case('jam_mus0.3_overcompress_N1e6', 'over-compression: P = 1e-3, then 1e-5', 1_000_000,
                  pressures=(1e-3, 1e-5)))
    for f in (10, 100):
        c.append(case(f'jam_mus0.3_P{f}x_N1e6', f'target pressure x {f}', 1_000_000, pressures=(1e-5 * f,)))
    return c


def extreme_cases():
    # Stiff and extreme variants that exist only at small N (RESULTS.md, "Stiff and extreme").
    # P = 1e-7: overlaps 100 times smaller than at 1e-5. The barostat's drive is
    # (P - sigma) V / W with W = (N+1) ptemp Pdamp^2, so ptemp falls with P (1e-4, as every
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
    os.makedirs('cases/timeline', exist_ok=True)
    for name, text in timeline_cases():
        with open(f'cases/timeline/{name}.toml', 'w') as f:
            f.write(text)


if __name__ == '__main__':
    main()
