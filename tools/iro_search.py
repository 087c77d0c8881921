#!/usr/bin/env python3
"""The protocol search of the paper's intermediate-range order (IRO): runs one point of the
unstated parameters (barostat drag, Pdamp, ptemp, pchain, the contact damping, the relax stage, dt)
for the frictional (mu_s = 0.3) and the frictionless packing from the same random start, and
measures what the paper states of its time line (N = 1e6, phi0 = 0.01):

  phi(1e5), phi(2e5)   compress-stage steps; paper 0.600 / 0.629 (mu_s = 0), 0.572 / 0.593 (0.3)
  R = max S(q) over q sigma in [0.1, 0.63] / max S over the primary peak (q sigma in [5, 8]),
      at 1e5 steps; the paper's Fig. 4b inset: "comparable to the primary neighbour peak" (R ~ 1)
  D = max S over [0.1, 0.63] at 2e5 / the same at 1e5; the paper scales 1e5 by 0.02 (D ~ 0.02)
  c_16 spread: standard deviation of c_W (W = 16) and the fraction outside 1 +- 1 % at 1e5

S(q) is `jampack sq` (NUFFT, gated against the direct sum), binned at one reciprocal spacing;
coordination is `jampack coord` (exact counts). Each point appends one JSON line to RESULTS_FILE
and prints it; `--table` prints the Markdown table of a results file.

  /usr/bin/python3 tools/iro_search.py --name drag0 --n 30000 --set drag=0 \
      --out /tmp/iro_search [--threads 1] [--jampack build/jampack] [--frictions 0.3,0.0]
  /usr/bin/python3 tools/iro_search.py --table /tmp/iro_search/points.jsonl

--set takes make_cases.case() keywords: drag, pdamp, ptemp, pchain, ploop, gn, damping, xgt, dt,
relax_gamma, relax_steps, zero_velocities, phi0, seed, mur, mut (comma separated, key=value).
"""
import argparse
import csv
import json
import os
import subprocess
import sys
import time

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import make_cases  # noqa: E402

LOWQ = (0.1, 0.63)
PRIMARY = (5.0, 8.0)
PAPER = {0.3: (0.572, 0.593), 0.0: (0.600, 0.629)}
TYPES = {'drag': float, 'pdamp': float, 'ptemp': float, 'pchain': int, 'ploop': int, 'gn': float,
         'damping': str, 'xgt': float, 'dt': float, 'relax_gamma': float, 'relax_steps': int,
         'zero_velocities': lambda v: v.lower() in ('1', 'true', 'yes'), 'phi0': float, 'seed': int,
         'mur': float, 'mut': float}


def parse_set(text):
    out = {}
    for item in filter(None, (text or '').split(',')):
        k, v = item.split('=', 1)
        if k not in TYPES:
            raise SystemExit(f'iro_search: --set {k}: not one of {", ".join(TYPES)}')
        out[k] = TYPES[k](v)
    return out


def read_rows(path):
    with open(path) as f:
        lines = [ln for ln in f if not ln.startswith('#')]
    return list(csv.DictReader(lines))


def phi_at(thermo, step):
    for r in thermo:
        if r['stage'] == '2' and int(r['step']) == step:
            return float(r['phi'])
    raise SystemExit(f'iro_search: thermo.csv has no row at compress step {step}')


def sq_metrics(rows, frame):
    pts = [(float(r['q_mean']), float(r['S_mean']), float(r['S_sem'])) for r in rows if int(r['frame']) == frame]
    low = [p for p in pts if LOWQ[0] <= p[0] <= LOWQ[1]]
    prim = [p for p in pts if PRIMARY[0] <= p[0] <= PRIMARY[1]]
    lmax = max(low, key=lambda p: p[1]) if low else (float('nan'),) * 3
    pmax = max(p[1] for p in prim) if prim else float('nan')
    return {'lowq_S': lmax[1], 'lowq_q': lmax[0], 'lowq_sem': lmax[2], 'primary': pmax,
            'q_min': min(p[0] for p in pts) if pts else float('nan')}


def run(cmd, log):
    t0 = time.time()
    with open(log, 'a') as f:
        f.write('$ ' + ' '.join(cmd) + '\n')
        f.flush()
        subprocess.run(cmd, check=True, stdout=f, stderr=subprocess.STDOUT)
    return time.time() - t0


def one_friction(args, mus, params, outdir):
    os.makedirs(outdir, exist_ok=True)
    kw = dict(params)
    name, text = make_cases.case('search', f'IRO search point {args.name}, mu_s = {mus}', args.n, mus=mus,
                                 max_steps=args.steps, thermo_every=min(5000, args.steps // 10),
                                 snapshots=(args.steps // 2, args.steps), **kw)
    case_path = os.path.join(outdir, 'case.toml')
    with open(case_path, 'w') as f:
        f.write(text)
    log = os.path.join(outdir, 'search.log')
    rund = os.path.join(outdir, 'run')
    wall = run([args.jampack, 'run', case_path, '-o', rund, '--threads', str(args.threads)], log)
    thermo = read_rows(os.path.join(rund, 'thermo.csv'))
    sq_csv = os.path.join(outdir, 'sq.csv')
    run([args.jampack, 'sq', os.path.join(rund, 'snapshots.h5'), '--frame', 'all', '--qmax', '8',
         '--threads', str(args.threads), '-o', sq_csv], log)
    sq = read_rows(sq_csv)
    m1, m2 = sq_metrics(sq, 0), sq_metrics(sq, 1)
    co_csv = os.path.join(outdir, 'c16.csv')
    run([args.jampack, 'coord', os.path.join(rund, 'snapshots.h5'), '--frame', '0', '--W', '16',
         '--threads', str(args.threads), '-o', co_csv], log)
    c = [float(r['c_W16']) for r in read_rows(co_csv)]
    mean = sum(c) / len(c)
    std = (sum((x - mean) ** 2 for x in c) / len(c)) ** 0.5
    outside = sum(1 for x in c if abs(x - 1) > 0.01) / len(c)
    half = args.steps // 2
    return {'mus': mus, 'phi_1e5': phi_at(thermo, half), 'phi_2e5': phi_at(thermo, args.steps),
            'R': m1['lowq_S'] / m1['primary'], 'D': m2['lowq_S'] / m1['lowq_S'],
            'lowq_S_1e5': m1['lowq_S'], 'lowq_q_1e5': m1['lowq_q'], 'lowq_sem_1e5': m1['lowq_sem'],
            'primary_1e5': m1['primary'], 'lowq_S_2e5': m2['lowq_S'], 'lowq_q_2e5': m2['lowq_q'],
            'q_min': m1['q_min'], 'c16_std_1e5': std, 'c16_outside_1e5': outside, 'wall_s': wall,
            'case': case_path}


def table(path):
    print('| point | set | N | mu_s | phi(1e5) | phi(2e5) | R | D | S_low(1e5) at q | c16 std / outside |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    with open(path) as f:
        for ln in f:
            p = json.loads(ln)
            for r in p['frictions']:
                print(f"| {p['name']} | {p['set'] or 'defaults'} | {p['n']} | {r['mus']} | {r['phi_1e5']:.4f} | "
                      f"{r['phi_2e5']:.4f} | {r['R']:.3f} | {r['D']:.3f} | {r['lowq_S_1e5']:.3f} at "
                      f"{r['lowq_q_1e5']:.3f} | {r['c16_std_1e5']:.4f} / {r['c16_outside_1e5']:.3f} |")


def main():
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--name')
    ap.add_argument('--n', type=int, default=30000)
    ap.add_argument('--steps', type=int, default=200000, help='compress steps; frames at steps/2 and steps')
    ap.add_argument('--set', default='')
    ap.add_argument('--out', default='/tmp/iro_search')
    ap.add_argument('--threads', type=int, default=1)
    ap.add_argument('--jampack', default='build/jampack')
    ap.add_argument('--frictions', default='0.3,0.0')
    ap.add_argument('--table')
    args = ap.parse_args()
    if args.table:
        return table(args.table)
    params = parse_set(args.set)
    rows = []
    for mus in (float(x) for x in args.frictions.split(',')):
        rows.append(one_friction(args, mus, params, os.path.join(args.out, f'{args.name}_N{args.n}', f'mus{mus}')))
    point = {'name': args.name, 'set': args.set, 'n': args.n, 'steps': args.steps, 'frictions': rows,
             'command': ' '.join(sys.argv)}
    with open(os.path.join(args.out, 'points.jsonl'), 'a') as f:
        f.write(json.dumps(point) + '\n')
    print(json.dumps(point))


if __name__ == '__main__':
    main()
