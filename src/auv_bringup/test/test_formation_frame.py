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
Where the formation sits in the target's frame (runner): scenarios 1-3, as the thesis puts it.

The lead ends L behind the target *on its track* (eq 8.3: its heading is its line of sight),
the wings abreast at +-W; the steady errors are the seed law's structural lag and nothing
else.  The lead's along error is the thrust balance of the printed gain: at steady speed
the position feedback along the track, ``(K[0,3:5] . (cos h, sin h) + 5) e``, must carry the
drag 1.62 Vt^2; a wing, anchored on the lead's actual position, lags twice that.
"""

import math

from auv_analysis.metrics import (
    compute_metrics, formation_errors, Histories, rudder_sign_flips, target_frame)
from auv_bringup import runner
from auv_bringup.scenario import load_scenario
from auv_lq_controller.lq import PRINTED_K
import numpy as np
from numpy.testing import assert_allclose
import pytest

L, W, VT = 15.0, 10.0, 1.5
FINAL_HEADING = {'scenario1': 60.0, 'scenario2': 90.0, 'scenario3': 0.0}


@pytest.fixture(scope='module', params=['scenario1', 'scenario2', 'scenario3'])
def run(request):
    r = runner.run(load_scenario(request.param))
    return request.param, r, compute_metrics(r.histories)


def lag(heading_deg: float) -> float:
    """Return the seed-law steady along-track lag in m of the printed gain on this heading."""
    h = math.radians(heading_deg)
    k = PRINTED_K[0][3] * math.cos(h) + PRINTED_K[0][4] * math.sin(h)
    return 1.62 * VT ** 2 / (k + 5.0)


def test_lead_sits_on_the_target_track_L_behind(run):
    name, _, m = run
    lead = m['target_frame']['lead']
    assert abs(lead['cross_offset_steady_m']) < 0.01, lead      # on the track
    assert lead['cross_offset_max_steady_m'] < 0.02, lead
    e = lag(FINAL_HEADING[name])
    assert_allclose(lead['along_offset_steady_m'], -L - e, atol=2e-3)
    assert_allclose(lead['along_error_steady_m'], -e, atol=2e-3)


def test_wings_sit_abreast_at_W(run):
    name, _, m = run
    e = lag(FINAL_HEADING[name])
    v = {d['index']: d for d in m['target_frame']['vehicles']}
    assert v[1]['slot_m'] == [0.0, W] and v[2]['slot_m'] == [0.0, -W]
    for i in (1, 2):
        assert abs(v[i]['cross_error_steady_m']) < 0.01, v[i]
        assert v[i]['cross_error_max_steady_m'] < 0.02, v[i]
        assert_allclose(v[i]['along_error_steady_m'], -2.0 * e, atol=5e-3)
    for s in m['spacing'].values():
        assert abs(s['steady_error_m']) < 0.01


def test_no_bang_bang_rudder_in_the_default_runs(run):
    """
    At 20 Hz (the scenarios' dt) the printed gain's rudder does not chatter.

    It does not flip between the limits; at 10 Hz it flips 40-130 times per vehicle
    (deviation 16).
    """
    name, r, m = run
    flips = [v['rudder_sat_flips'] for v in m['vehicles']]
    assert max(flips) <= 3, flips
    slow = runner.run(load_scenario(name, duration=60.0, overrides={'time': {'dt': 0.1}}))
    rm = slow.histories.rudder_max
    assert max(rudder_sign_flips(slow.histories.tau[:, i, 1], rm) for i in range(3)) > 20


def test_seed_law_sprints_as_the_thesis_clamp_allows(run):
    """
    The seed law's thrust clamp (19.845 N) holds sqrt(19.845 / 1.62) = 3.50 m/s.

    That is above Table 2.1's U_max = 2.88 m/s: kept as printed (deviation 22), the
    planner's reference never exceeds U_max.
    """
    _, r, m = run
    assert max(v['max_speed_mps'] for v in m['vehicles']) <= math.sqrt(19.845 / 1.62) + 1e-6
    assert np.all(r.histories.x_ref[:, :, 0] <= 2.88 + 1e-12)


def test_improved_law_never_exceeds_the_rated_speed():
    r = runner.run(load_scenario('scenario1', overrides={
        'controller': {'law': 'improved', 'gain_policy': 'scheduled'}}))
    m = compute_metrics(r.histories)
    assert max(v['max_speed_mps'] for v in m['vehicles']) <= 2.88 + 1e-6
    assert np.all(r.histories.tau[:, :, 0] <= 1.62 * 2.88 ** 2 + 1e-9)
    lead = m['target_frame']['lead']
    assert abs(lead['along_error_steady_m']) < 0.05 and abs(lead['cross_offset_steady_m']) < 0.05


def test_target_faster_than_the_rated_speed_is_followed_at_u_max():
    r = runner.run(load_scenario('scenario1', duration=60.0,
                                 overrides={'target': {'speed': 3.2, 'y0': 30.0}}))
    u_ref = r.histories.x_ref[:, :, 0]
    assert np.all(r.histories.mode[-1] == 1)
    assert np.max(u_ref) == pytest.approx(2.88) and np.all(u_ref[-100:] == 2.88)


def test_search_faster_than_the_rated_speed_is_refused():
    from auv_bringup.graph_params import build_configs
    sc = load_scenario('scenario1', overrides={'formation': {'search_speed': 3.0}})
    with pytest.raises(ValueError, match=r'search_speed: expected <= u_max \(2.88 m/s'):
        build_configs(sc)


# -- the metric itself, on crafted histories ------------------------------------------------

def _crafted(lead_cross: float, wing_along: float) -> Histories:
    """Target on heading 30 deg at 1.5 m/s; the formation placed by hand in its frame."""
    n = 50
    t = np.arange(n) * 0.1
    h = math.radians(30.0)
    c, s = math.cos(h), math.sin(h)
    tgt = np.zeros((n, 4))
    tgt[:, 0] = 100.0 + VT * t * c
    tgt[:, 1] = -20.0 + VT * t * s
    tgt[:, 2] = h
    tgt[:, 3] = VT
    offsets = [(-L, lead_cross), (-L + wing_along, W), (-L, -W)]
    x = np.zeros((n, 3, 6))
    for i, (a, b) in enumerate(offsets):
        x[:, i, 3] = tgt[:, 0] + a * c - b * s
        x[:, i, 4] = tgt[:, 1] + a * s + b * c
        x[:, i, 5] = h
    return Histories(t=t, x=x, tau=np.zeros((n, 3, 2)), x_ref=x.copy(), target=tgt,
                     mode=np.ones((n, 3), np.int8), lead=np.zeros(n, np.int16), L=L, W=W,
                     track_slots=np.array([[0.0, 0.0], [0.0, W], [0.0, -W]]))


def test_target_frame_shows_a_lead_off_the_track_that_range_hides():
    """
    A lead 4.2 m to the side of the target's track at range L has no range error.

    But it has a cross-track offset of 4.2 m (what the review found in scenario 1 before
    the fix).
    """
    side = 4.2
    along_needed = -math.sqrt(L ** 2 - side ** 2)        # range exactly L
    hh = _crafted(side, 0.0)
    c, s = math.cos(hh.target[0, 2]), math.sin(hh.target[0, 2])
    hh.x[:, 0, 3] = hh.target[:, 0] + along_needed * c - side * s
    hh.x[:, 0, 4] = hh.target[:, 1] + along_needed * s + side * c
    m = compute_metrics(hh)
    assert abs(m['lead_range_error_steady_m']) < 1e-9          # the range hides it
    assert_allclose(m['target_frame']['lead']['cross_offset_steady_m'], side, atol=1e-9)
    assert_allclose(m['target_frame']['lead']['along_offset_steady_m'], along_needed,
                    atol=1e-9)


def test_formation_errors_of_crafted_offsets():
    hh = _crafted(0.3, -0.7)
    along, cross = target_frame(hh)
    assert_allclose(along[:, 0], -L, atol=1e-9)
    assert_allclose(cross[:, 0], 0.3)
    ea, ec = formation_errors(hh)
    assert_allclose(ea, np.array([[0.0, -0.7, 0.0]] * len(hh.t)), atol=1e-9)
    assert_allclose(ec, np.array([[0.3, 0.0, 0.0]] * len(hh.t)), atol=1e-9)
    v = compute_metrics(hh)['target_frame']['vehicles']
    assert_allclose([v[1]['along_error_steady_m'], v[0]['cross_error_steady_m']], [-0.7, 0.3])


def test_formation_errors_undefined_in_search_mode_and_after_a_loss():
    hh = _crafted(0.0, 0.0)
    hh.mode[:10] = 0
    hh.alive = np.ones((len(hh.t), 3), bool)
    hh.alive[30:, 2] = False
    ea, ec = formation_errors(hh)
    assert np.all(np.isnan(ea[:10])) and np.all(np.isfinite(ea[10:30]))
    assert np.all(np.isnan(ea[30:]))       # index slots no longer hold after a loss


def test_rudder_sign_flips_counts_limit_to_limit_changes():
    r = math.radians(15.0)
    assert rudder_sign_flips(np.array([r, -r, r, -r]), r) == 3
    assert rudder_sign_flips(np.array([r, 0.1, 0.0, -r, -r]), r) == 1   # a turn each way
    assert rudder_sign_flips(np.array([0.1, -0.1, 0.2]), r) == 0        # never at a limit
