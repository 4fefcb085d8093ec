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
Unit tests of the graph's ROS-side helpers (no node processes).

* ``params_spec.validate_flat``: defaults, strict types (no silent int -> double), ranges,
  choices, required and unknown names, one-line messages; every package's SPECS build
  their core configs; ParameterDescriptors carry description, unit, range, read_only.
* The serialized (CDR) fast path: our bytes deserialize with rclpy to the same message,
  and we parse rclpy's bytes to the same numbers, for every message type we use.
* GraphWire: the acoustic packet round trip keeps every PeerMessage field.
"""

import math
import random

from auv_common.core import codecs as C
from auv_common.core.params_spec import check_value, ParamSpec, validate_flat
import numpy as np
import pytest

SPECS = [
    ParamSpec('L', 15.0, 'lead distance', 'm', min=0.0),
    ParamSpec('n', 3, 'count', min=1, max=9),
    ParamSpec('law', 'seed', 'law', choices=('seed', 'improved')),
    ParamSpec('on', False, 'switch'),
    ParamSpec('Q', [1.0] * 6, 'weights', length=(6, 36)),
    ParamSpec('index', None, 'vehicle', type='integer', min=0),
    ParamSpec('names', [], 'names', type='string_array'),
]


def test_validate_fills_defaults_and_normalises():
    v = validate_flat(SPECS, {'index': 2}, 'src')
    assert v == {'L': 15.0, 'n': 3, 'law': 'seed', 'on': False, 'Q': (1.0,) * 6, 'index': 2,
                 'names': ()}
    v = validate_flat(SPECS, {'index': 0, 'Q': [2.0] * 36, 'names': ['a']}, 'src')
    assert v['Q'] == (2.0,) * 36 and v['names'] == ('a',)


@pytest.mark.parametrize('flat, words', [
    ({'index': 0, 'L': 2}, ['parameter L', 'expected a double', 'found integer 2']),
    ({'index': 0, 'L': 'far'}, ['parameter L', 'expected a double', "found string 'far'"]),
    ({'index': 0, 'L': -1.0}, ['parameter L', 'expected >= 0.0 m', 'found -1.0']),
    ({'index': 0, 'L': math.nan}, ['parameter L', 'expected a finite number']),
    ({'index': 0, 'n': 10}, ['parameter n', 'expected <= 9', 'found 10']),
    ({'index': 0, 'n': 2.0}, ['parameter n', 'expected an integer', 'found double 2.0']),
    ({'index': 0, 'n': True}, ['parameter n', 'expected an integer', 'found bool True']),
    ({'index': 0, 'law': 'best'}, ['parameter law', "one of 'seed', 'improved'", "'best'"]),
    ({'index': 0, 'Q': [1.0] * 5}, ['parameter Q', 'expected length 6 or 36', 'length 5']),
    ({'index': 0, 'Q': [1, 2, 3, 4, 5, 6]}, ['parameter Q', 'expected a double array',
                                             'integer array']),
    ({}, ['parameter index', 'expected an integer', 'required, not set']),
    ({'index': 0, 'Lx': 1.0}, ['parameter Lx', 'unknown name']),
])
def test_validate_errors_name_the_parameter(flat, words):
    with pytest.raises(ValueError) as exc:
        validate_flat(SPECS, flat, '/auv0/node')
    msg = str(exc.value)
    assert msg.startswith('/auv0/node: parameter ') and '\n' not in msg
    for w in words:
        assert w in msg, msg


def test_spec_needs_a_type_when_required_and_a_valid_default():
    with pytest.raises(ValueError):
        ParamSpec('x', None, 'required without a type')
    with pytest.raises(ValueError):
        ParamSpec('x', -1.0, 'bad default', min=0.0)
    assert check_value(ParamSpec('a', [0.0], 'arr'), [], 's') == ()


def test_package_specs_build_the_core_configs():
    from auv_dynamics_sim import params as dyn
    from auv_lq_controller import params as ctrl
    from auv_lq_controller.lq import ControllerConfig
    from formation_planner import params as plan
    from formation_planner.planner import PlannerConfig
    from target_sim import params as tgt
    from target_sim.motion import TargetConfig
    from target_sim.sonar import SonarConfig
    d = dyn.build({'index': 1, 'initial_state': [1.0, 0.0, 0.0, 2.0, 3.0, 0.5]})
    assert d.params.profile == 'seed' and d.dt == 0.1 and d.substeps == 1
    np.testing.assert_array_equal(d.initial_state, [1.0, 0.0, 0.0, 2.0, 3.0, 0.5])
    cfg = ctrl.build({'index': 0})
    assert isinstance(cfg, ControllerConfig)
    np.testing.assert_array_equal(np.diag(cfg.R), [5.0, 500.0])
    full = ctrl.build({'index': 0, 'Q': list(np.diag([0.0, 0, 0, 500, 500, 1500.0]).ravel()),
                       'R': [5.0, 0.0, 0.0, 500.0]})
    np.testing.assert_array_equal(full.Q, cfg.Q)
    pc = plan.build({'index': 2, 'n_vehicles': 3,
                     'track_slots': [0.0, 0.0, 0.0, 7.0, 0.0, -7.0]})
    assert isinstance(pc, PlannerConfig) and pc.track_formation.slots[1] == (0.0, 7.0)
    tc = tgt.build({'n_vehicles': 2, 'waypoints': [1.0, 2.0, 3.0, 4.0]})
    assert isinstance(tc.target, TargetConfig) and isinstance(tc.sonar, SonarConfig)
    assert tc.target.waypoints == ((1.0, 2.0), (3.0, 4.0)) and (tc.seed, tc.n_vehicles) == (0, 2)
    clock = dyn.build_clock({'n_steps': 10})
    assert clock.mode == 'lockstep' and clock.extra_ready == ()


@pytest.mark.parametrize('builder, flat, words', [
    ('formation_planner', {'index': 3, 'n_vehicles': 3}, ['parameter index', '[0, 2]']),
    ('formation_planner', {'index': 0, 'n_vehicles': 3, 'track_slots': [0.0, 0.0, 1.0]},
     ['track_slots', 'even']),
    ('lq_controller', {'index': 0, 'R': [5.0, -1.0]}, ['R', 'positive definite']),
    ('dynamics_sim', {'index': 0, 'params_file': '/nonexistent.yaml'}, ['params_file']),
])
def test_builders_raise_one_line(builder, flat, words):
    import importlib
    mod = {'formation_planner': 'formation_planner.params',
           'lq_controller': 'auv_lq_controller.params',
           'dynamics_sim': 'auv_dynamics_sim.params'}[builder]
    with pytest.raises(ValueError) as exc:
        importlib.import_module(mod).build(flat, f'/auv0/{builder}')
    msg = str(exc.value)
    assert msg.startswith(f'/auv0/{builder}') and '\n' not in msg
    for w in words:
        assert w in msg, msg


def test_coerce_numbers_for_generators():
    from auv_common.core.params_spec import coerce_numbers
    out = coerce_numbers(SPECS, {'L': 2, 'n': 3, 'Q': [1, 2, 3, 4, 5, 6], 'law': 'seed'})
    assert out == {'L': 2.0, 'n': 3, 'Q': [1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 'law': 'seed'}
    assert isinstance(out['L'], float) and isinstance(out['n'], int)


def test_descriptors():
    from rcl_interfaces.msg import ParameterType
    from auv_common.ros.params import descriptor_for
    d = descriptor_for(SPECS[0])
    assert d.read_only and d.type == ParameterType.PARAMETER_DOUBLE
    assert d.description == 'lead distance [m]'
    assert d.floating_point_range[0].from_value == 0.0
    d = descriptor_for(SPECS[1])
    assert (d.integer_range[0].from_value, d.integer_range[0].to_value) == (1, 9)
    assert 'one of: seed, improved' in descriptor_for(SPECS[2]).additional_constraints


# ---- CDR fast path ------------------------------------------------------------------------

def _fill_odom(child: str, ns: int, x):
    """Build an rclpy Odometry with state ``x`` (the reference our codec must reproduce)."""
    from nav_msgs.msg import Odometry
    u, v, r, X, Y, psi = x
    msg = Odometry()
    msg.header.frame_id = 'map'
    msg.child_frame_id = child
    msg.header.stamp.sec, msg.header.stamp.nanosec = divmod(ns, 10 ** 9)
    p = msg.pose.pose
    p.position.x, p.position.y = float(X), float(Y)
    p.orientation.z, p.orientation.w = math.sin(0.5 * psi), math.cos(0.5 * psi)
    msg.twist.twist.linear.x, msg.twist.twist.linear.y = float(u), float(v)
    msg.twist.twist.angular.z = float(r)
    return msg


def _odom_to_state(msg) -> list:
    p, t = msg.pose.pose, msg.twist.twist
    return [t.linear.x, t.linear.y, t.angular.z, p.position.x, p.position.y,
            C.quat_to_yaw(p.orientation.z, p.orientation.w)]


@pytest.mark.parametrize('frame, child', [('map', 'auv0/base_link'),
                                          ('map', 'auv12/target_estimate'), ('', ''),
                                          ('abc', 'ab'), ('abcd', 'abcde')])
def test_odom_codec_matches_rclpy(frame, child):
    from nav_msgs.msg import Odometry
    from rclpy.serialization import deserialize_message, serialize_message
    rnd = random.Random(1)
    codec = C.OdomCodec(frame, child)
    x = [1.5, -0.2, 0.01, 12.3, -45.6, 2.5]
    cov = [rnd.random() for _ in range(36)]
    ns = 123_456_789_012
    ours = codec.encode_state(ns, x, cov)
    ref = _fill_odom(child, ns, x)
    ref.header.frame_id = frame
    ref.pose.covariance = cov
    assert str(deserialize_message(ours, Odometry)) == str(ref)
    theirs = serialize_message(ref)
    assert C.raw_odom_state(theirs) == _odom_to_state(ref)
    assert list(C.odom_fields(theirs)[7:43]) == cov
    assert C.raw_step(theirs, 100_000_000) == 1235
    assert C.raw_stamp_ns(theirs) == ns


@pytest.mark.parametrize('frame', ['', 'x', 'abcd', 'abcde'])
def test_cmd_codec_matches_rclpy(frame):
    from rclpy.serialization import deserialize_message, serialize_message
    from sensor_msgs.msg import JointState
    ours = C.CmdCodec(frame).encode(5_300_000_000, 12.5, -0.1)
    ref = JointState(name=['propeller', 'rudder'], position=[0.0, -0.1], effort=[12.5, 0.0])
    ref.header.frame_id = frame
    ref.header.stamp.sec, ref.header.stamp.nanosec = 5, 300_000_000
    assert str(deserialize_message(ours, JointState)) == str(ref)
    assert C.raw_cmd(serialize_message(ref)) == (12.5, -0.1)
    other = JointState(name=['a', 'bb', 'ccc'], position=[1.0, 2.0, 3.0],
                       velocity=[1.0], effort=[4.0, 5.0, 6.0])
    assert C.raw_cmd(serialize_message(other)) == (4.0, 2.0)


@pytest.mark.parametrize('frame', ['map', '', 'abc', 'abcd', 'abcde'])
def test_twist_stamped_codec_matches_rclpy(frame):
    from geometry_msgs.msg import TwistStamped
    from rclpy.serialization import deserialize_message, serialize_message
    ours = C.TwistStampedCodec(frame).encode_current(7_250_000_000, 0.3 * math.cos(1.2),
                                                     -0.25)
    ref = TwistStamped()
    ref.header.frame_id = frame
    ref.header.stamp.sec, ref.header.stamp.nanosec = 7, 250_000_000
    ref.twist.linear.x, ref.twist.linear.y = 0.3 * math.cos(1.2), -0.25
    assert str(deserialize_message(ours, TwistStamped)) == str(ref)
    assert len(ours) == len(serialize_message(ref))   # rclpy leaves its padding unset
    ref.twist.angular.z = 4.0
    theirs = serialize_message(ref)
    assert C.raw_twist_linear_xy(theirs) == (0.3 * math.cos(1.2), -0.25)
    assert C.raw_stamp_ns(theirs) == 7_250_000_000


@pytest.mark.parametrize('poses', [[], [(1.0, 2.0, 0.3, 0.9)],
                                   [(1.0, 2.0, 0.3, 0.9), (-3.0, 4.0, 0.0, 1.0)]])
def test_pose_array_codec_matches_rclpy(poses):
    from geometry_msgs.msg import Pose, PoseArray
    from rclpy.serialization import deserialize_message, serialize_message
    ours = C.PoseArrayCodec('auv10/base_link').encode(7_000_000_000, poses)
    ref = PoseArray()
    ref.header.frame_id = 'auv10/base_link'
    ref.header.stamp.sec = 7
    for x, y, qz, qw in poses:
        p = Pose()
        p.position.x, p.position.y, p.orientation.z, p.orientation.w = x, y, qz, qw
        ref.poses.append(p)
    assert str(deserialize_message(ours, PoseArray)) == str(ref)
    assert C.raw_pose_array_xy(serialize_message(ref)) == [(x, y) for x, y, _, _ in poses]


def test_clock_codec():
    from rclpy.serialization import serialize_message
    from rosgraph_msgs.msg import Clock
    c = Clock()
    c.clock.sec, c.clock.nanosec = 3, 100
    assert C.encode_clock(3_000_000_100) == serialize_message(c)


@pytest.mark.parametrize('psi', [0.0, 1.0, -1.0, math.pi, -math.pi + 1e-12, 3.5, -7.0, 40.0])
def test_heading_round_trip(psi):
    w = C.quat_to_yaw(*C.yaw_to_quat(psi))
    assert -math.pi < w <= math.pi
    assert abs(math.remainder(w - psi, 2 * math.pi)) < 1e-14
    x = [1.0, 0.1, 0.01, 5.0, -6.0, psi]
    assert C.wire_state(x)[:5] == x[:5]


@pytest.mark.parametrize('est', [
    None,
    {'stamp': 24 * 0.05, 'x': 3.0, 'y': 4.0},            # on the step grid: k * dt exactly
    {'stamp': 24 * 0.05, 'x': 3.0, 'y': 4.0, 'heading': 0.7, 'speed': 1.5},
    {'stamp': 1.23456, 'x': 3.0, 'y': 4.0, 'heading': None, 'speed': 0.0},     # off the grid
    {'stamp': 50 * 0.05, 'x': -3.0, 'y': 4.5, 'heading': -2.9, 'speed': 1.2,
     'cov': np.arange(16.0).reshape(4, 4) / 7.0},
])
@pytest.mark.parametrize('mode', ['search', 'track'])
def test_acoustic_packet_round_trip(est, mode):
    from formation_planner.conversions import GraphWire
    from formation_planner.estimator import TargetEstimate
    from formation_planner.planner import PeerMessage
    target = TargetEstimate(**est) if est is not None else None
    msg = PeerMessage(2, 3.4, [1.0, 0.1, 0.01, 5.0, -6.0, 1.1], mode, target)
    got = GraphWire(0.05).peer(msg)
    assert (got.index, got.stamp, got.mode) == (2, 3.4, mode)
    np.testing.assert_array_equal(got.state[:5], msg.state[:5])
    if target is None:
        assert got.target is None
        return
    t = got.target
    assert (t.stamp, t.x, t.y, t.heading, t.speed) == (target.stamp, target.x, target.y,
                                                       target.heading, target.speed)
    if target.cov is None:
        assert t.cov is None
    else:
        np.testing.assert_array_equal(t.cov, target.cov)


def test_contacts_round_trip():
    from formation_planner.conversions import GraphWire
    from formation_planner.estimator import Contact
    cs = [Contact(1.0, 30.0, 0.4), Contact(1.0, 12.0, -2.0)]
    got = GraphWire(0.05).contacts(cs, 1.0)
    for a, b in zip(got, cs):
        assert a.stamp == b.stamp
        assert a.rng == pytest.approx(b.rng, rel=1e-15)
        assert a.rel_bearing == pytest.approx(b.rel_bearing, abs=1e-15)
    assert GraphWire(0.05).contacts([], 1.0) == []


def test_tf_codec_matches_rclpy():
    from rclpy.serialization import deserialize_message
    from tf2_msgs.msg import TFMessage
    buf = C.encode_tf(3_250_000_000, [('map', 'auv3/base_link', 12.5, -4.0, 2.9),
                                      ('map', 'target', -1.0, 0.5, -0.3)])
    msg = deserialize_message(buf, TFMessage)
    assert [(t.header.frame_id, t.child_frame_id) for t in msg.transforms] == [
        ('map', 'auv3/base_link'), ('map', 'target')]
    t = msg.transforms[0]
    assert (t.header.stamp.sec, t.header.stamp.nanosec) == (3, 250_000_000)
    assert (t.transform.translation.x, t.transform.translation.y,
            t.transform.translation.z) == (12.5, -4.0, 0.0)
    r = t.transform.rotation
    assert C.quat_to_yaw(r.z, r.w) == pytest.approx(2.9, abs=1e-15) and r.x == r.y == 0.0
    assert deserialize_message(C.encode_tf(0, []), TFMessage).transforms == []


def test_formation_markers():
    from visualization_msgs.msg import Marker
    from formation_planner.markers import formation_markers
    from formation_planner.planner import FormationPlanner, PlannerConfig
    p = FormationPlanner(PlannerConfig(), 1)
    out = p.step(0.0, [1.5, 0, 0, 0.0, -10.0, 1.57], [], {})
    ma = formation_markers(1, 50_000_000, [1.5, 0, 0, 0.0, -10.0, 1.57], out)
    kinds = [m.type for m in ma.markers]
    assert kinds == [Marker.SPHERE, Marker.LINE_STRIP, Marker.TEXT_VIEW_FACING, Marker.CYLINDER]
    assert all(m.header.frame_id == 'map' and m.ns == 'auv1' for m in ma.markers)
    assert ma.markers[0].pose.position.x == out.x_ref[3]
    assert ma.markers[3].action == Marker.DELETE          # no target estimate yet
    assert 'auv1 slot' in ma.markers[2].text
