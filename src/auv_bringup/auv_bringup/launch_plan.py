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
The launcher's pure parts: options, process layouts, commands, capacity, the verdict.

Everything the launcher (:mod:`auv_bringup.launcher`) decides without touching a process
or DDS lives here, so it is tested without either:

* :func:`parse_options` checks every option before anything starts (one-line
  :class:`LaunchError`, exit code 2).
* :func:`plan_processes` groups the node list of a run (:func:`graph_nodes`) into
  processes for a layout: ``process`` (one process per node), ``vehicle`` (one process
  per vehicle holding its dynamics, controller and planner nodes on one executor; every
  other node its own process), ``single`` (every graph node in one process; the nodes
  that are not components, the recorder, stay processes of their own).
* :func:`estimate_capacity` estimates the memory of a layout from measured per-process
  figures and compares it with ``MemAvailable``.
* :func:`verdict` turns what happened into the exit code and the lines that say why.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field, replace
import math
from pathlib import Path
import re
import signal

from auv_bringup.graph_params import NodeEntry, RECORDER
from auv_common.core.scheduling import default_policy, POLICIES
from auv_common.ros.transport import TRANSPORTS

PROG = 'run_formation'
LAYOUTS = ('process', 'vehicle', 'single')
MODES = ('lockstep', 'realtime')
EXECUTORS = ('events', 'single')
PLANTS = ('seed', 'coupled', 'fossen')
# Fast DDS accepts ROS_DOMAIN_ID 0..232 (port 7400 + 250 id + ... stays below 65536).  The
# ROS 2 docs call 0..101 the safe range on Linux (above it a participant's ports may fall in
# the ephemeral range 32768..60999); the tests' graph runs use 101..231 on localhost-only
# discovery, where Fast DDS moves a participant whose port is taken to the next one.
DOMAIN_MAX = 232
CLOCK_EXE = 'sim_clock'
CONTAINER = ('auv_common', 'graph_container')

# exit codes
OK, FAILED, REFUSED, INTERRUPTED = 0, 1, 2, 130

# What the launcher writes into --out (and what --overwrite removes again): nothing else
# in the folder is touched.
OUTPUTS = ('params.yaml', 'nodes.txt', 'run.json', 'launcher.yaml', 'processes.json',
           'fastdds.xml', 'groups', 'logs', 'bag', 'analysis')


class LaunchError(Exception):
    """A refused option, scenario, domain or output folder: one line, exit code 2."""


class HelpRequested(Exception):
    """``-h`` / ``--help``: print :attr:`text` and exit 0."""

    def __init__(self, text: str):
        super().__init__(text)
        self.text = text


# ---- options ---------------------------------------------------------------------------

@dataclass(frozen=True)
class Options:
    """The launcher's options, validated (:func:`parse_options`)."""

    scenario: str = 'scenario1'
    vehicles: int | None = None
    mode: str = 'lockstep'
    rtf: float = 1.0
    duration: float | None = None
    out: str | None = None
    overwrite: bool = False
    domain_id: int | None = None
    record: bool = True
    layout: str = 'process'
    executor: str | None = None
    stop_timeout: float | None = None     # None: resolve_stop_timeout (from the processes)
    drain_timeout: float = 120.0
    probe_time: float = 3.0
    extra_params: str | None = None
    analysis: bool = True
    plant: str | None = None
    current: str | None = None
    keep_going: bool = False
    dds_transport: str = 'udp'
    sched: str = default_policy('lockstep')     # default_policy(mode) in parse_options


class _Parser(argparse.ArgumentParser):
    def error(self, message):               # argparse's two-line usage + error: one line
        m = re.match(r'argument (\S+?)(?:/\S+)?: expected one argument', message)
        if m:
            raise LaunchError(f'{m.group(1)} needs a value')
        if message.startswith('unrecognized arguments: '):
            raise LaunchError(f'unknown option {message.split(": ", 1)[1]} (see --help)')
        raise LaunchError(message)


def _parser() -> argparse.ArgumentParser:
    ap = _Parser(prog=PROG, add_help=False, allow_abbrev=False,
                 description='Run the AUV formation node graph of a scenario (real processes,'
                             ' real DDS), record it and analyse the bag.')
    a = ap.add_argument
    a('scenario', nargs='*', help='scenario name (scenario1..3) or YAML path '
                                  '(default scenario1)')
    a('-h', '--help', action='store_true', help='show this help and exit')
    a('--vehicles', metavar='N', help='number of vehicles (the formation scales)')
    a('--mode', metavar='M', help='lockstep (default) | realtime')
    a('--rtf', metavar='F', help='real-time factor of the realtime mode (default 1.0)')
    a('--duration', metavar='S', help="sim duration in s (default: the scenario's)")
    a('--plant', metavar='P', help='vehicle dynamics: seed | coupled | fossen '
                                   "(default: the scenario's)")
    a('--current', metavar='SPEED,DIRECTION_DEG',
      help='a constant ocean current (m/s, deg the water moves toward)')
    a('--out', metavar='DIR', help='output folder (default runs/<scenario>-<timestamp>); '
                                   'an existing non-empty one only with --overwrite')
    a('--overwrite', action='store_true',
      help="replace the launcher's outputs in an existing --out folder")
    a('--domain-id', metavar='ID', help='ROS_DOMAIN_ID 0..232, the ids Fast DDS accepts '
                                        '(default: an unclaimed id of 101..231, the test '
                                        "suite's range; discovery stays on localhost); "
                                        'refused when claimed or in use')
    a('--layout', metavar='L', help='process (default): one process per node | vehicle: '
                                    "one per vehicle's three nodes | single: every graph "
                                    'node in one process')
    a('--container', action='store_true', help='the same as --layout single')
    a('--no-record', action='store_true', help='do not start the MCAP recorder')
    a('--executor', metavar='E', help="events (default; rclpy's C++ EventsExecutor) | "
                                      'single')
    a('--dds-transport', metavar='T',
      help='udp (default): every process on UDP over 127.0.0.1 only, no shared memory '
           '(profile <out>/fastdds.xml) | shm: Fast DDS defaults (shared memory + UDP)')
    a('--sched', metavar='P',
      help="the nodes' Linux scheduling policy: batch (lockstep default; a woken process "
           'does not preempt the one that woke it: faster on few cores) | normal (realtime '
           'default)')
    a('--stop-timeout', metavar='S', help='seconds to wait after SIGINT and after SIGTERM '
                                          'before the next signal (default 10, or 0.25 per '
                                          'process when more)')
    a('--drain-timeout', metavar='S',
      help='lockstep + recorder: seconds to wait, once the clock is done, for the recorder '
           'to hold every step before the graph is stopped (default 120)')
    a('--probe-time', metavar='S', help='seconds to look for nodes already answering on '
                                        'the domain before starting, less when a '
                                        '/sim_clock answers (default 3; 0: no look)')
    a('--keep-going', action='store_true',
      help="a vehicle's process that ends during the run does not stop it (the clock "
           'declares the vehicle down); the run still fails naming it')
    a('--extra-params', metavar='FILE', help='a further ROS 2 params file given to every '
                                             'node after params.yaml')
    a('--no-analysis', action='store_true', help='do not analyse the bag at the end')
    return ap


def usage() -> str:
    """Return the ``--help`` text."""
    return _parser().format_help()


def parse_int(option: str, text: str, lo: int, hi: int | None = None) -> int:
    """``text`` as an integer in ``lo..hi``; :class:`LaunchError` naming ``option``."""
    rng = f'in {lo}..{hi}' if hi is not None else f'>= {lo}'
    try:
        value = int(str(text).strip(), 10)
    except ValueError:
        raise LaunchError(f'{option}: expected an integer {rng}, found {text!r}') from None
    if value < lo or (hi is not None and value > hi):
        raise LaunchError(f'{option}: expected an integer {rng}, found {value}')
    return value


def parse_float(option: str, text: str, lo: float | None = None, hi: float | None = None,
                positive: bool = False) -> float:
    """``text`` as a finite number (> 0 with ``positive``, in ``lo..hi``)."""
    if positive:
        want = 'a positive number'
    elif lo is not None and hi is not None:
        want = f'a number in {lo:g}..{hi:g}'
    elif lo is not None:
        want = f'a number >= {lo:g}'
    else:
        want = 'a number'
    if positive and hi is not None:
        want += f' <= {hi:g}'
    try:
        value = float(str(text).strip())
    except ValueError:
        raise LaunchError(f'{option}: expected {want}, found {text!r}') from None
    if (not math.isfinite(value) or (positive and value <= 0.0)
            or (lo is not None and value < lo) or (hi is not None and value > hi)):
        raise LaunchError(f'{option}: expected {want}, found {text}')
    return value


def _choice(option: str, text: str | None, choices: tuple, default: str | None) -> str | None:
    if text is None:
        return default
    if text not in choices:
        expected = ' or '.join(choices) if len(choices) == 2 else ', '.join(choices[:-1]) \
            + ' or ' + choices[-1]
        raise LaunchError(f'{option}: expected {expected}, found {text}')
    return text


def _value_options(ap: argparse.ArgumentParser) -> set:
    return {s for a in ap._actions if a.nargs is None and a.option_strings
            for s in a.option_strings}


def _glue_values(argv, takes_value) -> list[str]:
    """
    Glue ``--opt VALUE`` into ``--opt=VALUE``: the next word is the value, whatever it is.

    As the shell launcher did: ``--current -0.2,90`` gives ``--current`` the value
    ``-0.2,90`` (which its check then refuses), not an unknown option ``-0.2,90``.
    """
    out, i = [], 0
    argv = list(argv)
    while i < len(argv):
        word = argv[i]
        if word in takes_value and i + 1 < len(argv):
            out.append(f'{word}={argv[i + 1]}')
            i += 2
        else:
            out.append(word)
            i += 1
    return out


def parse_options(argv: list[str]) -> Options:
    """
    Check every option of the command line; nothing is started or written.

    Raises
    ------
    LaunchError
        One line naming the option, the expected and the found value.
    HelpRequested
        ``-h`` / ``--help``.

    """
    ap = _parser()
    ns = ap.parse_args(_glue_values(argv, _value_options(ap)))
    if ns.help:
        raise HelpRequested(ap.format_help())
    bad = [s for s in ns.scenario if s.startswith('-')]
    if bad:
        raise LaunchError(f'unknown option {bad[0]} (see --help)')
    if len(ns.scenario) > 1:
        raise LaunchError(f'more than one scenario given ({", ".join(ns.scenario)})')
    layout = _choice('--layout', ns.layout, LAYOUTS, None)
    if ns.container:
        if layout not in (None, 'single'):
            raise LaunchError(f'--container is --layout single, found --layout {layout} too')
        layout = 'single'
    if ns.plant is not None or ns.current is not None:
        # the scenario's own check of both (the runner's and make_params' messages)
        from auv_bringup.scenario import cli_overrides, ScenarioError
        try:
            cli_overrides(plant=ns.plant, current=ns.current)
        except ScenarioError as exc:
            raise LaunchError(' '.join(str(exc).split())) from None
    mode = _choice('--mode', ns.mode, MODES, 'lockstep')
    extra = None
    if ns.extra_params is not None:
        p = Path(ns.extra_params)
        if not p.is_file():
            raise LaunchError(f'--extra-params: no file {ns.extra_params}')
        extra = str(p.resolve())
    if ns.out is not None and not ns.out.strip():
        raise LaunchError("--out: expected a folder, found ''")
    return Options(
        scenario=ns.scenario[0] if ns.scenario else 'scenario1',
        vehicles=None if ns.vehicles is None else parse_int('--vehicles', ns.vehicles, 1,
                                                            1000),
        mode=mode,
        rtf=1.0 if ns.rtf is None else parse_float('--rtf', ns.rtf, positive=True),
        duration=None if ns.duration is None else parse_float('--duration', ns.duration,
                                                              positive=True),
        out=ns.out, overwrite=ns.overwrite,
        domain_id=None if ns.domain_id is None else parse_int('--domain-id', ns.domain_id,
                                                              0, DOMAIN_MAX),
        record=not ns.no_record, layout=layout or 'process',
        executor=_choice('--executor', ns.executor, EXECUTORS, None),
        stop_timeout=None if ns.stop_timeout is None else parse_float(
            '--stop-timeout', ns.stop_timeout, lo=0.0, hi=600.0),
        drain_timeout=120.0 if ns.drain_timeout is None else parse_float(
            '--drain-timeout', ns.drain_timeout, lo=0.0, hi=3600.0),
        probe_time=3.0 if ns.probe_time is None else parse_float(
            '--probe-time', ns.probe_time, lo=0.0, hi=60.0),
        extra_params=extra, analysis=not ns.no_analysis,
        plant=ns.plant, current=ns.current,
        keep_going=ns.keep_going,
        dds_transport=_choice('--dds-transport', ns.dds_transport, TRANSPORTS, 'udp'),
        sched=_choice('--sched', ns.sched, POLICIES, default_policy(mode)))


STOP_TIMEOUT_S = 10.0           # --stop-timeout's floor
STOP_S_PER_PROCESS = 0.25       # ... and what it grows by per process (93 processes: 23 s)


def resolve_stop_timeout(opts: Options, processes: int) -> Options:
    """
    Return ``opts`` with ``stop_timeout`` set: the user's, else 10 s or 0.25 s per process.

    Stopping 93 processes on 2 cores took over 10 s here (every participant that leaves
    makes every other one drop its endpoints), so a fixed 10 s SIGTERMed processes that
    were only slow.
    """
    if opts.stop_timeout is not None:
        return opts
    return replace(opts, stop_timeout=max(STOP_TIMEOUT_S, STOP_S_PER_PROCESS * processes))


def teardown_timeout(opts: Options) -> float:
    """Return the s a stopped process's DDS teardown may take: 2 s under --stop-timeout."""
    return max(1.0, float(opts.stop_timeout) - 2.0)


def clock_linger(opts: Options) -> float:
    """
    Return the s the clock stays up after done: longer than the launcher can need.

    The launcher stops the clock; it only leaves by itself when the launcher is gone.
    """
    stop = STOP_TIMEOUT_S if opts.stop_timeout is None else opts.stop_timeout
    return opts.drain_timeout + 2.0 * stop + 30.0


# ---- the output folder -----------------------------------------------------------------

def default_out(scenario: str, stamp: str) -> str:
    """``runs/<scenario name>-<stamp>`` (the name without folder and .yaml)."""
    name = Path(scenario).name
    for ext in ('.yaml', '.yml'):
        if name.endswith(ext):
            name = name[:-len(ext)]
    return f'runs/{name}-{stamp}'


def check_out_dir(path: Path, overwrite: bool) -> None:
    """
    Refuse an ``--out`` that is not a folder, or a non-empty one without ``--overwrite``.

    Raises :class:`LaunchError`.
    """
    if path.exists() and not path.is_dir():
        raise LaunchError(f'--out: {path} exists and is not a folder')
    if path.is_dir() and any(path.iterdir()) and not overwrite:
        have = sorted(p.name for p in path.iterdir())
        shown = ', '.join(have[:4]) + (', ...' if len(have) > 4 else '')
        raise LaunchError(f'--out: {path} is not empty ({shown}); choose a new folder or '
                          f'give --overwrite to replace its run')


# ---- processes of a layout -------------------------------------------------------------

_VEHICLE_NS = re.compile(r'^/auv(\d+)$')


def node_fqn(e: NodeEntry) -> str:
    return f'{e.namespace.rstrip("/")}/{e.name}'


def node_label(e: NodeEntry) -> str:
    """``auv1_lq_controller``, ``target_sim``: the log file name of a node's process."""
    return e.name if e.namespace == '/' else f'{e.namespace.strip("/")}_{e.name}'


def vehicle_of(e: NodeEntry) -> int | None:
    """Return the vehicle index of a node in ``/auvN``, else None."""
    m = _VEHICLE_NS.match(e.namespace)
    return int(m.group(1)) if m else None


@dataclass(frozen=True)
class ProcSpec:
    """
    One process of a run.

    A node's own executable, or ``graph_container`` holding ``nodes`` on one executor
    (``container``).
    """

    label: str
    nodes: tuple
    container: bool = False

    @property
    def has_clock(self) -> bool:
        return any(n.executable == CLOCK_EXE for n in self.nodes)

    @property
    def is_recorder(self) -> bool:
        return any((n.package, n.executable) == RECORDER for n in self.nodes)

    @property
    def vehicle(self) -> int | None:
        """Return the vehicle whose nodes (and only those) this process holds, else None."""
        vs = {vehicle_of(n) for n in self.nodes}
        return vs.pop() if len(vs) == 1 and None not in vs else None

    @property
    def fqns(self) -> tuple:
        return tuple(node_fqn(n) for n in self.nodes)

    def describe(self) -> str:
        """``node auv1_lq_controller`` or ``process auv1 (/auv1/dynamics_sim, ...)``."""
        if not self.container:
            return f'node {self.label}'
        shown = ', '.join(self.fqns[:4]) + (', ...' if len(self.fqns) > 4 else '')
        return f'process {self.label} ({shown})'


def plan_processes(nodes, layout: str, components) -> list[ProcSpec]:
    """
    Return the processes of ``nodes`` (:func:`graph_nodes` order) in ``layout``.

    ``components`` are the executables ``graph_container`` can hold (entry points of
    ``auv_common.components``); any other node (the recorder) is a process of its own in
    every layout, and so is, in the ``vehicle`` layout, every node outside a vehicle's
    namespace (target, clock, acoustic channel, ...).  The process holding the clock
    starts last (it waits for the others).
    """
    if layout not in LAYOUTS:
        raise ValueError(f'layout: expected one of {LAYOUTS}, found {layout!r}')
    components = set(components)
    own = [ProcSpec(node_label(n), (n,)) for n in nodes]
    if layout == 'process':
        specs = own
    else:
        specs, groups = [], {}
        for n, single in zip(nodes, own):
            if n.executable not in components:
                specs.append(single)
                continue
            key = 'container' if layout == 'single' else vehicle_of(n)
            if key is None:
                specs.append(single)
                continue
            if key not in groups:
                groups[key] = len(specs)
                specs.append(ProcSpec('container' if key == 'container' else f'auv{key}',
                                      (), True))
            i = groups[key]
            specs[i] = ProcSpec(specs[i].label, specs[i].nodes + (n,), True)
    return [s for s in specs if not s.has_clock] + [s for s in specs if s.has_clock]


def group_file_text(spec: ProcSpec) -> str:
    """Return the ``nodes.txt`` subset a container process reads."""
    return ''.join(n.line() + '\n' for n in spec.nodes)


def ros_args(node: NodeEntry | None, params_files) -> list[str]:
    """``--ros-args [-r __node:=... -r __ns:=...] --params-file F ...``."""
    out = ['--ros-args']
    if node is not None:
        out += ['-r', f'__node:={node.name}']
        if node.namespace != '/':
            out += ['-r', f'__ns:={node.namespace}']
    for f in params_files:
        out += ['--params-file', str(f)]
    return out


def command(spec: ProcSpec, executable, params_files, group_file=None) -> list[str]:
    """
    Return the command line of ``spec``.

    ``executable(pkg, exe)`` gives the command prefix (``['ros2', 'run', pkg, exe]`` or
    ``[<install>/lib/<pkg>/<exe>]``).
    """
    if spec.container:
        if group_file is None:
            raise ValueError(f'{spec.label}: a container needs its nodes file')
        return [*executable(*CONTAINER), str(group_file), *ros_args(None, params_files)]
    (node,) = spec.nodes
    return [*executable(node.package, node.executable), *ros_args(node, params_files)]


# ---- capacity --------------------------------------------------------------------------

# Measured on the 2-core test machine (PSS from /proc/<pid>/smaps_rollup, scenario 1 with
# 3 vehicles, lockstep, recorder on; RSS counts the shared libraries in every process and
# is about twice as much): a one-node process 38.5-50 MB (sim_clock, target_sim 38.5,
# dynamics 40, planner 41, recorder 46, controller 50), a vehicle process of three nodes
# 60 MB.  So a Python node process costs PROC_MB, each further node in a process NODE_MB,
# and every process grows by PEER_MB per node in the whole graph (DDS discovery data of
# every other participant's endpoints).
PROC_MB = 38.0
NODE_MB = 10.0
PEER_MB = 0.12
PROCS_PER_CORE_WARN = 12        # beyond this start-up and stop crawl (load >> cores)


@dataclass(frozen=True)
class Capacity:
    """A layout's estimate against the machine: ``verdict`` ok | warn | refuse."""

    processes: int
    nodes: int
    estimate_mb: float
    available_mb: float | None
    cores: int
    verdict: str
    text: str


def estimate_mb(specs) -> float:
    """Estimated memory (MB, proportional set size) of the processes ``specs``."""
    total_nodes = sum(len(s.nodes) for s in specs)
    return sum(PROC_MB + NODE_MB * (len(s.nodes) - 1) + PEER_MB * total_nodes
               for s in specs)


def estimate_capacity(specs, available_kb: int | None, cores: int,
                      layout: str = 'process', alternatives: dict | None = None) -> Capacity:
    """
    Refuse a run whose estimate exceeds ``MemAvailable``; warn when it is a heavy one.

    Warn when the estimate takes more than half of ``MemAvailable`` or the run has more
    than :data:`PROCS_PER_CORE_WARN` processes per core.

    ``alternatives`` ``{layout: process count}`` are named in the warning.
    """
    n_proc = len(specs)
    n_nodes = sum(len(s.nodes) for s in specs)
    est = estimate_mb(specs)
    avail = None if available_kb is None else available_kb / 1024.0
    cores = max(int(cores), 1)
    what = (f'{n_proc} processes ({layout} layout, {n_nodes} nodes), about {est / 1024:.1f} '
            f'GB estimated ({est / n_proc:.0f} MB each)')
    others = ''
    if alternatives:
        others = '; ' + ', '.join(f'--layout {k}: {v} processes'
                                  for k, v in alternatives.items() if k != layout)
    if avail is not None and est > avail:
        return Capacity(n_proc, n_nodes, est, avail, cores, 'refuse',
                        f'{what}, but only {avail / 1024:.1f} GB available (MemAvailable)'
                        f'{others}')
    if (avail is not None and est > 0.5 * avail) or n_proc > PROCS_PER_CORE_WARN * cores:
        have = f'{avail / 1024:.1f} GB available' if avail is not None else 'memory unknown'
        return Capacity(n_proc, n_nodes, est, avail, cores, 'warn',
                        f'{what} on {cores} cores, {have}: start-up and stop will be slow'
                        f'{others}')
    return Capacity(n_proc, n_nodes, est, avail, cores, 'ok', what)


def mem_available_kb(meminfo: str) -> int | None:
    """``MemAvailable`` (kB) of a ``/proc/meminfo`` text, None when absent."""
    m = re.search(r'^MemAvailable:\s+(\d+)\s*kB', meminfo, re.M)
    return int(m.group(1)) if m else None


# ---- logs and the verdict --------------------------------------------------------------

_NOISE = ('RTPS_TRANSPORT_SHM',)


def last_line(text: str) -> str:
    """Return the last meaningful line of a log (blank lines, Fast DDS shm noise skipped)."""
    for line in reversed(text.splitlines()):
        if line.strip() and not any(n in line for n in _NOISE):
            return line.strip()
    return ''


def describe_code(code: int | None) -> str:
    """``code 2`` / ``killed by SIGKILL`` / ``still running``."""
    if code is None:
        return 'still running'
    if code < 0:
        try:
            return f'killed by {signal.Signals(-code).name}'
        except ValueError:
            return f'killed by signal {-code}'
    return f'code {code}'


def ended_text(code: int | None, early: bool = False) -> str:
    """
    Describe how a process ended: ``exited early with code 2``, ``was killed by SIGKILL``.

    ``early``: ``... before the run was done``.
    """
    if code is not None and code >= 0:
        return f'exited early with code {code}' if early else f'exited with code {code}'
    return f'was {describe_code(code)}' + (' before the run was done' if early else '')


@dataclass
class ProcOutcome:
    """What became of one process of the run."""

    spec: ProcSpec
    code: int | None                # exit code, negative: the signal; None: never ended
    early: bool = False             # ended on its own before the launcher stopped it
    lost: bool = False              # a vehicle's process the run went on without
    traceback: bool = False
    last: str = ''

    @property
    def teardown_hung(self) -> bool:
        """Tell whether its bounded teardown ended it (killed by SIGALRM) at the stop."""
        return not self.early and self.code == -signal.SIGALRM


@dataclass
class RunState:
    """What the launcher saw: the inputs of :func:`verdict`."""

    done: bool = False                      # the clock printed DONE
    interrupted: bool = False
    first_failure: ProcOutcome | None = None    # the early end that stopped the run
    clock_failed: str | None = None         # the clock's FAILED line
    incomplete: str | None = None           # the bag lacks steps (why, what)
    analysis: str | None = None             # the analysis failed (its last line)
    procs: list = field(default_factory=list)


def clip(text: str, n: int = 300) -> str:
    """Cut ``text`` to ``n`` characters (``...`` marks the cut)."""
    text = ' '.join(str(text).split())
    return text if len(text) <= n else text[:n - 3] + '...'


def _listed(procs, what) -> str:
    shown = ', '.join(what(p) for p in procs[:6])
    return shown + (f', ... ({len(procs)} in all)' if len(procs) > 6 else '')


def verdict(state: RunState) -> tuple[int, list[str]]:
    """
    Return the exit code and the lines for stderr: 0 complete, 130 interrupted, else 1.

    One line per problem; processes that did not exit cleanly are named one per line up
    to three, beyond that in one line (a 30-vehicle run that timed out at the start would
    otherwise print a hundred lines).
    """
    lines = []
    f = state.first_failure
    if f is not None:
        lines.append(clip(f'FAILED: {f.spec.describe()} {ended_text(f.code, True)}: {f.last}',
                          1000))
    elif state.clock_failed and not state.interrupted:
        lines.append(clip(f'FAILED: {state.clock_failed}', 600))
    if state.incomplete:
        lines.append(clip(f'FAILED: incomplete bag: {state.incomplete}', 600))
    others = [p for p in state.procs if p is not f]
    for p in others:
        if p.lost:
            lines.append(clip(f'FAILED: {p.spec.describe()} ended during the run '
                              f'({describe_code(p.code)}: {p.last}); the run went on '
                              f'without it (--keep-going)'))
    # a process whose DDS teardown hung once the run was done (a Fast DDS deadlock,
    # auv_common.ros.main.bounded_teardown): its work is complete, so a warning
    hung = [p for p in others if state.done and p.teardown_hung]
    if hung:
        lines.append('warning: the DDS teardown of ' + _listed(
            hung, lambda p: p.spec.describe()) + ' did not finish after the run was done '
            '(a Fast DDS endpoint-destruction deadlock, or a very slow stop) and its '
            "teardown watchdog ended it (killed by SIGALRM; every thread's stack is in its "
            'log); its work was complete')
    unclean = [p for p in others if not p.lost and p.code != 0 and p not in hung]
    if len(unclean) <= 3:
        for p in unclean:
            if p.code is None:
                lines.append(f'{p.spec.describe()} could not be stopped (still running)')
            else:
                lines.append(clip(f'{p.spec.describe()} {ended_text(p.code)}: {p.last}'))
    else:
        lines.append(f'{len(unclean)} processes did not exit cleanly: ' + _listed(
            unclean, lambda p: f'{p.spec.label} ({describe_code(p.code)})'))
    traced = [p for p in others if p.traceback]
    if traced:
        lines.append('printed a traceback (see its log): ' + _listed(
            traced, lambda p: p.spec.describe()))
    if state.analysis:
        lines.append(clip(f'FAILED: analysis: {state.analysis}'))
    if state.interrupted:
        return INTERRUPTED, lines
    failed = (f is not None or state.clock_failed or state.incomplete or state.analysis
              or not state.done or any(p.lost or (p.code != 0 and p not in hung)
                                       or p.traceback for p in state.procs))
    if failed and not lines:
        lines.append('FAILED: the clock never reported the run done')
    return (FAILED if failed else OK), lines
