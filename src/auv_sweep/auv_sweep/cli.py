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
``auv_sweep``: a batch sweep of seeded runs (``make sweep ARGS='SPEC --out DIR'``).

Usage::

    auv_sweep SPEC --out DIR [--workers N] [--scheduler tcp://host:8786]
              [--backend runner|graph] [--conditions FILE] [--metric NAME ...]
              [--no-figures] [--no-progress]

``SPEC``: a sweep spec (YAML, :mod:`auv_sweep.spec`) or the name of one in
``share/auv_sweep/config/sweeps/``.  Every case is validated before anything runs: a bad
key or value is one line naming SPEC, the key, expected and found, exit 2, nothing started
or written.
Then the cases that ``DIR`` does not hold yet are run (``DIR/cases/<key>.json`` each,
``DIR/results.csv``, ``DIR/figures/``, ``DIR/sweep.json``), with a progress bar on stderr
and a summary at the end.

Exit status: 0 when every case ran; 1 when a case could not run or was not recorded
(named in the output; a later run into DIR tries the missing ones again); 2 for bad
input; 130 when interrupted (what finished is kept).
"""

from __future__ import annotations

import argparse
import os
import sys

BACKENDS = ('runner', 'graph')


def _parser() -> argparse.ArgumentParser:
    ap = argparse.ArgumentParser(
        prog='auv_sweep',
        description='Batch sweep of seeded runs on Dask: a results table, figures and the '
                    'mission verdicts of every case; resumable.')
    ap.add_argument('spec', help='sweep spec (YAML) or the name of one shipped in '
                                 'share/auv_sweep/config/sweeps/')
    ap.add_argument('--out', required=True, help='output folder (resumed when it exists)')
    ap.add_argument('--workers', type=int, default=None,
                    help='local Dask worker processes (default: the number of cores for '
                         'the runner backend, 1 for graph); 0 = a plain loop in this process')
    ap.add_argument('--scheduler', default=None,
                    help='address of an existing Dask scheduler (tcp://host:8786); its '
                         'workers run the cases')
    ap.add_argument('--backend', default='runner',
                    help='runner (monolithic, default) or graph (one launcher run per case)')
    ap.add_argument('--conditions', default=None,
                    help="conditions file (default: the spec's conditions)")
    ap.add_argument('--metric', action='append', default=None,
                    help="metric to draw (repeatable; default: the spec's metrics)")
    ap.add_argument('--no-figures', action='store_true', help='write no figures')
    ap.add_argument('--no-progress', action='store_true', help='no progress bar')
    ap.add_argument('--graph-timeout', type=float, default=None,
                    help='graph backend: seconds a launcher run may take (default: no limit)')
    ap.add_argument('--graph-retries', type=int, default=1,
                    help='graph backend: runs again of a failed launcher run (default 1; '
                         'the failed run is kept as <case>.failed<N>)')
    return ap


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    from auv_sweep.conditions import ConditionsError
    from auv_sweep.spec import SpecError, load_spec

    def bad(msg: str) -> int:
        print(f'auv_sweep: {msg}', file=sys.stderr)
        return 2

    if args.backend not in BACKENDS:
        return bad(f'--backend: expected runner or graph, found {args.backend!r}')
    if args.workers is not None and args.workers < 0:
        return bad(f'--workers: expected an integer >= 0, found {args.workers}')
    if args.scheduler and args.workers is not None:
        return bad(f"--workers: expected nothing with --scheduler (the cluster's workers "
                   f'run the cases), found {args.workers}')
    if args.scheduler and '://' not in args.scheduler and ':' not in args.scheduler:
        return bad(f'--scheduler: expected an address such as tcp://host:8786, found '
                   f'{args.scheduler!r}')
    if args.conditions and not os.path.isfile(args.conditions):
        return bad(f'--conditions: expected a conditions file, found no file '
                   f'{args.conditions}')
    workers = args.workers
    if workers is None and not args.scheduler:
        workers = (os.cpu_count() or 1) if args.backend == 'runner' else 1
    if os.path.exists(args.out) and not os.path.isdir(args.out):
        return bad(f'--out: expected a folder, found a file {args.out}')
    from auv_sweep.engine import run_sweep, summary_lines
    try:
        spec = load_spec(args.spec)
        res = run_sweep(spec, args.out, workers=workers or 0, scheduler=args.scheduler,
                        backend=args.backend, conditions_path=args.conditions,
                        metrics=args.metric, progress=not args.no_progress,
                        figures=not args.no_figures, graph_timeout=args.graph_timeout,
                        graph_retries=max(0, args.graph_retries))
    except (SpecError, ConditionsError) as exc:
        return bad(' '.join(str(exc).split()))
    except KeyboardInterrupt:
        print('auv_sweep: interrupted', file=sys.stderr)
        return 130
    for line in summary_lines(res):
        print(line)
    if res.interrupted:
        return 130
    if res.lost:
        print(f'auv_sweep: {len(res.lost)} case(s) not recorded (run again into {args.out} '
              f'to retry them)', file=sys.stderr)
        return 1
    if res.errors:
        print(f'auv_sweep: {res.errors} case(s) could not run (their error is in '
              f'results.csv, column error)', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
