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
Tests of the fossen profile (auv_dynamics_sim.fossen; model.load_params(profile='fossen')).

Known answers are closed-form (mass, added mass, bollard thrust, straight-line speed) or the
numbers the team computed from the published 6-DOF model (PythonVehicleSimulator
``remus100.py``, run with its own integrator and depth autopilot, the rudder and rpm fixed:
docs in README "A REMUS 100 in a current"): those are *measured against* here, with the
gap stated.  Published: PVS/MSS "max speed 2.5 m/s at 1525 rpm"; no published turning
diameter was found.
"""

from __future__ import annotations

import math
import random

from auv_dynamics_sim import model
import auv_dynamics_sim.fossen as F
import numpy as np
from numpy.testing import assert_allclose
import pytest

P = F.FossenParams()
D2R = math.pi / 180.0
CUR = (0.4, -0.25)


# ------------------------------------------------------------------------------------------
# parameters and the model's public contract

def test_yaml_matches_defaults():
    assert F.load_fossen() == P
    assert model.load_params(profile='fossen') == P
    assert P.n_states == 8 and P.profile == 'fossen'
    assert model.RemusParams.n_states == 6 and model.load_params().n_states == 6
    # profile None takes the file's own 'profile: fossen' key
    assert model.load_params(F.default_config_path(), profile=None) == P
    assert P.U_max == 2.5 and P.thrust_max == P.thrust_max_bollard


def test_shipped_yaml_has_unit_and_source_comment_on_every_key():
    lines = F.default_config_path().read_text(encoding='utf-8').splitlines()
    for i, line in enumerate(lines):
        if line and not line.startswith((' ', '#')):
            key, _, rest = line.partition(':')
            assert '#' in rest, f'{key} has no unit/source comment'
            comment = rest.split('#', 1)[1]
            for more in lines[i + 1:]:                 # continuation lines of the comment
                if not more.lstrip().startswith('#') or not more.startswith(' '):
                    break
                comment += more
            assert '(' in comment, f'{key}: no source'


def test_model_dispatches_to_fossen():
    x = np.array([1.4, 0.05, 0.02, 3.0, -2.0, 0.3, 0.05, 850.0])
    tau = (12.0, 0.1)
    for cur in (None, CUR):
        assert model.derivatives(x, tau, P, current=cur).tobytes() == \
            F.derivatives(x, tau, P, current=cur).tobytes()
        assert model.rk4_step(x, tau, 0.05, P, 2, current=cur).tobytes() == \
            F.rk4_step(x, tau, 0.05, P, 2, current=cur).tobytes()
    with pytest.raises(ValueError, match=r'x: expected shape \(8,\), found \(6,\)'):
        model.rk4_step(x[:6], tau, 0.05, P)


def test_full_state_starts_in_a_steady_straight_run():
    x = model.full_state([1.5, 0.0, 0.0, 1.0, 2.0, 0.4], P)
    assert x.shape == (8,) and x[6] == 0.0
    assert_allclose(x[7], 896.2433, atol=1e-3)            # rpm that holds 1.5 m/s
    y = x
    for _ in range(100):
        y = model.rk4_step(y, (F.drag_thrust(1.5, P), 0.0), 0.1, P)
    assert_allclose(y[0], 1.5, atol=1e-6)                 # no braking while the shaft spins up
    assert model.full_state([0.0] * 6, P)[7] == 0.0
    seed = model.load_params()
    assert model.full_state([1.0] * 6, seed).shape == (6,)
    with pytest.raises(ValueError, match='full_state: x: expected 6'):
        model.full_state([1.0, 2.0], P)


def test_wrong_file_for_the_profile_is_named():
    with pytest.raises(ValueError, match=r"remus100.yaml: key 'profile': expected 'fossen' "
                                         r"\(a FossenParams file\), found 'seed'"):
        model.load_params(model.find_config('remus100.yaml', 'auv_dynamics_sim'), profile='fossen')
    with pytest.raises(ValueError, match=r"remus100.yaml: key 'profile': expected one of "
                                         r"\['seed', 'coupled', 'fossen'\], found 'x'"):
        model.load_params(profile='x')


# ------------------------------------------------------------------------------------------
# validation against the 6-DOF original's horizontal behaviour

# (rpm, rudder deg) -> (U m/s, r deg/s, R m) of PVS's 6-DOF remus100 (own Euler integrator at
# 0.01 s, depth held by its autopilot, rudder and rpm fixed), measured by the team
PVS_6DOF_TURNS = {
    (896.24, 5.0): (1.4952, 1.8034, 47.505),
    (896.24, 15.0): (1.4741, 4.0401, 20.906),
    (1525.0, 5.0): (2.5443, 3.6115, 40.364),
    (1525.0, 15.0): (2.5066, 7.7779, 18.465),
}


@pytest.mark.parametrize('rpm, rudder_deg', sorted(PVS_6DOF_TURNS))
def test_steady_turn_radius_and_yaw_rate_match_the_6dof_model(rpm, rudder_deg):
    U6, r6, R6 = PVS_6DOF_TURNS[(rpm, rudder_deg)]
    x = F.full_state([U6, 0, 0, 0, 0, 0], P)
    x[7] = rpm
    for _ in range(1500):
        x = F.rk4_step_rpm(x, rpm, rudder_deg * D2R, 0.1, P)
    U = math.hypot(x[0], x[1])
    R = U / x[2]
    # 'smooth' surge drag (cos(drift) in a turn) is the whole gap: <= 0.2 %
    assert_allclose(R, R6, rtol=2e-3)
    assert_allclose(math.degrees(x[2]), r6, rtol=2e-3)
    assert_allclose(U, U6, rtol=2e-3)
    assert x[2] > 0.0                      # positive rudder, positive yaw rate (Fossen)


@pytest.mark.parametrize('rpm, u_6dof', [(500.0, 0.8314), (1000.0, 1.6741), (1525.0, 2.5536)])
def test_steady_speed_against_propeller_command(rpm, u_6dof):
    """
    Steady speed at a propeller command matches PVS 6-DOF.

    PVS 6-DOF steady speed at these rpm (team run, 4 decimals); published: 2.5 m/s at
    1525 rpm (PVS/MSS docstrings, the Ja_max calibration point).
    """
    x = F.full_state([u_6dof, 0, 0, 0, 0, 0], P)
    x[7] = rpm
    for _ in range(400):
        x = F.rk4_step_rpm(x, rpm, 0.0, 0.1, P)
    assert_allclose(x[0], u_6dof, atol=1e-4)


def test_directionally_stable_at_cruise():
    """
    Open-loop sway/yaw eigenvalues at 1.5 m/s are stable.

    Open-loop sway/yaw eigenvalues at 1.5 m/s: -1.000 (yaw) and -5.55e-4 (sway), both
    stable (PVS 6-DOF v-r block: -1.000004 and -5.82e-4); the thesis plant: +0.995.
    """
    A, _ = F.linearize([1.5, 0, 0, 0, 0, 0], P)
    ev = np.sort(np.linalg.eigvals(A[1:3, 1:3]).real)
    assert_allclose(ev, [-1.0, -5.5545e-4], rtol=1e-3)
    # a small fixed rudder gives a steady turn, not a spiral: r settles
    x = F.full_state([1.5, 0, 0, 0, 0, 0], P)
    rs = []
    for _ in range(900):
        x = F.rk4_step(x, (F.drag_thrust(1.5, P), 1.0 * D2R), 0.1, P)
        rs.append(x[2])
    assert abs(rs[-1] - rs[-50]) < 1e-6 and 0.0 < rs[-1] < 0.01


def test_step_size_convergence():
    """
    RK4 converges at order ~4 in the step size.

    60 s at full rudder from cruise: RK4 converges at order ~4 (MSS issue #47 asks
    exactly this); dt = 0.05 s is within 1e-5 m of dt = 0.0025 s.
    """
    x0 = F.full_state([1.5, 0, 0, 0, 0, 0], P)

    def run(dt, t_end=30.0):
        x = x0.copy()
        for _ in range(int(round(t_end / dt))):
            x = F.rk4_step(x, (13.77, 15 * D2R), dt, P)
        return x

    ref = run(0.0025)
    err = {dt: float(np.linalg.norm(run(dt)[3:5] - ref[3:5])) for dt in (0.1, 0.05)}
    assert err[0.05] < 1e-5
    assert 10.0 < err[0.1] / err[0.05] < 24.0      # 2^4 = 16


# ------------------------------------------------------------------------------------------
# model terms
def _nu_c(psi, cur=CUR):
    cp, sp = math.cos(psi), math.sin(psi)
    return cur[0] * cp + cur[1] * sp, -cur[0] * sp + cur[1] * cp


# ------------------------------------------------------------------------------------------
# parameters

def test_mass_matrix_known_answers():
    m = 4.0 / 3.0 * math.pi * 1026.0 * 0.8 * 0.095 ** 2
    assert_allclose(P.m, m, rtol=1e-15)
    assert_allclose(P.m, 31.029384975800244, rtol=1e-13)
    # PVS remus100.__init__: M = MRB + MA, diagonal entries (0, 1, 5)
    assert_allclose(np.diag(P.M), [31.86829356913801, 60.46702159153752, 7.453979431507365],
                    rtol=1e-13)
    assert P.M[1, 2] == 0.0 and P.M[2, 1] == 0.0
    assert_allclose(P.CD_0, 0.05595961914206819, rtol=1e-13)
    assert_allclose(P.Cd_2D, F.hoerner_cd2d(0.19, 0.19), rtol=0, atol=0)
    assert_allclose(P.x_r, -0.8)
    # MSS mass with spheroid_scale 1.0096 (MSS uses rho 1025 in spheroid.m: 31.90)
    assert_allclose(F.FossenParams(spheroid_scale=1.0096).m, 31.93, atol=0.01)


def test_coupled_mass_matrix():
    p = F.FossenParams(x_g=0.01, MA26=0.3)
    assert_allclose(p.M[1, 2], p.m * 0.01 + 0.3)
    assert_allclose(p.M[2, 2], P.M[2, 2] + p.m * 0.01 ** 2)


# ------------------------------------------------------------------------------------------
# forces and known answers

def test_crossflow_prefix_sums_equal_strip_loop():
    c = P._c
    rng = random.Random(3)
    for _ in range(2000):
        vr = rng.uniform(-1, 1)
        r = rng.uniform(-1, 1) * rng.choice([1.0, 1e-3, 10.0, 0.0])
        y = n = 0.0
        for i in range(21):
            x = -0.8 + i * 0.08
            w = vr + x * r
            y += abs(w) * w
            n += x * abs(w) * w
        a, b = F._crossflow(vr, r, c)
        assert_allclose([a, b], [y, n], rtol=1e-12, atol=1e-13)


def test_bollard_and_max_thrust():
    n = 1525.0 / 60.0
    bollard = 0.9 * 1026.0 * 0.14 ** 4 * 0.4566 * n * n
    assert_allclose(P.thrust_max_bollard, bollard, rtol=1e-14)
    assert_allclose(P.thrust_max_bollard, 104.6345, atol=1e-4)
    assert_allclose(F.max_thrust(0.0, P), bollard, rtol=1e-14)
    # at the max speed the max thrust equals the drag
    u_max = _u_max()
    assert_allclose(F.max_thrust(u_max, P), F.drag_thrust(u_max, P), rtol=1e-10)


def _u_max():
    """
    Solve the closed form of the top speed.

    (1-t) rho D^4 (KT0 n^2 + s Va/D n) = q S CD0 u^2 (+ the linear damping, a fixed-point
    correction).
    """
    n = 1525.0 / 60.0
    k = 0.9 * 1026.0 * 0.14 ** 4
    a = 0.5 * 1026.0 * P.S * P.CD_0
    s = (0.1798 - 0.4566) / 0.6632
    u = 2.5
    for _ in range(50):
        lin = P.M[0, 0] / 20.0 * math.exp(-3.0 * u)
        bq = -k * s * 0.944 / 0.14 * n + lin
        u = (-bq + math.sqrt(bq * bq + 4 * a * k * 0.4566 * n * n)) / (2 * a)
    return u


def test_top_speed_known_answer():
    u_max = _u_max()
    assert_allclose(u_max, 2.5536, atol=1e-4)
    x = np.array([2.0, 0, 0, 0, 0, 0, 0, 1525.0])
    for _ in range(600):
        x = F.rk4_step(x, (200.0, 0.0), 0.1, P)       # thrust command above T_max
    assert_allclose(x[0], u_max, rtol=1e-9)
    assert_allclose(x[7], 1525.0, rtol=1e-12)        # rpm clamped
    assert x[1] == 0.0 and x[2] == 0.0


def test_thrust_inversion_roundtrip():
    for U in (0.0, 0.7, 1.5, 2.4):
        for T in (0.5, 5.0, 13.77, 30.0):
            if T > F.max_thrust(U, P):
                continue
            n = F.rpm_for_thrust(T, U, P)
            assert_allclose(F.thrust_at(n, U, P), T, rtol=1e-12)
    pb = F.FossenParams(thrust_inversion='bollard')
    n = F.rpm_for_thrust(13.77, 1.5, pb)
    assert F.thrust_at(n, 0.0, pb) == pytest.approx(13.77, rel=1e-12)
    assert F.thrust_at(n, 1.5, pb) < 13.77 * 0.8        # bollard inversion under-delivers
    assert F.rpm_for_thrust(-3.0, 1.0, P) == 0.0
    assert F.rpm_for_thrust(1e6, 1.0, P) == 1525.0


def test_steady_thrust_delivers_command():
    # 'advance' inversion: in steady state the surge force equals the thrust command,
    # so the steady speed solves T = drag(u): 13.77 N -> 1.4999 m/s
    x = np.array([1.0, 0, 0, 0, 0, 0, 0, 500.0])
    for _ in range(800):
        x = F.rk4_step(x, (13.772, 0.0), 0.1, P)
    assert_allclose(F.drag_thrust(x[0], P), 13.772, rtol=1e-9)
    assert_allclose(x[0], 1.5, atol=2e-4)


def test_rudder_sign_and_turn_radius():
    d = F.derivatives([1.5, 0, 0, 0, 0, 0, 0.1, 896.24], [13.77, 0.1], P)
    assert d[2] > 0.0 and d[1] < 0.0      # +rudder: -sway force, +yaw moment (x_r < 0)
    # steady turn at 896.24 rpm, 15 deg (PVS 6-DOF with depth autopilot: R = 20.906 m)
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 896.24])
    for _ in range(1500):
        x = F.rk4_step_rpm(x, 896.24, 15 * D2R, 0.1, P)
    R_ours = math.hypot(x[0], x[1]) / x[2]
    assert_allclose(R_ours, 20.900, atol=2e-3)
    assert_allclose(R_ours, 20.906, rtol=1e-3)


def test_actuator_dynamics():
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 896.24])
    y = F.rk4_step(x, (13.77, 0.2), 0.1, P, substeps=10)      # one rudder time constant
    assert_allclose(y[6], 0.2 * (1 - math.exp(-1.0)), rtol=1e-6)
    for _ in range(50):
        y = F.rk4_step(y, (13.77, 1.0), 0.1, P)                 # saturated command
    assert_allclose(y[6], 15 * D2R, rtol=1e-12)
    pr = F.FossenParams(rudder_rate_max_deg=10.0)
    d = F.derivatives(x, (13.77, 0.2), pr)
    assert_allclose(d[6], 10 * D2R)
    d = F.derivatives(x, (13.77, -0.2), pr)
    assert_allclose(d[6], -10 * D2R)
    # shaft lag: n_dot = (n_c - n)/T_n; negative thrust command -> n_c = 0
    d = F.derivatives(x, (-5.0, 0.0), P)
    assert_allclose(d[7], -896.24 / 1.0)
    # the actual rudder state is clamped before it makes force
    xa = x.copy()
    xa[6] = 0.5
    xb = x.copy()
    xb[6] = 15 * D2R
    assert_allclose(F.derivatives(xa, (13.77, 0.0), P)[:3],
                    F.derivatives(xb, (13.77, 0.0), P)[:3], rtol=0, atol=0)


def test_surge_drag_options():
    c = F.FossenParams()._c
    cp = F.FossenParams(surge_drag='pvs')._c
    # smooth: continuous through u_r = 0 with sideslip; pvs: jumps (alpha = 0 -> pi)
    assert abs(F._hull_drag(1e-9, 0.3, c) - F._hull_drag(-1e-9, 0.3, c)) < 1e-8
    assert F._hull_drag(1e-9, 0.3, cp) < 0 < F._hull_drag(-1e-9, 0.3, cp)
    # same in straight forward flow
    assert F._hull_drag(1.5, 1.5, c) == pytest.approx(F._hull_drag(1.5, 1.5, cp), rel=1e-15)


# ------------------------------------------------------------------------------------------
# current

def test_drift_with_current_feels_no_force():
    for psi in (0.0, 0.7, -2.5):
        uc, vc = _nu_c(psi)
        x = np.array([uc, vc, 0.0, 3.0, -1.0, psi, 0.0, 0.0])
        d = F.derivatives(x, (0.0, 0.0), P, current=CUR)
        assert_allclose(d[[0, 1, 2, 5, 6, 7]], 0.0, atol=1e-16)
        assert_allclose(d[3:5], CUR, rtol=1e-14)
    # spinning in the water: d/dt nu_r = 0, so nu_dot = [r v_c, -r u_c]
    psi, r = 0.7, 0.3
    uc, vc = _nu_c(psi)
    d = F.derivatives([uc, vc, r, 0, 0, psi, 0, 0], (0.0, 0.0), P, current=CUR)
    assert_allclose(d[:2], [r * vc, -r * uc], rtol=1e-14, atol=1e-16)
    # integrate 100 s: it drifts exactly with the water
    x = np.array([*_nu_c(0.7), 0.0, 0.0, 0.0, 0.7, 0.0, 0.0])
    for _ in range(1000):
        x = F.rk4_step(x, (0.0, 0.0), 0.1, P, current=CUR)
    assert_allclose(x[:2], _nu_c(0.7), atol=1e-14)
    assert_allclose(x[3:5], [100 * CUR[0], 100 * CUR[1]], atol=1e-9)


def test_galilean_invariance():
    """Same relative flow -> same relative acceleration, in any current (r = 0)."""
    psi = 0.4
    uc, vc = _nu_c(psi)
    a = F.derivatives([1.2, 0.1, 0.0, 0, 0, psi, 0.1, 800.0], (10.0, 0.1), P)
    b = F.derivatives([1.2 + uc, 0.1 + vc, 0.0, 0, 0, psi, 0.1, 800.0], (10.0, 0.1), P,
                      current=CUR)
    assert_allclose(b[:3], a[:3], rtol=1e-13, atol=1e-15)
    assert_allclose(b[6:], a[6:], rtol=1e-13)
    # PVS's ground-speed advance (advance_speed 'ground') breaks it (PVS PR #23)
    pg = F.FossenParams(advance_speed='ground')
    a = F.derivatives([1.2, 0.1, 0.0, 0, 0, psi, 0.1, 800.0], (10.0, 0.1), pg)
    b = F.derivatives([1.2 + uc, 0.1 + vc, 0.0, 0, 0, psi, 0.1, 800.0], (10.0, 0.1), pg,
                      current=CUR)
    assert abs(b[0] - a[0]) > 1e-3


def test_zero_current_bit_identical():
    rng = np.random.default_rng(5)
    for _ in range(200):
        x = rng.normal(size=8) * [1, 0.3, 0.3, 10, 10, 3, 0.2, 500]
        tau = rng.normal(size=2) * [10, 0.2]
        ref = F.derivatives(x, tau, P).tobytes()
        for cur in ((0.0, 0.0), np.zeros(2), [0.0, -0.0], (0, 0)):
            assert F.derivatives(x, tau, P, current=cur).tobytes() == ref
        ref = F.rk4_step(x, tau, 0.1, P, substeps=2).tobytes()
        for cur in ((0.0, 0.0), np.zeros(2)):
            assert F.rk4_step(x, tau, 0.1, P, substeps=2, current=cur).tobytes() == ref


# ------------------------------------------------------------------------------------------
# linearisation

@pytest.mark.parametrize('kw', [{}, {'ca_horizontal': True}, {'surge_drag': 'pvs'},
                                {'x_g': 0.02, 'MA26': 0.5}])
def test_linearize_matches_finite_differences(kw):
    p = F.FossenParams(**kw)
    for x in ([1.5, 0, 0, 0, 0, 0], [1.5, 0.05, 0.1, 3, 4, 0.3, 0.1, 900],
              [0.8, -0.2, -0.15, 0, 0, 2.0, -0.2, 600], [0.3, 0.4, 0.05, 0, 0, -1.0]):
        for cur in (None, CUR):
            # eps 1e-7: at v = r = 0 the cross-flow |w| w has a kink in its 2nd derivative,
            # the central difference is then O(eps) (3.9e-7 here), elsewhere O(eps^2)
            assert F.check_linearization(x, p, cur, eps=1e-7) < 1e-6


def test_linearize_known_answers():
    A, B = F.linearize([1.5, 0, 0, 0, 0, 0], P)
    M11, M22, M66 = np.diag(P.M)
    q = 0.5 * 1026 * 2 * 6.65e-3 * 0.5 * 1.5 ** 2
    assert_allclose(B[0, 0], 1 / M11)
    assert_allclose(B[1, 1], -q / M22)
    assert_allclose(B[2, 1], 0.8 * q / M66)
    assert_allclose(A[1, 2], -P.m * 1.5 / M22)            # -m u r (C_RB)
    assert_allclose(A[2, 2], -1.0)                         # -D66/M66 = -1/T_yaw
    ev = np.sort(np.linalg.eigvals(A[1:3, 1:3]).real)
    assert_allclose(ev, [-1.0, -M22 / 20 * math.exp(-4.5) / M22], rtol=1e-12)
    # directionally stable; the Munk moment (ca_horizontal) would make it unstable
    Ac, _ = F.linearize([1.5, 0, 0, 0, 0, 0], F.FossenParams(ca_horizontal=True))
    assert max(np.linalg.eigvals(Ac[1:3, 1:3]).real) > 1.0


# ------------------------------------------------------------------------------------------
# integration

def test_rk4_fourth_order():
    x0 = np.array([1.5, 0, 0, 0, 0, 0, 0, 896.2])

    def run(dt, t_end=20.0):
        x = x0.copy()
        for _ in range(int(round(t_end / dt))):
            x = F.rk4_step(x, (13.77, 15 * D2R), dt, P)
        return x

    ref = run(0.0025)
    e1 = np.linalg.norm(run(0.04)[3:5] - ref[3:5])
    e2 = np.linalg.norm(run(0.02)[3:5] - ref[3:5])
    assert 10.0 < e1 / e2 < 24.0
    # substeps = dt split
    assert_allclose(F.rk4_step(x0, (13.77, 0.2), 0.1, P, substeps=4),
                    run_sub(x0, 0.025, 4), rtol=1e-14)


def run_sub(x0, h, n):
    x = x0.copy()
    for _ in range(n):
        x = F.rk4_step(x, (13.77, 0.2), h, P)
    return x


# ------------------------------------------------------------------------------------------
# error paths

@pytest.mark.parametrize('bad, found', [
    ((1.0, 2.0, 3.0), 'shape (3,)'),
    ((float('nan'), 0.0), 'nan'),
    ((0.0, float('inf')), 'inf'),
    (0.5, 'shape ()'),
    ('ab', "'ab'"),
    ([[0.1, 0.2]], 'shape (1, 2)'),
])
def test_bad_current_raises(bad, found):
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 900.0])
    for call in (lambda: F.derivatives(x, (10, 0), P, current=bad),
                 lambda: F.rk4_step(x, (10, 0), 0.1, P, current=bad),
                 lambda: F.linearize(x, P, current=bad),
                 lambda: F.rk4_step_rpm(x, 900, 0.0, 0.1, P, current=bad)):
        with pytest.raises(ValueError) as ei:
            call()
        msg = str(ei.value)
        assert msg.startswith('current:') and 'expected' in msg and 'found' in msg
        assert found in msg


def test_bad_state_input_step():
    x = np.array([1.5, 0, 0, 0, 0, 0, 0, 900.0])
    with pytest.raises(ValueError, match=r'x: expected shape \(8,\), found \(6,\)'):
        F.derivatives(x[:6], (10, 0), P)
    with pytest.raises(ValueError, match=r'x: expected 8 finite numbers, found'):
        F.rk4_step(np.r_[x[:7], np.nan], (10, 0), 0.1, P)
    with pytest.raises(ValueError, match=r'tau: expected 2 finite numbers, found'):
        F.derivatives(x, (float('nan'), 0.0), P)
    with pytest.raises(ValueError, match=r'tau: expected 2 elements, found 3'):
        F.derivatives(x, (1.0, 0.0, 2.0), P)
    with pytest.raises(ValueError, match=r'dt: expected a finite number > 0 s, found 0'):
        F.rk4_step(x, (10, 0), 0.0, P)
    with pytest.raises(ValueError, match=r'substeps: expected an integer >= 1, found 0'):
        F.rk4_step(x, (10, 0), 0.1, P, substeps=0)


def _write_yaml(tmp_path, replace=None, drop=None, add=None):
    lines = open(F.default_config_path(), encoding='utf-8').read().splitlines()
    out = []
    for ln in lines:
        key = ln.split(':', 1)[0].strip() if ':' in ln and not ln.startswith(' ') \
            and not ln.startswith('#') else None
        if key is not None and drop == key:
            continue
        if key is not None and replace and key in replace:
            ln = f'{key}: {replace[key]}'
        out.append(ln)
    if add:
        out.append(add)
    p = tmp_path / 'f.yaml'
    p.write_text('\n'.join(out) + '\n', encoding='utf-8')
    return p


@pytest.mark.parametrize('kw, pattern', [
    ({'drop': 'rho'}, r"key 'rho': expected a value \(missing\), found nothing"),
    ({'add': 'rhoo: 1.0'}, r"key 'rhoo': expected one of the FossenParams fields"),
    ({'replace': {'rho': '-1.0'}}, r"key 'rho': expected a positive value, found -1.0"),
    ({'replace': {'L': '1.6e2x'}}, r"key 'L': expected a number, found '1.6e2x' \(str\)"),
    ({'replace': {'S_fin': '6.65e03'}}, r"key 'S_fin': expected a number, found '6.65e03'"),
    ({'replace': {'S_fin': '1e-3'}}, r"key 'S_fin': expected a number, found '1e-3'"),
    ({'replace': {'surge_drag': 'fast'}}, r"key 'surge_drag': expected one of \['smooth', "
                                          r"'pvs'\], found 'fast'"),
    ({'replace': {'ca_horizontal': '1'}}, r"key 'ca_horizontal': expected true or false"),
    ({'replace': {'n_strips': '0'}}, r"key 'n_strips': expected an integer >= 1, found 0"),
    ({'replace': {'T_yaw': '.nan'}}, r"key 'T_yaw': expected a finite number, found nan"),
    ({'replace': {'rudder_max_deg': '95.0'}}, r"key 'rudder_max_deg': expected 0 < value"),
])
def test_load_errors(tmp_path, kw, pattern):
    p = _write_yaml(tmp_path, **kw)
    with pytest.raises(ValueError, match=pattern) as ei:
        F.load_fossen(p)
    assert str(p) in str(ei.value)


def test_load_ros_params_file(tmp_path):
    body = open(F.default_config_path(), encoding='utf-8').read()
    lines = ['/**:', '  ros__parameters:'] + ['    ' + ln for ln in body.splitlines()]
    p = tmp_path / 'ros.yaml'
    p.write_text('\n'.join(lines) + '\n', encoding='utf-8')
    assert F.load_fossen(p) == P
    with pytest.raises(FileNotFoundError):
        F.load_fossen(tmp_path / 'none.yaml')
