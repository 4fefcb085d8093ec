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
The no-math floor of ``make bench``: the old process-per-node graph without any math.

Before the ``acoustic_channel`` node, every formation planner subscribed to every other
planner's ``/acomms/auvJ/state``: N(N-1) packet deliveries per step.  This module runs a
graph of that topology in which no node computes anything: each node waits for the inputs
of step k (the same topics, message types and serialized sizes, raw CDR bytes, the events
executor of the project, :func:`auv_common.ros.main.spin_nodes`), stamps a fixed template
of each output with ``t_k`` and publishes it.  The sim clock of the floor is the same
lockstep barrier: ``t_(k+1)`` once ``/auvN/cmd`` stamped ``t_k`` has arrived from every
vehicle.  What the real graph costs above this floor is its math and its bookkeeping.

Per vehicle ``i`` (as on main before the channel node)::

    dynamics_sim       /clock @k, /auvI/cmd @k-1        -> /auvI/odom, /tf
    formation_planner  /auvI/odom, /auvI/sonar/contacts,
                       /acomms/auvJ/state @k-1 (J != I) -> /auvI/reference, /acomms/auvI/state
    lq_controller      /auvI/odom, /auvI/reference      -> /auvI/cmd
    target_sim         every /auvJ/odom                 -> every /auvJ/sonar/contacts,
                                                           /target/odom, /tf
    sim_clock          every /auvJ/cmd @k-1 (odom read) -> /ocean/current, /clock

Every node also reads ``/clock`` (the project's nodes do).  Start-up as in the project: a
node publishes its name on the transient-local ``/sim/ready`` once every one of its
publishers has matched its readers; the clock starts when every name is in and ``/clock``
has matched every node.

Usage::

    python -m auv_bringup.bench_floor run --vehicles 9 --steps 600 [--out DIR]
    python -m auv_bringup.bench_floor node ROLE [INDEX] --vehicles N --steps S

``run`` starts one process per node on the current ``ROS_DOMAIN_ID`` (the caller isolates
it), waits for the clock's ``DONE`` line, stops every process and prints one JSON line
(``wall_s``, ``ready_s``, ``run_s``, ``processes``).  The plan is pure
(:func:`floor_plan`) and tested without DDS.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
import os
from pathlib import Path
import signal
import struct
import subprocess
import sys
import tempfile
import time

from auv_common.core.scheduling import child_policy, default_policy
from auv_common.ros.transport import transport_env

__all__ = ['Role', 'floor_plan', 'readers', 'packet_deliveries', 'channel_deliveries',
           'run_floor', 'DT_S']

DT_S = 0.05                     # s per step (the scenarios' 20 Hz)
_TIME = struct.Struct('<iI')
NS_PER_S = 1_000_000_000

# topic -> message kind (the template the node stamps)
CLOCK, CURRENT, TF, TARGET = '/clock', '/ocean/current', '/tf', '/target/odom'


def odom(i: int) -> str:
    """Return the odometry topic of vehicle ``i``."""
    return f'/auv{i}/odom'


def cmd(i: int) -> str:
    """Return the command topic of vehicle ``i``."""
    return f'/auv{i}/cmd'


def reference(i: int) -> str:
    """Return the reference topic of vehicle ``i``."""
    return f'/auv{i}/reference'


def contacts(i: int) -> str:
    """Return the sonar contacts topic of vehicle ``i``."""
    return f'/auv{i}/sonar/contacts'


def packet(i: int) -> str:
    """Return the acoustic packet topic of vehicle ``i`` (old topology: read by all)."""
    return f'/acomms/auv{i}/state'


@dataclass(frozen=True)
class Role:
    """One node of the floor: its inputs ``(topic, lag)`` and its outputs."""

    name: str                   # fully qualified node name
    role: str                   # clock, dynamics, planner, controller, target
    index: int | None
    inputs: tuple               # (topic, lag): step k needs the message of step k - lag
    outputs: tuple              # topics, one message each per step
    reads: tuple = ()           # topics read without waiting for them


def floor_plan(n: int) -> list[Role]:
    """Return the nodes of the old process-per-node topology for ``n`` vehicles."""
    if n < 1:
        raise ValueError(f'--vehicles: expected >= 1, found {n}')
    roles = [Role('/sim_clock', 'clock', None, tuple((cmd(i), 1) for i in range(n)),
                  (CURRENT, CLOCK), tuple(odom(i) for i in range(n)))]
    for i in range(n):
        roles.append(Role(f'/auv{i}/dynamics_sim', 'dynamics', i,
                          ((CLOCK, 0), (cmd(i), 1)), (odom(i), TF)))
        roles.append(Role(f'/auv{i}/formation_planner', 'planner', i,
                          ((odom(i), 0), (contacts(i), 0))
                          + tuple((packet(j), 1) for j in range(n) if j != i),
                          (reference(i), packet(i)), (CLOCK,)))
        roles.append(Role(f'/auv{i}/lq_controller', 'controller', i,
                          ((odom(i), 0), (reference(i), 0)), (cmd(i),), (CLOCK,)))
    roles.append(Role('/target_sim', 'target', None, tuple((odom(i), 0) for i in range(n)),
                      tuple(contacts(i) for i in range(n)) + (TARGET, TF), (CLOCK,)))
    return roles


def readers(plan: list[Role]) -> dict[str, int]:
    """Return how many nodes read each topic (what a publisher waits to match)."""
    count: dict[str, int] = {}
    for r in plan:
        for t in {t for t, _ in r.inputs} | set(r.reads):
            count[t] = count.get(t, 0) + 1
    return count


def packet_deliveries(plan: list[Role]) -> int:
    """Return the acoustic packets delivered per step: planners reading another's packet."""
    return sum(1 for r in plan for t, _ in r.inputs if t.startswith('/acomms/'))


def channel_deliveries(n: int) -> int:
    """Return the acoustic messages delivered per step with the channel node: one each."""
    return n


def role_of(plan: list[Role], role: str, index: int | None) -> Role:
    """Return the plan's node ``role`` (``index`` for a vehicle's)."""
    for r in plan:
        if r.role == role and r.index == index:
            return r
    raise ValueError(f'role: no {role} {index if index is not None else ""} in the plan '
                     f'(expected clock, target or dynamics/planner/controller INDEX)')


def stamp(template: bytes, k: int, dt_ns: int) -> bytes:
    """Return ``template`` (a serialized stamped message) with its stamp set to ``t_k``."""
    buf = bytearray(template)
    t = k * dt_ns
    _TIME.pack_into(buf, 4, t // NS_PER_S, t % NS_PER_S)
    return bytes(buf)


def _types_and_templates(topics) -> dict:
    """Message type and a serialized template of each topic (the project's sizes)."""
    from auv_interfaces.msg import AcousticPacket
    from geometry_msgs.msg import Pose, PoseArray, TransformStamped, TwistStamped
    from nav_msgs.msg import Odometry
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from tf2_msgs.msg import TFMessage

    def make(topic):
        if topic == CLOCK:
            return Clock()
        if topic == CURRENT:
            m = TwistStamped()
            m.header.frame_id = 'map'
            return m
        if topic == TF:
            tr = TransformStamped()
            tr.header.frame_id, tr.child_frame_id = 'map', 'auv0/base_link'
            return TFMessage(transforms=[tr])
        if topic.endswith('/odom') or topic.endswith('/reference'):
            m = Odometry()
            m.header.frame_id = 'map'
            m.child_frame_id = topic.split('/')[1] + '/base_link'
            return m
        if topic.endswith('/cmd'):
            return JointState(name=['propeller', 'rudder'], position=[0.0, 0.0],
                              velocity=[0.0, 0.0], effort=[0.0, 0.0])
        if topic.endswith('/contacts'):
            m = PoseArray(poses=[Pose()])
            m.header.frame_id = topic.split('/')[1] + '/base_link'
            return m
        if topic.startswith('/acomms/'):
            m = AcousticPacket()
            m.header.frame_id = 'map'
            return m
        raise ValueError(f'topic: no message type for {topic}')

    out = {}
    for t in topics:
        msg = make(t)
        out[t] = (type(msg), serialize_message(msg))
    return out


def make_node(plan: list[Role], role: Role, n_steps: int, dt: float = DT_S):
    """Return the rclpy node of ``role`` (its imports only here: the plan stays pure)."""
    from rclpy.node import Node
    from rclpy.task import Future
    from std_msgs.msg import String

    from auv_common.core.codecs import raw_step
    from auv_common.ros.qos import (
        LATCHED_QOS, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS, READY_READER_QOS)

    n_readers = readers(plan)
    in_topics = sorted({t for t, _ in role.inputs} | set(role.reads))
    types = _types_and_templates(set(in_topics) | set(role.outputs))
    dt_ns = int(round(dt * NS_PER_S))
    ns, _, base = role.name.rpartition('/')

    class FloorNode(Node):
        """A node of the floor: step k once its inputs of step k are in, then publish."""

        def __init__(self):
            super().__init__(base, namespace=ns or '/')
            self.done = Future()
            self.exit_code = 0
            self.latest = {t: -1 for t in in_topics}
            self.k = 0
            self.started = role.role != 'clock'
            self.is_ready = False
            self.pubs = [(t, self.create_publisher(types[t][0], t, LOCKSTEP_PUB_QOS),
                          types[t][1]) for t in role.outputs]
            self.subs = [self.create_subscription(types[t][0], t, self._cb(t), LOCKSTEP_QOS,
                                                  raw=True) for t in in_topics]
            self.pub_ready = self.create_publisher(String, '/sim/ready', LATCHED_QOS)
            self.names: set[str] = set()
            if role.role == 'clock':
                self.sub_ready = self.create_subscription(String, '/sim/ready', self._on_ready,
                                                          READY_READER_QOS)
            self.t0 = time.monotonic()
            self.timer = self.create_timer(0.02, self._startup)

        def _cb(self, topic):
            def on_msg(data: bytes) -> None:
                k = raw_step(data, dt_ns)
                if k > self.latest[topic]:
                    self.latest[topic] = k
                self._advance()
            return on_msg

        def _on_ready(self, msg) -> None:
            self.names.add(msg.data)

        def _matched(self) -> bool:
            return all(p.get_subscription_count() >= n_readers.get(t, 0)
                       for t, p, _ in self.pubs)

        def _startup(self) -> None:
            if not self.is_ready and self._matched():
                self.is_ready = True
                self.pub_ready.publish(String(data=role.name))
            if role.role != 'clock' or not self.is_ready or self.started:
                if self.is_ready and role.role != 'clock':
                    self.timer.cancel()
                return
            if self.names >= {r.name for r in plan if r.role != 'clock'}:
                self.timer.cancel()
                self.started = True
                print(f'[floor_clock] all {len(plan)} nodes ready after '
                      f'{time.monotonic() - self.t0:.1f} s; running', flush=True)
                self.t_run = time.monotonic()
                self._advance()

        def _ready_for(self, k: int) -> bool:
            return all(self.latest[t] >= k - lag for t, lag in role.inputs)

        def _advance(self) -> None:
            if not self.started:
                return
            while self.k < n_steps and self._ready_for(self.k):
                for _, pub, tpl in self.pubs:
                    pub.publish(stamp(tpl, self.k, dt_ns))
                self.k += 1
            if (role.role == 'clock' and self.k == n_steps and not self.done.done()
                    and self._ready_for(n_steps)):
                wall = time.monotonic() - self.t_run
                print(f'[floor_clock] DONE {n_steps} steps in {wall:.3f} s '
                      f'({n_steps / max(wall, 1e-9):.1f} steps/s)', flush=True)
                self.done.set_result(True)

    return FloorNode()


def node_main(role: str, index: int | None, n: int, steps: int) -> int:
    """Run one floor node until the clock is done (clock) or a signal arrives."""
    from auv_common.ros.main import init_without_signal_handlers, spin_nodes
    import rclpy
    plan = floor_plan(n)
    r = role_of(plan, role, index)
    init_without_signal_handlers()
    node = make_node(plan, r, steps)
    try:
        spin_nodes([node], until=[node] if r.role == 'clock' else [])
    finally:
        node.destroy_node()
        if rclpy.ok():
            rclpy.shutdown()
    return 0


def _node_cmd(r: Role, n: int, steps: int) -> list[str]:
    idx = [] if r.index is None else [str(r.index)]
    return [sys.executable, '-m', 'auv_bringup.bench_floor', 'node', r.role, *idx,
            '--vehicles', str(n), '--steps', str(steps)]


def _stop(procs, timeout: float = 5.0) -> None:
    """SIGINT, SIGTERM, SIGKILL each process group (our own), ``timeout`` apart; reap."""
    for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
        alive = [p for p in procs if p.poll() is None]
        if not alive:
            break
        for p in alive:
            try:
                os.killpg(p.pid, sig)
            except (ProcessLookupError, PermissionError):
                pass
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and any(p.poll() is None for p in alive):
            time.sleep(0.05)
    for p in procs:
        try:
            p.wait(timeout)
        except subprocess.TimeoutExpired:
            pass


def run_floor(n: int, steps: int, out: Path | None = None, env: dict | None = None,
              timeout: float = 600.0, on_start=None, transport: str = 'udp',
              policy: str | None = default_policy('lockstep')) -> dict:
    """
    Run the floor graph of ``n`` vehicles for ``steps`` steps as real processes.

    ``env``: the environment of the processes (the caller's ``ROS_DOMAIN_ID``);
    ``transport``: the DDS transport, as the launcher's ``--dds-transport``; ``policy``: the
    processes' scheduling policy, as the launcher's ``--sched``.  Returns
    ``wall_s`` (start of the first process to the clock's DONE), ``ready_s`` (to the
    clock's start), ``run_s`` (the clock's own lockstep time), ``processes``.
    ``on_start(pids)`` is called once every process is started.  Raises RuntimeError
    naming the process when one ends early or the clock is not done within ``timeout``.
    """
    plan = floor_plan(n)
    if steps < 1:
        raise ValueError(f'--steps: expected >= 1, found {steps}')
    tmp = None
    if out is None:
        tmp = tempfile.TemporaryDirectory(prefix='auv-floor-')
        out = Path(tmp.name)
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    env = dict(os.environ if env is None else env, PYTHONUNBUFFERED='1')
    env = transport_env(env, transport, out, len(plan))     # as the launcher's processes
    procs, logs = [], []
    t0 = time.monotonic()
    try:
        for r in plan:
            log = out / (r.name.strip('/').replace('/', '_') + '.log')
            with open(log, 'wb') as fh, child_policy(policy):
                procs.append(subprocess.Popen(
                    _node_cmd(r, n, steps), env=env, stdin=subprocess.DEVNULL, stdout=fh,
                    stderr=subprocess.STDOUT, start_new_session=True))
            logs.append(log)
        if on_start is not None:
            on_start([p.pid for p in procs])
        ready = done = None
        run_s = None
        deadline = t0 + timeout
        while done is None:
            text = logs[0].read_text(errors='replace')
            if ready is None and '; running' in text:
                ready = time.monotonic() - t0
            if '[floor_clock] DONE' in text:
                done = time.monotonic() - t0
                line = next(ln for ln in text.splitlines() if 'DONE' in ln)
                run_s = float(line.split(' in ')[1].split()[0])
                break
            for r, p, log in zip(plan, procs, logs):
                if p.poll() is not None:
                    tail = log.read_text(errors='replace').strip().splitlines()[-1:]
                    raise RuntimeError(f'floor: {r.name} ended early (code {p.returncode}): '
                                       f'{tail[0] if tail else "no output"}')
            if time.monotonic() > deadline:
                raise RuntimeError(f'floor: the clock was not done within {timeout:g} s '
                                   f'({n} vehicles, {steps} steps; logs in {out})')
            time.sleep(0.02)
    finally:
        _stop(procs)
        if tmp is not None:
            tmp.cleanup()
    return {'vehicles': n, 'steps': steps, 'wall_s': done, 'ready_s': ready, 'run_s': run_s,
            'processes': len(plan)}


def main(argv=None) -> int:
    """Command line: ``run`` a floor graph, or one ``node`` of it."""
    ap = argparse.ArgumentParser(prog='bench_floor', description=__doc__.strip().split('\n')[0])
    sub = ap.add_subparsers(dest='cmd', required=True)
    a = sub.add_parser('run', help='the whole floor graph as processes')
    b = sub.add_parser('node', help='one node of it')
    b.add_argument('role', choices=['clock', 'dynamics', 'planner', 'controller', 'target'])
    b.add_argument('index', type=int, nargs='?')
    for p in (a, b):
        p.add_argument('--vehicles', type=int, default=3)
        p.add_argument('--steps', type=int, default=600)
    a.add_argument('--out', default=None, help='directory of the node logs (default: temp)')
    args = ap.parse_args(argv)
    try:
        if args.cmd == 'node':
            return node_main(args.role, args.index, args.vehicles, args.steps)
        print(json.dumps(run_floor(args.vehicles, args.steps, args.out)), flush=True)
    except (ValueError, RuntimeError) as exc:
        print(f'bench_floor: {exc}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
