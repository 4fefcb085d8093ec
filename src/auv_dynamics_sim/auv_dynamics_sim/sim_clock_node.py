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
The sim clock (``/sim_clock``): the one source of ``/clock`` and the lockstep barrier.

Start: waits until every expected node (``/auvN/dynamics_sim``, ``/auvN/lq_controller``,
``/auvN/formation_planner`` for N < n_vehicles, ``/target_sim``, plus ``extra_ready``)
has published its name on the transient-local ``/sim/ready`` and its own ``/clock``
publisher has matched every ``/clock`` subscription of the graph; fails after
``start_timeout`` naming the nodes that never became ready.

Lockstep: publishes ``t_0``; then ``t_{k+1}`` once ``/auvN/cmd`` stamped ``t_k`` has
arrived from every vehicle.  After step ``n_steps - 1`` is complete (every command
stamped ``t_{n_steps-1}``) the run is over: ``/sim/status`` (transient local) becomes
``done ...``, a ``DONE`` line goes to stdout, and after ``linger`` seconds the process
exits 0.  So the launcher knows the run is over when this process ends.  When a command
is missing for ``barrier_timeout`` wall seconds, status ``failed: ...`` naming the missing
topic and stamp, exit 1.

Lost vehicles (lockstep, ``vehicle_timeout`` > 0): the clock is the authority on who is
in the barrier.  When step k has waited ``vehicle_timeout`` wall seconds and some vehicles
did answer, it declares DOWN from step k: the vehicles whose ``/auvN/odom`` stamped t_k
is missing (dead dynamics: it also blocks target_sim, hence every planner), or, if every
odometry is there, the vehicles whose ``/auvN/cmd`` stamped t_k is missing.  It publishes
the live-set history on the transient-local ``/sim/alive`` (std_msgs/String, JSON
``{"step": k, "alive": [...], "events": [[vehicle, from_step, alive], ...]}``) BEFORE
``/clock`` moves on, and completes step k with the vehicles left.  ``alive_at(j, k)``
(every node follows the topic) says whether j's step-k outputs are part of the run:
target_sim waits for ``/auvJ/odom`` @ t_k and planners for ``/acomms/auvJ/state`` @ t_k
(at their step k+1) only then, and ignore them otherwise.  A command from a down vehicle
(restarted) stamped before the current step k holds the barrier while the vehicle
catches up on the steps it missed (each of its commands resets the wait; it is dropped
after ``vehicle_timeout`` without progress); its command stamped t_k puts it back from
step k (event ``[j, k, true]``).
``barrier_timeout`` still ends the run when a step waits that long (nobody answers).

Realtime: ``t`` advances by ``dt`` every ``dt / rtf`` wall seconds regardless of the
commands; late commands are counted on ``/diagnostics``.

The water: with every ``t_k`` (just before it) the clock publishes ``/ocean/current``
(geometry_msgs/TwistStamped, frame ``map``, stamp ``t_k``, ``twist.linear = (Vx, Vy, 0)``
m/s; zero in still water), the current of step k from its ``current_*`` parameters: the
same :class:`~auv_dynamics_sim.current.CurrentField` every dynamics node applies over
``[t_k, t_{k+1})`` (make_params gives them the same values).  One publisher for the world's
water, in every run, whichever vehicle is down.

Progress: a line on stdout every ``progress_period`` wall seconds::

    [sim_clock] t = 12.300 s  step 123/600  20.5 %  rtf 24.1  (241 steps/s)
"""

from __future__ import annotations

import json
import time

from auv_common.core import topics as T
from auv_common.core.barrier import Action, Barrier
from auv_common.core.codecs import encode_clock, raw_cmd, raw_step, TwistStampedCodec
from auv_common.core.topics import expected_nodes  # noqa: F401 (the graph's node list)
from auv_common.ros.graph_node import ALIVE_TOPIC, GraphNode, READY_TOPIC, STATUS_TOPIC
from auv_common.ros.main import main_for
from auv_common.ros.qos import LATCHED_QOS, LOCKSTEP_PUB_QOS, READY_READER_QOS
from auv_dynamics_sim import params as P
from auv_dynamics_sim.current import CurrentField
from geometry_msgs.msg import TwistStamped
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String


def _ignore(_data: bytes) -> None:
    """Drop a /clock message of the clock's own (only its publisher is of interest)."""


class SimClockNode(GraphNode):
    """``sim_clock``: /clock, the lockstep barrier, progress and the end of the run."""

    wants_ticks = False

    def __init__(self, namespace: str | None = None, node_name: str = 'sim_clock'):
        super().__init__(node_name, P.CLOCK_SPECS, P.build_clock, namespace=namespace,
                         use_sim_time=False)
        c = self.config
        self.n_steps, self.n_veh, self.rtf = c.n_steps, c.n_vehicles, c.rtf
        self.expected = expected_nodes(self.n_veh, tuple(c.extra_ready))
        self.ready: set[str] = set()
        self.barrier = Barrier(self.n_veh, c.vehicle_timeout, c.barrier_timeout, self.dt)
        self.late_cmds = 0
        self.t_start = None
        self.running = False
        self.finished_run = False
        self.pub_clock = self.create_publisher(Clock, T.topic('clock'), LOCKSTEP_PUB_QOS)
        self.water = CurrentField(c.current)
        self._twist = TwistStampedCodec('map')
        self.pub_current = self.create_publisher(TwistStamped, T.topic('current'),
                                                 LOCKSTEP_PUB_QOS)
        self.pub_status = self.create_publisher(String, STATUS_TOPIC, LATCHED_QOS)
        self.pub_alive = self.create_publisher(String, ALIVE_TOPIC, LATCHED_QOS)
        self.sub_ready = self.create_subscription(String, READY_TOPIC, self.on_ready_msg,
                                                  READY_READER_QOS)
        self._subscribe_vehicles()
        # /clock itself, read back: a second publisher on it (another clock, a replayed bag)
        # fails the run here (lockstep), whoever else reads /clock
        self.sub_own_clock = self.subscribe_input(Clock, T.topic('clock'), _ignore)
        # every node's TimeSource (best effort) + every lockstep/realtime own subscription
        # (the one above is a reader outside the consumers: :meth:`unmatched` adds it)
        n_nodes = 3 * self.n_veh + 1
        own = self.n_veh if not self.realtime else n_nodes
        self.expect(self.pub_clock, n_nodes + own, T.topic('clock'),
                    consumers=expected_nodes(self.n_veh))
        self.expect(self.pub_current)   # no graph consumer: the observers only (recorder)
        self._status('waiting')
        self.t_created = time.monotonic()
        self.start_timer = self.create_timer(0.02, self._try_start, clock=self._steady)
        self.progress_timer = self.create_timer(float(c.progress_period), self._progress,
                                                clock=self._steady)
        self.barrier_timer = self.create_timer(0.5, self._check_barrier, clock=self._steady)
        self.announce_when_ready()
        print(f'[sim_clock] {c.mode}: {self.n_veh} vehicles, {self.n_steps} '
              f'steps of {self.dt:g} s; waiting for {len(self.expected)} nodes', flush=True)

    def _subscribe_vehicles(self) -> None:
        self.subs = []
        for i in range(self.n_veh):
            if not self.realtime:
                self.subs.append(self.subscribe_input(
                    Odometry, T.topic('odom', i), lambda m, i=i: self.on_odom(i, m)))
                self.expect(self.subs[-1], 1)
            self.subs.append(self.subscribe_input(
                JointState, T.topic('cmd', i), lambda m, i=i: self.on_cmd(i, m)))
            self.expect(self.subs[-1], 1)

    # ---- start ---------------------------------------------------------------------------
    def on_ready_msg(self, msg: String) -> None:
        self.ready.add(msg.data)

    def _try_start(self) -> None:
        if self.running or self.finished_run:
            return
        missing = [n for n in self.expected if n not in self.ready]
        if not missing and self.is_ready:
            self.start_timer.cancel()
            self._start()
            return
        if time.monotonic() - self.t_created > self.config.start_timeout:
            self.start_timer.cancel()
            self._fail(f'start timeout after {self.config.start_timeout:.0f} s: never '
                       f'ready: {self._not_ready(missing)}')

    def _not_ready(self, missing: list[str]) -> str:
        if not missing:
            return 'own endpoints: ' + ', '.join(self.unmatched())
        running = {(ns.rstrip('/') + '/' + n) for n, ns in
                   self.get_node_names_and_namespaces()}
        state = {True: 'running, endpoints not matched', False: 'not running'}
        return ', '.join(f'{m} ({state[m in running]})' for m in missing)

    def _start(self) -> None:
        self.running = True
        self.t_start = time.monotonic()
        self._status('running')
        print(f'[sim_clock] all {len(self.expected)} nodes ready after '
              f'{self.t_start - self.t_created:.1f} s; running', flush=True)
        if self.realtime:
            self.tick_timer = self.create_timer(self.dt / self.rtf, self._tick,
                                                clock=self._steady)
        self._publish(0)

    def _publish(self, k: int) -> None:
        self.barrier.published(k, time.monotonic())
        ns = k * self.dt_ns
        self.pub_current.publish(self._twist.encode_current(ns, *self.water.current_at(k)))
        self.pub_clock.publish(encode_clock(ns))

    # ---- lockstep barrier ----------------------------------------------------------------
    def on_odom(self, i: int, msg: bytes) -> None:
        try:
            self.barrier.on_odom(i, raw_step(msg, self.dt_ns))
        except Exception:               # noqa: BLE001 - a malformed buffer
            pass

    def on_cmd(self, i: int, msg: bytes) -> None:
        # a rejected command (NaN, malformed ...) still says the vehicle answered step k:
        # its dynamics holds the last good command
        b = self.barrier
        k_min = max(b.k - 1, 0) if self.realtime else b.cmd_window(i)
        k, _value = self.screen(T.topic('cmd', i), msg, raw_cmd, k_min)
        if k is None:
            if self.realtime:
                self.late_cmds += 1
            return
        if self.realtime or (i not in b.alive and not self.running):
            return
        self._apply(b.on_cmd(i, k, time.monotonic()))
        self._try_complete()

    def _apply(self, actions: list[Action]) -> None:
        for a in actions:
            if a.kind == 'alive':
                self._announce_alive(a)
            elif a.kind == 'note':
                print(f'[sim_clock] {a.text}', flush=True)
            elif a.kind == 'fail':
                self._fail(a.text)

    def _announce_alive(self, a: Action) -> None:
        self.pub_alive.publish(String(data=json.dumps(self.barrier.alive_doc())))
        what = 'rejoins' if a.alive else 'is DOWN'
        self.get_logger().warning(f'vehicle auv{a.i} {what} from step {a.k} (t = '
                                  f'{a.k * self.dt:.3f} s); live set '
                                  f'{sorted(self.barrier.alive)}')
        print(f'[sim_clock] auv{a.i} {what} from step {a.k}', flush=True)

    def _try_complete(self) -> None:
        b = self.barrier
        if self.running and b.complete():
            k = b.k
            b.finish_step()
            self.step_done(k)
            if k + 1 >= self.n_steps:
                self._done()
            else:
                self._publish(k + 1)

    def _check_barrier(self) -> None:
        if not self.running or self.realtime:
            return
        self._apply(self.barrier.check(time.monotonic()))
        self._try_complete()

    # ---- realtime ------------------------------------------------------------------------
    def _tick(self) -> None:
        k = self.barrier.k
        self.step_done(k)
        if k + 1 >= self.n_steps:
            self.tick_timer.cancel()
            self._done()
        else:
            self._publish(k + 1)

    # ---- end -----------------------------------------------------------------------------
    def _progress(self) -> None:
        if not self.running:
            return
        steps = self.barrier.k + 1
        wall = max(time.monotonic() - self.t_start, 1e-9)
        print(f'[sim_clock] t = {self.barrier.k * self.dt:.3f} s  step {steps}/{self.n_steps}  '
              f'{100.0 * steps / self.n_steps:5.1f} %  rtf {steps * self.dt / wall:.1f}  '
              f'({steps / wall:.0f} steps/s)', flush=True)

    def _done(self) -> None:
        self.running = False
        self.finished_run = True
        wall = max(time.monotonic() - self.t_start, 1e-9)
        sim = self.n_steps * self.dt
        text = (f'done: {self.n_steps} steps, {sim:.3f} s sim in {wall:.3f} s wall, '
                f'rtf {sim / wall:.2f}, {self.n_steps / wall:.1f} steps/s')
        self._status(text)
        print(f'[sim_clock] DONE {text}', flush=True)
        self.create_timer(max(self.config.linger, 0.001), lambda: self.finish(0),
                          clock=self._steady)

    def on_halt(self, text: str) -> None:
        """Fail the run: a foreign publisher on an input (status, no more steps)."""
        if not self.finished_run:
            self.running = False
            self.finished_run = True
            self._status('failed: ' + text)
            print(f'[sim_clock] FAILED {text}', flush=True)

    def _fail(self, text: str) -> None:
        if self.finished_run:
            return
        self.running = False
        self.finished_run = True
        self._status('failed: ' + text)
        self.get_logger().error(text)
        print(f'[sim_clock] FAILED {text}', flush=True)
        self.create_timer(0.2, lambda: self.finish(1), clock=self._steady)

    def _status(self, text: str) -> None:
        self.pub_status.publish(String(data=text))

    def diag_values(self) -> list[tuple[str, str]]:
        b = self.barrier
        return [('late_cmds', str(self.late_cmds)), ('pending_steps', str(len(b.pending))),
                ('alive', ' '.join(str(i) for i in sorted(b.alive)))]


def main(args=None) -> int:
    return main_for(SimClockNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
