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

"""Known-answer tests of formation_planner.geometry (eqs 6.1-6.12, 8.1-8.6)."""

import math

from formation_planner import geometry as g
from numpy.testing import assert_allclose
import pytest

D = math.radians


@pytest.mark.parametrize('X, Y, psi, rng, rel, expected', [
    # thesis-style hand case: heading 90 deg, target 30 deg to starboard -> true 60 deg
    (0.0, 0.0, D(90), 10.0, D(30), (5.0, 10.0 * math.sqrt(3) / 2)),
    (0.0, 0.0, 0.0, 10.0, 0.0, (10.0, 0.0)),            # dead ahead
    (0.0, 0.0, 0.0, 10.0, D(90), (0.0, -10.0)),         # starboard beam (east -> south)
    (0.0, 0.0, 0.0, 10.0, D(-90), (0.0, 10.0)),         # port beam
    (1.0, 2.0, D(180), 4.0, D(-90), (1.0, -2.0)),       # phi_true = 270 deg
    (-5.0, 3.0, D(-45), 2.0, D(-45), (-3.0, 3.0)),      # phi_true = 0
])
def test_target_from_contact_hand_cases(X, Y, psi, rng, rel, expected):
    assert_allclose(g.target_from_contact(X, Y, psi, rng, rel), expected, atol=1e-12)


@pytest.mark.parametrize('psi_deg', [-179.0, -90.0, -30.0, 0.0, 45.0, 135.0, 180.0])
@pytest.mark.parametrize('bearing_deg', [-170.0, -60.0, 0.0, 20.0, 90.0, 179.0])
def test_contact_round_trip(psi_deg, bearing_deg):
    X, Y, rng = 3.0, -7.0, 42.0
    xt, yt = g.target_from_contact(X, Y, D(psi_deg), rng, D(bearing_deg))
    r2, b2 = g.contact_from_target(X, Y, D(psi_deg), xt, yt)
    assert_allclose(r2, rng, rtol=1e-12)
    assert_allclose(math.cos(b2 - D(bearing_deg)), 1.0, atol=1e-12)
    assert -math.pi < b2 <= math.pi


def test_contact_from_target_hand_case_and_wrap():
    # vehicle heading 170 deg, target at true bearing -170 deg: 20 deg to port -> -20 deg
    rng, rel = g.contact_from_target(0.0, 0.0, D(170), 10 * math.cos(D(-170)),
                                     10 * math.sin(D(-170)))
    assert_allclose([rng, rel], [10.0, D(-20)], atol=1e-12)
    assert g.contact_from_target(1.0, 1.0, 2.0, 1.0, 1.0) == (0.0, 0.0)


@pytest.mark.parametrize('rng, rel, expected', [
    (10.0, 0.0, (10.0, 0.0)),
    (10.0, D(90), (0.0, -10.0)),     # starboard = -y in FLU
    (10.0, D(-90), (0.0, 10.0)),     # port = +y
    (2.0, D(180), (-2.0, 0.0)),
])
def test_contact_to_base_link(rng, rel, expected):
    assert_allclose(g.contact_to_base_link(rng, rel), expected, atol=1e-12)
    r2, b2 = g.base_link_to_contact(*expected)
    assert_allclose([r2, math.cos(b2 - rel), math.sin(b2 - rel)], [rng, 1.0, 0.0], atol=1e-12)


def test_base_link_agrees_with_map_geometry():
    """Rotating the FLU point by psi gives the same map position as (6.1)-(6.3)."""
    X, Y, psi, rng, rel = 4.0, -2.0, D(35), 17.0, D(-62)
    bx, by = g.contact_to_base_link(rng, rel)
    xm = X + bx * math.cos(psi) - by * math.sin(psi)
    ym = Y + bx * math.sin(psi) + by * math.cos(psi)
    assert_allclose((xm, ym), g.target_from_contact(X, Y, psi, rng, rel), atol=1e-12)
    assert g.base_link_to_contact(0.0, 0.0) == (0.0, 0.0)


# lead at the origin, L = 15, |target| = 50: the reference is 35/50 of the way
@pytest.mark.parametrize('xt, yt, expected', [
    (30.0, 40.0, (21.0, 28.0, math.atan2(4, 3))),                 # quadrant I
    (-30.0, 40.0, (-21.0, 28.0, math.pi - math.atan2(4, 3))),     # II (atan would fail)
    (-30.0, -40.0, (-21.0, -28.0, -math.pi + math.atan2(4, 3))),  # III (atan would fail)
    (30.0, -40.0, (21.0, -28.0, -math.atan2(4, 3))),              # IV
    (0.0, 50.0, (0.0, 35.0, math.pi / 2)),                        # x_t == x_lead
    (-50.0, 0.0, (-35.0, 0.0, math.pi)),                          # wrap to +pi
])
def test_lead_reference_all_quadrants(xt, yt, expected):
    assert_allclose(g.lead_reference(xt, yt, 0.0, 0.0, 15.0), expected, atol=1e-12)


def test_lead_reference_offset_lead_and_standoff():
    x, y, psi = g.lead_reference(110.0, 220.0, 100.0, 200.0, 15.0)
    assert_allclose(math.hypot(110.0 - x, 220.0 - y), 15.0, rtol=1e-12)
    assert_allclose(psi, math.atan2(20.0, 10.0), atol=1e-12)
    # lead closer than L: the reference lies behind the lead on the LOS
    assert_allclose(g.lead_reference(0.0, 10.0, 0.0, 0.0, 15.0), (0.0, -5.0, math.pi / 2),
                    atol=1e-12)


@pytest.mark.parametrize('heading, along, cross, expected', [
    (0.0, 0.0, 10.0, (0.0, 10.0)),          # port of an east-going formation = north
    (D(90), 0.0, 10.0, (-10.0, 0.0)),       # port of a north-going formation = west
    (D(90), 0.0, -10.0, (10.0, 0.0)),
    (D(90), -10.0, 0.0, (0.0, -10.0)),      # behind
    (D(180), -5.0, 5.0, (5.0, -5.0)),
])
def test_slot_reference_hand_cases(heading, along, cross, expected):
    assert_allclose(g.slot_reference(0.0, 0.0, heading, along, cross), expected, atol=1e-12)


@pytest.mark.parametrize('heading_deg', [-150.0, -60.0, 0.0, 33.0, 90.0, 179.0])
def test_line_abreast_slot_is_perpendicular(heading_deg):
    h = D(heading_deg)
    ax, ay = 12.0, -3.0
    x, y = g.slot_reference(ax, ay, h, 0.0, 8.0)
    dx, dy = x - ax, y - ay
    assert_allclose(math.hypot(dx, dy), 8.0, rtol=1e-12)
    assert_allclose(dx * math.cos(h) + dy * math.sin(h), 0.0, atol=1e-12)
    # port: cross product heading x offset is positive
    assert math.cos(h) * dy - math.sin(h) * dx > 0


def test_wing_reference_reading_of_8_4_to_8_6():
    lead = (0.0, 0.0)
    target = (0.0, 50.0)
    x, y, psi = g.wing_reference(*lead, *target, D(60), 0.0, 10.0)
    assert_allclose((x, y), (-10 * math.sin(D(60)), 10 * math.cos(D(60))), atol=1e-12)
    assert_allclose(psi, math.pi / 2, atol=1e-12)        # lead's LOS, not the target heading
    x, y, psi = g.wing_reference(*lead, *target, D(60), 0.0, -10.0)
    assert_allclose((x, y), (10 * math.sin(D(60)), -10 * math.cos(D(60))), atol=1e-12)
    # unknown target heading: slot frame = LOS
    assert_allclose(g.wing_reference(*lead, *target, None, 0.0, 10.0),
                    (-10.0, 0.0, math.pi / 2), atol=1e-12)


def test_tracking_errors_6_8_to_6_11():
    ex, ey, epsi, er = g.tracking_errors(1.0, 2.0, 3.0, 4.0, 6.0, -3.0)
    assert_allclose([ex, ey, er], [3.0, 4.0, 5.0], atol=1e-12)
    assert_allclose(epsi, -6.0 + 2 * math.pi, atol=1e-12)      # wrapped
    assert_allclose(g.range_error(1.0, 2.0, 4.0, 6.0), 5.0, atol=1e-12)


def test_cte_heading_and_los_defaults():
    assert_allclose(g.cte_heading(1.0, 1.0), math.pi / 4)
    assert_allclose(g.cte_heading(-1.0, 0.0), math.pi)
    assert g.cte_heading(0.0, 0.0, default=0.7) == 0.7
    assert g.los_angle(1.0, 1.0, 1.0, 1.0, default=-0.3) == -0.3
    assert_allclose(g.los_angle(0.0, 0.0, 0.0, -2.0), -math.pi / 2)


def test_search_path_point():
    assert_allclose(g.search_path_point(5.0, -1.0, D(90), 1.5, 10.0), (5.0, 14.0), atol=1e-12)
    assert_allclose(g.search_path_point(0.0, 0.0, D(30), 2.0, 0.0), (0.0, 0.0))


@pytest.mark.parametrize('X, Y, xr, yr, heading_deg, D, expected_deg', [
    (0.0, 0.0, 0.0, 0.0, 0.0, 10.0, 0.0),        # on the reference: the formation heading
    (0.0, -10.0, 0.0, 0.0, 0.0, 10.0, 45.0),     # 10 m to starboard of it: 45 deg back
    (0.0, 10.0, -10.0, 10.0, 90.0, 10.0, 135.0),  # heading north, ref 10 m to port
    (5.0, 0.0, 0.0, 0.0, 0.0, 10.0, 0.0),        # 5 m ahead on the path: still on course
])
def test_lookahead_heading_hand_cases(X, Y, xr, yr, heading_deg, D, expected_deg):
    got = g.lookahead_heading(X, Y, xr, yr, math.radians(heading_deg), D)
    assert math.degrees(got) == pytest.approx(expected_deg, abs=1e-9)


def test_lookahead_heading_degenerate_point_returns_default():
    assert g.lookahead_heading(1.0, 2.0, 1.0, 2.0, 0.3, 0.0, default=-0.7) == -0.7
