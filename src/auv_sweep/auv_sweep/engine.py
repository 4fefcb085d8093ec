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
The sweep engine: runs the missing cases serially or on Dask distributed.

Thin layer over the pure modules: :func:`auv_sweep.spec.resolve` gives the keyed cases,
:mod:`auv_sweep.table` the records and the table; this module only decides where each
case runs and writes what comes back.

* ``workers=0``: a plain loop in this process (no Dask).
* ``workers=N``: a ``distributed.LocalCluster`` of N single-threaded worker processes on
  127.0.0.1 (no dashboard), closed at the end.
* ``scheduler='tcp://host:8786'``: a ``distributed.Client`` of an existing cluster
  (``dask scheduler`` / ``dask worker``); its workers must import this workspace
  (``source scripts/env.sh``) -- each task checks that the worker's code fingerprint is
  the client's and refuses otherwise.

Only the client writes: each result is written as ``DIR/cases/<key>.json`` the moment it
arrives (atomically), ``DIR/results.csv`` is regenerated every ``csv_interval`` seconds and
at the end, so a killed sweep loses only the cases in flight and the next run into the
same DIR computes only what is missing.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import datetime as _dt
import logging
import os
from pathlib import Path
import sys
import time
import uuid

from auv_sweep import backends, table
from auv_sweep.conditions import evaluate, load_conditions
from auv_sweep.spec import resolve, Spec


class CodeMismatch(RuntimeError):
    """A worker runs other code than the client (its fingerprint differs)."""


def compute_case(task: dict) -> dict:
    """
    Run one case (on a worker or in process) and return its record.

    A case the runner cannot run (an exception in the core) is recorded with status
    ``error`` and its message, and not run again; a graph run that fails raises (nothing
    is recorded, the next sweep tries again), as does a worker with other code.
    """
    t0 = time.perf_counter()
    mine = backends.code_version(task['backend'])
    if mine != task['code']:
        raise CodeMismatch(f'worker {os.uname().nodename} pid {os.getpid()} has code '
                           f'{mine}, the client {task["code"]}: start the workers from the '
                           f'same workspace')
    base = Path(task['base'])
    status, error, metrics, verdicts, retried = 'ok', None, {}, [], []
    try:
        if task['backend'] == 'graph':
            metrics, series, retried = backends.run_graph(
                task['data'], base, Path(task['graph_dir']), timeout=task.get('graph_timeout'),
                retries=task.get('graph_retries', 1))
        else:
            metrics, series = backends.run_runner(task['data'], base)
        if task['conditions']:
            verdicts = evaluate(task['conditions'], metrics, series)
    except Exception as exc:
        if task['backend'] == 'graph':
            raise
        status, error, metrics, verdicts = 'error', backends.one_line(exc), {}, []
    verdicts = backends.json_ready(verdicts)
    extra = {'graph_retried': retried} if task['backend'] == 'graph' else {}
    return {
        'format': table.RECORD_FORMAT,
        'key': task['key'],
        'backend': task['backend'],
        'scenario': task['data'].get('name'),
        'params': task['params'],
        'seed': task['seed'],
        'status': status,
        'error': error,
        'metrics': metrics,
        'verdicts': verdicts,
        'pass': (all(v['passed'] for v in verdicts) if status == 'ok' else False)
        if task['conditions'] else None,
        'wall_time_s': time.perf_counter() - t0,
        'code_version': task['code'],
        'host': os.uname().nodename,
        'finished_at': _dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds'),
        **extra,
    }


@dataclass
class SweepResult:
    out_dir: Path
    total: int
    reused: int
    computed: int = 0
    errors: int = 0                       # recorded with status error
    lost: list = field(default_factory=list)   # (key, message): not recorded
    passed: int | None = None
    wall_s: float = 0.0
    compute_wall_s: float = 0.0
    engine: str = ''
    figures: list = field(default_factory=list)
    columns: int = 0
    interrupted: bool = False
    warnings: list = field(default_factory=list)
    rows: int = 0

    @property
    def ok(self) -> bool:
        return not self.lost and not self.errors and not self.interrupted


def _utc() -> str:
    return _dt.datetime.now(_dt.timezone.utc).isoformat(timespec='seconds')


class _Executor:
    """Where the tasks run: serial, a LocalCluster, or an external scheduler."""

    def __init__(self, workers: int, scheduler: str | None):
        self.workers = workers
        self.scheduler = scheduler
        self.client = None
        self.cluster = None
        if scheduler:
            self.name = f'scheduler {scheduler}'
        elif workers == 0:
            self.name = 'serial (this process)'
        else:
            self.name = f'local cluster of {workers} worker{"s" if workers != 1 else ""}'

    def __enter__(self):
        if self.scheduler or self.workers:
            from distributed import Client, LocalCluster
            if self.scheduler:
                self.client = Client(self.scheduler, timeout='30s')
                n = len(self.client.scheduler_info().get('workers', {}))
                self.name += f' ({n} worker{"s" if n != 1 else ""})'
            else:
                self.cluster = LocalCluster(
                    n_workers=self.workers, threads_per_worker=1, processes=True,
                    host='127.0.0.1', dashboard_address=None,
                    silence_logs=logging.CRITICAL)   # task errors come back as futures
                self.client = Client(self.cluster)
        return self

    def __exit__(self, *exc):
        if self.client is not None:
            self.client.close()
        if self.cluster is not None:
            self.cluster.close()

    def results(self, tasks):
        """Yield (task, record or None, error message or None) as cases finish."""
        if self.client is None:
            for task in tasks:
                try:
                    rec = compute_case(task)
                except Exception as exc:          # a graph failure: not recorded
                    yield task, None, backends.one_line(exc)
                else:
                    yield task, rec, None
            return
        from distributed import as_completed
        token = uuid.uuid4().hex[:8]
        futures = {}
        for task in tasks:
            fut = self.client.submit(compute_case, task, key=f'auv-case-{task["key"]}-{token}',
                                     pure=False)
            futures[fut.key] = (fut, task)
        try:
            for fut in as_completed([f for f, _ in futures.values()]):
                task = futures[fut.key][1]
                try:
                    rec = fut.result()
                except Exception as exc:          # a lost worker, other code, a graph failure
                    yield task, None, backends.one_line(exc)
                else:
                    yield task, rec, None
                fut.release()
        finally:
            for fut, _ in futures.values():
                if not fut.done():
                    fut.cancel()


def write_table(spec: Spec, cases: list, out_dir: Path, verdict_names: list[str]) -> tuple:
    """Regenerate DIR/results.csv from the records of the spec's cases; (rows, columns)."""
    records = table.load_records(out_dir / 'cases')
    rows = [dict(records[c.key], params=c.params, seed=c.seed)
            for c in cases if c.key in records]
    text = table.csv_text(spec.keys, rows, verdict_names)
    table.write_atomic(out_dir / 'results.csv', text)
    return rows, len(text.split('\n', 1)[0].split(','))


def run_sweep(spec: Spec, out_dir, workers: int = 0, scheduler: str | None = None,
              backend: str = 'runner', conditions_path=None, metrics: list | None = None,
              progress: bool = True, figures: bool = True, stream=None,
              csv_interval: float = 10.0, graph_timeout: float | None = None,
              graph_retries: int = 1) -> SweepResult:
    """
    Validate every case, then compute the ones DIR does not hold yet (module docstring).

    Raises
    ------
    SpecError, ConditionsError
        Before anything runs or is written.

    """
    stream = stream if stream is not None else sys.stderr
    t_start = time.perf_counter()
    cond_path = conditions_path or spec.conditions
    conditions = load_conditions(cond_path) if cond_path else None
    cases = resolve(spec, conditions=conditions, backend=backend)     # validates all
    verdict_names = [c['name'] for c in conditions] if conditions else []
    out_dir = Path(out_dir)
    cases_dir = out_dir / 'cases'
    cases_dir.mkdir(parents=True, exist_ok=True)
    table.remove_stale_temps(cases_dir)
    code = backends.code_version(backend)
    _write_manifest(spec, out_dir, backend, code, cond_path, cases)
    unique, todo = _pending(cases, table.load_records(cases_dir))
    res = SweepResult(out_dir=out_dir, total=len(cases), reused=len(unique) - len(todo))
    tasks = [{
        'key': c.key, 'backend': backend, 'code': code, 'base': str(spec.base_path),
        'data': c.data, 'params': c.params, 'seed': c.seed, 'conditions': conditions,
        'graph_dir': str(out_dir / 'graph' / c.key), 'graph_timeout': graph_timeout,
        'graph_retries': graph_retries,
    } for c in todo]
    executor = _Executor(workers, scheduler)
    res.engine = executor.name
    print(f'auv_sweep: {spec.path}: {len(cases)} cases ({len(unique) - len(todo)} already in '
          f'{out_dir}, {len(todo)} to run), {backend} backend, {executor.name}',
          file=stream, flush=True)
    bar = None
    try:
        if todo:
            from tqdm import tqdm
            tty = hasattr(stream, 'isatty') and stream.isatty()
            bar = tqdm(total=len(unique), initial=res.reused, unit='case', desc='sweep',
                       file=stream, dynamic_ncols=True, disable=not progress,
                       mininterval=0.5 if tty else 5.0, smoothing=0.1)
            with executor:
                res.engine = executor.name          # with the external cluster's workers
                t0 = time.perf_counter()
                _compute(executor, tasks, res, bar, stream, cases_dir,
                         lambda: write_table(spec, cases, out_dir, verdict_names), csv_interval)
                res.compute_wall_s = time.perf_counter() - t0
    except KeyboardInterrupt:
        res.interrupted = True
    finally:
        if bar is not None:
            bar.close()
        rows, res.columns = write_table(spec, cases, out_dir, verdict_names)
        res.rows = len(rows)
    _conclude(res, spec, rows, conditions, out_dir, metrics, verdict_names, figures)
    res.wall_s = time.perf_counter() - t_start
    return res


def _write_manifest(spec: Spec, out_dir: Path, backend: str, code: str, cond_path, cases):
    """Write DIR/sweep.json: the spec, the code version and every case (atomically)."""
    import json
    manifest = {
        'spec': str(spec.path), 'spec_text': spec.text, 'base': str(spec.base_path),
        'backend': backend, 'code_version': code, 'git_describe': backends.git_describe(),
        'conditions': str(cond_path) if cond_path else None, 'started_at': _utc(),
        'cases': [{'index': c.index, 'key': c.key, 'params': c.params, 'seed': c.seed}
                  for c in cases],
    }
    table.write_atomic(out_dir / 'sweep.json', json.dumps(manifest, indent=1))


def _pending(cases, done) -> tuple[list, list]:
    """(cases with distinct keys in order, those of them DIR does not hold yet)."""
    unique, seen = [], set()
    for c in cases:
        if c.key not in seen:
            seen.add(c.key)
            unique.append(c)
    return unique, [c for c in unique if c.key not in done]


def _compute(executor, tasks, res: SweepResult, bar, stream, cases_dir: Path, rewrite_table,
             csv_interval: float):
    """Run the tasks, record each result as it arrives, rewrite the table now and then."""
    last_csv = time.monotonic()
    for task, rec, err in executor.results(tasks):
        if rec is None:
            res.lost.append((task['key'], err))
            bar.write(f'auv_sweep: case {task["key"]} {task["params"]} seed '
                      f'{task["seed"]}: not recorded: {err}', file=stream)
        else:
            for msg in rec.get('graph_retried') or []:
                bar.write(f'auv_sweep: case {task["key"]}: graph run failed '
                          f'and was run again: {msg}', file=stream)
            table.write_record(cases_dir, rec)
            res.computed += 1
            res.errors += rec['status'] != 'ok'
            if rec['status'] != 'ok':
                bar.write(f'auv_sweep: case {task["key"]} {task["params"]} '
                          f'seed {task["seed"]}: error: {rec["error"]}', file=stream)
        bar.update(1)
        if time.monotonic() - last_csv > csv_interval:
            rewrite_table()
            last_csv = time.monotonic()


def _conclude(res: SweepResult, spec: Spec, rows, conditions, out_dir: Path, metrics,
              verdict_names, figures: bool):
    """Pass counts, warnings for conditions no case could evaluate, and the figures."""
    if conditions and rows:
        res.passed = sum(1 for r in rows if r.get('pass'))
        for c in conditions:
            if c['kind'] == 'metric' and all(
                    any(v['name'] == c['name'] and v['value'] is None and
                        v['detail'].startswith('no metric') for v in r.get('verdicts') or [])
                    for r in rows if r.get('status') == 'ok'):
                res.warnings.append(f'condition {c["name"]!r}: no case has a metric '
                                    f'{c["metric"]}')
    res.errors = sum(1 for r in rows if r.get('status') != 'ok')
    if figures and rows and not res.interrupted:
        from auv_sweep.figures import write_figures
        chosen = metrics or spec.metrics or [DEFAULT_METRIC]
        res.figures, notes = write_figures(out_dir / 'figures', spec, rows, chosen,
                                           verdict_names)
        res.warnings += notes


DEFAULT_METRIC = 'formation.spacing_error_max_after_switch_m'


def summary_lines(res: SweepResult) -> list[str]:
    lines = []
    rate = (60.0 * res.computed / res.compute_wall_s) if res.compute_wall_s > 0 else None
    lines.append(f'cases: {res.total} ({res.reused} reused, {res.computed} computed now'
                 + (f', {res.errors} with errors' if res.errors else '')
                 + (f', {len(res.lost)} not recorded' if res.lost else '') + ')'
                 + (' -- INTERRUPTED' if res.interrupted else ''))
    if res.passed is not None:
        lines.append(f'pass: {res.passed} of {res.rows} cases (every condition holds)')
    lines.append(f'engine: {res.engine}; wall {res.wall_s:.1f} s'
                 + (f', {rate:.1f} cases/min while computing' if rate else ''))
    lines.append(f'results: {res.out_dir / "results.csv"} ({res.columns} columns), records '
                 f'in {res.out_dir / "cases"}')
    if res.figures:
        lines.append(f'figures: {len(res.figures)} in {res.out_dir / "figures"}')
    for w in res.warnings:
        lines.append(f'warning: {w}')
    return lines
