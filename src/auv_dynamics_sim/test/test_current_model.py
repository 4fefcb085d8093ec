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
Ocean current in auv_dynamics_sim.model: every profile, relative-velocity form (no ROS).

* ``current`` None or (0, 0) gives today's numbers bit for bit: compared with a frozen copy of
  the seed/coupled arithmetic of ``model.py`` before the current existed (below, ``_ref_*``,
  copied verbatim from commit 9159bd5 apart from the names and the docstrings).
* A vehicle drifting with the water (zero velocity relative to it, no thrust, no rudder, no
  rotation) feels no force in any profile (MSS issue #17), and drifts exactly with it.
* With a current the dynamics of ``nu - nu_c`` are today's dynamics of ``nu_r`` plus the
  turning body-frame current ``[r v_c, -r u_c]``.
* A bad current is rejected with one line naming it.
"""

from __future__ import annotations

import math

from auv_dynamics_sim import fossen, model
import numpy as np
from numpy.testing import assert_allclose
import pytest

CUR = (0.4, -0.25)
PROFILES = ('seed', 'coupled', 'fossen')


@pytest.fixture(scope='module', params=PROFILES)
def params(request):
    return model.load_params(profile=request.param)


def _nu_c(psi, cur=CUR):
    cp, sp = math.cos(psi), math.sin(psi)
    return cur[0] * cp + cur[1] * sp, -cur[0] * sp + cur[1] * cp


# ------------------------------------------------------------------------------------------
# the frozen reference: model.py's seed/coupled arithmetic before the current (9159bd5)

def _ref_deriv_seed(u, v, r, psi, T, dr, c):
    """auvProc.m's f(x, U), term by term in its order (Python floats)."""
    (X_uu, X_vrm, X_rr, m11, Y_vv, Y_rr, Y_urm, Y_uv, Y_d, m22,
     N_vv, N_rr, N_ur, N_uv, N_d, m33) = c[:16]
    ud = (X_uu * u * abs(u) + X_vrm * v * r + X_rr * r ** 2) / m11 + T / m11
    vd = ((Y_vv * v * abs(v) + Y_rr * r * abs(r) + Y_urm * u * r + Y_uv * u * v) / m22
          + (Y_d * u ** 2 * dr) / m22)
    rd = ((N_vv * v * abs(v) + N_rr * r * abs(r) + N_ur * u * r + N_uv * u * v) / m33
          + (N_d * u ** 2 * dr) / m33)
    cp = math.cos(psi)
    sp = math.sin(psi)
    return ud, vd, rd, u * cp - v * sp, u * sp + v * cp, r


def _ref_deriv_coupled(u, v, r, psi, T, dr, c):
    """Eqs (5.18)-(5.23) with the full mass matrix (code signs), Python floats."""
    (X_uu, X_vrm, X_rr, m11, Y_vv, Y_rr, Y_urm, Y_uv, Y_d, _m22,
     N_vv, N_rr, N_ur, N_uv, N_d, _m33, i11, i12, i21, i22) = c[:20]
    ud = (X_uu * u * abs(u) + X_vrm * v * r + X_rr * r ** 2 + T) / m11
    uu = u * u
    fy = Y_vv * v * abs(v) + Y_rr * r * abs(r) + Y_urm * u * r + Y_uv * u * v + Y_d * uu * dr
    fn = N_vv * v * abs(v) + N_rr * r * abs(r) + N_ur * u * r + N_uv * u * v + N_d * uu * dr
    cp = math.cos(psi)
    sp = math.sin(psi)
    return ud, i11 * fy + i12 * fn, i21 * fy + i22 * fn, u * cp - v * sp, u * sp + v * cp, r


def _ref_as_floats(a, n, name):
    """Array-like of n numbers -> list of Python floats (fast for ndarray and lists)."""
    if type(a) is np.ndarray:
        if a.shape != (n,):
            raise ValueError(f'{name}: expected shape ({n},), found {a.shape}')
        return a.tolist()
    if len(a) != n:
        raise ValueError(f'{name}: expected {n} elements, found {len(a)}')
    return [float(e) for e in a]


def _ref_saturate(tau, c):
    thrust, rudder = _ref_as_floats(tau, 2, 'tau')
    t_max = c[20]
    r_max = c[21]
    if thrust > t_max:
        thrust = t_max
    elif thrust < 0.0:
        thrust = 0.0
    if rudder > r_max:
        rudder = r_max
    elif rudder < -r_max:
        rudder = -r_max
    return thrust, rudder


def _ref_derivatives(x, tau, params):
    c = params._coef
    u, v, r, _, _, psi = _ref_as_floats(x, 6, 'x')
    thrust, rudder = _ref_saturate(tau, c)
    f = _ref_deriv_seed if c[22] else _ref_deriv_coupled
    return np.array(f(u, v, r, psi, thrust, rudder, c))


def _ref_rk4_step(x, tau, dt, params, substeps=1):
    c = params._coef
    u, v, r, X, Y, psi = _ref_as_floats(x, 6, 'x')
    T, dr = _ref_saturate(tau, c)
    f = _ref_deriv_seed if c[22] else _ref_deriv_coupled
    h = dt / substeps
    for _ in range(substeps):
        a1, a2, a3, a4, a5, a6 = f(u, v, r, psi, T, dr, c)
        k1u = h * a1
        k1v = h * a2
        k1r = h * a3
        k1x = h * a4
        k1y = h * a5
        k1p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k1u / 2, v + k1v / 2, r + k1r / 2, psi + k1p / 2,
                                   T, dr, c)
        k2u = h * a1
        k2v = h * a2
        k2r = h * a3
        k2x = h * a4
        k2y = h * a5
        k2p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k2u / 2, v + k2v / 2, r + k2r / 2, psi + k2p / 2,
                                   T, dr, c)
        k3u = h * a1
        k3v = h * a2
        k3r = h * a3
        k3x = h * a4
        k3y = h * a5
        k3p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k3u, v + k3v, r + k3r, psi + k3p, T, dr, c)
        u = u + k1u / 6 + k2u / 3 + k3u / 3 + h * a1 / 6
        v = v + k1v / 6 + k2v / 3 + k3v / 3 + h * a2 / 6
        r = r + k1r / 6 + k2r / 3 + k3r / 3 + h * a3 / 6
        X = X + k1x / 6 + k2x / 3 + k3x / 3 + h * a4 / 6
        Y = Y + k1y / 6 + k2y / 3 + k3y / 3 + h * a5 / 6
        psi = psi + k1p / 6 + k2p / 3 + k3p / 3 + h * a6 / 6
    return np.array((u, v, r, X, Y, psi))


# ------------------------------------------------------------------------------------------
# current 0 == today's numbers, bit for bit

@pytest.mark.parametrize('profile', ['seed', 'coupled'])
def test_no_current_is_bit_identical_to_todays_model(profile):
    p = model.load_params(profile=profile)
    rng = np.random.default_rng(11)
    zeros = (None, (0.0, 0.0), np.zeros(2), [0.0, -0.0], (0, 0))
    for k in range(300):
        x = rng.normal(size=6) * [1, 0.3, 0.3, 10, 10, 3]
        tau = rng.normal(size=2) * [10, 0.3]
        if k % 3 == 0:
            x, tau = x.tolist(), tau.tolist()          # list inputs take the other branch
        ref = _ref_derivatives(x, tau, p).tobytes()
        assert model.derivatives(x, tau, p).tobytes() == ref
        for cur in zeros:
            assert model.derivatives(x, tau, p, current=cur).tobytes() == ref
        for sub in (1, 3):
            ref = _ref_rk4_step(x, tau, 0.05, p, sub).tobytes()
            assert model.rk4_step(x, tau, 0.05, p, sub).tobytes() == ref
            for cur in zeros:
                assert model.rk4_step(x, tau, 0.05, p, sub, current=cur).tobytes() == ref


def test_fossen_zero_current_is_bit_identical_to_none():
    p = model.load_params(profile='fossen')
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = rng.normal(size=8) * [1, 0.3, 0.3, 10, 10, 3, 0.2, 500]
        tau = rng.normal(size=2) * [10, 0.2]
        ref = model.derivatives(x, tau, p).tobytes()
        ref_step = model.rk4_step(x, tau, 0.05, p, 2).tobytes()
        for cur in ((0.0, 0.0), np.zeros(2), [0.0, -0.0]):
            assert model.derivatives(x, tau, p, current=cur).tobytes() == ref
            assert model.rk4_step(x, tau, 0.05, p, 2, current=cur).tobytes() == ref_step


# ------------------------------------------------------------------------------------------
# drifting with the water

def _still(params, psi, r=0.0):
    uc, vc = _nu_c(psi)
    x = model.full_state([uc, vc, r, 3.0, -1.0, psi], params)
    if params.n_states == 8:
        x[7] = 0.0                                     # propeller stopped
    return x


@pytest.mark.parametrize('psi', [0.0, 0.7, -2.5])
def test_drifting_with_the_water_feels_no_force(params, psi):
    d = model.derivatives(_still(params, psi), (0.0, 0.0), params, current=CUR)
    assert_allclose(d[[0, 1, 2, 5]], 0.0, atol=1e-16)
    assert_allclose(d[3:5], CUR, rtol=1e-14)
    if params.n_states == 8:
        assert_allclose(d[6:], 0.0, atol=0.0)


def test_drifting_vehicle_moves_exactly_with_the_water(params):
    x = _still(params, 0.7)
    x0 = x.copy()
    for _ in range(1000):                               # 50 s
        x = model.rk4_step(x, (0.0, 0.0), 0.05, params, current=CUR)
    assert_allclose(x[:2], x0[:2], atol=1e-14)          # nu = nu_c: nu_r stays 0
    assert_allclose(x[3:5], x0[3:5] + 50.0 * np.array(CUR), atol=1e-9)


def test_spinning_in_the_water_only_turns_the_body_frame_current(params):
    """
    Spinning with the water: the hull feels a spin in still water plus the turning current.

    r != 0 and nu = nu_c: relative to the water the hull only spins, so it feels the
    forces of a hull spinning on the spot in still water, and nu_dot adds the turning
    body-frame current [r v_c, -r u_c].
    """
    psi, r = 0.7, 0.3
    uc, vc = _nu_c(psi)
    x = _still(params, psi, r)
    d = model.derivatives(x, (0.0, 0.0), params, current=CUR)
    d0 = model.derivatives(model.full_state([0.0, 0.0, r, 3.0, -1.0, psi], params)
                           if params.n_states == 6 else _zero_speed(params, psi, r),
                           (0.0, 0.0), params)
    # the same relative motion (pure rotation) in still water, plus the turning current
    assert_allclose(d[:3], [d0[0] + r * vc, d0[1] - r * uc, d0[2]], rtol=1e-12, atol=1e-15)


def _zero_speed(params, psi, r):
    x = np.zeros(8)
    x[2], x[3], x[4], x[5] = r, 3.0, -1.0, psi
    return x


@pytest.mark.parametrize('profile', ['seed', 'coupled'])
def test_relative_form_of_the_thesis_profiles(profile):
    p = model.load_params(profile=profile)
    psi = 0.9
    uc, vc = _nu_c(psi)
    nu_r = (1.1, 0.05, 0.02)
    a = model.derivatives([*nu_r, 0, 0, psi], (5.0, 0.05), p)
    x = [nu_r[0] + uc, nu_r[1] + vc, nu_r[2], 0, 0, psi]
    b = model.derivatives(x, (5.0, 0.05), p, current=CUR)
    assert_allclose(b[:3], a[:3] + [0.02 * vc, -0.02 * uc, 0.0], rtol=1e-13, atol=1e-15)
    assert_allclose(b[3:5], [x[0] * math.cos(psi) - x[1] * math.sin(psi),
                             x[0] * math.sin(psi) + x[1] * math.cos(psi)], rtol=1e-14)
    # rk4 with a current integrates that right-hand side
    y = model.rk4_step(x, (5.0, 0.05), 1e-4, p, current=CUR)
    assert_allclose((y - np.array(x)) / 1e-4, b, rtol=1e-3, atol=1e-6)


def test_a_cross_current_carries_a_straight_running_vehicle_sideways(params):
    """
    A cross current carries a straight-running vehicle sideways at the current's speed.

    Heading 0 at 1.5 m/s through the water, a 0.3 m/s current toward +Y: over ground the
    vehicle moves at (1.5, 0.3) m/s once the transient is over; the thesis profiles and
    fossen alike (their steady speed for the thrust differs, the drift does not).
    """
    x = model.full_state([1.5, 0.0, 0.0, 0.0, 0.0, 0.0], params)
    x[1] = 0.3
    thrust = 1.62 * 1.5 ** 2 if params.n_states == 6 else fossen.drag_thrust(1.5, params)
    for _ in range(400):
        x = model.rk4_step(x, (thrust, 0.0), 0.05, params, current=(0.0, 0.3))
    assert_allclose(x[1], 0.3, atol=1e-9)                 # sway over ground = the current
    assert_allclose(x[0], 1.5, atol=2e-3)


# ------------------------------------------------------------------------------------------
# bad currents

@pytest.mark.parametrize('bad, found', [
    ((1.0, 2.0, 3.0), 'shape (3,)'),
    ((float('nan'), 0.0), 'nan'),
    ((0.0, float('inf')), 'inf'),
    (0.5, 'shape ()'),
    ('ab', "'ab'"),
    ([[0.1, 0.2]], 'shape (1, 2)'),
])
def test_bad_current_is_rejected_with_one_line(params, bad, found):
    x = model.full_state([1.5, 0, 0, 0, 0, 0], params)
    for call in (lambda: model.derivatives(x, (10.0, 0.0), params, current=bad),
                 lambda: model.rk4_step(x, (10.0, 0.0), 0.05, params, current=bad)):
        with pytest.raises(ValueError) as ei:
            call()
        msg = str(ei.value)
        assert msg.startswith('current:') and 'expected' in msg and found in msg
        assert '\n' not in msg
