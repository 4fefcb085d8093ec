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
``analyze`` reads who was down from a bag's ``/sim/alive``: outages and formation changes.

A runner run with a failure (auv2 down at t = 10 s, back at t = 20 s) is written into a
real MCAP bag by the team's writer as the graph publishes it: a down vehicle's odom, cmd and
reference are missing, and the live set goes out on ``/sim/alive`` as the sim clock sends
it -- the JSON document of the clock's own :class:`auv_common.core.barrier.Barrier`, driven
step by step with the runner's live set, in a ``std_msgs/msg/String`` serialized by rclpy.
The analysis must give the runner's ``liveness`` section and its re-formation changes.
"""

import json
import math

from auv_analysis import analyze, inputs
from auv_analysis.metrics import compute_metrics, summary_lines
from auv_bag.writer import BagWriter
from auv_bringup import runner       # the reference histories (test only: bringup is above)
from auv_bringup.scenario import load_scenario
from auv_common.core.barrier import Barrier
import numpy as np
import pytest

pytest.importorskip('nav_msgs.msg')

from builtin_interfaces.msg import Time  # noqa: E402,I100
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

DURATION = 30.0
FAILURE = {'vehicle': 2, 't': 10.0, 'rejoin': 20.0}


def _time(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _odom(t, s, child='base_link'):
    m = Odometry()
    m.header.stamp = _time(t)
    m.header.frame_id = 'map'
    m.child_frame_id = child
    m.pose.pose.position.x, m.pose.pose.position.y = float(s[3]), float(s[4])
    m.pose.pose.orientation.z = math.sin(float(s[5]) / 2.0)
    m.pose.pose.orientation.w = math.cos(float(s[5]) / 2.0)
    m.twist.twist.linear.x, m.twist.twist.linear.y = float(s[0]), float(s[1])
    m.twist.twist.angular.z = float(s[2])
    return m


def _cmd(t, tau):
    m = JointState()
    m.header.stamp = _time(t)
    m.name = ['propeller', 'rudder']
    m.position = [0.0, float(tau[1])]
    m.effort = [float(tau[0]), 0.0]
    return m


def _messages(h, dt):
    """Step by step as the lockstep graph publishes, the live set by the clock's Barrier."""
    n = h.n_vehicles
    b = Barrier(n, vehicle_timeout=2.0, barrier_timeout=20.0, dt=dt)
    now = 0.0
    for k in range(len(h.t)):
        t, ns = k * dt, int(round(k * dt * 1e9))
        b.published(k, now)
        answered = [i for i in range(n) if h.alive[k, i]]
        actions = []
        for i in answered:
            b.on_odom(i, k)
            actions += b.on_cmd(i, k, now)
        if not b.complete():                # a vehicle is silent: the clock times it out
            now += 2.5
            actions += b.check(now)
        assert b.complete() and all(a.kind == 'alive' for a in actions), actions
        if actions:                         # published before /clock moves on
            yield '/sim/alive', ns, String(data=json.dumps(b.alive_doc()))
        b.finish_step()
        now += 0.01
        yield '/clock', ns, Clock(clock=_time(t))
        tg = h.target[k]
        yield '/target/odom', ns, _odom(t, [tg[3], 0.0, 0.0, tg[0], tg[1], tg[2]])
        for i in answered:
            yield f'/auv{i}/odom', ns, _odom(t, h.x[k, i], child=f'auv{i}/base_link')
            yield f'/auv{i}/reference', ns, _odom(t, h.x_ref[k, i])
            yield f'/auv{i}/cmd', ns, _cmd(t, h.tau[k, i])


@pytest.fixture(scope='module')
def outage(tmp_path_factory):
    sc = load_scenario('scenario1', duration=DURATION,
                       overrides={'failures': [dict(FAILURE)]})
    r = runner.run(sc)
    path = tmp_path_factory.mktemp('bags') / 'outage_bag'
    with BagWriter(path) as w:
        for topic, log_time, msg in _messages(r.histories, sc.dt):
            w.write(topic, msg, log_time)
    return sc, r, path


def test_runner_metrics_carry_liveness(outage):
    sc, r, _ = outage
    live = compute_metrics(r.histories)['liveness']
    assert live['outages'] == {'auv2': [{'down_s': 10.0, 'back_s': 20.0,
                                         'duration_s': pytest.approx(10.0)}]}
    assert live['changes'] == [
        {'t_s': 10.0, 'from': ['auv0', 'auv1', 'auv2'], 'to': ['auv0', 'auv1']},
        {'t_s': 20.0, 'from': ['auv0', 'auv1'], 'to': ['auv0', 'auv1', 'auv2']}]
    still = load_scenario('scenario1', duration=5.0)
    assert 'liveness' not in compute_metrics(runner.run(still).histories)


def test_bag_liveness_equals_runner(outage, tmp_path):
    sc, r, bag = outage
    loaded = inputs.load_bag(bag)
    np.testing.assert_array_equal(loaded.histories.alive, r.histories.alive)
    out = tmp_path / 'ana'
    assert analyze.main([str(bag), '--out', str(out), '--no-figures']) == 0
    got = json.loads((out / 'metrics.json').read_text())
    want = compute_metrics(r.histories)
    assert got['liveness'] == json.loads(json.dumps(want['liveness']))
    assert [c['t_s'] for c in got['formation']['changes']] == [10.0, 20.0]
    assert got['formation']['changes'][0]['down'] == [2]
    assert got['formation']['changes'][1]['back'] == [2]
    line = [ln for ln in summary_lines(got) if ln.startswith('liveness')]
    assert line == ['liveness: auv2 down 10.0-20.0 s (10.0 s); 2 formation change(s), up '
                    'at the end: auv0, auv1, auv2'], line


def test_bag_without_alive_topic_has_no_liveness(outage, tmp_path):
    sc, r, _ = outage
    path = tmp_path / 'no_alive'
    with BagWriter(path) as w:
        for topic, log_time, msg in _messages(r.histories, sc.dt):
            if topic != '/sim/alive':
                w.write(topic, msg, log_time)
    h = inputs.load_bag(path).histories
    assert h.alive is None and 'liveness' not in compute_metrics(h)
