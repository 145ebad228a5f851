#!/usr/bin/env python3
"""Issue 12's wall-clock benchmarks, two builds alternated.

    python3 docs/bench/alternate.py OLD_NARTPLAN NEW_NARTPLAN [ROUNDS]

Run from the repository's root with two release binaries of `nartplan`
(e.g. the issue start's `1983fc5` and `main`). Every round runs each job
with both binaries, the order swapped every round; prints each run, then
per job the medians, their spread, the median of the rounds' old / new
ratios and whether both wrote the same output file. Only those ratios
mean something on a machine whose speed varies between rounds.
"""
import filecmp
import os
import statistics
import subprocess
import sys
import tempfile
import time

old, new = sys.argv[1], sys.argv[2]
rounds = int(sys.argv[3]) if len(sys.argv) > 3 else 5
builds = {'old': old, 'new': new}
out_dir = tempfile.mkdtemp(prefix='nartplan-bench-')


def has_option(binary, command, option):
    text = subprocess.run([binary, command, '--help'], capture_output=True, text=True).stdout
    return option in text


# The replan's --threads came later: a build without it runs one thread.
replan_threads = {b: has_option(path, 'replan', '--threads') for b, path in builds.items()}

jobs = []
for case in ['baseline-a', 'uavs2', 'uavs3', 'uavs5', 'uavs8']:
    jobs.append((f'chain {case}', ['plan', f'docs/bench/{case}.toml', '--chains', '1',
                                    '--per-level', '1053', '--seed', '1', '--threads', '1'], 99_855))
jobs.insert(0, ('chain env-a', ['plan', 'examples/env-a.toml', '--chains', '1',
                                '--per-level', '1053', '--seed', '1', '--threads', '1'], 99_855))
for threads in ['1', '2']:
    jobs.append((f'paper plan {threads} thread(s)',
                 ['plan', 'examples/env-a.toml', '--threads', threads], None))
replan = ['replan', 'examples/env-a.toml', 'examples/env-a.plan.json', '--at', '30', '--lost', '1']
jobs.append(('replan 1 thread', replan, None))

times = {}
for r in range(rounds):
    for name, args, _ in jobs:
        order = ['old', 'new'] if r % 2 == 0 else ['new', 'old']
        for b in order:
            extra = ['--threads', '1'] if name.startswith('replan') and replan_threads[b] else []
            out = os.path.join(out_dir, f'{name.replace(" ", "_")}-{b}.json')
            t0 = time.perf_counter()
            subprocess.run([builds[b]] + args + extra + ['--quiet', '-o', out], check=True,
                           stdout=subprocess.DEVNULL)
            dt = time.perf_counter() - t0
            times.setdefault((name, b), []).append(dt)
            print(f'  round {r} {name} {b} {dt:.3f} s', flush=True)

for name, _, n in jobs:
    line = name
    for b in ['old', 'new']:
        v = times[(name, b)]
        med = statistics.median(v)
        rate = f' ({n / med / 1000:.0f}k candidates/s)' if n else ''
        line += f' | {b} median {med:.3f} s{rate} [{min(v):.3f}-{max(v):.3f}]'
    ratios = [a / b for a, b in zip(times[(name, 'old')], times[(name, 'new')])]
    line += f' | old/new median {statistics.median(ratios):.2f}'
    same = filecmp.cmp(os.path.join(out_dir, f'{name.replace(" ", "_")}-old.json'),
                       os.path.join(out_dir, f'{name.replace(" ", "_")}-new.json'), shallow=False)
    line += ' | same file' if same else ' | files differ'
    print(line, flush=True)
