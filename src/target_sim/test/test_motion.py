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

"""Target motion: constant course, bounded-rate turn, waypoints; exact integration."""

import math

import numpy as np
from numpy.testing import assert_allclose
import pytest
from target_sim.motion import TargetConfig, TargetModel, validate_target

D = math.radians


def run(model, dt, n):
    hist = [model.state]
    for _ in range(n):
        hist.append(model.step(dt))
    return np.array(hist)


def test_constant_course_exact():
    m = TargetModel(TargetConfig(x0=10.0, y0=-5.0, heading0=D(60), speed=1.5))
    assert m.state == (10.0, -5.0, D(60), 1.5) and m.t == 0.0
    h = run(m, 0.1, 500)
    t = 0.1 * np.arange(501)
    assert_allclose(h[:, 0], 10.0 + 1.5 * math.cos(D(60)) * t, atol=1e-9)
    assert_allclose(h[:, 1], -5.0 + 1.5 * math.sin(D(60)) * t, atol=1e-9)
    assert_allclose(h[:, 2], D(60))
    assert_allclose(m.t, 50.0)
    assert_allclose(m.velocity, (0.75, 1.5 * math.sin(D(60))))


@pytest.mark.parametrize('h0, h2, rate_deg, t_turn, t_needed', [
    (0.0, 90.0, 5.0, 10.0, 18.0),        # left turn, 90/5 = 18 s
    (0.0, -90.0, 5.0, 10.0, 18.0),       # right turn
    (-170.0, 170.0, 2.0, 5.0, 10.0),     # shortest way crosses +-180: 20 deg, not 340
    (60.0, 30.0, 3.0, 0.0, 10.0),        # turn from the start
    (45.0, -135.0, 10.0, 2.0, 18.0),     # exact half turn: counter-clockwise
    (0.0, 90.0, 5.0, 10.05, 18.0),       # t_turn inside a step
])
def test_turn_bounded_rate_reaches_heading2_in_expected_time(h0, h2, rate_deg, t_turn,
                                                             t_needed):
    cfg = TargetConfig(heading0=D(h0), speed=2.0, mode='turn', t_turn=t_turn,
                       heading2=D(h2), max_turn_rate=D(rate_deg))
    m = TargetModel(cfg)
    dt = 0.1
    h = run(m, dt, int(round((t_turn + t_needed + 5.0) / dt)))
    t = dt * np.arange(len(h))
    psi = h[:, 2]
    dpsi = np.abs(np.angle(np.exp(1j * np.diff(psi))))
    assert np.all(dpsi <= D(rate_deg) * dt + 1e-12)                 # bounded rate
    before = t <= t_turn + 1e-9
    assert_allclose(psi[before], D(h0) if h0 != 180 else math.pi)  # holds until t_turn
    done = t >= t_turn + t_needed - 1e-9
    assert_allclose(np.cos(psi[done] - D(h2)), 1.0, atol=1e-12)      # reached and held
    almost = (t > t_turn + 1e-9) & (t < t_turn + t_needed - dt / 2)
    assert np.all(np.cos(psi[almost] - D(h2)) < 1.0 - 1e-9)           # not earlier
    # during the turn the heading is exactly h0 + sign(err) * rate * (t - t_turn)
    err = math.remainder(D(h2) - D(h0), 2 * math.pi)
    if abs(abs(err) - math.pi) < 1e-12:
        err = math.pi                                 # half turn: counter-clockwise
    turning = (t > t_turn) & (t < t_turn + t_needed)
    assert turning.sum() >= 5
    expected = D(h0) + math.copysign(D(rate_deg), err) * (t[turning] - t_turn)
    assert_allclose(np.cos(psi[turning] - expected), 1.0, atol=1e-12)
    assert_allclose(np.sin(psi[turning] - expected), 0.0, atol=1e-9)


def test_turn_follows_exact_circle_and_is_step_size_independent():
    w = D(5.0)
    V = 1.5
    cfg = TargetConfig(speed=V, mode='turn', t_turn=0.0, heading2=D(90), max_turn_rate=w)
    R = V / w
    a = TargetModel(cfg)
    run(a, 0.1, 180)                               # 18 s = the whole quarter circle
    assert_allclose(a.state[:3], (R, R, D(90)), atol=1e-9)
    b = TargetModel(cfg)
    run(b, 0.45, 40)
    assert_allclose(b.state[:3], a.state[:3], atol=1e-9)
    # a turn that ends inside a step then goes straight for the rest of it
    c = TargetModel(cfg)
    c.step(18.25)
    assert_allclose(c.state[:3], (R, R + 0.25 * V, D(90)), atol=1e-9)


def test_instantaneous_turn_with_infinite_rate():
    m = TargetModel(TargetConfig(speed=1.0, mode='turn', t_turn=1.0, heading2=D(90),
                                 max_turn_rate=math.inf))
    run(m, 0.1, 10)
    assert m.state[2] == 0.0
    m.step(0.1)
    assert_allclose(m.state[:3], (1.0, 0.1, D(90)), atol=1e-9)


def test_waypoints_visited_in_order_with_bounded_rate():
    wps = ((50.0, 0.0), (50.0, 50.0), (0.0, 50.0))
    cfg = TargetConfig(speed=2.0, mode='waypoints', waypoints=wps, waypoint_radius=3.0,
                       max_turn_rate=D(10.0))
    m = TargetModel(cfg)
    reached = {}
    prev = m.state[2]
    for k in range(1, 1500):
        m.step(0.1)
        assert abs(math.remainder(m.state[2] - prev, 2 * math.pi)) <= D(10.0) * 0.1 + 1e-12
        prev = m.state[2]
        reached.setdefault(m.waypoint_index, k)
    assert m.waypoint_index == 3
    assert reached[1] < reached[2] < reached[3]
    # each leg is ~50 m at 2 m/s, i.e. roughly 25 s apart
    assert 20.0 < 0.1 * (reached[2] - reached[1]) < 30.0
    # after the last waypoint the target holds its heading (west)
    h = run(m, 0.1, 20)
    assert_allclose(h[:, 2], h[0, 2])
    assert math.cos(h[0, 2] - math.pi) > 0.95


def test_waypoint_already_within_radius_is_skipped():
    m = TargetModel(TargetConfig(mode='waypoints', waypoints=[(1.0, 0.0), (0.0, 100.0)],
                                 waypoint_radius=2.0, max_turn_rate=math.inf))
    assert m.waypoint_index == 1
    m.step(0.1)
    assert_allclose(m.state[2], D(90))


@pytest.mark.parametrize('kwargs, match', [
    ({'mode': 'zigzag'}, "target.mode.*'zigzag'"),
    ({'speed': -1.0}, 'target.speed.*>= 0.*found -1.0'),
    ({'max_turn_rate': 0.0}, 'max_turn_rate.*> 0.*found 0.0'),
    ({'heading0': float('nan')}, 'heading0'),
    ({'waypoint_radius': 0.0}, 'waypoint_radius'),
    ({'mode': 'waypoints'}, 'waypoints.*at least 1.*found 0'),
    ({'waypoints': [(0.0, float('inf'))]}, 'waypoints\\[0\\]'),
])
def test_config_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        validate_target(TargetConfig(**kwargs))
    with pytest.raises(ValueError, match=match):
        TargetModel(TargetConfig(**kwargs))


def test_bad_waypoint_shape_and_dt():
    with pytest.raises(ValueError, match='waypoints.*pairs'):
        TargetConfig(waypoints=[(1.0, 2.0, 3.0)])
    m = TargetModel(TargetConfig())
    with pytest.raises(ValueError, match='dt.*>= 0.*found -0.1'):
        m.step(-0.1)
