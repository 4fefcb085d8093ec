"""The sim clock (``/sim_clock``): the one source of ``/clock`` and the lockstep barrier.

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

Progress: a line on stdout every ``progress_period`` wall seconds::

    [sim_clock] t = 12.300 s  step 123/600  20.5 %  rtf 24.1  (241 steps/s)
"""

from __future__ import annotations

import time

from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String

from auv_dynamics_sim import params as P
import json

from nav_msgs.msg import Odometry

from auv_dynamics_sim.base_node import (ALIVE_TOPIC, LATCHED_QOS, LOCKSTEP_PUB_QOS,
                                        LOCKSTEP_QOS,
                                        READY_READER_QOS, READY_TOPIC, STATUS_TOPIC,
                                        GraphNode, main_for)
from auv_dynamics_sim.conversions import encode_clock, raw_cmd, raw_step

PER_VEHICLE = ('dynamics_sim', 'lq_controller', 'formation_planner')


def expected_nodes(n_vehicles: int, extra: tuple = ()) -> list[str]:
    """Fully qualified names that must be on /sim/ready before t_0."""
    names = [f'/auv{i}/{n}' for i in range(n_vehicles) for n in PER_VEHICLE]
    return names + ['/target_sim'] + [e for e in extra if e]


class SimClockNode(GraphNode):
    """``sim_clock``: /clock, the lockstep barrier, progress and the end of the run."""

    wants_ticks = False

    def __init__(self, namespace: str | None = None, node_name: str = 'sim_clock'):
        super().__init__(node_name, P.CLOCK_SPECS, P.build_clock, namespace=namespace,
                         use_sim_time=False)
        c = self.config
        self.n_steps = int(c['n_steps'])
        self.n_veh = int(c['n_vehicles'])
        self.rtf = float(c['rtf'])
        self.expected = expected_nodes(self.n_veh, tuple(c['extra_ready']))
        self.ready: set[str] = set()
        self.k = -1                     # last published step
        self.pending: dict[int, set] = {}
        self.late_cmds = 0
        self.t_start = None
        self.t_last_progress = 0.0
        self.t_step = time.monotonic()  # wall time the current step was published
        self.running = False
        self.finished_run = False
        self.pub_clock = self.create_publisher(Clock, '/clock', LOCKSTEP_PUB_QOS)
        self.pub_status = self.create_publisher(String, STATUS_TOPIC, LATCHED_QOS)
        self.sub_ready = self.create_subscription(String, READY_TOPIC, self.on_ready_msg,
                                                  READY_READER_QOS)
        self.alive = set(range(self.n_veh))
        self.rejoin: dict[int, float] = {}  # down vehicle catching up -> wall time of its cmd
        self.events: list = []          # [vehicle, from step, alive]
        self.odom_k = [-1] * self.n_veh     # latest odometry step seen per vehicle
        self.pub_alive = self.create_publisher(String, ALIVE_TOPIC, LATCHED_QOS)
        self.subs_odom = []
        self.subs_cmd = []
        for i in range(self.n_veh):
            if not self.realtime:
                self.subs_odom.append(self.create_subscription(
                    Odometry, f'/auv{i}/odom', lambda m, i=i: self.on_odom(i, m),
                    LOCKSTEP_QOS, raw=True))
                self.expect(self.subs_odom[-1], 1)
            sub = self.create_subscription(
                JointState, f'/auv{i}/cmd', lambda m, i=i: self.on_cmd(i, m), LOCKSTEP_QOS,
                raw=True)
            self.subs_cmd.append(sub)
            self.expect(sub, 1)
        # every node's TimeSource (best effort) + every lockstep/realtime own subscription
        n_nodes = 3 * self.n_veh + 1
        own = self.n_veh if not self.realtime else n_nodes
        self.expect(self.pub_clock, n_nodes + own, '/clock',
                    consumers=expected_nodes(self.n_veh))
        self._status('waiting')
        self.t_created = time.monotonic()
        self.start_timer = self.create_timer(0.02, self._try_start, clock=self._steady)
        self.progress_timer = self.create_timer(float(c['progress_period']), self._progress,
                                                clock=self._steady)
        self.barrier_timer = self.create_timer(0.5, self._check_barrier, clock=self._steady)
        self.announce_when_ready()
        print(f'[sim_clock] {self.config["mode"]}: {self.n_veh} vehicles, {self.n_steps} '
              f'steps of {self.dt:g} s; waiting for {len(self.expected)} nodes', flush=True)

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
        if time.monotonic() - self.t_created > self.config['start_timeout']:
            self.start_timer.cancel()
            running = {(ns.rstrip('/') + '/' + n) for n, ns in
                       self.get_node_names_and_namespaces()}
            what = ', '.join(
                f'{m} ({"running, endpoints not matched" if m in running else "not running"})'
                for m in missing) if missing else 'own endpoints: ' + ', '.join(
                self.unmatched())
            self._fail(f'start timeout after {self.config["start_timeout"]:.0f} s: never '
                       f'ready: {what}')

    def _start(self) -> None:
        self.running = True
        self.t_start = time.monotonic()
        self.t_last_progress = self.t_start
        self._status('running')
        print(f'[sim_clock] all {len(self.expected)} nodes ready after '
              f'{self.t_start - self.t_created:.1f} s; running', flush=True)
        if self.realtime:
            self.tick_timer = self.create_timer(self.dt / self.rtf, self._tick,
                                                clock=self._steady)
        self._publish(0)

    def _publish(self, k: int) -> None:
        self.k = k
        self.t_step = time.monotonic()
        self.pub_clock.publish(encode_clock(k * self.dt_ns))

    # ---- lockstep barrier ----------------------------------------------------------------
    def on_odom(self, i: int, msg: bytes) -> None:
        try:
            k = raw_step(msg, self.dt_ns)
        except Exception:               # noqa: BLE001
            return
        if k > self.odom_k[i] and k <= self.k + 1:
            self.odom_k[i] = k

    def on_cmd(self, i: int, msg: bytes) -> None:
        topic = f'/auv{i}/cmd'
        # a rejected command (NaN, malformed ...) still says the vehicle answered step k:
        # its dynamics holds the last good command
        if self.realtime:
            k_min = max(self.k - 1, 0)
        elif i in self.alive:
            k_min = max(self.k, 0)
        else:                           # down: its catching-up commands are not 'past'
            k_min = self.down_from(i)
        k, _value = self.screen(topic, msg, raw_cmd, k_min)
        if k is None:
            if self.realtime:
                self.late_cmds += 1
            return
        if self.realtime:
            return
        if i not in self.alive:
            if not self.running or k < self.down_from(i):
                return
            if k < self.k:              # restarted, catching up: the others wait for it
                if i not in self.rejoin:
                    print(f'[sim_clock] auv{i} is back at step {k}: waiting for it to '
                          f'catch up with step {self.k}', flush=True)
                self.rejoin[i] = time.monotonic()
                self.t_step = time.monotonic()
                return
            self.rejoin.pop(i, None)
            self._set_alive(i, True, self.k)            # caught up: in again from step k
        got = self.pending.get(k)
        if got is None:
            got = self.pending[k] = set()
        got.add(i)
        self._try_complete()

    def _try_complete(self) -> None:
        k = self.k
        got = self.pending.get(k, set())
        if self.running and self.alive <= got and not self.rejoin:
            self.pending.pop(k, None)
            for old in [kk for kk in self.pending if kk < k]:
                del self.pending[old]
            self.step_done(k)
            if k + 1 >= self.n_steps:
                self._done()
            else:
                self._publish(k + 1)

    def down_from(self, i: int) -> int:
        for j, k, a in reversed(self.events):
            if j == i and not a:
                return k
        return 0

    def _set_alive(self, i: int, alive: bool, k: int) -> None:
        if alive:
            self.alive.add(i)
        else:
            self.alive.discard(i)
        self.events.append([i, k, alive])
        self.pub_alive.publish(String(data=json.dumps(
            {'step': k, 'alive': sorted(self.alive), 'events': self.events})))
        what = 'rejoins' if alive else 'is DOWN'
        self.get_logger().warning(f'vehicle auv{i} {what} from step {k} (t = '
                                  f'{k * self.dt:.3f} s); live set {sorted(self.alive)}')
        print(f'[sim_clock] auv{i} {what} from step {k}', flush=True)

    def _check_barrier(self) -> None:
        if not self.running or self.realtime:
            return
        waited = time.monotonic() - self.t_step
        vt = self.config['vehicle_timeout']
        for i, t in list(self.rejoin.items()):
            if time.monotonic() - t > vt:
                del self.rejoin[i]
                print(f'[sim_clock] auv{i} stopped catching up: stays down', flush=True)
                self.t_step = time.monotonic()
                self._try_complete()
        if vt > 0 and waited > vt and waited <= self.config['barrier_timeout']:
            k = self.k
            got = self.pending.get(k, set())
            no_odom = [i for i in sorted(self.alive) if self.odom_k[i] < k]
            no_cmd = [i for i in sorted(self.alive) if i not in got]
            down = no_odom if no_odom else no_cmd
            # somebody must still answer: a graph where no vehicle does is a failed run
            if down and len(down) < len(self.alive):
                for i in down:
                    self._set_alive(i, False, k)
                self.t_step = time.monotonic()
                self._try_complete()
                return
        if waited > self.config['barrier_timeout']:
            got = self.pending.get(self.k, set())
            missing = [f'/auv{i}/cmd' for i in sorted(self.alive) if i not in got]
            self._fail(f'barrier timeout: step {self.k} (t = {self.k * self.dt:.3f} s) '
                       f'waited {waited:.1f} s for {", ".join(missing)} stamped '
                       f'{self.k * self.dt:.3f} s')

    # ---- realtime ------------------------------------------------------------------------
    def _tick(self) -> None:
        k = self.k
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
        now = time.monotonic()
        self.t_last_progress = now
        steps = self.k + 1
        wall = max(now - self.t_start, 1e-9)
        print(f'[sim_clock] t = {self.k * self.dt:.3f} s  step {steps}/{self.n_steps}  '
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
        self.create_timer(max(self.config['linger'], 0.001), lambda: self.finish(0),
                          clock=self._steady)

    def _fail(self, text: str) -> None:
        self.running = False
        self.finished_run = True
        self._status('failed: ' + text)
        self.get_logger().error(text)
        print(f'[sim_clock] FAILED {text}', flush=True)
        self.create_timer(0.2, lambda: self.finish(1), clock=self._steady)

    def _status(self, text: str) -> None:
        self.pub_status.publish(String(data=text))

    def diag_values(self) -> list[tuple[str, str]]:
        return [('late_cmds', str(self.late_cmds)),
                ('pending_steps', str(len(self.pending))),
                ('alive', ' '.join(str(i) for i in sorted(self.alive)))]


def main(args=None) -> int:
    return main_for(SimClockNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
