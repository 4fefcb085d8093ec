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
The 'seed' profile and the seed law against a literal transcription of Appendix A.

The functions below are an independent, line-by-line transcription of ``auvDynamics.m``
(constants), ``auvProc.m`` (RK4 and ``f``) and the control part of ``auvControl.m``, with
their own constants, so that a change in model.py / lq.py that alters the seed arithmetic
is caught.  Two deliberate departures from the printed code, both documented in
docs/THESIS_NOTES.md: the unbalanced parenthesis of ``dx(1)`` is read as
``(X_vr+m)*x(2)*x(3)``, and the thrust clamp is applied in the proper order (the printed
order turns a large negative thrust into +19.845 N).
"""

import math

from auv_dynamics_sim.model import load_params, rk4_step
from auv_lq_controller.lq import control
import numpy as np
from numpy.testing import assert_allclose
import pytest

# ---- auvDynamics.m (only what auvProc.m / auvControl.m use)
X_uu = -1.62
X_udot = -9.30e-01
X_vr = 3.55e01
X_rr = -1.93
Y_vv = -1.31e02
Y_rr = 6.32e-01
Y_uv = -2.86e01
Y_vdot = -3.55e01
Y_rdot = 1.93
Y_ur = 5.22
N_vv = -3.18
N_rr = -9.40
N_uv = -2.40e01
N_vdot = 1.93
N_rdot = -4.88
N_ur = -2.00
I_zz = 3.45
rho = 1.03e03
S_fin = 6.65e-03
x_finpost = -6.38e-01
c_Lalpha = 3.12e00
g = 9.81
W = 2.99e02
m = W / g
x_fin = x_finpost
Y_deltar = rho * c_Lalpha * S_fin
N_deltar = rho * c_Lalpha * S_fin * x_fin
rudder_sat = 15


def f(x, U_nonlinear):
    """
    Return auvProc.m's derivative ``dx`` at state ``x`` and input ``U_nonlinear``.

    The MATLAB ``function dx = f(x, U_nonlinear)``, with 0-based indices.
    """
    dx = [0.0] * 6
    dx[0] = ((X_uu * x[0] * abs(x[0]) + (X_vr + m) * x[1] * x[2]
              + X_rr * x[2] ** 2) / (m - X_udot) + U_nonlinear[0] / (m - X_udot))
    dx[1] = ((Y_vv * x[1] * abs(x[1]) + Y_rr * x[2] * abs(x[2])
              + (Y_ur - m) * x[0] * x[2] + Y_uv * x[0] * x[1]) / (m - Y_vdot)
             + (Y_deltar * x[0] ** 2 * U_nonlinear[1]) / (m - Y_vdot))
    dx[2] = ((N_vv * x[1] * abs(x[1]) + N_rr * x[2] * abs(x[2])
              + N_ur * x[0] * x[2] + N_uv * x[0] * x[1]) / (I_zz - N_rdot)
             + (N_deltar * x[0] ** 2 * U_nonlinear[1]) / (I_zz - N_rdot))
    dx[3] = x[0] * math.cos(x[5]) - x[1] * math.sin(x[5])
    dx[4] = x[0] * math.sin(x[5]) + x[1] * math.cos(x[5])
    dx[5] = x[2]
    return dx


def auvProc(X, dT, U_nonlinear, ii=1):
    """
    Step ``X`` by ``dT`` with ``ii`` RK4 sub-steps, as auvProc.m does.

    The MATLAB ``out = auvProc(X, dT, U_nonlinear)`` (ii = 1 in the printed code).
    """
    dt = dT / ii
    X = list(X)
    for _ in range(ii):
        k1 = [dt * e for e in f(X, U_nonlinear)]
        k2 = [dt * e for e in f([X[i] + k1[i] / 2 for i in range(6)], U_nonlinear)]
        k3 = [dt * e for e in f([X[i] + k2[i] / 2 for i in range(6)], U_nonlinear)]
        k4 = [dt * e for e in f([X[i] + k3[i] for i in range(6)], U_nonlinear)]
        X = [X[i] + k1[i] / 6 + k2[i] / 3 + k3[i] / 3 + k4[i] / 6 for i in range(6)]
    return X


def auvControl_law(x, x_ref, K):
    """auvControl.m after the gain (ii > 1 branch: deltaU = -K*x_err), proper clamp."""
    x_err = [x[i] - x_ref[i] for i in range(6)]
    psi_err = x_err[5]
    while abs(psi_err) > math.pi:
        psi_err = psi_err - math.copysign(1.0, psi_err) * 2 * math.pi
    x_err[5] = psi_err
    deltaU = [-sum(K[j][i] * x_err[i] for i in range(6)) for j in range(2)]
    Uss = 0
    range_error = math.sqrt(x_err[3] ** 2 + x_err[4] ** 2)
    range_gain = 5
    range_comp = 0 if range_error == 0 else range_gain * range_error
    U = [deltaU[0] + Uss + range_comp, deltaU[1]]
    if abs(U[1]) > rudder_sat * math.pi / 180:
        U[1] = rudder_sat * math.pi / 180 * math.copysign(1.0, U[1])
    if U[0] > 19.845:                       # the printed code tests abs(U(1)) > 19.845
        U[0] = 19.845
    if U[0] < 0:
        U[0] = 0
    return U


K_THESIS = [[24.7417, 0, 0, 6.3298, 7.7417, 0], [0, 9.6012, 0, 0, 0, -3.0132]]


def _reference(x, target, L=15.0, speed=1.5):
    """Eqs (8.1)-(8.3) with atan2, u_ref = target speed, v = r = 0."""
    los = math.atan2(target[1] - x[4], target[0] - x[3])
    return [speed, 0.0, 0.0, target[0] - L * math.cos(los), target[1] - L * math.sin(los), los]


def _closed_loop(step_fn, law_fn, x0, target0, heading, n=500, dt=0.1, speed=1.5):
    x = list(x0)
    xt, yt = target0
    hist, taus = [list(x)], []
    for _ in range(n):
        x_ref = _reference(x, (xt, yt))
        tau = law_fn(x, x_ref)
        x = list(step_fn(x, tau, dt))
        hist.append(x)
        taus.append(list(tau))
        xt += speed * dt * math.cos(heading)
        yt += speed * dt * math.sin(heading)
    return np.array(hist), np.array(taus)


def test_transcription_constants_match_the_yaml():
    p = load_params(profile='seed', fins='code')
    assert_allclose([p.m, p.Y_deltar, p.N_deltar], [m, Y_deltar, N_deltar], rtol=0, atol=0)


@pytest.mark.parametrize('x0, target0, heading', [
    ([0.1, 0.0, 0.0, 0.0, 0.0, 0.0], (20.0, 0.0), 0.0),                 # Table 4.1 start
    ([0.1, 0.0, 0.0, 0.0, 1.0, 0.1], (20.0, 0.0), 0.0),                 # offset, heading
    ([0.1, 0.0, 0.0, 0.0, 0.0, math.radians(50.7297)], (12.0, 14.0), math.radians(60.0)),
])
@pytest.mark.parametrize('substeps', [1, 2])
def test_seed_profile_equals_auvProc_in_closed_loop(x0, target0, heading, substeps):
    p = load_params(profile='seed', fins='code')
    K = np.array(K_THESIS)
    ours, our_tau = _closed_loop(
        lambda x, tau, dt: rk4_step(np.array(x), tau, dt, p, substeps=substeps),
        lambda x, x_ref: control(np.array(x), np.array(x_ref), K, p), x0, target0, heading)
    ref, ref_tau = _closed_loop(
        lambda x, tau, dt: auvProc(x, dt, tau, ii=substeps),
        lambda x, x_ref: auvControl_law(x, x_ref, K_THESIS), x0, target0, heading)
    assert np.ptp(ref[:, 1]) > 1e-3 or x0[5] == 0.0 == x0[4]   # sway is exercised
    assert_allclose(our_tau, ref_tau, rtol=1e-12, atol=1e-12)
    assert_allclose(ours, ref, rtol=1e-12, atol=1e-12)


def test_coupled_profile_is_not_the_seed():
    """The comparison above can fail: the coupled profile departs from auvProc.m."""
    p = load_params(profile='coupled', fins='code')
    K = np.array(K_THESIS)
    x0, target0 = [0.1, 0.0, 0.0, 0.0, 1.0, 0.1], (20.0, 0.0)
    ours, _ = _closed_loop(lambda x, tau, dt: rk4_step(np.array(x), tau, dt, p),
                           lambda x, x_ref: control(np.array(x), np.array(x_ref), K, p),
                           x0, target0, 0.0)
    ref, _ = _closed_loop(lambda x, tau, dt: auvProc(x, dt, tau),
                          lambda x, x_ref: auvControl_law(x, x_ref, K_THESIS),
                          x0, target0, 0.0)
    assert np.max(np.abs(ours - ref)) > 1e-6
