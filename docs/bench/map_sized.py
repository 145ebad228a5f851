#!/usr/bin/env python3
"""Map-sized missions: the commands a user runs on a mission made from a map,
timed for two builds alternated, and whether both wrote the same files.

    python3 docs/bench/map_sized.py OLD_NARTPLAN NEW_NARTPLAN [ROUNDS]

Run from the repository's root. The mission is `grid
examples/search-area.geojson --cell 41.7 --uavs 8` (69 x 59 cells, 3,291
valid, 8 UAVs of about 400 steps, the example's no-fly zone and POC
points), made by the new build; its plan is the new build's
1,000,000-candidate plan (one chain, seed 1). Per round and build, wall
clock of: `eval` of that plan; `plan --budget 20000` (default chains, seed
= round); `simulate --trials 100`; `simulate --trials 2 --policy replan
--threads 1` (the in-flight loop: UAVs that meet replan). Prints the median
of each and the median of the rounds' old / new ratios (this machine's
speed varies by tens of percent from hour to hour: only ratios from one run
mean something).
"""
import os
import statistics
import subprocess
import sys
import tempfile
import time

old, new = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
tmp = tempfile.mkdtemp(prefix='nartplan-map-sized-')
mission = os.path.join(tmp, 'map.toml')
plan = os.path.join(tmp, 'map.plan.json')


def run(args, out=None):
    with open(out or os.devnull, 'wb') as f:
        subprocess.run(args, check=True, stdout=f, stderr=subprocess.DEVNULL)


run([new, 'grid', 'examples/search-area.geojson', '--cell', '41.7', '--no-fly',
     'examples/search-nofly.geojson', '--poc', 'examples/search-poc.geojson', '--uavs', '8',
     '-o', mission])
run([new, 'plan', mission, '--chains', '1', '--budget', '1000000', '--seed', '1', '-q',
     '-o', plan])

jobs = {
    'eval': lambda b, r, o: [b, 'eval', mission, plan, '--json'],
    'plan --budget 20000': lambda b, r, o: [b, 'plan', mission, '--budget', '20000',
                                            '--seed', str(r), '-q', '-o', o],
    'simulate --trials 100': lambda b, r, o: [b, 'simulate', mission, plan, '--trials', '100',
                                              '--json'],
    'simulate --trials 2 --policy replan': lambda b, r, o: [b, 'simulate', mission, plan,
                                                            '--trials', '2', '--policy', 'replan',
                                                            '--threads', '1', '--json'],
}
times = {(j, b): [] for j in jobs for b in ('old', 'new')}
ratios = {j: [] for j in jobs}
same = {j: True for j in jobs}
for r in range(rounds):
    for j, cmd in jobs.items():
        outs = {}
        for b, binary in (('old', old), ('new', new)):
            o = os.path.join(tmp, f'{b}.out')
            t0 = time.perf_counter()
            run(cmd(binary, r, o), None if '-o' in cmd(binary, r, o) else o)
            times[(j, b)].append(time.perf_counter() - t0)
            with open(o, 'rb') as f:
                outs[b] = f.read()
        same[j] &= outs['old'] == outs['new']
        ratios[j].append(times[(j, 'old')][-1] / times[(j, 'new')][-1])
for j in jobs:
    print(f"{j}: old {statistics.median(times[(j, 'old')]):.3f} s, "
          f"new {statistics.median(times[(j, 'new')]):.3f} s, "
          f"old/new {statistics.median(ratios[j]):.2f}x ({rounds} rounds), "
          f"{'the same output' if same[j] else 'the outputs DIFFER'}", flush=True)
