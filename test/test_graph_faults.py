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
Faults in the real node graph (issue 5, node side): lost vehicles, bad input, restarts.

* Lost vehicles in lockstep: the three nodes of the lead (then of a wing) are SIGKILLed at
  sim t = 40 s of a scenario-1 run; the sim clock declares the vehicle down after
  ``vehicle_timeout`` (live set on ``/sim/alive``), the run completes, the survivors
  re-form (new lead auv1), no other node crashes and the recorder's bag is valid.
* Bad input: a test-side publisher fuzzes every node input with malformed-but-typed
  messages; no node dies and the ``rejected_<reason>:<topic>`` counters on /diagnostics
  count them.
* Restart: /auv1/lq_controller SIGKILLed and started again with the same params: its
  vehicle recovers.
* Across hosts: auv2's three nodes in their own network namespace, DDS over a veth pair.

Every GraphRun ends with the post-shutdown checks (exit codes, no traceback in any output).
"""

import math
from pathlib import Path
import random
import re
import signal
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from graph_fixtures import executable, GraphRun  # noqa: E402
import pytest  # noqa: E402

pytestmark = pytest.mark.graph

N_VEH = 3
T_KILL = 40.0             # s of sim: the formation has converged (scenario 1)
DURATION = 80.0           # s of sim
# measured (2-core machine; identical to the monolithic runner with failures at t = 40 s):
# lead lost -> at t = 80 s |range(auv1) - L| = 0.24 m, |spacing(auv2-auv1) - W| = 0.38 m,
# both < 1 m for good from t = 70.0 s (lost declared at 46.05 s; the new lead, a wing 10 m
# off the target's track, pursues its line of sight back onto the track); wing auv2 lost ->
# 0.25 m and 0.002 m; restarted /auv1/lq_controller -> spacing error 0.003 m at t = 150 s.
# Bounds:
RANGE_TOL = 1.0           # m, |lead range - L| at the end
SPACING_TOL = 1.0         # m, |spacing - W| at the end


def _xy(probe, i):
    return [(k, f[0], f[1]) for k, f in probe.odom[i]]


def _params(tmp_path, duration=DURATION, record=True):
    from auv_bringup.graph_params import write_params as lead_write
    from auv_bringup.scenario import load_scenario
    sc = load_scenario('scenario1', n_vehicles=N_VEH, duration=duration)
    out = tmp_path / 'params'
    lead_write(sc, out, record=record)
    return out


def _start_recorder(g):
    """Start the recorder as one more process of the run (reaped and checked with the rest)."""
    p = g._start([executable('auv_bag', 'record'), '--ros-args', '-r',
                  '__node:=recorder', '--params-file', str(g.dir / 'params.yaml')], 'recorder')
    return p


def _wait_sim_time(g, t, timeout=120.0):
    deadline = time.monotonic() + timeout
    k = round(t / g.dt)
    while not g.probe.clock or g.probe.clock[-1] < k:
        assert time.monotonic() < deadline, f'sim time {t} s not reached'
        assert g.clock_proc.poll() is None, g.clock_proc.describe()
        time.sleep(0.01)


def _wait_done(g, victims, timeout=120.0):
    """Wait for the clock's DONE line while the victims are dead (g.wait_done would refuse)."""
    g.wait_for_clock_line('DONE', timeout, victims)
    time.sleep(0.5)                     # the last messages may still be in flight


def _kill(g, labels):
    for p in g.procs:
        if p.name in labels:
            p.send_signal(signal.SIGKILL)
    for p in g.procs:
        if p.name in labels:
            p.wait(timeout=10.0)


def _end_errors(g, lead, wing):
    prm = g.params['/auv0/formation_planner']['ros__parameters']
    L, W = prm['L'], prm['track_spacing']
    xt, yt = g.probe.target[-1][1][0], g.probe.target[-1][1][1]
    _, Xl, Yl = _xy(g.probe, lead)[-1]
    _, Xw, Yw = _xy(g.probe, wing)[-1]
    return abs(math.hypot(xt - Xl, yt - Yl) - L), abs(math.hypot(Xw - Xl, Yw - Yl) - W)


def _reform_time(g, lead, wing, t_from):
    """First sim time after which |range - L| and |spacing - W| stay below the bounds."""
    prm = g.params['/auv0/formation_planner']['ros__parameters']
    L, W = prm['L'], prm['track_spacing']
    tgt = {k: (f[0], f[1]) for k, f in g.probe.target}
    pl = {k: (x, y) for k, x, y in _xy(g.probe, lead)}
    pw = {k: (x, y) for k, x, y in _xy(g.probe, wing)}
    t_ok = None
    for k in sorted(pl):
        if k * g.dt < t_from or k not in tgt or k not in pw:
            continue
        ok = (abs(math.dist(tgt[k], pl[k]) - L) < RANGE_TOL
              and abs(math.dist(pw[k], pl[k]) - W) < SPACING_TOL)
        if not ok:
            t_ok = None
        elif t_ok is None:
            t_ok = k * g.dt
    return t_ok


def _lost_vehicle_run(tmp_path, victim):
    from auv_bag.reader import BagReader
    params = _params(tmp_path)
    labels = {f'auv{victim}_{n}' for n in ('dynamics_sim', 'lq_controller',
                                           'formation_planner')}
    extra = {'/sim_clock': {'extra_ready': ['/graph_test_probe', '/recorder'],
                            'vehicle_timeout': 2.0, 'barrier_timeout': 20.0}}
    with GraphRun(params, tmp_path / 'g', extra_params=extra, linger=3.0,
                  wait_running=False,
                  expect_codes={lb: -signal.SIGKILL for lb in labels}) as g:
        _start_recorder(g)
        g.wait_for_clock_line('running', 70.0)
        _wait_sim_time(g, T_KILL)
        t_wall = time.monotonic()
        _kill(g, labels)
        _wait_done(g, labels)
        wall_after = time.monotonic() - t_wall
        out = g.clock_proc.stdout_text()
        assert f'auv{victim} is DOWN from step' in out, out
        assert g.probe.status[-1].startswith(f'done: {round(DURATION / g.dt)} steps'), \
            g.probe.status
        survivors = [i for i in range(N_VEH) if i != victim]
        for i in survivors:
            assert g.probe.odom[i][-1][0] == g.n_steps - 1
        # the victim ran up to the kill and stopped: its last odometry is no earlier than
        # the step before the kill request (the kill goes out when the probe sees /clock
        # t_k, which the dynamics answer with x_k a moment later) and no later than the step
        # the clock declared it down from.  (How far past T_KILL the graph got before
        # SIGKILL landed depends on machine load.)
        k_dead = g.probe.odom[victim][-1][0]
        m = re.search(rf'auv{victim} is DOWN from step (\d+)', out)
        k_down = int(m.group(1))
        assert round(T_KILL / g.dt) - 1 <= k_dead <= k_down, (k_dead, k_down)
        lead, wing = survivors
        e_range, e_spacing = _end_errors(g, lead, wing)
        # the planner events of the survivors: the victim lost, auv1 leads (lead loss)
        logs = {i: g.log(f'auv{i}_formation_planner') for i in survivors}
        print(f'\nvictim auv{victim} killed at sim t = {k_dead * g.dt:.1f} s; run completed '
              f'{wall_after:.1f} s (wall) later; end: |range(auv{lead}) - L| = '
              f'{e_range:.3f} m, |spacing(auv{wing}-auv{lead}) - W| = {e_spacing:.3f} m')
        for i in survivors:
            ev = [ln for ln in logs[i].splitlines() if 'lost' in ln or 'lead' in ln]
            print(f'auv{i} events:', *ev[:6], sep='\n  ')
        assert e_range < RANGE_TOL and e_spacing < SPACING_TOL, (e_range, e_spacing)
        t_dead = k_dead * g.dt
        t_ok = _reform_time(g, lead, wing, t_dead)
        print(f'within {RANGE_TOL} m / {SPACING_TOL} m of L / W for good from sim t = {t_ok} s')
        assert t_ok is not None and t_ok < t_dead + 35.0, (t_ok, t_dead)
        if victim == 0:
            assert all(' lead 0 -> 1' in logs[i] for i in survivors)
    bag = params / 'bag'
    reader = BagReader(bag)
    topics = {t for t, *_ in reader.messages()}
    assert f'/auv{lead}/odom' in topics and '/clock' in topics
    # the analysis reads the clock's /sim/alive: the victim down from k_down, never back
    from auv_analysis.inputs import load_bag
    from auv_analysis.metrics import compute_metrics
    h = load_bag(bag).histories
    live = compute_metrics(h)['liveness']
    assert live['outages'] == {f'auv{victim}': [
        {'down_s': pytest.approx(k_down * g.dt), 'back_s': None,
         'duration_s': pytest.approx(h.t[-1] + g.dt - k_down * g.dt)}]}, live
    assert [c['t_s'] for c in live['changes']] == [pytest.approx(k_down * g.dt)], live
    assert live['alive_final'] == [f'auv{i}' for i in survivors], live
    return g


def test_lost_lead_reforms(tmp_path):
    _lost_vehicle_run(tmp_path, 0)


def test_lost_wing_reforms(tmp_path):
    _lost_vehicle_run(tmp_path, 2)


# ---- bad input: fuzz every node input ------------------------------------------------------

FUZZ_S = 8.0              # wall s of fuzzing


class Fuzzer:
    """Test-side rclpy node (own context): malformed-but-typed messages on every input."""

    def __init__(self, domain_id, n, dt, seed=5, ahead=(0, 1)):
        import rclpy
        from diagnostic_msgs.msg import DiagnosticArray
        from geometry_msgs.msg import PoseArray
        from nav_msgs.msg import Odometry
        from rclpy.context import Context
        from rosgraph_msgs.msg import Clock
        from auv_interfaces.msg import AcousticPacket
        from sensor_msgs.msg import JointState

        from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

        from auv_common.ros.graph_node import LOCKSTEP_QOS
        self.rclpy, self.n, self.dt, self.ahead = rclpy, n, dt, ahead
        self.rng = random.Random(seed)
        self.ctx = Context()
        rclpy.init(context=self.ctx, domain_id=domain_id)
        self.node = rclpy.create_node('fuzzer', context=self.ctx)
        from rclpy.executors import SingleThreadedExecutor
        self.ex = SingleThreadedExecutor(context=self.ctx)
        self.ex.add_node(self.node)
        self.k = 0
        self.diag = {}                  # node fqn -> {key: value} (latest)
        self.sent = {}
        # the latest /clock only: a fuzzer that took one callback per spin from a 1000-deep
        # queue lagged the clock by hundreds of steps under load (every stamp then 'past')
        self.node.create_subscription(Clock, '/clock', self._on_clock, QoSProfile(
            depth=1, reliability=ReliabilityPolicy.RELIABLE, history=HistoryPolicy.KEEP_LAST))
        self.node.create_subscription(DiagnosticArray, '/diagnostics', self._on_diag, 100)
        self.T = {'JointState': JointState, 'Odometry': Odometry, 'PoseArray': PoseArray,
                  'AcousticPacket': AcousticPacket}
        self.pubs = []
        for i in range(n):
            for topic, kind in ((f'/auv{i}/cmd', 'JointState'), (f'/auv{i}/odom', 'Odometry'),
                                (f'/auv{i}/reference', 'Odometry'),
                                (f'/auv{i}/sonar/contacts', 'PoseArray'),
                                (f'/acomms/auv{i}/state', 'AcousticPacket')):
                self.pubs.append((topic, kind, self.node.create_publisher(
                    self.T[kind], topic, LOCKSTEP_QOS)))

    def _on_clock(self, m):
        self.k = max(self.k, round((m.clock.sec + m.clock.nanosec * 1e-9) / self.dt))

    def _on_diag(self, m):
        for st in m.status:
            self.diag[st.name] = {kv.key: kv.value for kv in st.values}

    def spin(self, t):
        self.ex.spin_once(timeout_sec=t)

    def _stamp(self, msg, defect):
        r = self.rng
        # lockstep: steps ahead of the last /clock seen -- the graph moves on while the
        # message is in flight (~300 steps/s; a CPU-starved fuzzer lags further), a stamp
        # it has passed is only ever 'past',
        # one ahead (well inside FUTURE_STEPS) reaches the content checks; realtime: the
        # current tick (2 ahead is already 'future' there)
        k = self.k + r.randint(*self.ahead)
        if defect == 'past':
            k = max(self.k - r.randint(3, 50), 0)
            if self.k < 3:
                k = -5                  # before t_0: always in the past
        elif defect == 'future':
            k = self.k + r.randint(500, 10 ** 6)
        ns = max(k, 0) * round(self.dt * 1e9) if k >= 0 else 0
        msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10 ** 9)

    def _bad(self, defect):
        r = self.rng
        if defect == 'nan':
            return math.nan
        if defect == 'inf':
            return r.choice((math.inf, -math.inf))
        if defect == 'huge':
            return r.choice((1e12, -1e300, 1e30))
        return r.uniform(-50, 50)

    def make(self, topic, kind):
        r = self.rng
        msg = self.T[kind]()
        defects = ['nan', 'inf', 'huge', 'past', 'future', 'frame']
        if kind == 'JointState':
            defects += ['lengths', 'empty']
        if kind == 'PoseArray':
            defects += ['empty_past']
        if topic.startswith('/acomms'):
            defects += ['cov', 'mode', 'sender']
        d = r.choice(defects)
        self._stamp(msg, 'past' if d == 'empty_past' else d)
        val = self._bad(d)
        if kind == 'JointState':
            msg.header.frame_id = 'bogus' if d == 'frame' else ''
            msg.name = ['propeller', 'rudder']
            msg.position = [0.0, val if d in ('nan', 'inf', 'huge') else 0.1]
            msg.effort = [val if d in ('nan', 'inf', 'huge') else 5.0, 0.0]
            if d == 'lengths':
                msg.position = [0.0]
                msg.effort = [1.0, 2.0, 3.0]
            elif d == 'empty':
                msg.name, msg.position, msg.effort = [], [], []
        elif kind == 'AcousticPacket':
            self._packet(msg, d, val, int(topic.split('/')[2][3:]))
        elif kind == 'Odometry':
            msg.header.frame_id = 'wrong_frame' if d == 'frame' else 'map'
            msg.child_frame_id = 'x' * r.randint(0, 40)
            p = msg.pose.pose
            p.position.x, p.position.y = r.uniform(-200, 200), r.uniform(-200, 200)
            p.orientation.w = 1.0
            msg.twist.twist.linear.x = 1.5
            field = r.choice(('px', 'py', 'qz', 'u', 'v', 'r', 'cov'))
            if d in ('nan', 'inf', 'huge'):
                if field == 'px':
                    p.position.x = val
                elif field == 'py':
                    p.position.y = val
                elif field == 'qz':
                    p.orientation.z = val
                elif field == 'u':
                    msg.twist.twist.linear.x = val
                elif field == 'v':
                    msg.twist.twist.linear.y = val
                elif field == 'r':
                    msg.twist.twist.angular.z = val
                else:
                    c = [0.0] * 36
                    c[r.randrange(36)] = val
                    msg.twist.covariance = c
        else:
            msg.header.frame_id = 'nowhere' if d == 'frame' else topic.split('/')[1] + '/base_link'
            from geometry_msgs.msg import Pose
            if d == 'empty_past':
                msg.poses = []
            else:
                ps = []
                for _ in range(r.randint(1, 4)):
                    q = Pose()
                    q.position.x, q.position.y = r.uniform(-100, 100), r.uniform(-100, 100)
                    q.orientation.w = 1.0
                    ps.append(q)
                if d in ('nan', 'inf', 'huge'):
                    ps[0].position.x = val
                msg.poses = ps
        return msg, d

    def _packet(self, msg, d, val, sender):
        """
        Return an AcousticPacket with defect ``d``.

        A field NaN / Inf / absurd, a wrong frame, mode or sender, a random covariance.
        """
        r = self.rng
        msg.header.frame_id = 'wrong_frame' if d == 'frame' else 'map'
        msg.sender = r.choice((sender + 1, 999)) if d == 'sender' else sender
        msg.mode = r.choice((7, 200)) if d == 'mode' else r.choice((0, 1))
        msg.pose.position.x, msg.pose.position.y = r.uniform(-200, 200), r.uniform(-200, 200)
        msg.pose.orientation.w = 1.0
        msg.twist.linear.x = 1.5
        t = msg.target
        t.valid = r.random() < 0.7
        t.position.x, t.position.y = r.uniform(-200, 200), r.uniform(-200, 200)
        t.covariance_known = d == 'cov' or r.random() < 0.3
        c = [r.uniform(-1e3, 1e3) for _ in range(16)] if d == 'cov' else [0.0] * 16
        if d in ('nan', 'inf', 'huge'):
            field = r.choice(('px', 'u', 'r', 'tx', 'cov'))
            if field == 'px':
                msg.pose.position.x = val
            elif field == 'u':
                msg.twist.linear.x = val
            elif field == 'r':
                msg.twist.angular.z = val
            elif field == 'tx':
                t.valid, t.position.x = True, val
            else:
                t.valid, t.covariance_known = True, True
                c[r.randrange(16)] = val
        t.covariance = c

    def burst(self, count):
        for _ in range(count):
            topic, kind, pub = self.rng.choice(self.pubs)
            msg, d = self.make(topic, kind)
            pub.publish(msg)
            self.sent[(topic, d)] = self.sent.get((topic, d), 0) + 1

    def close(self):
        self.ex.remove_node(self.node)
        self.ex.shutdown()
        self.node.destroy_node()
        self.rclpy.try_shutdown(context=self.ctx)


def _rejects(diag):
    """{topic: {reason: max count over the nodes}} from the latest /diagnostics."""
    out = {}
    for name, kv in diag.items():
        for key, v in kv.items():
            if key.startswith('rejected_'):
                reason, topic = key[len('rejected_'):].split(':', 1)
                d = out.setdefault(topic, {})
                d[reason] = d.get(reason, 0) + int(v)
    return out


@pytest.mark.parametrize('mode', ['lockstep', 'realtime'])
def test_fuzzed_inputs_rejected_and_counted(tmp_path, mode):
    from graph_fixtures import write_params
    # runs that outlast the fuzzing (stopped by SIGINT, exit 0): a clock that ends by itself
    # while GraphRun stops the graph would race with the SIGINT
    duration, rtf = (1500.0, 1.0) if mode == 'lockstep' else ((FUZZ_S + 15.0) * 4, 4.0)
    params = write_params(tmp_path / 'params', 'scenario1', N_VEH, duration, mode=mode,
                          rtf=rtf)
    # the fuzzer publishes every node's inputs on purpose: trusted by name (else the first
    # message of a publisher the topic table does not name stops a lockstep node)
    trust = {'/**': {'trusted_publishers': ['/fuzzer']}}
    with GraphRun(params, tmp_path / 'g', probe=False, linger=60.0, extra_params=trust) as g:
        fz = Fuzzer(g.domain_id, N_VEH, g.dt,
                    ahead=(50, 3000) if mode == 'lockstep' else (0, 1))
        try:
            t0 = time.monotonic()
            while time.monotonic() - t0 < FUZZ_S and 'DONE' not in g.clock_proc.stdout_text():
                assert not g.failed_early(), [p.describe() for p in g.failed_early()]
                fz.burst(10)
                fz.spin(0.02)
            # the last /diagnostics of every node (every 50 steps)
            t1 = time.monotonic()
            while time.monotonic() - t1 < 3.0:
                fz.spin(0.05)
            rej = _rejects(fz.diag)
            k_end = fz.k
        finally:
            fz.close()
        assert not g.failed_early(), [p.describe() for p in g.failed_early()]
        sent = sum(fz.sent.values())
        print(f'\n{mode}: {sent} fuzz messages in {FUZZ_S:.0f} s, graph at step {k_end}; '
              f'rejects counted on /diagnostics:')
        for topic in sorted(rej):
            print(f'  {topic}: {dict(sorted(rej[topic].items()))}')
        assert k_end > 50, 'the graph must keep running under fuzz'
        for i in range(N_VEH):
            for topic in (f'/auv{i}/cmd', f'/auv{i}/odom', f'/auv{i}/reference',
                          f'/auv{i}/sonar/contacts', f'/acomms/auv{i}/state'):
                assert sum(rej.get(topic, {}).values()) > 0, (topic, rej)
        reasons = {r for d in rej.values() for r in d}
        assert {'nan', 'inf', 'huge', 'past', 'future', 'frame', 'malformed'} <= reasons, reasons
        if mode == 'lockstep':
            assert 'bad_cov' in reasons, reasons
    # post-shutdown checks of GraphRun: every node exits 0, no traceback in any output


# ---- restart a controller midway -------------------------------------------------------------

def test_restarted_controller_recovers(tmp_path):
    """
    SIGKILL /auv1/lq_controller at t = 40 s, start a fresh one with the same params.

    ``vehicle_timeout`` 1 s, and the new process starts once the clock has declared auv1
    down (a fresh process can be up within 1 s), so this takes the rejoin path: the new
    controller gets the last odometry and reference
    again (republished to a late subscriber), linearises at the straight-line point (late
    start), auv1 catches up on the steps it missed (target_sim serves their contacts from
    its stored target states) and the clock takes it back.
    """
    params = _params(tmp_path, duration=150.0, record=False)
    extra = {'/sim_clock': {'vehicle_timeout': 1.0, 'barrier_timeout': 30.0}}
    with GraphRun(params, tmp_path / 'g', extra_params=extra, linger=3.0,
                  expect_codes={'auv1_lq_controller': -signal.SIGKILL}) as g:
        _wait_sim_time(g, T_KILL)
        _kill(g, {'auv1_lq_controller'})
        g.wait_for_clock_line('auv1 is DOWN from step', 120.0, {'auv1_lq_controller'})
        g._start([executable('auv_lq_controller', 'lq_controller'),
                  *g._args('/auv1', 'lq_controller')], 'auv1_lq_controller_restarted')
        _wait_done(g, {'auv1_lq_controller'})
        out = g.clock_proc.stdout_text()
        new = g.log('auv1_lq_controller_restarted')
        print('\n' + '\n'.join(ln for ln in out.splitlines() if 'auv1' in ln))
        print('\n'.join(ln for ln in new.splitlines() if 'late start' in ln))
        assert 'late start at step' in new, new
        ks = [k for k, _ in g.probe.cmd[1]]
        assert ks[-1] == g.n_steps - 1, ks[-5:]
        assert 'auv1 is DOWN from step' in out and 'auv1 rejoins from step' in out, out
        e_range, e_spacing = _end_errors(g, 0, 1)
        print(f'end: |range(auv0) - L| = {e_range:.3f} m, |spacing(auv1-auv0) - W| = '
              f'{e_spacing:.3f} m')
        assert e_range < RANGE_TOL and e_spacing < SPACING_TOL, (e_range, e_spacing)


# ---- across hosts: one vehicle in its own network namespace ----------------------------------

def _netns_ok():
    import os
    import subprocess
    if os.geteuid() != 0:
        return 'not root: ip netns needs CAP_SYS_ADMIN'
    name = f'auvchk{os.getpid()}'
    r = subprocess.run(['ip', 'netns', 'add', name], capture_output=True, text=True)
    if r.returncode != 0:
        return f'ip netns add refused: {r.stderr.strip()}'
    subprocess.run(['ip', 'netns', 'del', name], capture_output=True)
    return None


def _wait_bag_complete(bag, topics, n, timeout):
    from auv_bag.base import BagError
    from auv_bag.reader import BagReader
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        try:
            count = {}
            for topic, *_ in BagReader(bag, recover=True).messages(topics=topics):
                count[topic] = count.get(topic, 0) + 1
            if all(count.get(t, 0) >= n for t in topics):
                return
        except BagError:                # the first chunk is not flushed yet
            pass
        time.sleep(1.0)


class NetnsGraphRun(GraphRun):
    """GraphRun whose nodes with a label in ``inside`` run in network namespace ``ns``."""

    def __init__(self, *a, ns, inside, inside_env, **kw):
        super().__init__(*a, **kw)
        self.ns, self.inside, self.inside_env = ns, set(inside), inside_env

    def _start(self, cmd, label):
        if label in self.inside:
            from proc_utils import start_process
            env = dict(self.env, **self.inside_env)
            p = start_process(['ip', 'netns', 'exec', self.ns, *cmd], env, self.log_dir,
                              name=label)
            self.procs.append(p)
            return p
        return super()._start(cmd, label)


def test_vehicle_in_own_network_namespace(tmp_path, monkeypatch):
    """
    Run auv2's three nodes in their own netns; the formation still tracks as on one host.

    DDS (UDPv4 only, no shared memory) over a veth pair 10.231.N.1 <-> 10.231.N.2.
    """
    import os
    import subprocess
    why = _netns_ok()
    if why:
        pytest.skip(why)
    tag = os.getpid() % 10000
    ns, va, vb = f'auvns{tag}', f'vauv{tag}a', f'vauv{tag}b'
    net = 10 + tag % 200
    host_ip, ns_ip = f'10.231.{net}.1', f'10.231.{net}.2'

    def ip(*args):
        subprocess.run(['ip', *args], check=True, capture_output=True)
    try:
        ip('netns', 'add', ns)
        ip('link', 'add', va, 'type', 'veth', 'peer', 'name', vb)
        ip('link', 'set', vb, 'netns', ns)
        ip('addr', 'add', f'{host_ip}/24', 'dev', va)
        ip('link', 'set', va, 'up')
        ip('netns', 'exec', ns, 'ip', 'addr', 'add', f'{ns_ip}/24', 'dev', vb)
        ip('netns', 'exec', ns, 'ip', 'link', 'set', vb, 'up')
        ip('netns', 'exec', ns, 'ip', 'link', 'set', 'lo', 'up')
        common = {'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SUBNET', 'FASTDDS_BUILTIN_TRANSPORTS': 'UDPv4'}
        for k, v in common.items():                 # the probe (this process) too
            monkeypatch.setenv(k, v)
        monkeypatch.setenv('ROS_STATIC_PEERS', ns_ip)
        from auv_bag.reader import BagReader
        # the recorder (a process with the same DDS settings) records the run: the in-process
        # probe cannot switch its (already initialised) Fast DDS to UDPv4-only
        params = _params(tmp_path, duration=60.0)
        inside = {f'auv2_{n}' for n in ('dynamics_sim', 'lq_controller', 'formation_planner')}
        g = NetnsGraphRun(params, tmp_path / 'g', ns=ns, inside=inside, probe=False,
                          inside_env={'ROS_STATIC_PEERS': host_ip}, wait_running=False,
                          linger=60.0, extra_params={'/sim_clock': {'extra_ready': ['/recorder']}},
                          env=dict(common, ROS_STATIC_PEERS=ns_ip),
                          transport='shm')    # its own UDP settings: 127.0.0.1 stays home
        with g:
            _start_recorder(g)
            g.wait_for_clock_line('running', 70.0)
            g.wait_for_clock_line('DONE', 120.0)
            ref = subprocess.run(['ip', 'netns', 'exec', ns, 'ip', '-s', 'link', 'show', vb],
                                 capture_output=True, text=True).stdout
            # over UDP a lost datagram is repaired on the writer's next heartbeat (seconds):
            # the recorder may still be receiving; stop it once the bag it is writing has
            # every step (read while open, up to its last flushed chunk), or after 30 s
            _wait_bag_complete(params / 'bag', ['/auv0/odom', '/auv2/odom', '/target/odom'],
                               g.n_steps, 30.0)
        last, count = {}, {}
        for topic, _, _, msg in BagReader(params / 'bag').messages(
                topics=['/auv0/odom', '/auv2/odom', '/target/odom']):
            last[topic] = (msg.pose.pose.position.x, msg.pose.pose.position.y)
            count[topic] = count.get(topic, 0) + 1
        prm = g.params['/auv0/formation_planner']['ros__parameters']
        e_range = abs(math.dist(last['/target/odom'], last['/auv0/odom']) - prm['L'])
        e_spacing = abs(math.dist(last['/auv2/odom'], last['/auv0/odom'])
                        - prm['track_spacing'])
        print(f'\nauv2 in netns {ns}: {count}; end |range(auv0) - L| = {e_range:.3f} m, '
              f'|spacing(auv2-auv0) - W| = {e_spacing:.3f} m\n{ref}')
        assert all(count[t] == g.n_steps for t in count), count
        assert e_range < RANGE_TOL and e_spacing < SPACING_TOL, (e_range, e_spacing)
        # the vehicle's DDS traffic went over the veth (no shared memory, no loopback)
        lines = ref.splitlines()
        rx = int(lines[[i for i, ln in enumerate(lines) if 'RX:' in ln][0] + 1].split()[0])
        tx = int(lines[[i for i, ln in enumerate(lines) if 'TX:' in ln][0] + 1].split()[0])
        assert rx > 500_000 and tx > 500_000, (rx, tx)
    finally:
        subprocess.run(['ip', 'netns', 'del', ns], capture_output=True)
        subprocess.run(['ip', 'link', 'del', va], capture_output=True)
