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

"""FormationPlanner: references in search and track, leads, relays, broadcast (no loop)."""

import math

from formation_planner.estimator import Contact, EstimatorConfig, TargetEstimate
from formation_planner.formation import line_abreast
from formation_planner.geometry import contact_from_target, lead_reference
from formation_planner.planner import (
    FormationPlanner, PeerMessage, PlannerConfig, PlannerOutput, validate_planner)
import numpy as np
from numpy.testing import assert_allclose, assert_array_equal
import pytest

D = math.radians
W = 10.0


def make_cfg(**kw):
    base = {'n_vehicles': 3, 'L': 15.0, 'track_spacing': W, 'search_along': 10.0,
            'search_cross': 8.0, 'search_heading': D(90), 'search_speed': 1.5,
            'search_origin': (0.0, 0.0), 'default_target_speed': 1.3}
    base.update(kw)
    return PlannerConfig(**base)


def msg(j, stamp, X, Y, psi=D(90), u=0.0, v=0.0, mode='search', target=None):
    return PeerMessage(j, stamp, np.array([u, v, 0.0, X, Y, psi]), mode, target)


def state(X, Y, psi=D(90), u=1.5):
    return np.array([u, 0.0, 0.0, X, Y, psi])


# -- configuration -----------------------------------------------------------------------
def test_default_config_is_valid_and_builds_formations():
    cfg = validate_planner(PlannerConfig())
    assert cfg.L == 15.0 and cfg.peer_timeout == math.inf
    assert len(cfg.search_formation) == 3 and cfg.search_formation.name == 'search'
    assert cfg.track_formation.slots == ((0.0, 0.0), (0.0, 10.0), (0.0, -10.0))
    cfg5 = PlannerConfig(n_vehicles=5, track_spacing=7.0)
    assert len(cfg5.track_formation) == 5 and cfg5.track_formation.slots[4] == (0.0, -14.0)


@pytest.mark.parametrize('kwargs, match', [
    ({'n_vehicles': 0}, 'n_vehicles.*found 0'),
    ({'L': -1.0}, 'planner.L.*>= 0.*found -1.0'),
    ({'search_speed': float('nan')}, 'search_speed'),
    ({'search_heading': float('inf')}, 'search_heading'),
    ({'default_target_speed': -0.1}, 'default_target_speed'),
    ({'search_origin': (0.0, 1.0, 2.0)}, 'search_origin.*2 values.*found 3'),
    ({'peer_timeout': 0.0}, 'peer_timeout.*> 0.*found 0.0'),
    ({'startup_grace': -1.0}, 'startup_grace'),
    ({'track_formation': line_abreast(2, 5.0)}, "formation 'track'.*at least 3.*found 2"),
    ({'search_formation': 'V'}, 'search_formation.*Formation'),
    ({'estimator': EstimatorConfig(method='magic')}, 'estimator.method'),
])
def test_config_errors(kwargs, match):
    with pytest.raises(ValueError, match=match):
        validate_planner(make_cfg(**kwargs))
    with pytest.raises(ValueError, match=match):
        FormationPlanner(make_cfg(**kwargs), 0)


@pytest.mark.parametrize('index', [-1, 3, 1.0, True])
def test_index_errors(index):
    with pytest.raises(ValueError, match='index.*\\[0, 2\\]'):
        FormationPlanner(make_cfg(), index)


def test_step_input_errors():
    p = FormationPlanner(make_cfg(), 1)
    with pytest.raises(ValueError, match='state.*\\(6,\\).*\\(5,\\)'):
        p.step(0.0, np.zeros(5), [], {})
    with pytest.raises(ValueError, match='peers\\[2\\].*vehicle 2.*found index 0'):
        p.step(0.0, state(0, 0), [], {2: msg(0, 0.0, 0, 0)})
    with pytest.raises(ValueError, match='peers\\[7\\]'):
        p.step(0.0, state(0, 0), [], {7: msg(7, 0.0, 0, 0)})
    with pytest.raises(ValueError, match='PeerMessage.mode'):
        msg(0, 0.0, 0, 0, mode='hunt')
    with pytest.raises(ValueError, match='PeerMessage.state.*\\(6,\\)'):
        PeerMessage(0, 0.0, np.zeros(4), 'search', None)


# -- search mode -------------------------------------------------------------------------
def test_search_lead_follows_search_path():
    p = FormationPlanner(make_cfg(search_origin=(3.0, -2.0)), 0)
    out = p.step(10.0, state(1, 1), [], {1: msg(1, 9.9, 0, 0), 2: msg(2, 9.9, 0, 0)})
    assert isinstance(out, PlannerOutput)
    assert_allclose(out.x_ref, [1.5, 0, 0, 3.0, 13.0, D(90)], atol=1e-12)
    assert (out.mode, out.lead_index, out.slot, out.target) == ('search', 0, 0, None)


def test_search_wing_slot_around_extrapolated_lead():
    p = FormationPlanner(make_cfg(), 2)
    lead = msg(0, 4.9, 1.0, 7.0, psi=D(90), u=1.5, v=0.2)
    out = p.step(5.0, state(9, -3), [], {0: lead, 1: msg(1, 4.9, -8, -3)})
    # lead extrapolated by 0.1 s: Xdot = -v = -0.2, Ydot = u = 1.5 -> (0.98, 7.15)
    # slot 2 of the triangle is (-10, -8): 8 m east and 10 m south of the lead
    assert_allclose(out.x_ref, [1.5, 0, 0, 0.98 + 8.0, 7.15 - 10.0, D(90)], atol=1e-12)
    assert (out.lead_index, out.slot) == (0, 2)


def test_first_step_without_peers_presumes_roster_alive():
    p = FormationPlanner(make_cfg(), 1)
    out = p.step(0.0, state(-8, -10), [], {})
    # not its own lead at step 0: anchored on the lead's nominal search point (0, 0)
    assert (out.lead_index, out.slot) == (0, 1)
    assert_allclose(out.x_ref[3:], [-8.0, -10.0, D(90)], atol=1e-12)
    assert any('not heard' in e for e in out.events)
    # next step: vehicle 0 silent (grace 0) -> vehicle 1 is the lead on the search path
    out = p.step(0.1, state(-8, -10), [], {2: msg(2, 0.0, 8, -10)})
    assert (out.lead_index, out.slot) == (1, 0)
    assert_allclose(out.x_ref[3:], [0.0, 0.15, D(90)], atol=1e-12)
    assert 'lead 0 -> 1' in out.events


def test_startup_grace_keeps_unheard_vehicles_alive():
    p = FormationPlanner(make_cfg(startup_grace=1.0), 2)
    assert p.step(0.0, state(0, 0), [], {}).lead_index == 0
    assert p.step(0.5, state(0, 0), [], {1: msg(1, 0.4, 0, 0)}).lead_index == 0
    out = p.step(1.5, state(0, 0), [], {1: msg(1, 1.4, 0, 0)})
    assert (out.lead_index, out.slot) == (1, 1)


def test_lost_lead_is_replaced_by_next_index():
    p = FormationPlanner(make_cfg(), 2)
    out = p.step(2.9, state(0, 0), [], {0: msg(0, 2.8, 0, 0), 1: msg(1, 2.8, 20.0, 30.0)})
    assert (out.lead_index, out.slot) == (0, 2)
    out = p.step(3.0, state(0, 0), [], {1: msg(1, 2.9, 20.0, 30.0)})
    assert (out.lead_index, out.slot) == (1, 1)
    # slot 1 of the triangle (-10, +8) around vehicle 1 heading north: 8 m west, 10 m south
    assert_allclose(out.x_ref[3:5], [12.0, 20.0], atol=1e-12)


def test_own_index_in_peers_is_ignored():
    p = FormationPlanner(make_cfg(), 0)
    out = p.step(1.0, state(0, 0), [], {0: msg(0, 0.9, 50, 50, mode='track')})
    assert out.mode == 'search' and out.lead_index == 0


# -- track mode --------------------------------------------------------------------------
def track_peers(t_prev, target, lead_u=0.0):
    return {0: msg(0, t_prev, 100.0, 200.0, psi=D(60), u=lead_u, mode='track', target=target),
            2: msg(2, t_prev, 100.0, 190.0)}


@pytest.mark.parametrize('index, side', [(1, +1.0), (2, -1.0)])
def test_track_wing_is_W_abeam_of_lead_perpendicular_to_target_heading(index, side):
    h = D(60)
    tgt = TargetEstimate(9.9, 110.0, 240.0, h, 1.2, None)
    peers = track_peers(9.9, tgt)
    if index == 2:
        peers = {0: peers[0], 1: msg(1, 9.9, 100.0, 190.0)}
    p = FormationPlanner(make_cfg(), index)
    out = p.step(10.0, state(95, 195), [], peers)
    xt = 110.0 + 1.2 * math.cos(h) * 0.1
    yt = 240.0 + 1.2 * math.sin(h) * 0.1
    assert out.mode == 'track' and out.lead_index == 0 and out.slot == index
    assert_allclose([out.target.x, out.target.y, out.target.stamp], [xt, yt, 10.0])
    exp_x = 100.0 - side * W * math.sin(h)
    exp_y = 200.0 + side * W * math.cos(h)
    assert_allclose(out.x_ref, [1.2, 0.0, 0.0, exp_x, exp_y,
                                math.atan2(yt - 200.0, xt - 100.0)], atol=1e-12)
    off = out.x_ref[3:5] - np.array([100.0, 200.0])
    assert_allclose(np.hypot(*off), W)
    assert_allclose(off @ [math.cos(h), math.sin(h)], 0.0, atol=1e-12)   # perpendicular
    assert any('peer 0 reports track' in e for e in out.events)


def test_track_wing_extrapolates_lead_position():
    tgt = TargetEstimate(9.9, 110.0, 240.0, D(60), 1.2, None)
    p = FormationPlanner(make_cfg(), 1)
    out = p.step(10.0, state(95, 195), [], track_peers(9.9, tgt, lead_u=2.0))
    lx = 100.0 + 2.0 * math.cos(D(60)) * 0.1
    ly = 200.0 + 2.0 * math.sin(D(60)) * 0.1
    assert_allclose(out.x_ref[3:5], [lx - W * math.sin(D(60)), ly + W * math.cos(D(60))],
                    atol=1e-12)


def test_track_wing_unknown_heading_uses_los_and_default_speed():
    tgt = TargetEstimate(9.9, 100.0, 250.0, None, None, None)   # one contact so far
    p = FormationPlanner(make_cfg(), 1)
    out = p.step(10.0, state(95, 195), [], track_peers(9.9, tgt))
    # LOS from the lead (100, 200) to the target is due north: port slot is due west
    assert_allclose(out.x_ref, [1.3, 0, 0, 90.0, 200.0, D(90)], atol=1e-12)


def test_track_lead_from_own_contacts():
    cfg = make_cfg()
    p = FormationPlanner(cfg, 0)
    peers = {1: msg(1, -0.1, -8, -10), 2: msg(2, -0.1, 8, -10)}
    # the thesis-style contact: heading 90 deg, range 10 at 30 deg starboard -> (5, 8.66)
    out = p.step(0.0, state(0, 0), [Contact(0.0, 10.0, D(30))], peers)
    assert out.mode == 'track'
    assert any('own detection' in e for e in out.events)
    x, y, psi = lead_reference(5.0, 10 * math.sin(D(60)), 0.0, 0.0, 15.0)
    assert_allclose(out.x_ref, [1.3, 0, 0, x, y, psi], atol=1e-12)   # speed unknown: default
    assert_allclose([x, y, psi], [-2.5, -15 * math.sin(D(60)) + 8.660254037844386, D(60)])
    # second contact, target moved 0.12 m east in 0.1 s: u_ref = 1.2 m/s
    X1, Y1 = 0.0, 0.15
    rng, rel = contact_from_target(X1, Y1, D(90), 5.12, 10 * math.sin(D(60)))
    out = p.step(0.1, state(X1, Y1), [Contact(0.1, rng, rel)], peers)
    assert_allclose(out.x_ref[0], 1.2, rtol=1e-9)
    assert_allclose(out.target.heading, 0.0, atol=1e-9)
    x, y, psi = lead_reference(5.12, 10 * math.sin(D(60)), X1, Y1, 15.0)
    assert_allclose(out.x_ref[3:], [x, y, psi], atol=1e-9)
    # broadcast: own state and the estimate stamped with its contact time
    b = out.broadcast
    assert (b.index, b.stamp, b.mode) == (0, 0.1, 'track')
    assert_array_equal(b.state, state(X1, Y1))
    assert b.target.stamp == 0.1
    assert_allclose([b.target.x, b.target.y], [5.12, 10 * math.sin(D(60))], atol=1e-9)


def test_u_ref_keeps_last_known_speed():
    p = FormationPlanner(make_cfg(), 2)
    t1 = TargetEstimate(0.9, 50.0, 80.0, D(90), 1.1, None)
    p.step(1.0, state(0, 0), [], {0: msg(0, 0.9, 0, 0, mode='track', target=t1)})
    t2 = TargetEstimate(1.0, 50.0, 81.0, None, None, None)        # fresher, speed unknown
    out = p.step(1.1, state(0, 0), [], {0: msg(0, 1.0, 0, 0, mode='track', target=t2)})
    assert_allclose(out.x_ref[0], 1.1)


def test_freshest_estimate_wins_ties_to_lowest_index_then_own():
    p = FormationPlanner(make_cfg(), 2)
    a = TargetEstimate(0.5, 10.0, 10.0, 0.0, 1.0, None)
    b = TargetEstimate(0.7, 20.0, 20.0, 0.0, 1.0, None)
    out = p.step(1.0, state(0, 0), [], {0: msg(0, 0.9, 0, 0, target=a),
                                        1: msg(1, 0.9, 0, 0, target=b)})
    assert_allclose([out.target.x, out.target.y], [20.3, 20.0])      # b, moved 0.3 s
    assert out.broadcast.target is b                                 # relayed unchanged
    assert 'target source None -> peer 1' in out.events
    assert any('peer 0 relays a target estimate' in e for e in out.events)
    b2 = TargetEstimate(0.5, 30.0, 30.0, 0.0, 1.0, None)             # tie with a
    out = p.step(1.1, state(0, 0), [], {0: msg(0, 1.0, 0, 0, target=a),
                                        1: msg(1, 1.0, 0, 0, target=b2)})
    assert out.broadcast.target is a
    # an own contact is the freshest: own estimate
    out = p.step(1.2, state(0, 0), [Contact(1.2, 5.0, 0.0)],
                 {0: msg(0, 1.1, 0, 0, target=a)})
    assert_allclose([out.target.x, out.target.y], [0.0, 5.0], atol=1e-12)
    assert out.broadcast.target.stamp == 1.2
    assert 'target source peer 0 -> own' in out.events


def test_track_mode_without_estimate_keeps_search_reference():
    p = FormationPlanner(make_cfg(), 0)
    out = p.step(2.0, state(0, 0), [], {1: msg(1, 1.9, 0, 0, mode='track')})
    assert out.mode == 'track'
    assert_allclose(out.x_ref, [1.5, 0, 0, 0.0, 3.0, D(90)], atol=1e-12)
    assert any('without a target estimate' in e for e in out.events)
    assert out.broadcast.target is None


def test_kalman_planner_reports_covariance():
    cfg = make_cfg(estimator=EstimatorConfig(method='kalman', range_noise_std=0.5,
                                             bearing_noise_std=0.01))
    p = FormationPlanner(cfg, 0)
    for k in range(30):
        out = p.step(0.1 * k, state(0, 0), [Contact(0.1 * k, 20.0 + 0.1 * k, 0.0)], {})
    assert out.target.cov.shape == (4, 4)
    assert_allclose([out.target.speed, out.target.heading], [1.0, D(90)], atol=0.05)
    # range std 0.5 m along the LOS (north), bearing 0.01 rad * 23 m across it
    assert out.target.cov[1, 1] > out.target.cov[0, 0]
    assert out.mode == 'track'


def run_sequence():
    cfg = make_cfg()
    ps = [FormationPlanner(cfg, i) for i in range(3)]
    xs = [state(0, 0), state(-8, -10), state(8, -10)]
    target = np.array([0.0, 40.0])
    msgs, log = {}, []
    for k in range(40):
        t = 0.1 * k
        new = {}
        for i, p in enumerate(ps):
            cs = []
            rng, rel = contact_from_target(xs[i][3], xs[i][4], xs[i][5], *target)
            if rng < 45.0:
                cs = [Contact(t, rng, rel)]
            out = p.step(t, xs[i], cs, {j: m for j, m in msgs.items() if j != i})
            new[i] = out.broadcast
            log.append((out.x_ref.copy(), out.mode, tuple(out.events)))
            xs[i] = xs[i] + np.array([0, 0, 0, 0.0, 0.15, 0.0])
        msgs = new
        target = target + [0.1, 0.05]
    return log


def test_deterministic():
    a, b = run_sequence(), run_sequence()
    assert len(a) == len(b) == 120
    for (xa, ma, ea), (xb, mb, eb) in zip(a, b):
        assert_array_equal(xa, xb)
        assert (ma, ea) == (mb, eb)
    assert {m for _, m, _ in a} == {'search', 'track'}
