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

"""Integral line-of-sight guidance (formation_planner.guidance) and its planner hook."""

import math

from formation_planner.geometry import contact_from_target, lookahead_heading
from formation_planner.guidance import (cross_track_error, GuidanceConfig, ILOS,
                                        validate_guidance)
from formation_planner.planner import Contact, FormationPlanner, PlannerConfig
import numpy as np
from numpy.testing import assert_allclose
import pytest

ILOS_ON = GuidanceConfig(law='ilos', kappa=1.0, band=math.inf)


def test_cross_track_error_is_positive_to_port():
    assert_allclose(cross_track_error(0.0, 2.0, 5.0, 0.0, 0.0), 2.0)        # path along +X
    assert_allclose(cross_track_error(-3.0, 0.0, 0.0, 0.0, math.pi / 2), 3.0)  # along +Y
    assert_allclose(cross_track_error(1.0, 1.0, 0.0, 0.0, math.pi / 4), 0.0, atol=1e-15)


def test_lookahead_law_leaves_the_aim_point_alone():
    g = ILOS(GuidanceConfig())
    for t in (0.0, 0.1, 0.2):
        assert g.aim(t, 'k', 0.0, 3.0, 7.0, 1.0, 0.4, 10.0) == (7.0, 1.0)
    assert g.y_int == 0.0


def test_integral_update_is_borhaugs_ilos():
    """
    The integral update is Borhaug's ILOS; the aim shifts to starboard for a port offset.

    y_int[k+1] = y_int[k] + dt Delta y_e / (Delta^2 + (y_e + kappa y_int)^2); the aim
    moves kappa y_int to starboard of the path for a vehicle to port of it.
    """
    g = ILOS(GuidanceConfig(law='ilos', kappa=0.5, band=math.inf))
    D = 10.0
    assert g.aim(0.0, 'k', 0.0, 2.0, 5.0, 0.0, 0.0, D) == (5.0, 0.0)   # y_int = 0 at first
    rate0 = D * 2.0 / (D * D + 2.0 ** 2)
    ax, ay = g.aim(0.1, 'k', 0.0, 2.0, 5.0, 0.0, 0.0, D)
    assert_allclose(g.y_int, 0.1 * rate0, rtol=1e-15)
    assert_allclose((ax, ay), (5.0, -0.5 * 0.1 * rate0), rtol=1e-15)
    rate1 = D * 2.0 / (D * D + (2.0 + 0.5 * g.y_int) ** 2)
    y1 = g.y_int
    g.aim(0.3, 'k', 0.0, 2.0, 5.0, 0.0, 0.0, D)
    assert_allclose(g.y_int, y1 + 0.2 * rate1, rtol=1e-15)
    g.aim(0.4, 'other path', 0.0, 2.0, 5.0, 0.0, 0.0, D)                  # new path: reset
    assert g.y_int == 0.0


def test_band_and_bound():
    g = ILOS(GuidanceConfig(law='ilos', kappa=1.0, band=1.0))
    g.aim(0.0, 'k', 0.0, 3.0, 0.0, 0.0, 0.0, 10.0)
    g.aim(1.0, 'k', 0.0, 3.0, 0.0, 0.0, 0.0, 10.0)
    assert g.y_int == 0.0                                  # 3 m off: outside the band
    g = ILOS(GuidanceConfig(law='ilos', kappa=1.0, band=math.inf,
                            max_correction=math.radians(10.0)))
    for k in range(2000):
        g.aim(0.1 * k, 'k', 0.0, 0.5, 0.0, 0.0, 0.0, 10.0)
    assert_allclose(math.atan(g.y_int * 1.0 / 10.0), math.radians(10.0), rtol=1e-12)


def _kinematic_run(guide: ILOS, U=1.5, Vc=0.3, D=15.0, dt=0.1, t_end=600.0):
    """
    Run a vehicle that steers exactly the law's heading; return its final cross-track error.

    The vehicle moves at speed U through a current Vc across a path along +X.
    """
    x, y = 0.0, 5.0
    for k in range(int(t_end / dt)):
        ax, ay = guide.aim(k * dt, 'k', x, y, x, 0.0, 0.0, D)     # path point abeam
        psi = lookahead_heading(x, y, ax, ay, 0.0, D)
        x += dt * U * math.cos(psi)
        y += dt * (U * math.sin(psi) + Vc)
    return y


def test_plain_los_leaves_the_textbook_offset_and_ilos_removes_it():
    """
    Plain LOS leaves the textbook offset in a cross current; ILOS removes it.

    LOS in a cross current V_c settles at y = Delta V_c / sqrt(U^2 - V_c^2) (3.062 m for
    U = 1.5, V_c = 0.3, Delta = 15 m); ILOS drives it to zero (Borhaug et al. 2008).
    """
    y_los = _kinematic_run(ILOS(GuidanceConfig()))
    assert_allclose(y_los, 15.0 * 0.3 / math.sqrt(1.5 ** 2 - 0.3 ** 2), rtol=1e-6)
    y_ilos = _kinematic_run(ILOS(GuidanceConfig(law='ilos', kappa=0.4, band=math.inf)))
    assert abs(y_ilos) < 1e-3


@pytest.mark.parametrize('kw, msg', [
    ({'law': 'alos'}, r"planner.guidance.law: expected one of \['lookahead', 'ilos'\]"),
    ({'kappa': 0.0}, r'planner.guidance.kappa: expected a finite number > 0'),
    ({'max_correction': 2.0}, r'planner.guidance.max_correction: expected < pi/2 rad'),
    ({'band': -1.0}, r'planner.guidance.band: expected a number > 0'),
])
def test_bad_guidance_configs(kw, msg):
    with pytest.raises(ValueError, match=msg):
        validate_guidance(GuidanceConfig(**kw))
    with pytest.raises(ValueError, match=msg):
        FormationPlanner(PlannerConfig(guidance=GuidanceConfig(**kw)), 0)


def test_planner_hook_wing_and_lead():
    """
    ILOS turns the lead and a wing (0.4 m to port) to starboard; the lookahead law does not.

    The target on +X at 1.5 m/s along y = 0; the lead 0.4 m to port of the target's track,
    the wing 0.4 m to port of its slot line (10 m to port of the lead): with ILOS their
    headings turn to starboard step by step, by the integral's shift; with the lookahead
    law they do not; at the first step the two laws agree bit for bit (the lead's path, the
    target's track, is known from the second contact on).
    """
    outs = {}
    for law in ('lookahead', 'ilos'):
        g = GuidanceConfig(law=law, kappa=1.0, band=math.inf)
        cfg = PlannerConfig(n_vehicles=3, L=15.0, lookahead=15.0, guidance=g)
        lead, wing = FormationPlanner(cfg, 0), FormationPlanner(cfg, 1)
        hs = []
        for k in range(4):
            t = 0.1 * k
            xt = 100.0 + 1.5 * t
            xl = np.array([1.5, 0, 0, 85.0 + 1.5 * t, 0.4, 0.0])
            xw = np.array([1.5, 0, 0, 85.0 + 1.5 * t, 10.8, 0.0])
            rng, rel = contact_from_target(xl[3], xl[4], xl[5], xt, 0.0)
            ol = lead.step(t, xl, [Contact(t, rng, rel)], {})
            ow = wing.step(t, xw, [], {0: ol.broadcast})
            assert ol.mode == ow.mode == 'track'
            hs.append((ol.x_ref[5], ow.x_ref[5]))
        outs[law] = np.array(hs)
    la, il = outs['lookahead'], outs['ilos']
    assert_allclose(il[0], la[0], rtol=0, atol=0)       # y_int = 0 at the first step
    assert il[1, 0] == la[1, 0]        # the lead's path (the target's heading) from step 1
    assert np.all(np.diff(il[1:, 1]) < 0.0) and np.all(np.diff(il[1:, 0]) < 0.0)
    assert np.all(il[2:] < la[2:]) and il[1, 1] < la[1, 1]
