#!/usr/bin/env python3
"""Times Google Benchmark binaries against each other on a shared machine.

Runs each binary in turn, ROUNDS times, with --benchmark_repetitions=REPS, so that a change
in the machine's load falls on both; prints for every benchmark and binary the minimum and
the median of the real and CPU times over all repetitions, and the 1-minute load average
seen before each run (docs/performance.md, "First-action selection").

    python3 scripts/compare_benchmarks.py 'BM_FirstActionPowerDrill/' 3 3 \\
        before/benchmarks/tactex_benchmarks build/benchmarks/tactex_benchmarks
"""
import collections
import json
import os
import statistics
import subprocess
import sys


def main():
    if len(sys.argv) < 5:
        sys.exit(__doc__)
    pattern, reps, rounds, binaries = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4:]
    times = collections.defaultdict(lambda: collections.defaultdict(lambda: ([], [])))
    loads = []
    for _ in range(rounds):
        for binary in binaries:
            loads.append(os.getloadavg()[0])
            out = subprocess.run([binary, f'--benchmark_filter={pattern}',
                                  f'--benchmark_repetitions={reps}', '--benchmark_format=json'],
                                 capture_output=True, text=True, check=True).stdout
            for run in json.loads(out)['benchmarks']:
                if run.get('run_type') != 'iteration':
                    continue
                to_ms = {'ns': 1e-6, 'us': 1e-3, 'ms': 1.0, 's': 1e3}[run['time_unit']]
                times[run['run_name']][binary][0].append(run['real_time'] * to_ms)
                times[run['run_name']][binary][1].append(run['cpu_time'] * to_ms)
    print(f'load average (1 min) before the runs: {min(loads):.2f}-{max(loads):.2f}')
    for name, per_binary in times.items():
        for binary in binaries:
            real, cpu = per_binary[binary]
            print(f'{name:45s} {binary[-45:]:45s} real min {min(real):8.2f} '
                  f'med {statistics.median(real):8.2f}  cpu min {min(cpu):8.2f} '
                  f'med {statistics.median(cpu):8.2f} ms  (n={len(real)})')


if __name__ == '__main__':
    main()
