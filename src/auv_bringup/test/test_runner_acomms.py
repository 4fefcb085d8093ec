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
Runner with acoustic links and vehicle losses (issue 5): the formation keeps tracking.

Every run is scenario 1 (150 s, ~0.3-0.5 s each).  Bounds: TOL = 0.5 m, as the perfect-link
runner tests (spacing within 0.5 m of W, lead range within 0.5 m of L).
"""

from auv_analysis.metrics import compute_metrics
from auv_bringup import runner
from auv_bringup.scenario import load_scenario
import numpy as np
import pytest

TOL = 0.5
L, W = 15.0, 10.0
LOSSY = {'acomms': {'enabled': True, 'loss_prob': 0.3, 'modem_latency': 2.0},
         'peers': {'stale_timeout': 3.0}}
OLD_KEYS = {'n_vehicles', 'duration_s', 'dt_s', 'L_m', 'W_m', 'mode_switch_time_s',
            'all_tracking_at_end', 'lead_index_final', 'lead_range_steady_m',
            'lead_range_error_steady_m', 'lead_range_final_m', 'lead_range_settling_time_s',
            'spacing', 'vehicles'}


def run(**overrides):
    r = runner.run(load_scenario('scenario1', overrides=overrides))
    return r, compute_metrics(r.histories, links=r.links)


@pytest.fixture(scope='module')
def runs():
    return {
        'perfect': run(),
        'lead': run(failures=[{'vehicle': 0, 't': 60.0}]),
        'wing': run(failures=[{'vehicle': 1, 't': 60.0}]),
        'wing_index': run(failures=[{'vehicle': 1, 't': 60.0}], peers={'slot_policy': 'index'}),
        'lossy': run(**LOSSY),
        'rejoin': run(failures=[{'vehicle': 0, 't': 60.0, 'rejoin': 70.0}]),
    }


def last_seconds(h, seconds=10.0):
    return h.t >= h.t[-1] - seconds


# -- perfect links: exactly the behaviour without a channel ----------------------------------
def test_disabled_channel_ignores_its_impairments_bit_for_bit(runs):
    r0, _ = runs['perfect']
    r1, _ = run(acomms={'enabled': False, 'loss_prob': 0.9, 'modem_latency': 5.0,
                        'min_interval': 3.2, 'max_bytes': 8})
    assert np.array_equal(r0.histories.x, r1.histories.x)
    assert np.array_equal(r0.histories.tau, r1.histories.tau)


def test_ideal_enabled_channel_equals_perfect_links(runs):
    """Range / 1500 m/s is < dt at formation ranges: delivery at the next step, as perfect."""
    r0, _ = runs['perfect']
    r1, m1 = run(acomms={'enabled': True})
    assert np.array_equal(r0.histories.x, r1.histories.x)
    tot = m1['links']['total']
    assert tot['delivered'] == tot['sent'] == 6 * 2999
    assert tot['mean_age_s'] == pytest.approx(0.05)


def test_metrics_keep_their_keys_and_add_links_and_formation(runs):
    r, m = runs['perfect']
    assert set(m) == OLD_KEYS | {'links', 'formation', 'target_frame'}
    plain = compute_metrics(r.histories)             # no counters given: no 'links'
    assert set(plain) == OLD_KEYS | {'formation', 'target_frame'}
    assert plain['vehicles'] == m['vehicles'] and plain['spacing'] == m['spacing']
    assert set(m['links']['per_link']) == {'1->0', '2->0', '0->1', '2->1', '0->2', '1->2'}
    assert m['formation']['changes'] == [] and m['formation']['alive_final'] == [0, 1, 2]
    assert m['formation']['spacing_error_max_steady_m'] < 0.1
    assert np.all(r.histories.alive) and np.all(r.leads == 0)


# -- the lead is lost --------------------------------------------------------------------------
def test_lead_lost_the_two_others_reform_and_track(runs):
    r, m = runs['lead']
    h = r.histories
    assert not np.any(h.alive[h.t >= 60.0 - 1e-9, 0]) and np.all(h.alive[:, 1:])
    # last heard with stamp 59.9 s; lost once its age exceeds 6 s: new lead 1 at t = 66.0 s
    k1 = int(np.argmax(h.lead == 1))
    assert h.t[k1] == pytest.approx(66.0)
    assert np.all(h.lead[k1:] == 1) and np.all(r.leads[k1:, 1:] == 1)
    f = m['formation']
    assert f['alive_final'] == [1, 2] and m['lead_index_final'] == 1
    sel = last_seconds(h)
    d12 = np.linalg.norm(h.x[sel, 1, 3:5] - h.x[sel, 2, 3:5], axis=1)
    rng1 = np.linalg.norm(h.target[sel, :2] - h.x[sel, 1, 3:5], axis=1)
    assert np.all(np.abs(d12 - W) < TOL), d12
    assert np.all(np.abs(rng1 - L) < TOL), rng1
    assert abs(f['lead_range_error_final_m']) < TOL and f['spacing_error_max_final_m'] < TOL
    (c,) = f['changes']
    assert (c['t_s'], c['down'], c['lead_before'], c['lead_after']) == (60.0, [0], 0, 1)
    # measured 29.5 s (6 s of it detecting): the new lead, a wing 10 m off the target's
    # track, pursues its line of sight back onto the track (eq 8.3)
    assert 6.0 < c['reform_time_s'] < 35.0
    lead = m['target_frame']['lead']
    assert abs(lead['cross_offset_final_m']) < TOL and abs(lead['along_offset_final_m'] + L) < TOL
    # 'nearest': 1 moves to the centre, 2 keeps its starboard slot (no crossing)
    assert tuple(r.slot_offset[-1, 1]) == (0.0, 0.0)
    assert tuple(r.slot_offset[-1, 2]) == (0.0, -W)
    # a down vehicle's own figures stop at its failure
    v0 = m['vehicles'][0]
    err = np.linalg.norm(h.x[1199, 0, 3:5] - h.x_ref[1199, 0, 3:5])
    assert v0['range_error_final_m'] == pytest.approx(err)
    assert any('lead 0 stale' in e for _, _, e in r.events)


# -- a wing is lost ----------------------------------------------------------------------------
def test_wing_lost_lead_and_other_wing_keep_the_formation(runs):
    r, m = runs['wing']
    h = r.histories
    assert np.all(h.lead == 0)
    sel = last_seconds(h)
    d02 = np.linalg.norm(h.x[sel, 0, 3:5] - h.x[sel, 2, 3:5], axis=1)
    assert np.all(np.abs(d02 - W) < TOL)
    assert abs(m['lead_range_steady_m'] - L) < TOL
    (c,) = m['formation']['changes']
    assert c['down'] == [1] and c['lead_after'] == 0
    assert c['reform_time_s'] == 0.0                 # 'nearest': nobody has to move
    assert tuple(r.slot_offset[-1, 2]) == (0.0, -W)


def test_wing_lost_with_index_policy_the_other_wing_crosses_over(runs):
    r, m = runs['wing_index']
    h = r.histories
    assert tuple(r.slot_offset[-1, 2]) == (0.0, W)   # thesis rule: slot 1 (port)
    (c,) = m['formation']['changes']
    assert 6.0 < c['reform_time_s'] < 30.0           # measured 16.9 s: 20 m across
    sel = last_seconds(h)
    d02 = np.linalg.norm(h.x[sel, 0, 3:5] - h.x[sel, 2, 3:5], axis=1)
    assert np.all(np.abs(d02 - W) < TOL)


def test_lost_vehicle_rejoins_and_takes_the_lead_back(runs):
    r, m = runs['rejoin']
    h = r.histories
    k_back = int(np.argmax(h.t >= 70.0 - 1e-9))
    assert h.alive[k_back, 0] and not h.alive[k_back - 1, 0]
    assert h.lead[k_back - 1] == 1 and np.all(h.lead[k_back + 1:] == 0)
    f = m['formation']
    assert [c['back'] for c in f['changes']] == [[], [0]]
    assert f['changes'][1]['reform_time_s'] < 20.0   # measured 7.2 s
    assert f['alive_final'] == [0, 1, 2] and m['all_tracking_at_end']
    for s in m['spacing'].values():
        assert abs(s['steady_m'] - W) < TOL
    assert abs(m['lead_range_steady_m'] - L) < TOL


def test_a_frozen_vehicle_stays_put():
    r, _ = run(failures=[{'vehicle': 2, 't': 30.0, 'motion': 'freeze'}], time={'duration': 40.0})
    h = r.histories
    k = int(np.argmax(h.t >= 30.0 - 1e-9))
    assert np.all(h.x[k:, 2] == h.x[k, 2]) and np.all(h.tau[k:, 2] == 0.0)


# -- 30 % loss and 2 s latency -------------------------------------------------------------------
def test_lossy_links_still_track(runs):
    (_, m0), (r, m) = runs['perfect'], runs['lossy']
    assert m['all_tracking_at_end']
    assert abs(m['lead_range_steady_m'] - L) < TOL
    for pair, s in m['spacing'].items():
        assert abs(s['steady_m'] - W) < TOL, pair
    assert m['formation']['changes'] == [] and np.all(r.leads == 0)   # nobody falsely lost
    # against the perfect-link run: steady state unchanged within 2 cm, transient worse
    assert abs(m['lead_range_error_steady_m'] - m0['lead_range_error_steady_m']) < 0.02
    assert abs(m['formation']['spacing_error_max_steady_m']
               - m0['formation']['spacing_error_max_steady_m']) < 0.02
    assert m['formation']['spacing_error_max_after_switch_m'] > \
        m0['formation']['spacing_error_max_after_switch_m']
    # the wings learn of the detection ~2.1-2.2 s later (latency + one step)
    sw0 = [v['mode_switch_time_s'] for v in m0['vehicles']]
    sw = [v['mode_switch_time_s'] for v in m['vehicles']]
    assert sw[0] == sw0[0]
    for i in (1, 2):
        assert 2.0 <= sw[i] - sw0[i] <= 2.35
    tot = m['links']['total']
    n = tot['sent']
    assert n == 6 * 2999 and abs(tot['dropped']['loss'] - 0.3 * n) < 4 * np.sqrt(n * 0.21)
    assert tot['mean_age_s'] == pytest.approx(2.05) and tot['max_age_s'] < 2.05 + 1e-6  # 2 s + dt


# -- sparse detections: the estimate coasts and reports its uncertainty ----------------------
def test_sparse_detections_coast_and_report_uncertainty():
    r, m = run(estimator={'method': 'kalman'},
               sonar={'ping_interval': 20, 'p_detect': 0.5, 'range_noise_std': 0.5,
                      'bearing_noise_std_deg': 1.0})
    assert m['all_tracking_at_end'] and abs(m['lead_range_steady_m'] - L) < TOL
    assert m['formation']['spacing_error_max_steady_m'] < TOL
    std = r.target_std[:, 0]
    k = np.arange(len(std))
    ok = ~np.isnan(std[1:]) & ~np.isnan(std[:-1])
    drops = k[1:][ok & (std[1:] < std[:-1] - 1e-12)]
    assert len(drops) > 10
    # it shrinks only at a ping (own contact) or the step after (a peer's relayed contact)
    assert {int(d) % 20 for d in drops} <= {0, 1}
    # between pings it grows: coasting at constant velocity with process noise
    grow = ok & (k[1:] % 20 > 1)
    assert np.all(std[1:][grow] >= std[:-1][grow])
    assert np.nanmax(std[k > 300]) < 3.0
