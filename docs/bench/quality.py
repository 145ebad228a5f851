#!/usr/bin/env python3
"""Issue 12's quality benchmark: J of 20,000-candidate plans and replans
against the whole schedule's.

    python3 docs/bench/quality.py OLD_NARTPLAN NEW_NARTPLAN

Run from the repository's root. Prints the mean and median J over seeds of
a 20,000-candidate plan (env A and B; each build with its default chains
and with --chains 1), of one chain's whole schedule and of the default 15
chains' (the new build: without a budget both write the same plans), and
of a 20,000-candidate replan of examples/env-a.plan.json (UAV 1 lost at
step 30) against its whole schedule.
"""
import json
import os
import statistics
import subprocess
import sys
import tempfile

builds = {'old': sys.argv[1], 'new': sys.argv[2]}
out = os.path.join(tempfile.mkdtemp(prefix='nartplan-quality-'), 'out.json')


def run(b, args):
    subprocess.run([builds[b]] + args + ['--quiet', '-o', out], check=True,
                   stdout=subprocess.DEVNULL)
    with open(out) as f:
        return json.load(f)


def plan_j(b, mission, extra, seeds):
    return [run(b, ['plan', f'examples/{mission}.toml', '--seed', str(s), '--threads', '2'] + extra)
            ['metrics']['J'] for s in seeds]


def replan_j(b, extra, seeds):
    return [run(b, ['replan', 'examples/env-a.toml', 'examples/env-a.plan.json', '--at', '30',
                    '--lost', '1', '--seed', str(s)] + extra)['replan']['after']['J'] for s in seeds]


def show(name, v):
    print(f'{name}: mean {statistics.mean(v):.4f} median {statistics.median(v):.4f} '
          f'({len(v)} seeds)', flush=True)


for mission, full_seeds in [('env-a', 5), ('env-b', 3)]:
    for b in builds:
        show(f'{mission} {b} --budget 20000', plan_j(b, mission, ['--budget', '20000'], range(30)))
        show(f'{mission} {b} --budget 20000 --chains 1',
             plan_j(b, mission, ['--budget', '20000', '--chains', '1'], range(30)))
    show(f'{mission} whole schedule, one chain', plan_j('new', mission, ['--chains', '1'], range(30)))
    show(f'{mission} whole schedule, 15 chains', plan_j('new', mission, [], range(full_seeds)))
for b in builds:
    show(f'replan {b} --budget 20000', replan_j(b, ['--budget', '20000'], range(20)))
show('replan whole schedule, one chain', replan_j('new', ['--chains', '1'], range(10)))
show('replan whole schedule, 15 chains', replan_j('new', [], range(5)))
