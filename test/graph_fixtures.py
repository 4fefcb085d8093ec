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
Start the real node graph for a test, shaped like launch_testing (without launch).

::

    with GraphRun(params_dir, tmp_path) as g:     # processes up, every node ready
        g.wait_done()                             # the lockstep run is complete
        ...active tests on g.probe (a test-side rclpy node that recorded the topics)...
    # __exit__: SIGINT -> SIGTERM -> SIGKILL, reap, then post-shutdown checks:
    # exit codes 0 (a node stopped by SIGINT exits 0) and no 'Traceback' in any output

* Isolation: a fresh ``ROS_DOMAIN_ID`` (``conftest.unique_domain_id``) and
  ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` for the probe (this process).  The node
  processes run on the launcher's transport (``transport='udp'``, the default: the
  launcher's UDP profile, ``<log_dir>/fastdds.xml``, from ``auv_common.ros.transport``);
  ``transport='shm'`` leaves Fast DDS's defaults and the test's own ``env``.
  They run under the launcher's scheduling policy for the graph's mode too (``batch`` in
  lockstep, ``auv_common.core.scheduling``); the test process keeps its own.
* Ready: the probe subscribes to the topics it records, waits until each subscription sees
  its publisher, then reports ``/graph_test_probe`` on ``/sim/ready``; the sim clock is
  told (extra params file) to wait for it before ``t_0``, so nothing is missed.  The run
  is "up" when the clock prints that every node is ready.
* The clock lingers (``linger``) after the run so the graph can still be inspected.

:func:`write_params` produces ``params.yaml`` + ``nodes.txt`` with the lead's
``make_params`` (auv_bringup.graph_params), ``write_overrides`` the per-test overrides.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import os
from pathlib import Path
import sys
import threading
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))
from auv_common.core.scheduling import default_policy  # noqa: E402
from auv_common.ros.transport import transport_env  # noqa: E402
from proc_utils import ros_env, start_process, stop_process, unique_domain_id  # noqa: E402
import yaml  # noqa: E402

PROBE_NAME = 'graph_test_probe'
WS = Path(os.environ.get('AUV_WS', Path(__file__).resolve().parents[1]))


def executable(pkg: str, exe: str) -> str:
    return str(WS / 'install' / pkg / 'lib' / pkg / exe)


def write_params(out: Path, scenario: str = 'scenario1', n_vehicles: int = 3,
                 duration: float = 30.0, mode: str = 'lockstep', rtf: float = 1.0) -> Path:
    """``out/params.yaml`` and ``out/nodes.txt`` of a scenario (no recorder)."""
    from auv_bringup.graph_params import write_params as lead_write
    from auv_bringup.scenario import load_scenario
    sc = load_scenario(scenario, n_vehicles=n_vehicles, duration=duration)
    lead_write(sc, Path(out), mode=mode, rtf=rtf, record=False)
    return Path(out)


def read_params(path: Path) -> dict:
    return yaml.safe_load(Path(path).read_text())


def write_yaml(path: Path, doc: dict) -> Path:
    Path(path).write_text(yaml.safe_dump(doc, sort_keys=False, default_flow_style=None))
    return Path(path)


@dataclass
class Probe:
    """Test-side rclpy node (own context) that records the graph's topics."""

    domain_id: int
    n_vehicles: int
    dt: float
    odom: dict = field(default_factory=dict)        # i -> [(k, 85 doubles)]
    cmd: dict = field(default_factory=dict)         # i -> [(k, (thrust, rudder))]
    ref: dict = field(default_factory=dict)         # i -> [(k, x_ref)]
    modes: dict = field(default_factory=dict)       # i -> [str]
    gains: dict = field(default_factory=dict)       # i -> [Float64MultiArray]
    target: list = field(default_factory=list)      # [(k, 85 doubles)]
    status: list = field(default_factory=list)
    ready: set = field(default_factory=set)
    diagnostics: list = field(default_factory=list)
    clock: list = field(default_factory=list)
    deliveries: dict = field(default_factory=dict)  # i -> [(k, AcousticDelivery bytes)]

    def start(self) -> None:
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PoseArray, TwistStamped
        from nav_msgs.msg import Odometry
        from rclpy.context import Context
        from rosgraph_msgs.msg import Clock
        from auv_interfaces.msg import AcousticDelivery, AcousticPacket
        from sensor_msgs.msg import JointState
        from std_msgs.msg import Float64MultiArray, String

        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        from auv_common.ros.graph_node import LATCHED_QOS, READY_READER_QOS
        # keep-all, like the recorder: the probe is outside the barrier and may fall behind
        # on a loaded machine; a keep-last reader would then lose samples
        LOCKSTEP_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                                  history=HistoryPolicy.KEEP_ALL)
        from auv_common.core.codecs import (dt_to_ns, odom_fields, raw_cmd,
                                            raw_odom_state, raw_step)
        self._rclpy = rclpy
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=self.domain_id)
        self.node = rclpy.create_node(PROBE_NAME, context=self.ctx)
        dt_ns = dt_to_ns(self.dt)
        n = self.node
        subs = []
        for i in range(self.n_vehicles):
            self.odom[i], self.cmd[i], self.ref[i] = [], [], []
            self.modes[i], self.gains[i], self.deliveries[i] = [], [], []
            subs.append(n.create_subscription(
                AcousticDelivery, f'/acomms/auv{i}/delivery',
                lambda m, i=i: self.deliveries[i].append((raw_step(m, dt_ns), bytes(m))),
                LOCKSTEP_QOS, raw=True))
            subs.append(n.create_subscription(
                Odometry, f'/auv{i}/odom',
                lambda m, i=i: self.odom[i].append((raw_step(m, dt_ns), odom_fields(m))),
                LOCKSTEP_QOS, raw=True))
            subs.append(n.create_subscription(
                JointState, f'/auv{i}/cmd',
                lambda m, i=i: self.cmd[i].append((raw_step(m, dt_ns), raw_cmd(m))),
                LOCKSTEP_QOS, raw=True))
            subs.append(n.create_subscription(
                Odometry, f'/auv{i}/reference',
                lambda m, i=i: self.ref[i].append((raw_step(m, dt_ns), raw_odom_state(m))),
                LOCKSTEP_QOS, raw=True))
            n.create_subscription(String, f'/auv{i}/mode',
                                  lambda m, i=i: self.modes[i].append(m.data), LATCHED_QOS)
            n.create_subscription(Float64MultiArray, f'/auv{i}/lq/gain',
                                  lambda m, i=i: self.gains[i].append(m), LATCHED_QOS)
        # the other per-step topics, read and dropped: the graph's publishers wait for every
        # observer (the probe is one, GraphRun's 'observers') on every per-step topic
        others = [(PoseArray, f'/auv{i}/sonar/contacts') for i in range(self.n_vehicles)]
        others += [(AcousticPacket, f'/acomms/auv{i}/state') for i in range(self.n_vehicles)]
        others.append((TwistStamped, '/ocean/current'))
        for msg_type, topic in others:
            subs.append(n.create_subscription(msg_type, topic, lambda m: None, LOCKSTEP_QOS,
                                              raw=True))
        subs.append(n.create_subscription(
            Odometry, '/target/odom',
            lambda m: self.target.append((raw_step(m, dt_ns), odom_fields(m))),
            LOCKSTEP_QOS, raw=True))
        subs.append(n.create_subscription(
            Clock, '/clock', lambda m: self.clock.append(raw_step(m, dt_ns)), LOCKSTEP_QOS,
            raw=True))
        n.create_subscription(String, '/sim/status', lambda m: self.status.append(m.data),
                              LATCHED_QOS)
        n.create_subscription(String, '/sim/ready', lambda m: self.ready.add(m.data),
                              READY_READER_QOS)
        n.create_subscription(DiagnosticArray, '/diagnostics', self.diagnostics.append, 100)
        self._subs = subs
        self._ready_pub = n.create_publisher(String, '/sim/ready', LATCHED_QOS)
        self._announced = False
        self._t0 = time.monotonic()
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._spin, daemon=True)
        self._thread.start()

    def _spin(self) -> None:
        from rclpy.experimental import EventsExecutor
        from std_msgs.msg import String
        ex = EventsExecutor(context=self.ctx)
        ex.add_node(self.node)
        matched_at = None
        try:
            while not self._stop.is_set() and self.ctx.ok():
                ex.spin_once(timeout_sec=0.05)
                if not self._announced:
                    if all(s.get_publisher_count() > 0 for s in self._subs):
                        matched_at = matched_at or time.monotonic()
                        # let the writers' side of the matches settle, then report ready
                        if time.monotonic() - matched_at > 0.3:
                            self._ready_pub.publish(String(data='/' + PROBE_NAME))
                            self._announced = True
        except Exception:                    # context shut down under us
            if not self._stop.is_set():
                raise
        finally:
            ex.remove_node(self.node)

    def topic_types(self) -> dict:
        return dict(self.node.get_topic_names_and_types())

    def publishers_info(self, topic: str):
        return self.node.get_publishers_info_by_topic(topic)

    def close(self) -> None:
        self._stop.set()
        self._thread.join(timeout=5.0)
        try:
            self.node.destroy_node()
        finally:
            self._rclpy.try_shutdown(context=self.ctx)


class GraphRun:
    """
    The node processes of ``params_dir`` (params.yaml, nodes.txt) plus the probe.

    Parameters
    ----------
    params_dir : Path
        Holds ``params.yaml`` and ``nodes.txt``.
    log_dir : Path
        Per-process ``<name>.out`` / ``.err``.
    container : bool
        All graph nodes in one process (``python -m auv_common.ros.graph_node``).
    extra_params : dict, optional
        ``{node fqn: {param: value}}`` written to a further params file (given after
        params.yaml to every process).
    probe : bool
        Start the probe and make the clock wait for it.
    linger : float
        Seconds the clock stays up after the run.
    env : dict
        Further environment variables of the processes.
    start_timeout : float
        The clock's start timeout (s).
    skip : tuple of str
        Labels (``auv1_lq_controller``, ``target_sim`` ...) of nodes not to start.
    expect_codes : dict
        ``{label: exit code}`` expected by the post-shutdown check (default 0).
    wait_running : bool
        Wait in ``__enter__`` until the clock runs.
    stop_timeout : float
        Seconds each process has to exit after SIGINT before SIGKILL (a container of many
        nodes needs more).
    transport : str
        ``'udp'`` (default): the node processes on the launcher's UDP profile; ``'shm'``:
        Fast DDS's defaults (with ``env``).
    policy : str
        The node processes' scheduling policy, as the launcher's ``--sched`` (default: the
        launcher's for the graph's mode, ``batch`` in lockstep;
        :mod:`auv_common.core.scheduling`).

    """

    def __init__(self, params_dir: Path, log_dir: Path, container: bool = False,
                 extra_params: dict | None = None, probe: bool = True, linger: float = 60.0,
                 env: dict | None = None, start_timeout: float = 60.0,
                 skip: tuple = (), expect_codes: dict | None = None,
                 wait_running: bool = True, stop_timeout: float = 5.0,
                 transport: str = 'udp', policy: str | None = None):
        self.dir = Path(params_dir)
        self.log_dir = Path(log_dir)
        self.container = container
        self.params = read_params(self.dir / 'params.yaml')
        clock = self.params['/sim_clock']['ros__parameters']
        self.n_vehicles = int(clock['n_vehicles'])
        self.n_steps = int(clock['n_steps'])
        self.dt = float(clock['dt'])
        self.domain_id = unique_domain_id()
        self.log_dir.mkdir(parents=True, exist_ok=True)
        rows = [line.split() for line in (self.dir / 'nodes.txt').read_text().splitlines()
                if line.strip() and not line.startswith('#')]
        self.rows = [r for r in rows if r[:2] != ['auv_bag', 'record']]
        self.env = transport_env(ros_env(self.domain_id, **(env or {})), transport,
                                 self.log_dir, 1 if container else len(self.rows))
        self.policy = policy or default_policy(str(clock.get('mode', 'lockstep')))
        self.procs = []
        self.probe = Probe(self.domain_id, self.n_vehicles, self.dt) if probe else None
        extra = {k: dict(v) for k, v in (extra_params or {}).items()}
        ov = extra.setdefault('/sim_clock', {})
        ov.setdefault('extra_ready', ['/' + PROBE_NAME] if probe else [''])
        # every per-step publisher waits until it has matched the probe (graph_node.expect)
        extra.setdefault('/**', {}).setdefault('observers',
                                               ['/' + PROBE_NAME] if probe else [''])
        ov.setdefault('linger', float(linger))
        ov.setdefault('start_timeout', float(start_timeout))
        self.overrides = write_yaml(self.log_dir / 'overrides.yaml',
                                    {k: {'ros__parameters': v} for k, v in extra.items()})
        self.start_timeout = start_timeout
        self.skip = set(skip)
        self.expect_codes = dict(expect_codes or {})
        self.wait_running = wait_running
        self.stop_timeout = float(stop_timeout)
        self.clock_proc = None
        self._stopped = False

    # ---- start -------------------------------------------------------------------------
    def _args(self, ns: str, name: str) -> list:
        args = ['--ros-args', '-r', f'__node:={name}', '--params-file',
                str(self.dir / 'params.yaml'), '--params-file', str(self.overrides)]
        if ns != '/':
            args += ['-r', f'__ns:={ns}']
        return args

    def __enter__(self) -> 'GraphRun':
        self.log_dir.mkdir(parents=True, exist_ok=True)
        try:
            if self.probe is not None:
                self.probe.start()
            if self.container:
                cmd = [executable('auv_common', 'graph_container'),
                       str(self.dir / 'nodes.txt'), '--ros-args', '--params-file',
                       str(self.dir / 'params.yaml'), '--params-file', str(self.overrides)]
                self.clock_proc = self._start(cmd, 'container')
            else:
                for pkg, exe, ns, name in self.rows:
                    label = name if ns == '/' else f'{ns.strip("/")}_{name}'
                    if label in self.skip:
                        continue
                    p = self._start([executable(pkg, exe), *self._args(ns, name)], label)
                    if exe == 'sim_clock':
                        self.clock_proc = p
            if self.wait_running:
                self.wait_for_clock_line('running', self.start_timeout + 10.0)
        except BaseException:
            self.__exit__(None, None, None)
            raise
        return self

    def _start(self, cmd, label):
        p = start_process(cmd, self.env, self.log_dir, name=label, policy=self.policy)
        self.procs.append(p)
        return p

    def failed_early(self, victims=()):
        """Return the processes that ended (other than the clock after a completed run).

        ``victims``: labels of processes a test ended on purpose, left out.
        """
        return [p for p in self.procs if p.poll() is not None and p is not self.clock_proc
                and p.name not in victims]

    def wait_for_clock_line(self, text: str, timeout: float, victims=()) -> None:
        """Wait for ``text`` from the clock; fail if another process (not a victim) ended."""
        deadline = time.monotonic() + timeout
        while text not in self.clock_proc.stdout_text():
            early = self.failed_early(victims)
            if early or self.clock_proc.poll() is not None:
                dead = early or [self.clock_proc]
                raise AssertionError('graph process ended early:\n' + '\n'.join(
                    p.describe() for p in dead))
            if time.monotonic() > deadline:
                raise AssertionError(f'no {text!r} from the sim clock within {timeout} s:\n'
                                     + self.clock_proc.describe())
            time.sleep(0.05)

    def wait_done(self, timeout: float = 120.0) -> float:
        """Wait for the clock's DONE line; return the reported real-time factor."""
        self.wait_for_clock_line('DONE', timeout)
        line = [x for x in self.clock_proc.stdout_text().splitlines() if 'DONE' in x][-1]
        self.done_line = line
        rtf = float(line.split('rtf ')[1].split(',')[0])
        if self.probe is not None:       # the last messages may still be in flight
            deadline = time.monotonic() + 5.0
            while time.monotonic() < deadline and (any(
                    len(v) < self.n_steps for v in self.probe.cmd.values())
                    or any(len(v) < self.n_steps for v in self.probe.odom.values())
                    or not (self.probe.status and self.probe.status[-1].startswith('done'))):
                time.sleep(0.02)
        return rtf

    # ---- stop and post-shutdown checks -------------------------------------------------
    def stop(self) -> dict:
        if self._stopped:
            return self.codes
        self._stopped = True
        self.codes = {}
        for p in reversed(self.procs):
            self.codes[p.name] = stop_process(p, timeout=self.stop_timeout)
        if self.probe is not None:
            self.probe.close()
        return self.codes

    def post_shutdown_problems(self) -> list[str]:
        problems = []
        for p in self.procs:
            if p.returncode != self.expect_codes.get(p.name, 0):
                problems.append(f'exit code {p.returncode}: {p.describe()}')
            if 'Traceback' in p.output():
                problems.append(f'traceback in the output: {p.describe()}')
        return problems

    def __exit__(self, exc_type, exc, tb):
        self.stop()
        problems = self.post_shutdown_problems()
        if problems and exc_type is None:
            raise AssertionError('post-shutdown checks failed:\n' + '\n'.join(problems))
        return False

    def log(self, label: str) -> str:
        for p in self.procs:
            if p.name == label:
                return p.output()
        raise KeyError(label)
