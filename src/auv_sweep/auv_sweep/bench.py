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
Sweep throughput: cases per minute of a plain serial loop against Dask, in one run.

``make bench`` calls :func:`sweep_throughput` (``auv_bringup.bench``); alone::

    python -m auv_sweep.bench [--workers 1 2] [--duration 60] [--out FILE]

The same small sweep (scenario 1 over lossy links, 2 x 2 grid x 3 seeds = 12 cases of
``duration`` sim seconds, with the shipped conditions) runs

* ``serial``: :func:`auv_sweep.engine.compute_case` in a loop in this process (modules
  already imported: the floor of the per-case cost), first and again last: the baseline is
  the mean of the two, and their ratio shows how much the machine's load drifted;
* ``dask N``: on a fresh ``LocalCluster`` of N worker processes, twice: ``cold`` (the
  workers import the code during the first cases) and ``warm`` (the same cases again under
  new task keys).  Cluster start-up is timed separately.

Every figure is a ratio to the serial loop of this run (the machine is shared: absolute
rates move with its load).  Nothing is written to a sweep folder.
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path
import sys
import time

BENCH_SPEC = {
    'base': 'scenario1',
    'set': {'acomms.enabled': True},
    'seeds': [1, 2, 3],
    'grid': {'acomms.loss_prob': [0.0, 0.3], 'acomms.modem_latency': [0.0, 2.0]},
}


def _tasks(duration: float) -> list[dict]:
    from auv_sweep import backends
    from auv_sweep.conditions import load_conditions
    from auv_sweep.spec import parse_spec, resolve
    raw = json.loads(json.dumps(BENCH_SPEC))
    raw['set']['time.duration'] = float(duration)
    spec = parse_spec(raw, Path('<bench>'))
    cond = backends.shipped_conditions()
    conditions = load_conditions(cond) if cond.is_file() else None
    cases = resolve(spec, conditions=conditions)
    code = backends.code_version('runner')
    return [{'key': c.key, 'backend': 'runner', 'code': code, 'base': str(spec.base_path),
             'data': c.data, 'params': c.params, 'seed': c.seed, 'conditions': conditions,
             'graph_dir': '', 'graph_timeout': None} for c in cases]


def _strip(record: dict) -> str:
    """Return a record without its wall-clock fields, as canonical JSON (NaN == NaN there)."""
    return json.dumps({k: v for k, v in record.items()
                       if k not in ('wall_time_s', 'finished_at', 'host')}, sort_keys=True)


def _timed(executor, tasks) -> tuple[float, list]:
    t0 = time.perf_counter()
    recs = [rec for _task, rec, _err in executor.results(tasks)]
    return time.perf_counter() - t0, recs


def sweep_throughput(workers=(1, 2), duration: float = 60.0, log=print) -> dict:
    """Measure and print the throughput table; return the numbers (JSON-ready)."""
    from auv_sweep.engine import _Executor
    tasks = _tasks(duration)
    n = len(tasks)
    serial = _Executor(0, None)
    with serial:
        wall, ref = _timed(serial, tasks)
    strip = {r['key']: _strip(r) for r in ref}
    rows = []
    for w in workers:
        ex = _Executor(w, None)
        t0 = time.perf_counter()
        with ex:
            start = time.perf_counter() - t0
            cold, recs1 = _timed(ex, tasks)
            warm, recs2 = _timed(ex, tasks)
        same = all({r['key']: _strip(r) for r in recs} == strip for recs in (recs1, recs2))
        rows.append({'engine': f'dask LocalCluster, {w} worker{"s" if w > 1 else ""}',
                     'workers': w, 'cluster_start_s': start, 'wall_cold_s': cold,
                     'wall_warm_s': warm, 'identical_to_serial': same})
    with serial:
        wall2, ref2 = _timed(serial, tasks)
    same2 = {r['key']: _strip(r) for r in ref2} == strip
    mean = (wall + wall2) / 2
    rows.insert(0, {'engine': 'serial loop, one process', 'workers': 0, 'cluster_start_s': 0.0,
                    'wall_cold_s': mean, 'wall_warm_s': mean, 'wall_first_s': wall,
                    'wall_last_s': wall2, 'identical_to_serial': same2})
    base = 60.0 * n / rows[0]['wall_warm_s']
    for r in rows:
        r['cases_per_min_cold'] = 60.0 * n / r['wall_cold_s']
        r['cases_per_min_warm'] = 60.0 * n / r['wall_warm_s']
        r['warm_vs_serial'] = r['cases_per_min_warm'] / base
        r['cold_vs_serial'] = r['cases_per_min_cold'] / base
        r['with_start_vs_serial'] = (60.0 * n / (r['wall_cold_s'] + r['cluster_start_s'])
                                     ) / base
    log(f'\nsweep throughput ({n} cases of scenario 1, {duration:g} s sim each, runner '
        f'backend):')
    log('| engine | cluster start (s) | cases/min, warm | vs serial | cases/min, cold '
        '(first pass) | vs serial | incl. start, vs serial |')
    log('|---|---|---|---|---|---|---|')
    for r in rows:
        log(f'| {r["engine"]} | {r["cluster_start_s"]:.1f} | {r["cases_per_min_warm"]:.0f} | '
            f'{r["warm_vs_serial"]:.2f} | {r["cases_per_min_cold"]:.0f} | '
            f'{r["cold_vs_serial"]:.2f} | {r["with_start_vs_serial"]:.2f} |')
    ok = all(r.get('identical_to_serial', True) for r in rows)
    log(f'serial loop: {rows[0]["wall_first_s"]:.1f} s first, {rows[0]["wall_last_s"]:.1f} s '
        f'last (load drift x{rows[0]["wall_last_s"] / rows[0]["wall_first_s"]:.2f}); results '
        f'identical to the serial loop: {"yes" if ok else "NO"}')
    return {'cases': n, 'duration_s': duration, 'rows': rows, 'identical': ok}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='python -m auv_sweep.bench',
                                 description=__doc__.split('\n')[0])
    ap.add_argument('--workers', type=int, nargs='+', default=[1, 2])
    ap.add_argument('--duration', type=float, default=60.0, help='sim s per case')
    ap.add_argument('--out', default=None, help='write the numbers as JSON here')
    args = ap.parse_args(argv)
    res = sweep_throughput(args.workers, args.duration)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(res, indent=2))
        print(f'wrote {args.out}')
    return 0 if res['identical'] else 1


if __name__ == '__main__':
    sys.exit(main())
