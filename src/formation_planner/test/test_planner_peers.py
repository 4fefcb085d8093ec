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

"""Lost and late vehicles: ages, stale lead extrapolated, lost lead/wing re-formed, rejoin."""

import math

from formation_planner.estimator import TargetEstimate
from formation_planner.formation import line_abreast, reform_slots, search_triangle
from formation_planner.planner import FormationPlanner, PeerMessage, PlannerConfig
import numpy as np
from numpy.testing import assert_allclose
import pytest

D = math.radians
W = 10.0


def make_cfg(**kw):
    base = {'n_vehicles': 3, 'L': 15.0, 'track_spacing': W, 'search_along': 10.0,
            'search_cross': 8.0, 'search_heading': D(90), 'search_speed': 1.5,
            'search_origin': (0.0, 0.0),
            'stale_timeout': 2.0, 'peer_timeout': 6.0, 'startup_grace': 6.0}
    base.update(kw)
    return PlannerConfig(**base)


def msg(j, stamp, X, Y, psi=D(90), u=1.5, mode='search', target=None):
    return PeerMessage(j, stamp, np.array([u, 0.0, 0.0, X, Y, psi]), mode, target)


def state(X, Y, psi=D(90), u=1.5):
    return np.array([u, 0.0, 0.0, X, Y, psi])


def lead_pos(stamp, t, X=0.0, Y0=0.0):
    """Lead heading north at 1.5 m/s, at (X, Y0 + 1.5 stamp) at ``stamp``, seen at t."""
    return X, Y0 + 1.5 * stamp + 1.5 * (t - stamp)


# -- reform_slots ------------------------------------------------------------------------
@pytest.mark.parametrize('alive, index_exp, nearest_exp', [
    ([0, 1, 2], {0: (0, False), 1: (1, False), 2: (2, False)},
     {0: (0, False), 1: (1, False), 2: (2, False)}),
    ([1, 2], {1: (0, False), 2: (1, False)}, {1: (0, False), 2: (1, True)}),
    ([0, 2], {0: (0, False), 2: (1, False)}, {0: (0, False), 2: (1, True)}),
    ([0, 1], {0: (0, False), 1: (1, False)}, {0: (0, False), 1: (1, False)}),
    ([2], {2: (0, False)}, {2: (0, False)}),
])
def test_reform_slots_line_abreast_of_three(alive, index_exp, nearest_exp):
    f = line_abreast(3, W)
    assert reform_slots(f, alive, 'index') == index_exp
    assert reform_slots(f, alive, 'nearest') == nearest_exp


def test_reform_slots_nearest_keeps_survivors_on_their_side():
    # 5 abreast: -2W(4) -W(2) 0(0) +W(1) +2W(3); lose 0: 1 to the centre, the rest close up
    f = line_abreast(5, W)
    got = reform_slots(f, [1, 2, 3, 4], 'nearest')
    cross = {i: (-1 if m else 1) * f.slots[k][1] for i, (k, m) in got.items()}
    assert cross == {1: 0.0, 3: W, 2: -W, 4: -2 * W}
    # the triangle: losing the lead, the starboard wing stays to starboard of the new lead
    t = search_triangle(3, 10.0, 8.0)
    k, m = reform_slots(t, [1, 2], 'nearest')[2]
    assert (k, m) == (1, True) and t.slots[k] == (-10.0, 8.0)      # -> (-10, -8)


def test_reform_slots_errors():
    with pytest.raises(ValueError, match="policy.*found 'best'"):
        reform_slots(line_abreast(3, W), [0, 1], 'best')
    with pytest.raises(ValueError, match="'track'.*at least 3.*found 2"):
        reform_slots(line_abreast(2, W), [0, 1, 2], 'nearest')


# -- configuration -----------------------------------------------------------------------
@pytest.mark.parametrize('kw, match', [
    ({'stale_timeout': 7.0}, r'stale_timeout: expected <= peer_timeout \(6.0 s\), found 7.0'),
    ({'stale_timeout': 0.0}, 'stale_timeout.*> 0.*found 0.0'),
    ({'slot_policy': 'random'}, "slot_policy.*found 'random'"),
])
def test_config_errors(kw, match):
    with pytest.raises(ValueError, match=match):
        FormationPlanner(make_cfg(**kw), 0)


# -- a wing whose lead goes silent -------------------------------------------------------
def silent_lead_run(policy, t_end, t_silent=1.0):
    """
    Run vehicle 2's planner with a silent lead; return its outputs by step.

    Vehicle 0 (lead, x = 0) is last heard with stamp t_silent; vehicle 1 (x = -8, 10 m
    behind the lead's line) keeps talking.
    """
    p = FormationPlanner(make_cfg(slot_policy=policy), 2)
    outs = {}
    last0 = None
    for k in range(0, int(round(t_end / 0.1)) + 1):
        t = k * 0.1
        peers = {}
        if k > 0:
            s = (k - 1) * 0.1
            if s <= t_silent + 1e-9:
                last0 = msg(0, s, *lead_pos(s, s))
            peers[0] = last0
            peers[1] = msg(1, s, -8.0, 1.5 * s - 10.0)
        outs[k] = p.step(t, state(8.0, 1.5 * t - 10.0), [], peers)
    return outs


@pytest.mark.parametrize('policy, slot_after, offset_after', [
    ('index', 1, (-10.0, 8.0)), ('nearest', 1, (-10.0, -8.0))])
def test_silent_lead_is_extrapolated_then_stale_then_lost(policy, slot_after, offset_after):
    outs = silent_lead_run(policy, 7.5)
    # fresh (age 1.5 s at t = 2.5): slot 2 (-10, -8) around the extrapolated lead
    o = outs[25]
    assert (o.lead_index, o.slot, o.stale) == (0, 2, ())
    assert_allclose(o.peer_age[0], 1.5)
    lx, ly = lead_pos(1.0, 2.5)
    assert_allclose(o.x_ref[3:5], [lx + 8.0, ly - 10.0], atol=1e-9)
    # stale (2.0 < age = 2.1): still the lead, still extrapolated, flagged
    o = outs[31]
    assert (o.lead_index, o.slot, o.stale, o.alive) == (0, 2, (0,), (0, 1, 2))
    assert any(e.startswith('lead 0 stale') for e in o.events)
    lx, ly = lead_pos(1.0, 3.1)
    assert_allclose(o.x_ref[3:5], [lx + 8.0, ly - 10.0], atol=1e-9)
    assert not any('stale' in e for e in outs[32].events)       # flagged once
    # age = 6.0 at t = 7.0: still alive; 6.1 at t = 7.1: lost, 1 leads, 2 re-forms
    assert outs[70].lead_index == 0 and outs[70].alive == (0, 1, 2)
    o = outs[71]
    assert (o.lead_index, o.slot, o.alive) == (1, slot_after, (1, 2))
    assert o.slot_offset == offset_after
    assert any(e.startswith('lead 0 lost') for e in o.events) and 'lead 0 -> 1' in o.events
    # the new slot around vehicle 1 (heard at 7.0, extrapolated by 0.1 s), heading north:
    # along a -> a m north, cross c -> c m west
    a, c = offset_after
    assert_allclose(o.x_ref[3:5], [-8.0 - c, 1.5 * 7.1 - 10.0 + a], atol=1e-9)


def test_lost_lead_rejoins_with_a_fresh_message():
    p = FormationPlanner(make_cfg(slot_policy='nearest'), 2)
    p.step(1.0, state(8, -8.5), [], {0: msg(0, 0.9, 0, 1.35), 1: msg(1, 0.9, -8, -8.65)})
    o = p.step(7.0, state(8, 0.5), [], {0: msg(0, 0.9, 0, 1.35), 1: msg(1, 6.9, -8, 0.35)})
    assert o.lead_index == 1 and o.alive == (1, 2)
    o = p.step(7.1, state(8, 0.65), [], {0: msg(0, 7.0, 0, 10.5), 1: msg(1, 7.0, -8, 0.5)})
    assert (o.lead_index, o.slot, o.slot_offset, o.alive) == (0, 2, (-10.0, -8.0), (0, 1, 2))
    assert any(e.startswith('lead 0 rejoined') for e in o.events) and 'lead 1 -> 0' in o.events
    assert_allclose(o.x_ref[3:5], [8.0, 10.5 + 0.15 - 10.0], atol=1e-9)


@pytest.mark.parametrize('policy, offset', [('index', (-10.0, 8.0)), ('nearest', (-10.0, -8.0))])
def test_lost_wing_reassigns_the_slots(policy, offset):
    p = FormationPlanner(make_cfg(slot_policy=policy), 2)
    o = p.step(1.0, state(8, -8.5), [], {0: msg(0, 0.9, 0, 1.35), 1: msg(1, 0.9, -8, -8.65)})
    assert (o.slot, o.slot_offset) == (2, (-10.0, -8.0))
    o = p.step(7.0, state(8, 0.5), [], {0: msg(0, 6.9, 0, 10.35), 1: msg(1, 0.9, -8, -8.65)})
    assert o.alive == (0, 2) and o.lead_index == 0
    assert any(e.startswith('vehicle 1 lost') for e in o.events)
    assert (o.slot, o.slot_offset) == (1, offset)
    a, c = offset
    assert_allclose(o.x_ref[3:5], [0.0 - c, 10.5 + a], atol=1e-9)


def test_wing_disappearing_from_peers_is_lost_at_once():
    """
    A caller that drops a vehicle's entry makes it lost immediately, as before.

    (The perfect-link runner before channels did so; thesis behaviour kept.)
    """
    p = FormationPlanner(make_cfg(), 0)
    p.step(1.0, state(0, 0), [], {1: msg(1, 0.9, -8, -10), 2: msg(2, 0.9, 8, -10)})
    o = p.step(1.1, state(0, 0), [], {2: msg(2, 1.0, 8, -10)})
    assert o.alive == (0, 2) and any(e.startswith('vehicle 1 lost') for e in o.events)


def test_track_mode_lead_loss_reforms_line_abreast_of_two():
    """
    Track mode: after the lead is lost, vehicle 2 takes W abeam of vehicle 1.

    On its own (starboard) side with 'nearest', perpendicular to the target heading.
    """
    h = D(60)
    tgt = TargetEstimate(9.9, 110.0, 240.0, h, 1.2, None)
    for policy, side in (('index', +1.0), ('nearest', -1.0)):
        p = FormationPlanner(make_cfg(slot_policy=policy), 2)
        lead = msg(0, 3.0, 100.0, 200.0, psi=h, u=0.0, mode='track', target=tgt)
        w1 = msg(1, 9.9, 90.0, 205.0, psi=h, u=0.0, mode='track', target=tgt)
        o = p.step(10.0, state(105, 195), [], {0: lead, 1: w1})
        assert o.lead_index == 1 and o.alive == (1, 2)
        xt = 110.0 + 1.2 * math.cos(h) * 0.1
        yt = 240.0 + 1.2 * math.sin(h) * 0.1
        exp = [90.0 - side * W * math.sin(h), 205.0 + side * W * math.cos(h)]
        assert_allclose(o.x_ref[3:5], exp, atol=1e-9)
        assert_allclose(o.x_ref[5], math.atan2(yt - 205.0, xt - 90.0))


def test_startup_grace_covers_a_latency_channel():
    """
    Over a 2 s channel nobody is heard during the first 2 s.

    With the grace every vehicle keeps the roster's lead instead of taking itself for the
    lead.
    """
    p = FormationPlanner(make_cfg(), 1)
    for k in range(21):
        o = p.step(k * 0.1, state(-8, -10), [], {})
        assert (o.lead_index, o.slot) == (0, 1)
    o = p.step(6.1, state(-8, -10), [], {})       # grace over, 0 never heard: alone
    assert o.lead_index == 1


def test_alive_view_is_deterministic_and_order_free():
    peers = {2: msg(2, 4.0, 8, -10), 0: msg(0, 0.5, 0, 0), 1: msg(1, 4.95, -8, -10)}
    a = FormationPlanner(make_cfg(), 1)
    b = FormationPlanner(make_cfg(), 1)
    oa = a.step(5.0, state(-8, -10), [], peers)
    ob = b.step(5.0, state(-8, -10), [], dict(reversed(list(peers.items()))))
    assert oa.alive == ob.alive == (0, 1, 2)
    assert oa.stale == ob.stale == (0,)
    assert oa.peer_age == pytest.approx({0: 4.5, 2: 1.0})
    assert np.array_equal(oa.x_ref, ob.x_ref) and oa.events == ob.events
