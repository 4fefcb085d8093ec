# Copyright 2026 AUV formation team
#
# Licensed under the Apache License, Version 2.0 (the "License");
# you may not use this file except in compliance with the License.
# You may obtain a copy of the License at
#
#     http://www.apache.org/licenses/LICENSE-2.0
#
# Unless required by applicable law or agreed to in writing, software
# distributed under the License is distributed on an "AS IS" BASIS,
# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.
# See the License for the specific language governing permissions and
# limitations under the License.

"""
``make bench``: speed of the node graph against the monolithic runner, in one run.

Every number is a ratio measured in this run (these machines are shared and noisy; no
wall-clock limit is asserted anywhere). The graph's real-time factor is the *marginal*
rate of the lockstep loop: the launcher is run for two durations and
``(sim2 - sim1) / (wall2 - wall1)`` removes process start-up and DDS discovery from it.

Usage::

    bench [--scenario scenario1] [--vehicles 3 5 9] [--short 30] [--long 90]
          [--out bench/results.json]

The sweep engine's throughput has its own benchmark (``python -m auv_sweep.bench``);
``make bench`` runs both.
"""

from __future__ import annotations

import argparse
import json
import os
from pathlib import Path
import resource
import subprocess
import sys
import tempfile
import time

from auv_bringup.runner import run
from auv_bringup.scenario import load_scenario


def _workspace() -> Path:
    ws = os.environ.get('AUV_WS')
    if ws:
        return Path(ws)
    return Path(__file__).resolve().parents[3]


def graph_run(scenario: str, n: int, duration: float, extra: list[str],
              domain_id: int) -> float:
    """Wall time (s) of one launcher run of ``duration`` sim seconds."""
    ws = _workspace()
    with tempfile.TemporaryDirectory(prefix='auv-bench-') as tmp:
        cmd = ['bash', str(ws / 'scripts' / 'run_formation.sh'), scenario, '--vehicles',
               str(n), '--duration', f'{duration:g}', '--out', tmp, '--no-analysis', *extra]
        if domain_id is not None:
            cmd += ['--domain-id', str(domain_id)]
        t0 = time.perf_counter()
        proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
        wall = time.perf_counter() - t0
        if proc.returncode != 0:
            tail = '\n'.join(proc.stdout.strip().splitlines()[-15:])
            raise RuntimeError(f'launcher failed ({proc.returncode}) for {n} vehicles:\n{tail}')
    return wall


def marginal_rtf(scenario: str, n: int, short: float, long: float, extra: list[str],
                 domain_id: int) -> tuple[float, float, float]:
    """(marginal real-time factor, wall of the short run, wall of the long run)."""
    w1 = graph_run(scenario, n, short, extra, domain_id)
    w2 = graph_run(scenario, n, long, extra, domain_id)
    rtf = (long - short) / max(w2 - w1, 1e-9)
    return rtf, w1, w2


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='bench', description=__doc__.split('\n')[0])
    ap.add_argument('--scenario', default='scenario1')
    ap.add_argument('--vehicles', type=int, nargs='+', default=[3, 5, 9])
    ap.add_argument('--short', type=float, default=30.0, help='short run, sim s')
    ap.add_argument('--long', type=float, default=90.0, help='long run, sim s')
    ap.add_argument('--record', action='store_true', help='also run the recorder')
    ap.add_argument('--no-container', action='store_true',
                    help='skip the all-nodes-in-one-process (--container) runs')
    ap.add_argument('--out', default='bench/results.json')
    args = ap.parse_args(argv)
    extra = [] if args.record else ['--no-record']
    domain = None               # the launcher claims an unclaimed id for every run

    results = {'scenario': args.scenario, 'dt_s': None, 'graph': [], 'runner': {}}
    sc = load_scenario(args.scenario, duration=args.long)
    results['dt_s'] = sc.dt
    r = run(sc)
    runner_rtf = r.real_time_factor
    results['runner'] = {'vehicles': sc.n_vehicles, 'real_time_factor': runner_rtf,
                         'steps_per_s': sc.n_steps / r.wall_time_s,
                         'peak_rss_MiB': resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
                         / 1024.0}
    print(f'monolithic runner, {sc.n_vehicles} vehicles: real-time factor {runner_rtf:.0f}',
          flush=True)
    base = {}
    layouts = [('processes', [])] + ([] if args.no_container
                                     else [('container', ['--container'])])
    for layout, flags in layouts:
        for n in args.vehicles:
            rtf, w1, w2 = marginal_rtf(args.scenario, n, args.short, args.long,
                                       extra + flags, domain)
            cost = sc.dt / rtf                          # wall seconds per step
            base.setdefault(layout, (n, cost))
            b = base[layout]
            row = {'layout': layout, 'vehicles': n, 'real_time_factor': rtf,
                   'steps_per_s': 1.0 / cost, 'wall_per_step_ms': 1e3 * cost,
                   'cost_per_step_vs_first': cost / b[1], 'vehicles_vs_first': n / b[0],
                   'wall_short_s': w1, 'wall_long_s': w2}
            results['graph'].append(row)
            print(f'node graph ({layout}), {n} vehicles: real-time factor {rtf:.1f} '
                  f'({1e3 * cost:.2f} ms per step)', flush=True)
    g3 = next((g for g in results['graph'] if g['vehicles'] == sc.n_vehicles
               and g['layout'] == 'processes'), None)
    results['graph_vs_runner'] = g3['real_time_factor'] / runner_rtf if g3 else None
    results['children_peak_rss_MiB'] = (
        resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss / 1024.0)

    print()
    print(f'| configuration ({args.scenario}, dt = {sc.dt:g} s, lockstep) | real-time factor '
          f'| ms per step | cost per step vs {args.vehicles[0]} vehicles |')
    print('|---|---|---|---|')
    print(f'| monolithic runner, {sc.n_vehicles} vehicles, one process | {runner_rtf:.0f} | '
          f'{1e3 / results["runner"]["steps_per_s"]:.3f} | |')
    for g in results['graph']:
        where = (f'{3 * g["vehicles"] + 3} processes' if g['layout'] == 'processes'
                 else 'all nodes in one process')
        print(f'| node graph, {g["vehicles"]} vehicles ({where}) | '
              f'{g["real_time_factor"]:.1f} | {g["wall_per_step_ms"]:.2f} | '
              f'{g["cost_per_step_vs_first"]:.2f} (vehicles x{g["vehicles_vs_first"]:.2f}) |')
    if results['graph_vs_runner']:
        print(f'\ngraph / runner real-time factor ratio ({sc.n_vehicles} vehicles): '
              f'{results["graph_vs_runner"]:.3f}')
    print(f'peak RSS: runner process {results["runner"]["peak_rss_MiB"]:.0f} MiB, largest '
          f'node process {results["children_peak_rss_MiB"]:.0f} MiB')
    return _write(args.out, results)


def _write(path: str, results: dict) -> int:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2))
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
