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
The LQ controller on the fossen plant: linearisation, gain, laws, the printed gain's failure.

Known answers: the gain and closed-loop eigenvalues of the team's design study at 1.5 m/s
(Q = diag(100, 0, 0, 10, 10, 100), R = diag(0.01, 14.6)), the drag feed-forward of the
fossen drag curve, and the thesis gain's closed loop on the fossen linearisation.
"""

import math

from auv_dynamics_sim import fossen
from auv_dynamics_sim.model import full_state, load_params, rk4_step
from auv_lq_controller import lq
import numpy as np
from numpy.testing import assert_allclose
import pytest

P = load_params(profile='fossen')
Q = np.diag([100.0, 0.0, 0.0, 10.0, 10.0, 100.0])
R = np.diag([0.01, 14.6])
D2R = math.pi / 180.0


@pytest.mark.parametrize('x', [
    [1.5, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.5, 0.05, 0.1, 3.0, 4.0, 0.3, 0.1, 900.0],
    [2.4, -0.2, -0.15, 0.0, 0.0, 2.0, -0.2, 1400.0],
    [0.3, 0.4, 0.05, 0.0, 0.0, -1.0],
])
def test_linearize_dispatches_to_the_fossen_jacobian_and_matches_finite_differences(x):
    A, B = lq.linearize(x, P)
    Af, Bf = fossen.linearize(x, P)
    assert_allclose(A, Af, rtol=0, atol=0)
    assert_allclose(B, Bf, rtol=0, atol=0)
    An, Bn = fossen.numerical_jacobian(x, P, eps=1e-7)
    # central differences: O(eps^2) away from v = r = 0, O(eps) at the |w| w kink there
    assert_allclose(A, An, rtol=1e-6, atol=1e-6)
    assert_allclose(B, Bn, rtol=1e-6, atol=1e-6)


def test_gain_at_cruise_known_answer():
    A, B = lq.linearize([1.5, 0, 0, 0, 0, 0], P)
    assert B[2, 1] > 0.0                      # positive rudder, positive yaw acceleration
    K = lq.lq_gain(A, B, Q, R, mask=False)
    assert_allclose(K, [[92.8619, 0, 0, 31.6228, 0, 0],
                        [0, 5.6061, 2.6591, 0, 0.8276, 8.4290]], atol=1e-4)
    ev = np.sort_complex(np.linalg.eigvals(A - B @ K))
    assert_allclose(ev.real, [-3.1745, -1.1477, -1.1477, -0.3126, -0.1827, -0.0014],
                    atol=1e-4)
    # K_psi / K_v ~ u: the rudder acts on Y_dot = u psi + v, so a crab costs almost no offset
    assert_allclose(K[1, 5] / K[1, 1], 1.5, rtol=0.01)


def test_the_printed_gain_is_unstable_on_the_fossen_plant():
    """
    Section 4.8's K is unstable on the fossen plant (heading loop +3.24 1/s).

    It was designed on the thesis plant, whose positive rudder turns the other way: on
    the fossen plant its heading loop is positive feedback (+3.24 1/s).
    """
    A, B = lq.linearize([1.5, 0, 0, 0, 0, 0], P)
    ev = np.linalg.eigvals(A - B @ np.array(lq.PRINTED_K))
    assert_allclose(max(ev.real), 3.2398, atol=1e-3)
    seed = load_params(profile='seed')
    As, Bs = lq.linearize([1.5, 0, 0, 0, 0, 0], seed)
    assert Bs[2, 1] < 0.0 < B[2, 1]


def test_feedforward_and_rated_thrust_use_the_fossen_drag_curve():
    assert_allclose(lq.drag_feedforward(1.5, P), 13.7716, atol=1e-4)
    assert_allclose(lq.drag_feedforward(1.5, P), fossen.drag_thrust(1.5, P), rtol=1e-15)
    assert_allclose(lq.rated_thrust(P), 38.1829, atol=1e-4)          # drag at 2.5 m/s
    assert lq.rated_thrust(P) < fossen.max_thrust(2.5, P)              # deliverable
    seed = load_params(profile='seed')
    assert_allclose(lq.drag_feedforward(1.5, seed), 1.62 * 2.25)


def _tracker(**kw):
    base = {'law': 'improved', 'gain_policy': 'scheduled', 'sched_on': 'mixed', 'ki': 2.0,
            'integral_limit': 15.0, 'position_error_max': 3.0}
    base.update(kw)
    return lq.LQTracker(lq.ControllerConfig.from_diag(np.diag(Q), np.diag(R), **base), P)


@pytest.mark.parametrize('current, y_tol', [(None, 0.005), ((0.0, 0.3), 0.05)])
def test_closed_loop_on_the_8_state_plant(current, y_tol):
    """
    Reach the line within 60 s from 5 m off it with a 20 deg heading error.

    5 m off a straight line along +X at 1.5 m/s with a 20 deg heading error: on the
    line within 60 s, no overshoot beyond 0.5 m; a 0.3 m/s cross current leaves < 5 cm
    (the LQ holds the crab: K_psi / K_v ~ u).
    """
    tr = _tracker()
    x = full_state([1.5, 0.0, 0.0, 0.0, -5.0, 20 * D2R], P)
    dt = 0.05
    ys = []
    for k in range(int(90 / dt)):
        t = k * dt
        ref = np.array([1.5, 0.0, 0.0, 1.5 * t, 0.0, 0.0])
        tau = tr.step(t, x[:6], ref)
        x = rk4_step(x, tau, dt, P, current=current)
        ys.append(x[4])
    ys = np.array(ys)
    assert abs(ys[-1]) < y_tol and max(ys) < 0.5
    assert abs(1.5 * 90.0 - x[3]) < 0.05                        # on its reference point


def test_mixed_schedule_uses_the_vehicle_speed_and_the_reference_heading():
    tr = _tracker()
    ref = np.array([1.5, 0.0, 0.0, 10.0, 0.0, 0.3])
    tr.step(0.0, np.array([2.4, 0.0, 0.0, 0.0, 0.0, -0.2]), ref)
    assert_allclose(tr.x_lin[[0, 5]], [2.4, 0.3])
    n = tr.n_relin
    tr.step(0.05, np.array([2.3, 0.0, 0.0, 0.0, 0.0, -0.5]), ref)    # < 0.25 m/s, state psi
    assert tr.n_relin == n                                           # does not matter
    tr.step(0.1, np.array([2.0, 0.0, 0.0, 0.0, 0.0, -0.5]), ref)
    assert tr.n_relin == n + 1 and tr.x_lin[0] == 2.0


def test_position_error_bound():
    """A reference 30 m ahead is seen 3 m ahead; within 3 m the law is unchanged."""
    x = np.array([1.5, 0.0, 0.0, 0.0, 0.0, 0.0])
    far = np.array([1.5, 0.0, 0.0, 30.0, 0.0, 0.0])
    near = np.array([1.5, 0.0, 0.0, 3.0, 0.0, 0.0])
    a = _tracker(ki=0.0).step(0.0, x, far)
    b = _tracker(ki=0.0).step(0.0, x, near)
    assert_allclose(a, b, rtol=1e-14)
    c = _tracker(ki=0.0, position_error_max=math.inf).step(0.0, x, near)
    assert_allclose(b, c, rtol=1e-14)
    with pytest.raises(ValueError, match=r'ControllerConfig.position_error_max: expected a '
                                         r'positive number \(m\) or inf, found 0.0'):
        _tracker(position_error_max=0.0)
