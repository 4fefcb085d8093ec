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
``run_formation``: a scenario's node graph as real processes, in a run that cannot lie.

Usage (``scripts/run_formation.sh``, ``ros2 run auv_bringup run_formation``, ``auv run``)::

    run_formation [SCENARIO] [--vehicles N] [--layout process|vehicle|single] [--out DIR]
                  [--domain-id ID] ... (--help lists every option)

Order of a run:

1. Every option is checked (:func:`auv_bringup.launch_plan.parse_options`), the scenario
   is loaded and validated through every node's builder, the layout's memory is estimated
   against ``MemAvailable`` and ``--out`` must be new or empty (``--overwrite``).  The
   domain is claimed with :mod:`auv_common.core.domains` (the lock files of the tests and
   the sweeps; a claim handed down by the caller, ``pass_fds``, counts as this run's) and
   probed for nodes already answering there.  Any refusal: one line, exit 2, nothing
   started, nothing written.
2. ``params.yaml``, ``nodes.txt``, ``run.json`` (``graph_params.write_params``), the
   launcher's own ``launcher.yaml`` (the clock stays up until the launcher stops it),
   ``groups/<process>.txt`` (the nodes of each container process) and
   ``processes.json`` (label, pid, nodes, log of every process) are written.
3. The processes start, each in a process group of its own, output to
   ``logs/<process>.log``; the clock's progress lines are echoed.
4. The run ends when the clock reports DONE (or FAILED), a process ends early, or the
   launcher is interrupted.  In lockstep with the recorder the publishers stay up until
   the recorder holds every step of every per-step topic (``recorder: complete``), at
   most ``--drain-timeout`` s.
5. Every group is stopped: SIGINT, SIGTERM, SIGKILL, ``--stop-timeout`` apart, each
   followed by SIGCONT; a group has stopped when none of its members is alive.
6. Verdict (:func:`auv_bringup.launch_plan.verdict`): 0 complete; 1 with one line per
   problem (a process that ended early or non-zero, naming it and its last log line; an
   incomplete bag; an analysis that dropped steps; a traceback); 2 refused; 130
   interrupted.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
import shutil
import signal
import subprocess
import sys
import tempfile
import time

from auv_bringup.launch_plan import (
    check_out_dir, clock_linger, command, default_out, describe_code, estimate_capacity,
    group_file_text, HelpRequested, INTERRUPTED, last_line, LaunchError, mem_available_kb,
    OK, Options, OUTPUTS, parse_options, plan_processes, ProcOutcome, PROG, REFUSED,
    resolve_stop_timeout, RunState, teardown_timeout, verdict)
from auv_bringup.process_groups import become_subreaper, ProcessTable
from auv_common.ros.transport import transport_env
import yaml

COMPONENT_GROUP = 'auv_common.components'
TICK = 0.1                      # s between two rounds of the watch loop
PROBE_PARTICIPANTS = 256        # peer ids the probe looks at (a 30-vehicle process graph: 94)


def _say(line: str) -> None:
    print(f'{PROG}: {line}', file=sys.stderr, flush=True)


def workspace() -> Path:
    """Return the workspace root: ``$AUV_WS``, else the checkout this file lives in."""
    ws = os.environ.get('AUV_WS')
    if ws and (Path(ws) / 'install').is_dir():
        return Path(ws)
    return Path(__file__).resolve().parents[3]


def components() -> set[str]:
    """Return the executables ``graph_container`` can hold (``auv_common.components``)."""
    from importlib.metadata import entry_points
    return {ep.name for ep in entry_points(group=COMPONENT_GROUP)}


class LogFollower:
    """The lines a process appends to its log, read from where the last call stopped."""

    def __init__(self, path: Path):
        self.path = Path(path)
        self.offset = 0
        self.partial = b''

    def lines(self) -> list[str]:
        try:
            with open(self.path, 'rb') as fh:
                fh.seek(self.offset)
                data = fh.read()
        except OSError:
            return []
        self.offset += len(data)
        data = self.partial + data
        *done, self.partial = data.split(b'\n')
        return [ln.decode('utf-8', 'replace') for ln in done]


def _read(path: Path) -> str:
    try:
        return Path(path).read_text(errors='replace')
    except OSError:
        return ''


def _has_traceback(path: Path) -> bool:
    """
    Tell whether a log holds a Python traceback other than a ``KeyboardInterrupt``'s.

    A node the launcher stops with SIGINT while it is still importing (before its own
    handler is installed) ends with Python's ``KeyboardInterrupt`` traceback: the stop,
    not a fault.
    """
    try:
        with open(path, 'rb') as fh:
            lines = fh.read().decode('utf-8', 'replace').splitlines()
    except OSError:
        return False
    for i, line in enumerate(lines):
        if not line.startswith('Traceback'):
            continue
        end = next((ln for ln in lines[i + 1:] if ln and not ln[0].isspace()), '')
        if end.strip() != 'KeyboardInterrupt':
            return True
    return False


class Launcher:
    """One run of the launcher (:func:`main`)."""

    def __init__(self, opts: Options):
        self.opts = opts
        self.ws = workspace()
        self.table = ProcessTable()
        self.state = RunState()
        self.claim = None
        self.interrupts = 0
        self._seen_interrupts = 0
        self.use_ros2 = shutil.which('ros2') is not None
        self._probe_dir = None          # the probe's transport profile (deleted after it)

    # ---- signals -----------------------------------------------------------------------
    def _on_signal(self, signum, _frame) -> None:
        self.interrupts += 1
        if self.interrupts == 1:
            self.state.interrupted = True

    def _install_signals(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGHUP):
            signal.signal(sig, self._on_signal)

    def _new_interrupt(self) -> bool:
        """Tell whether a signal arrived since the last call (a second Ctrl-C)."""
        if self.interrupts > self._seen_interrupts:
            self._seen_interrupts = self.interrupts
            return True
        return False

    # ---- 1. everything that can refuse (writes nothing) --------------------------------
    def prepare(self) -> None:
        o = self.opts
        if not (self.ws / 'install').is_dir():
            raise LaunchError(f'no install/ in {self.ws}: build the workspace first '
                              f'(make build)')
        self._claim_domain()
        probe = self._start_probe(self.claim.id)
        try:
            self._load_scenario()
            self._check_capacity()
            out = Path(o.out or default_out(o.scenario, time.strftime('%Y%m%d-%H%M%S')))
            self.out = out.expanduser().absolute()
            check_out_dir(self.out, o.overwrite)
            busy = self._probe_result(probe)
            probe = None
            tried = {self.claim.id}
            while busy:
                if o.domain_id is not None:
                    raise LaunchError(
                        f'--domain-id {self.claim.id}: a node graph already answers on it '
                        f'({", ".join(busy[:4])}{", ..." if len(busy) > 4 else ""}); '
                        f'choose another id or leave --domain-id out')
                self.claim.release()            # unclaimed, yet in use: take the next one
                self._claim_domain(exclude=tried)
                tried.add(self.claim.id)
                busy = self._probe_result(self._start_probe(self.claim.id))
        finally:
            if probe is not None:
                probe.kill()
                probe.wait()

    def _claim_domain(self, exclude=()) -> None:
        from auv_common.core import domains
        d = self.opts.domain_id
        if d is None:
            lo, n = domains.GRAPH_RANGE
            start = os.getpid() * 7
            for off in range(n):
                dom = lo + (start + off) % n
                if dom in exclude:
                    continue
                self.claim = domains.try_claim(dom)
                if self.claim is not None:
                    return
            raise LaunchError(f'no unclaimed ROS domain id in {lo}..{lo + n - 1} (locks in '
                              f'{domains.lock_dir()})')
        self.claim = domains.inherited_claim(d) or domains.try_claim(d)
        if self.claim is None:
            pids = domains.holder_pids(d)
            who = f'pid {", ".join(map(str, pids))}' if pids else 'another process'
            raise LaunchError(f'--domain-id {d}: claimed by another run ({who}, lock '
                              f'{domains.lock_dir() / f"{d}.lock"}); choose another id or '
                              f'leave --domain-id out')

    def _start_probe(self, domain_id: int):
        if self.opts.probe_time <= 0:
            return None
        env = dict(os.environ, ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   ROS_DOMAIN_ID=str(domain_id))
        env.pop('ROS_STATIC_PEERS', None)
        if self._probe_dir is None:
            self._probe_dir = tempfile.TemporaryDirectory(prefix='auv-probe-')
        # the probe looks for any graph on the domain: room for the largest one
        env = transport_env(env, self.opts.dds_transport, Path(self._probe_dir.name),
                            PROBE_PARTICIPANTS)
        return subprocess.Popen(
            [sys.executable, '-m', 'auv_bringup.graph_probe_node', str(domain_id),
             f'{self.opts.probe_time:g}'], stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
            stderr=subprocess.PIPE, env=env, text=True)

    def _probe_result(self, probe) -> list[str]:
        """Return the nodes of this run's graph (or any ``/sim_clock``) answering already."""
        if probe is None:
            return []
        out, err = probe.communicate()
        if self._probe_dir is not None:
            self._probe_dir.cleanup()
            self._probe_dir = None
        try:
            seen = json.loads(out.strip().splitlines()[-1])
        except (ValueError, IndexError):
            _say(f'warning: could not look for nodes on domain {self.claim.id}: '
                 f'{last_line(err) or "no answer"} (probe: {describe_code(probe.returncode)})')
            return []
        ours = {f for s in self.specs for f in s.fqns} | {'/sim_clock'}
        # the clock first: it is what makes a domain a running graph's
        return sorted((n for n in seen if n in ours), key=lambda n: (n != '/sim_clock', n))

    def _load_scenario(self) -> None:
        from auv_bringup.graph_params import build_configs, graph_nodes
        from auv_bringup.scenario import ScenarioError, cli_overrides, load_scenario
        o = self.opts
        try:
            over = cli_overrides(plant=o.plant, current=o.current)
            self.sc = load_scenario(o.scenario, n_vehicles=o.vehicles, duration=o.duration,
                                    overrides=over)
            build_configs(self.sc)              # every node's builder: bad values stop here
        except (ScenarioError, ValueError, FileNotFoundError) as exc:
            raise LaunchError(' '.join(str(exc).split())) from None
        self.nodes = graph_nodes(self.sc.n_vehicles, o.record)
        self.components = components()
        self.specs = plan_processes(self.nodes, o.layout, self.components)
        self.opts = resolve_stop_timeout(o, len(self.specs))
        for s in self.specs:
            for pkg, exe in ({(n.package, n.executable) for n in s.nodes} if not s.container
                             else {('auv_common', 'graph_container')}):
                path = self._install_exe(pkg, exe)
                if not os.access(path, os.X_OK):
                    raise LaunchError(f'{path} not found (make build?)')

    def _check_capacity(self) -> None:
        try:
            avail = mem_available_kb(Path('/proc/meminfo').read_text())
        except OSError:
            avail = None
        try:
            cores = len(os.sched_getaffinity(0))
        except AttributeError:
            cores = os.cpu_count() or 1
        alts = {lay: len(plan_processes(self.nodes, lay, self.components))
                for lay in ('process', 'vehicle', 'single')}
        cap = estimate_capacity(self.specs, avail, cores, self.opts.layout, alts)
        self.capacity = cap
        n = self.sc.n_vehicles
        if cap.verdict == 'refuse':
            raise LaunchError(f'{n} vehicles: {cap.text}')
        if cap.verdict == 'warn':
            _say(f'warning: {n} vehicles: {cap.text}')

    # ---- 2. the run's files ------------------------------------------------------------
    def _install_exe(self, pkg: str, exe: str) -> Path:
        return self.ws / 'install' / pkg / 'lib' / pkg / exe

    def _executable(self, pkg: str, exe: str) -> list[str]:
        if self.use_ros2:
            return ['ros2', 'run', pkg, exe]
        return [str(self._install_exe(pkg, exe))]

    def write(self) -> None:
        from auv_bringup.graph_params import write_params
        o, out = self.opts, self.out
        created = not out.exists()
        try:
            out.mkdir(parents=True, exist_ok=True)
            if o.overwrite:
                for name in OUTPUTS:
                    p = out / name
                    if p.is_dir() and not p.is_symlink():
                        shutil.rmtree(p)
                    elif p.exists() or p.is_symlink():
                        p.unlink()
            write_params(self.sc, out, mode=o.mode, rtf=o.rtf, record=o.record)
        except (OSError, ValueError) as exc:
            if created:
                shutil.rmtree(out, ignore_errors=True)
            raise LaunchError(f'--out {out}: {exc}') from None
        # the processes start from the nodes.txt make_params wrote (the same list as
        # graph_nodes(), unless a newer graph_params adds nodes: then its list counts)
        from auv_bringup.graph_params import NodeEntry
        listed = [NodeEntry(*ln.split()[:4]) for ln in
                  (out / 'nodes.txt').read_text().splitlines()
                  if ln.strip() and not ln.lstrip().startswith('#')]
        if listed != self.nodes:
            self.nodes = listed
            self.specs = plan_processes(listed, o.layout, self.components)
        self.logs = out / 'logs'
        self.logs.mkdir(exist_ok=True)
        (out / 'launcher.yaml').write_text(
            '# written by run_formation: the clock stays up until the launcher stops it\n'
            + yaml.safe_dump({'/sim_clock': {'ros__parameters': {
                'linger': clock_linger(o)}}}, sort_keys=False))
        self.params_files = [out / 'params.yaml']
        if o.extra_params:
            self.params_files.append(Path(o.extra_params))
        self.params_files.append(out / 'launcher.yaml')
        self.group_files = {}
        for s in self.specs:
            if s.container:
                (out / 'groups').mkdir(exist_ok=True)
                p = out / 'groups' / f'{s.label}.txt'
                p.write_text(group_file_text(s))
                self.group_files[s.label] = p

    def _env(self) -> dict:
        env = dict(os.environ)
        env.update(ROS_DOMAIN_ID=str(self.claim.id), ROS_AUTOMATIC_DISCOVERY_RANGE='LOCALHOST',
                   PYTHONUNBUFFERED='1', RCUTILS_COLORIZED_OUTPUT='0')
        if self.opts.executor:
            env['AUV_EXECUTOR'] = self.opts.executor
        # a stopped process's DDS teardown ends before the next signal comes
        env['AUV_TEARDOWN_TIMEOUT_S'] = f'{teardown_timeout(self.opts):g}'
        # UDP on 127.0.0.1 (<out>/fastdds.xml) unless --dds-transport shm
        return transport_env(env, self.opts.dds_transport, self.out, len(self.specs))

    # ---- 3.-5. the processes -----------------------------------------------------------
    def execute(self) -> int:
        o, st = self.opts, self.state
        become_subreaper()                  # a wrapper's orphaned node is reaped here
        how = 'ros2 run' if self.use_ros2 else 'install executables'
        print(f'{PROG}: {self.sc.name}, mode {o.mode}, output {self.out}, '
              f'ROS_DOMAIN_ID={self.claim.id} ({how}); {len(self.specs)} processes, '
              f'{o.layout} layout, scheduling {o.sched}', flush=True)
        env = self._env()
        t0 = time.monotonic()
        self.groups = {}
        for s in self.specs:
            cmd = command(s, self._executable, self.params_files, self.group_files.get(s.label))
            g = self.table.start(s.label, cmd, self.logs / f'{s.label}.log', env=env,
                                 pass_fds=(self.claim.fd,), wrapper=self.use_ros2,
                                 policy=o.sched)
            self.groups[s.label] = (s, g)
        (self.out / 'processes.json').write_text(json.dumps(
            [{'label': s.label, 'pid': g.pid, 'nodes': list(s.fqns),
              'log': str(g.log_path)} for s, g in self.groups.values()], indent=1) + '\n')
        clock = next(lab for lab, (s, _) in self.groups.items() if s.has_clock)
        rec = next((lab for lab, (s, _) in self.groups.items() if s.is_recorder), None)
        self.follow = {clock: LogFollower(self.logs / f'{clock}.log')}
        if rec is not None:
            self.follow[rec] = LogFollower(self.logs / f'{rec}.log')
        self.clock_label, self.rec_label = clock, rec
        self.running_at = self.done_at = None
        self.rec_complete = False
        self.rec_incomplete = None
        self.lost: set[str] = set()

        while not (st.interrupted or st.first_failure or st.clock_failed or st.done):
            self._round()
            if not (st.interrupted or st.first_failure or st.clock_failed or st.done):
                time.sleep(TICK)
        t_run_end = time.monotonic()
        if st.done and not st.interrupted and not st.first_failure:
            self._drain()
        t_drain_end = time.monotonic()
        if st.interrupted:
            _say('interrupted; stopping every node')
        self._new_interrupt()
        left = self.table.stop(timeout=o.stop_timeout, on_round=self._new_interrupt, say=_say)
        t_stop_end = time.monotonic()
        self._collect(left)
        if st.done and not st.interrupted:
            self._analyse()
        code, lines = verdict(st)
        for line in lines:
            _say(line)
        ready = f'{self.running_at - t0:.1f} s' if self.running_at else 'never'
        print(f'{PROG}: {len(self.specs)} processes ({o.layout} layout): all ready {ready} '
              f'after the start, run {t_run_end - (self.running_at or t0):.1f} s, drain '
              f'{t_drain_end - t_run_end:.1f} s, stop {t_stop_end - t_drain_end:.1f} s',
              flush=True)
        print(f'{PROG}: output in {self.out} (exit {code})', flush=True)
        return code

    def _round(self) -> None:
        """One watch round: the process table, the followed logs, the ended groups."""
        ended = self.table.poll()
        self._follow_logs()
        for g in ended:
            self._ended(g)

    def _follow_logs(self) -> None:
        st = self.state
        for lab, f in self.follow.items():
            for line in f.lines():
                if lab == self.clock_label and line.startswith('[sim_clock]'):
                    print(line, flush=True)
                    if ' DONE ' in line:
                        st.done = True
                        self.done_at = time.monotonic()
                    elif ' FAILED ' in line:
                        st.clock_failed = line.strip()
                    elif line.rstrip().endswith('; running') and self.running_at is None:
                        self.running_at = time.monotonic()
                if lab == self.rec_label:
                    if line.startswith('recorder: complete:'):
                        self.rec_complete = True
                    elif line.startswith('recorder: incomplete:'):
                        self.rec_incomplete = line.strip()

    def _ended(self, g) -> None:
        """Handle a group that ended on its own (before the launcher stopped it)."""
        st = self.state
        s, _ = self.groups[g.label]
        if s.has_clock and st.done and g.code == 0:
            return
        if s.has_clock and st.clock_failed:
            return
        tolerated = (self.opts.keep_going and s.vehicle is not None
                     and self.running_at is not None)
        out = ProcOutcome(s, g.code, early=True, lost=tolerated,
                          last=last_line(_read(g.log_path)))
        if tolerated:
            self.lost.add(g.label)
            _say(f'{s.describe()} ended during the run ({describe_code(g.code)}: '
                 f'{out.last}); the run goes on without it (--keep-going)')
            return
        st.first_failure = out

    def _drain(self) -> None:
        """Keep the publishers up until the recorder holds every step (lockstep)."""
        o, st = self.opts, self.state
        if not (o.record and self.rec_label):
            return
        if o.mode != 'lockstep':
            time.sleep(0.3)                 # realtime: no ledger; the last messages in flight
            return
        deadline = time.monotonic() + o.drain_timeout
        _, rec = self.groups[self.rec_label]
        while not self.rec_complete:
            if st.interrupted or st.first_failure or not rec.alive:
                return
            if time.monotonic() >= deadline:
                st.incomplete = (f'the recorder did not hold every step {o.drain_timeout:g} s '
                                 f'after the clock was done')
                return
            time.sleep(TICK)
            self._round()

    # ---- 6. the verdict ----------------------------------------------------------------
    def _collect(self, left) -> None:
        st = self.state
        self.table.poll()
        self._follow_logs()
        for s, g in self.groups.values():
            if st.first_failure is not None and st.first_failure.spec is s:
                st.first_failure.traceback = _has_traceback(g.log_path)
                st.procs.append(st.first_failure)
                continue
            st.procs.append(ProcOutcome(
                s, g.code, early=g.label in self.lost, lost=g.label in self.lost,
                traceback=_has_traceback(g.log_path), last=last_line(_read(g.log_path))))
        self.table.kill_leftovers()
        if self.rec_label and self.opts.mode == 'lockstep' and st.done and not st.interrupted:
            if self.rec_complete and st.incomplete:
                # resumed by the stop (SIGCONT), it still got every step: the bag is whole
                _say(f'note: {st.incomplete}, but every step once the stop resumed it '
                     f'(recorder: complete)')
                st.incomplete = None
            elif not self.rec_complete:
                why = self.rec_incomplete or last_line(
                    _read(self.logs / f'{self.rec_label}.log'))
                st.incomplete = f'{st.incomplete or "the recorder never reported complete"}' \
                                f': {why}'

    def _analyse(self) -> None:
        o, st = self.opts, self.state
        bag = self.out / 'bag'
        if not (o.analysis and o.record and bag.is_dir()):
            return
        exe = self.ws / 'install' / 'auv_analysis' / 'lib' / 'auv_analysis' / 'analyze'
        log = self.logs / 'analyze.log'
        with open(log, 'wb') as err:
            rc = subprocess.run([str(exe), str(bag), '--out', str(self.out / 'analysis'),
                                 '--require-complete'], stdin=subprocess.DEVNULL,
                                stderr=err).returncode
        if rc != 0:
            st.analysis = last_line(_read(log)) or f'analyze exited with code {rc}'


def main(argv=None) -> int:
    """``run_formation``: exit 0 complete, 1 failed, 2 refused, 130 interrupted."""
    argv = list(sys.argv[1:] if argv is None else argv)
    try:
        opts = parse_options(argv)
    except HelpRequested as h:
        print(h.text, end='')
        return OK
    except LaunchError as exc:
        _say(str(exc))
        return REFUSED
    launcher = Launcher(opts)
    launcher._install_signals()
    try:
        launcher.prepare()
        if launcher.state.interrupted:
            raise KeyboardInterrupt
        launcher.write()
    except LaunchError as exc:
        _say(str(exc))
        if launcher.claim is not None:
            launcher.claim.release()
        return REFUSED
    except KeyboardInterrupt:
        _say('interrupted before the start; nothing started')
        if launcher.claim is not None:
            launcher.claim.release()
        return INTERRUPTED
    try:
        return launcher.execute()
    except BaseException:
        launcher.table.stop(timeout=min(launcher.opts.stop_timeout or 3.0, 3.0))
        launcher.table.kill_leftovers()
        raise
    finally:
        launcher.claim.release()


if __name__ == '__main__':
    sys.exit(main())
