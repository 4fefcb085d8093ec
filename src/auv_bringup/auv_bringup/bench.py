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
``make bench``: speed of the node graph in each layout, against its no-math floor, in one run.

Every number is measured in this run and every comparison is a ratio of numbers of this
run (these machines are shared and noisy; no wall-clock limit is asserted anywhere).

Configurations:

* the monolithic runner (no ROS, one process) of the scenario's own fleet;
* the node graph (``run_formation``) at every ``--vehicles`` count in every ``--layouts``
  layout: ``process`` (one process per node), ``vehicle`` (one per vehicle's three
  nodes), ``single`` (every node in one process);
* the no-math floor (:mod:`auv_bringup.bench_floor`): today's old process-per-node
  topology (every planner reads every other planner's packet, N(N-1) deliveries per step)
  with the same message types and sizes, raw bytes, the events executor, no math, the same
  lockstep barrier, one process per node, at every ``--floor`` count.

The graphs and the floor run under the same transport (``--dds-transport``) and the same
scheduling policy (``--sched``, :mod:`auv_common.core.scheduling`; default ``batch``, the
launcher's lockstep default), so the floor ratio compares topologies, not settings.

The real-time factor is the *marginal* rate of the lockstep loop: each configuration is
run for two lengths and ``(steps2 - steps1) * dt / (run2 - run1)``, where ``run`` is the
clock's own time from all-ready to done, so start-up, discovery settling in the first
steps and the stop are all left out.  Configurations in ``--single-run`` (default the
93-process one) are run once (their start-up alone takes minutes here): their rate is
``steps / run``, marked ``one run``.

A graph that is not all ready within ``--start-timeout`` (the 93 processes of 30
vehicles in the process layout, on 2 cores) is reported as ``not ready`` in the table.

The configurations run in the order of their process count (the table keeps the layout
order), each once the 1-minute load average is below ``SETTLE_LOAD`` per core (at most
``SETTLE_MAX_S`` of waiting): the load each started at is in the JSON (``load_before``).

Start-up ("all ready") is the time from the start of the processes to the clock's start
(every node ready, every endpoint matched), of the longer run.  Peak RSS is VmHWM from
``/proc/<pid>/status`` of every process of the run (the launcher itself left out), sampled
while it runs; the table gives the largest.  Acoustic deliveries per step: what the
planners receive, from the topic table (one ``/acomms/auvN/delivery`` each: N) and from the
floor's plan (N - 1 packets each: N(N-1)).

Usage::

    bench [--scenario scenario1] [--vehicles 3 9 30] [--layouts process vehicle single]
          [--floor 3 9] [--steps 3:300:900 9:200:600 30:100:300]
          [--single-run process:30] [--start-timeout 120] [--dds-transport udp|shm]
          [--sched batch|normal] [--out bench/graph.json]
          [--sweep-only]

A progress line per configuration goes to stderr; the results to ``--out`` (JSON) and a
Markdown table to stdout.  The sweep engine has its own benchmark
(``python -m auv_sweep.bench``); ``make bench`` runs both.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
from pathlib import Path
import re
import subprocess
import sys
import tempfile
import threading
import time

from auv_bringup import bench_floor
from auv_bringup.runner import run
from auv_bringup.scenario import load_scenario
from auv_common.core import domains
from auv_common.core import topics as T
from auv_common.core.scheduling import default_policy, POLICIES
from auv_common.ros.transport import TRANSPORTS

LAYOUTS = ('process', 'vehicle', 'single')
DEFAULT_STEPS = ('3:300:900', '9:200:600', '30:100:300')
START_TIMEOUT = 120.0           # s, default of --start-timeout (the clock's start_timeout)
# the numbers to reach
TARGET_VS_FLOOR = 1.5           # vehicle layout (9) / floor (9) real-time factor, at least
TARGET_COST_RATIO = 12.0        # cost per step (30) / cost (3), at most: 1.2 x linear

_DONE = re.compile(r'DONE done: (\d+) steps, [\d.]+ s sim in ([\d.]+) s wall')
_READY = re.compile(r'all ready ([\d.]+) s after the start')
_KILLED = re.compile(r'(?:node|process) (\S+) .*was killed by (SIGKILL|SIGTERM)')
_UNCLEAN = re.compile(r'(\d+) processes did not exit cleanly')
_HUNG = re.compile(r'warning: the DDS teardown of (.+?) did not finish after the run was done')


def stop_problem(out: str) -> str | None:
    """
    Name what went wrong at the stop of a run that did every step (None: a clean stop).

    The processes the launcher had to SIGTERM or SIGKILL, and those whose DDS teardown hung
    once the run was done (ended by their teardown watchdog).  A run with a ``FAILED`` line
    failed for more than its stop: None.
    """
    if 'run_formation: FAILED' in out:
        return None
    parts = []
    for sig in ('SIGTERM', 'SIGKILL'):
        names = sorted({name for name, s in _KILLED.findall(out) if s == sig})
        if names:
            parts.append(f'{sig} at the stop: {", ".join(names)}')
    parts += [f'{n} processes did not exit cleanly at the stop' for n in _UNCLEAN.findall(out)]
    parts += [f'DDS teardown hung at the stop: {h}' for h in _HUNG.findall(out)]
    return '; '.join(parts) or None


# ---- arithmetic (pure) -----------------------------------------------------------------
def marginal_rtf(steps1: int, run1: float, steps2: int, run2: float, dt: float) -> float:
    """Return the marginal real-time factor ``(steps2 - steps1) * dt / (run2 - run1)``."""
    if steps2 <= steps1:
        raise ValueError(f'--steps: the long run must have more steps than the short one '
                         f'(found {steps1} and {steps2})')
    if run2 <= run1:
        raise ValueError(f'the long run ({steps2} steps, {run2:.3f} s) did not take longer '
                         f'than the short one ({steps1} steps, {run1:.3f} s): too few steps '
                         f'for the noise')
    return (steps2 - steps1) * dt / (run2 - run1)


def ratio(a: float | None, b: float | None) -> float | None:
    """Return ``a / b``, or None when either is missing (a configuration not measured)."""
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt_ratio(x: float | None, digits: int = 2) -> str:
    """Format a ratio as ``1.52x``; a missing one as ``n/a``."""
    return 'n/a' if x is None else f'{x:.{digits}f}x'


def fmt(x: float | None, digits: int = 1) -> str:
    """Format a number with ``digits`` decimals; a missing one as an en dash."""
    return '–' if x is None else f'{x:.{digits}f}'


def parse_steps(specs) -> dict[int, tuple[int, int]]:
    """Parse ``N:SHORT:LONG`` items (steps of the two runs at N vehicles)."""
    out = {}
    for s in specs:
        try:
            n, a, b = (int(x) for x in s.split(':'))
        except ValueError:
            raise ValueError(f'--steps: expected N:SHORT:LONG (integers), found {s!r}') \
                from None
        if n < 1 or a < 1 or b <= a:
            raise ValueError(f'--steps {s}: expected N >= 1 and 1 <= SHORT < LONG')
        out[n] = (a, b)
    return out


def steps_for(n: int, table: dict[int, tuple[int, int]]) -> tuple[int, int]:
    """Return the (short, long) steps at ``n`` vehicles: the entry of the nearest count."""
    if not table:
        raise ValueError('--steps: no entry')
    key = min(table, key=lambda m: (abs(m - n), m))
    return table[key]


def parse_single_run(specs) -> set[tuple[str, int]]:
    """Parse ``LAYOUT:N`` items (configurations measured by one run)."""
    out = set()
    for s in specs:
        lay, _, n = s.partition(':')
        if lay not in LAYOUTS or not n.isdigit():
            raise ValueError(f'--single-run: expected LAYOUT:N with LAYOUT one of '
                             f'{", ".join(LAYOUTS)}, found {s!r}')
        out.add((lay, int(n)))
    return out


def deliveries_per_step(n: int) -> int:
    """Return the acoustic deliveries the planners receive per step (the topic table)."""
    return sum(len(T.consumers('delivery', i, n)) for i in range(n))


def processes_of(layout: str, n: int) -> int:
    """Return the processes of a layout (the launcher's plan without the recorder)."""
    nodes = 3 * n + 3                   # per vehicle 3, the clock, target, acoustic channel
    return {'process': nodes, 'vehicle': n + 3, 'single': 1}[layout]


def cost_ratios(rows: list[dict], small: int, large: int) -> dict[str, float | None]:
    """Return cost per step at ``large`` / at ``small`` vehicles for every layout."""
    out = {}
    for lay in sorted({r['layout'] for r in rows}):
        by_n = {r['vehicles']: r.get('ms_per_step') for r in rows if r['layout'] == lay}
        out[lay] = ratio(by_n.get(large), by_n.get(small))
    return out


# ---- measurement -----------------------------------------------------------------------
def _workspace() -> Path:
    ws = os.environ.get('AUV_WS')
    if ws:
        return Path(ws)
    return Path(__file__).resolve().parents[3]


def _children() -> dict[int, list[int]]:
    kids: dict[int, list[int]] = {}
    for d in os.listdir('/proc'):
        if not d.isdigit():
            continue
        try:
            with open(f'/proc/{d}/stat') as fh:
                stat = fh.read()
        except OSError:
            continue
        ppid = int(stat.rsplit(')', 1)[1].split()[1])
        kids.setdefault(ppid, []).append(int(d))
    return kids


_CLK_TCK = os.sysconf('SC_CLK_TCK')


def _counters(pid: int) -> tuple[float, int] | None:
    """CPU seconds (user + system) and context switches of every thread of ``pid``."""
    ticks = switches = 0
    try:
        for tid in os.listdir(f'/proc/{pid}/task'):
            with open(f'/proc/{pid}/task/{tid}/stat') as fh:
                f = fh.read().rsplit(')', 1)[1].split()
            ticks += int(f[11]) + int(f[12])
            with open(f'/proc/{pid}/task/{tid}/status') as fh:
                switches += sum(int(ln.split()[1]) for ln in fh if 'ctxt_switches:' in ln)
    except (OSError, ValueError, IndexError):
        return None
    return ticks / _CLK_TCK, switches


def _hwm_kb(pid: int) -> int | None:
    try:
        with open(f'/proc/{pid}/status') as fh:
            for line in fh:
                if line.startswith('VmHWM:'):
                    return int(line.split()[1])
    except OSError:
        pass
    return None


class RssSampler:
    """
    VmHWM of every descendant of ``root`` (not ``root`` itself), sampled in a thread.

    Also the CPU time and context switches of each (all its threads), at its last sample:
    a process is idle from the clock's DONE to its exit, so what it spends after its last
    sample is its shutdown, which the marginal rate subtracts out anyway.
    """

    def __init__(self, root: int, exclude=(), period: float = 0.5):
        self.root, self.exclude, self.period = root, set(exclude), period
        self.peak_kb: dict[int, int] = {}
        self.counters: dict[int, tuple[float, int]] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop, daemon=True)

    def __enter__(self):
        self._thread.start()
        return self

    def __exit__(self, *_exc):
        self._stop.set()
        self._thread.join()

    def sample(self) -> None:
        kids = _children()
        todo, seen = list(kids.get(self.root, ())), set()
        while todo:
            pid = todo.pop()
            if pid in seen:
                continue
            seen.add(pid)
            todo += kids.get(pid, ())
            if pid in self.exclude:
                continue
            kb = _hwm_kb(pid)
            if kb:
                self.peak_kb[pid] = max(kb, self.peak_kb.get(pid, 0))
            c = _counters(pid)
            if c is not None:
                self.counters[pid] = c

    def _loop(self) -> None:
        while not self._stop.is_set():
            self.sample()
            self._stop.wait(self.period)

    def max_mib(self) -> float | None:
        return max(self.peak_kb.values()) / 1024.0 if self.peak_kb else None

    def totals(self) -> dict:
        """``cpu_s`` and ``switches`` of every process seen (the run's whole cost)."""
        return {'cpu_s': sum(c for c, _ in self.counters.values()),
                'switches': sum(w for _, w in self.counters.values())}


SETTLE_LOAD = 1.5               # 1-minute load per core under which a configuration starts
SETTLE_MAX_S = 120.0            # the longest wait for it (then: measured anyway, load noted)


def _settle() -> float:
    """Wait (up to SETTLE_MAX_S) for the machine to calm down; return the 1-minute load."""
    cores = os.cpu_count() or 1
    deadline = time.monotonic() + SETTLE_MAX_S
    while os.getloadavg()[0] > SETTLE_LOAD * cores and time.monotonic() < deadline:
        time.sleep(2.0)
    return round(os.getloadavg()[0], 2)


def launcher_run(scenario: str, n: int, steps: int, dt: float, layout: str,
                 extra_params: Path, start_timeout: float, transport: str = 'udp',
                 policy: str = default_policy('lockstep')) -> dict:
    """Run the launcher once; return ``status``, ``run_s``, ``ready_s``, ``peak_rss_MiB``."""
    ws = _workspace()
    with tempfile.TemporaryDirectory(prefix='auv-bench-') as tmp:
        cmd = [sys.executable, '-m', 'auv_bringup.launcher', scenario, '--vehicles', str(n),
               '--duration', f'{steps * dt:.6g}', '--layout', layout, '--out', tmp,
               '--no-record', '--no-analysis', '--probe-time', '0',
               '--extra-params', str(extra_params), '--dds-transport', transport,
               '--sched', policy]
        proc = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                                text=True, cwd=str(ws))
        with RssSampler(proc.pid) as rss:
            rss.exclude.add(proc.pid)
            out, _ = proc.communicate()
        lines = out.strip().splitlines()
        if proc.returncode == 2:
            why = next((ln for ln in lines if ln.startswith('run_formation: ')
                        and 'warning' not in ln), lines[-1] if lines else 'no output')
            return {'status': 'refused', 'why': why.removeprefix('run_formation: ')}
        done = _DONE.search(out)
        ready = _READY.search(out)
        if 'FAILED start timeout' in out:
            return {'status': 'not ready', 'why': f'not all ready within {start_timeout:g} s '
                    f'(--start-timeout)', 'peak_rss_MiB': rss.max_mib()}
        # a run that did every step and only failed to stop (a process that ignored SIGINT
        # and SIGTERM was SIGKILLed, or whose DDS teardown hung) has a valid rate: kept,
        # with the stop's failure
        stopped_badly = stop_problem(out) if done and proc.returncode == 1 else None
        if (proc.returncode != 0 and not stopped_badly) or not done:
            tail = ' | '.join(ln[:200] for ln in lines[-4:])
            return {'status': 'failed', 'why': f'exit {proc.returncode}: {tail}'}
        if int(done.group(1)) != steps:
            return {'status': 'failed', 'why': f'{done.group(1)} steps done, not {steps}'}
        return {'status': 'ok', 'run_s': float(done.group(2)),
                'ready_s': float(ready.group(1)) if ready else None,
                'peak_rss_MiB': rss.max_mib(), 'rss_processes': len(rss.peak_kb),
                'stop': stopped_badly, **rss.totals()}


def floor_run(n: int, steps: int, domain_id: int, transport: str = 'udp',
              policy: str = default_policy('lockstep')) -> dict:
    """Run the no-math floor once on ``domain_id``; the same fields as :func:`launcher_run`."""
    env = dict(os.environ, ROS_DOMAIN_ID=str(domain_id),
               ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST')
    env.pop('ROS_STATIC_PEERS', None)
    with RssSampler(os.getpid()) as rss:
        try:
            r = bench_floor.run_floor(n, steps, env=env, transport=transport, policy=policy)
        except RuntimeError as exc:
            return {'status': 'failed', 'why': str(exc)}
    return {'status': 'ok', 'run_s': r['run_s'], 'ready_s': r['ready_s'],
            'peak_rss_MiB': rss.max_mib(), 'rss_processes': len(rss.peak_kb),
            **rss.totals()}


def measure(one, n: int, steps: tuple[int, int], dt: float, once: bool) -> dict:
    """Run ``one(steps)`` once or twice and derive the (marginal) rate of the lockstep loop."""
    row: dict = {'vehicles': n, 'method': 'one run' if once else 'marginal'}
    runs = [] if once else [(steps[0], one(steps[0]))]
    if not runs or runs[0][1]['status'] == 'ok':
        runs.append((steps[1], one(steps[1])))
    bad = next((r for _, r in runs if r['status'] != 'ok'), None)
    row['runs'] = [dict(steps=s, **r) for s, r in runs]
    if bad is not None:
        row.update(status=bad['status'], why=bad['why'])
        return row
    (s2, r2) = runs[-1]
    try:
        rtf = (marginal_rtf(runs[0][0], runs[0][1]['run_s'], s2, r2['run_s'], dt) if not once
               else s2 * dt / r2['run_s'])
    except ValueError as exc:
        row.update(status='failed', why=str(exc))
        return row
    stops = [r['stop'] for _, r in runs if r.get('stop')]
    if stops:
        row['stop'] = '; '.join(stops)
    row.update(status='ok', real_time_factor=rtf, ms_per_step=1e3 * dt / rtf,
               ready_s=r2['ready_s'],
               peak_rss_MiB=max(r['peak_rss_MiB'] or 0.0 for _, r in runs) or None,
               rss_processes=r2['rss_processes'])
    if all('cpu_s' in r for _, r in runs):
        # CPU time and context switches of all the run's processes, per step: marginal
        # like the rate (one run: start-up included)
        (s1, r1) = runs[0] if not once else (0, {'cpu_s': 0.0, 'switches': 0})
        row.update(cpu_ms_per_step=1e3 * (r2['cpu_s'] - r1['cpu_s']) / (s2 - s1),
                   switches_per_step=(r2['switches'] - r1['switches']) / (s2 - s1))
    return row


def _progress(text: str) -> None:
    print(f'bench: {text}', file=sys.stderr, flush=True)


def _describe(row: dict) -> str:
    if row['status'] != 'ok':
        return f'{row["status"]}: {row["why"]}'
    return (f'real-time factor {row["real_time_factor"]:.2f} ({row["ms_per_step"]:.2f} ms per '
            f'step, {row["method"]}), all ready {fmt(row["ready_s"])} s, peak RSS '
            f'{fmt(row["peak_rss_MiB"], 0)} MiB')


def _machine() -> dict:
    load = os.getloadavg()
    try:
        cores = len(os.sched_getaffinity(0))
    except AttributeError:
        cores = os.cpu_count()
    return {'cores': cores, 'loadavg_1_5_15': [round(x, 2) for x in load]}


def main(argv=None) -> int:
    """Command line of ``make bench`` (see the module docstring)."""
    ap = argparse.ArgumentParser(prog='bench', description=__doc__.strip().split('\n')[0])
    ap.add_argument('--scenario', default='scenario1')
    ap.add_argument('--vehicles', type=int, nargs='+', default=[3, 9, 30])
    ap.add_argument('--layouts', nargs='+', default=list(LAYOUTS), choices=LAYOUTS)
    ap.add_argument('--floor', type=int, nargs='*', default=[3, 9],
                    help='vehicle counts of the no-math floor (none: no floor)')
    ap.add_argument('--steps', nargs='+', default=list(DEFAULT_STEPS),
                    help='N:SHORT:LONG steps of the two runs at N vehicles (nearest N)')
    ap.add_argument('--single-run', nargs='*', default=['process:30'],
                    help='LAYOUT:N configurations measured by one run (not marginal)')
    ap.add_argument('--start-timeout', type=float, default=START_TIMEOUT,
                    help='s a graph may take to be all ready (else: not ready, in the table)')
    ap.add_argument('--dds-transport', default='udp', choices=TRANSPORTS,
                    help="every graph's and the floor's DDS transport (the launcher's "
                         '--dds-transport; default udp)')
    ap.add_argument('--sched', default=default_policy('lockstep'), choices=POLICIES,
                    help="every graph's and the floor's scheduling policy (the launcher's "
                         f"--sched; default {default_policy('lockstep')}, its lockstep "
                         'default)')
    ap.add_argument('--out', default='bench/graph.json')
    ap.add_argument('--sweep-only', action='store_true',
                    help='measure nothing here (make bench then runs only the sweep bench)')
    args = ap.parse_args(argv)
    if args.sweep_only:
        return 0
    try:
        table = parse_steps(args.steps)
        once = parse_single_run(args.single_run)
    except ValueError as exc:
        print(f'bench: {exc}', file=sys.stderr)
        return 2
    t_bench = time.monotonic()
    sc = load_scenario(args.scenario, duration=90.0)
    dt = sc.dt
    results = {'date_utc': datetime.datetime.now(datetime.timezone.utc).strftime(
        '%Y-%m-%d %H:%M'), 'scenario': args.scenario, 'dt_s': dt,
        'machine_before': _machine(), 'dds_transport': args.dds_transport,
        'sched': args.sched, 'targets': {
            'vehicle_vs_floor_9': TARGET_VS_FLOOR, 'cost_30_vs_3': TARGET_COST_RATIO}}
    r = run(sc)
    results['runner'] = {'vehicles': sc.n_vehicles, 'steps': sc.n_steps,
                         'real_time_factor': r.real_time_factor,
                         'ms_per_step': 1e3 * r.wall_time_s / sc.n_steps}
    _progress(f'monolithic runner, {sc.n_vehicles} vehicles: real-time factor '
              f'{r.real_time_factor:.0f}')

    with tempfile.TemporaryDirectory(prefix='auv-bench-params-') as tmp:
        extra = Path(tmp) / 'bench.yaml'
        extra.write_text(f'/sim_clock:\n  ros__parameters:\n    start_timeout: '
                         f'{args.start_timeout:.1f}\n')
        graph = []
        # fewest processes first: starting 93 processes loads this machine for minutes,
        # and the runs measured after it would pay for that
        configs = sorted(((lay, n) for lay in args.layouts for n in args.vehicles),
                         key=lambda c: processes_of(*c))
        for lay, n in configs:
            load = _settle()
            _progress(f'node graph, {lay} layout, {n} vehicles ...')
            row = measure(lambda s: launcher_run(args.scenario, n, s, dt, lay, extra,
                                                 args.start_timeout, args.dds_transport,
                                                 args.sched),
                          n, steps_for(n, table), dt, (lay, n) in once)
            row.update(layout=lay, processes=processes_of(lay, n),
                       deliveries_per_step=deliveries_per_step(n), load_before=load)
            graph.append(row)
            _progress(f'node graph, {lay} layout, {n} vehicles: {_describe(row)}')
        order = {c: i for i, c in enumerate((lay, n) for lay in args.layouts
                                            for n in args.vehicles)}
        graph.sort(key=lambda g: order[(g['layout'], g['vehicles'])])
    results['graph'] = graph

    floor = []
    if args.floor:
        try:
            claim = domains.claim_domain()
        except RuntimeError as exc:
            print(f'bench: the floor: {exc}', file=sys.stderr)
            return 1
        try:
            for n in args.floor:
                load = _settle()
                _progress(f'no-math floor, {n} vehicles ...')
                row = measure(lambda s: floor_run(n, s, claim.id, args.dds_transport,
                                                  args.sched), n,
                              steps_for(n, table), dt, False)
                plan = bench_floor.floor_plan(n)
                row.update(layout='floor', processes=len(plan),
                           deliveries_per_step=bench_floor.packet_deliveries(plan),
                           load_before=load)
                floor.append(row)
                _progress(f'no-math floor, {n} vehicles: {_describe(row)}')
        finally:
            claim.release()
    results['floor'] = floor

    def rtf(rows, lay, n):
        return next((x.get('real_time_factor') for x in rows
                     if x['layout'] == lay and x['vehicles'] == n), None)

    small, large = min(args.vehicles), max(args.vehicles)
    results['ratios'] = {
        'vehicle_vs_floor_9': ratio(rtf(graph, 'vehicle', 9), rtf(floor, 'floor', 9)),
        'process_vs_floor_9': ratio(rtf(graph, 'process', 9), rtf(floor, 'floor', 9)),
        f'cost_{large}_vs_{small}': cost_ratios(graph, small, large),
        'process_vs_runner_3': ratio(rtf(graph, 'process', sc.n_vehicles),
                                     results['runner']['real_time_factor']),
    }
    results['machine_after'] = _machine()
    results['bench_wall_s'] = time.monotonic() - t_bench
    print_table(results, small, large)
    bad = [g for g in graph + floor if g['status'] == 'failed']
    code = _write(args.out, results)
    return 1 if bad else code


def print_table(res: dict, small: int, large: int) -> None:
    """Print the Markdown table of the results and the issue's ratios."""
    dt = res['dt_s']
    print()
    print(f'| configuration ({res["scenario"]}, dt = {dt:g} s, lockstep) | processes '
          f'| all ready (s) | real-time factor | ms per step | cost per step vs {small} '
          f'vehicles | peak RSS per process (MiB) | acoustic deliveries per step '
          f'| CPU ms per step | context switches per step |')
    print('|---|---|---|---|---|---|---|---|---|---|')
    rn = res['runner']
    print(f'| monolithic runner, {rn["vehicles"]} vehicles | 1 | – | '
          f'{rn["real_time_factor"]:.0f} | {rn["ms_per_step"]:.3f} | | | | | |')
    rows = res['graph'] + res['floor']
    base = {(r['layout']): r.get('ms_per_step') for r in rows if r['vehicles'] == small}
    for r in rows:
        name = (f'no-math floor (old topology), {r["vehicles"]} vehicles'
                if r['layout'] == 'floor'
                else f'node graph, {r["layout"]} layout, {r["vehicles"]} vehicles')
        if r['status'] != 'ok':
            print(f'| {name} | {r["processes"]} | {r["status"]}: {r["why"]} | | | | | '
                  f'{r["deliveries_per_step"]} | | |')
            continue
        note = (' (one run)' if r['method'] == 'one run' else '') + (
            f' ({r["stop"]})' if r.get('stop') else '')
        print(f'| {name}{note} | {r["processes"]} | {fmt(r["ready_s"])} | '
              f'{r["real_time_factor"]:.2f} | {r["ms_per_step"]:.2f} | '
              f'{fmt_ratio(ratio(r["ms_per_step"], base.get(r["layout"])))} | '
              f'{fmt(r["peak_rss_MiB"], 0)} | {r["deliveries_per_step"]} | '
              f'{fmt(r.get("cpu_ms_per_step"), 1)} | {fmt(r.get("switches_per_step"), 0)} |')
    ra = res['ratios']
    t = res['targets']
    v = ra['vehicle_vs_floor_9']
    print(f'\nvehicle layout (9) / no-math floor (9) real-time factor: {fmt_ratio(v)} '
          f'(target >= {t["vehicle_vs_floor_9"]:g}x: '
          f'{"n/a" if v is None else "met" if v >= t["vehicle_vs_floor_9"] else "missed"})')
    for lay, c in ra[f'cost_{large}_vs_{small}'].items():
        verdict = ('n/a' if c is None else 'met' if c <= t['cost_30_vs_3'] else 'missed')
        print(f'cost per step {large} / {small} vehicles, {lay} layout: {fmt_ratio(c)} '
              f'(target <= {t["cost_30_vs_3"]:g}x: {verdict})')
    print(f'bench wall time {res["bench_wall_s"]:.0f} s; load before '
          f'{res["machine_before"]["loadavg_1_5_15"]}, after '
          f'{res["machine_after"]["loadavg_1_5_15"]} ({res["machine_before"]["cores"]} cores)')


def _write(path: str, results: dict) -> int:
    out = Path(path)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(json.dumps(results, indent=2) + '\n')
    print(f'wrote {out}')
    return 0


if __name__ == '__main__':
    sys.exit(main())
