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

"""Tests of auv_lq_controller.lq: linearisation, gain, control laws, tracker (no ROS)."""

import math
import warnings

from auv_dynamics_sim.model import derivatives, load_params
from auv_lq_controller import lq
from auv_lq_controller.lq import (control, control_improved, ControllabilityError,
                                  ControllerConfig, GainWarning, linearize, lq_gain,
                                  LQTracker, ObservabilityWarning, validate_controller)
import numpy as np
from numpy.testing import assert_allclose
import pytest

Q_48 = np.diag([0.0, 0.0, 0.0, 500.0, 500.0, 1500.0])      # section 4.8
R_48 = np.diag([5.0, 500.0])
K_THESIS = np.array([[24.7417, 0, 0, 6.3298, 7.7417, 0],
                     [0, 9.6012, 0, 0, 0, -3.0132]])        # section 4.8
# u = 0.1 m/s, psi = atan2(7.7417, 6.3298) = 50.7297 deg: K(1,4:5) = 10 (cos psi, sin psi)
X_K = np.array([0.1, 0.0, 0.0, 0.0, 0.0, math.atan2(7.7417, 6.3298)])


@pytest.fixture(scope='module')
def seed():
    return load_params(profile='seed', fins='code')


@pytest.fixture(scope='module')
def coupled():
    return load_params(profile='coupled', fins='code')


# ------------------------------------------------------------------------------------------
# the gain of section 4.8

def test_thesis_gain_is_reproduced(seed):
    assert_allclose(math.degrees(X_K[5]), 50.7297, atol=1e-4)
    A, B = linearize(X_K, seed)
    K = lq_gain(A, B, Q_48, R_48)
    np.set_printoptions(precision=4, suppress=True)
    print(f'\nK = {K}')
    assert K.shape == (2, 6)
    assert_allclose(K, K_THESIS, atol=1e-3)
    assert_allclose(K[0, 3:5], 10.0 * np.array([math.cos(X_K[5]), math.sin(X_K[5])]),
                    atol=1e-6)


def test_unmasked_gain_has_the_entries_the_mask_removes(seed):
    A, B = linearize(X_K, seed)
    K = lq_gain(A, B, Q_48, R_48, mask=False)
    for i, j in lq.MASKED_ENTRIES:
        assert abs(K[i, j]) > 0.1, (i, j, K[i, j])
    assert_allclose(K[1, 2:5], [-19.4409, 0.7742, -0.6330], atol=1e-3)
    masked = lq_gain(A, B, Q_48, R_48, mask=True)
    assert_allclose(masked[1, 2:5], 0.0, atol=0.0)
    keep = np.ones((2, 6), bool)
    keep[1, 2:5] = False
    assert_allclose(masked[keep], K[keep], rtol=1e-12)


def test_table_fins_do_not_reproduce_the_gain():
    p = load_params(fins='table')
    A, B = linearize(X_K, p)
    K = lq_gain(A, B, Q_48, R_48)
    assert abs(K[1, 1] - K_THESIS[1, 1]) > 10.0              # 30.24 instead of 9.60
    assert not np.allclose(K, K_THESIS, atol=1e-3)


def test_linearisation_uses_u_squared_not_2u(seed):
    """B0 rudder column is [Y_deltar, N_deltar] u^2 (auvControl.m), not eq 7.25's 2u."""
    for u in (0.1, 1.5):
        _, B = linearize([u, 0, 0, 0, 0, 0], seed)
        b0 = seed.M @ B
        assert_allclose(b0[:3, 1], [0.0, seed.Y_deltar * u * u, seed.N_deltar * u * u],
                        rtol=1e-12, atol=1e-15)
        assert_allclose(b0[:, 0], [1, 0, 0, 0, 0, 0], atol=1e-15)


# ------------------------------------------------------------------------------------------
# Jacobians

def _fd_jacobian(f, z, h):
    z = np.asarray(z, dtype=float)
    cols = []
    for i in range(z.size):
        dz = np.zeros_like(z)
        dz[i] = h * max(1.0, abs(z[i]))
        cols.append((f(z + dz) - f(z - dz)) / (2 * dz[i]))
    return np.column_stack(cols)


JAC_STATES = [
    [1.5, 0.1, -0.05, 3.0, -4.0, 0.0],
    [1.2, -0.2, 0.3, 0.0, 0.0, 2.5],
    [0.4, 0.05, 0.2, -10.0, 7.0, -3.0],
    [2.0, -0.02, -0.4, 1.0, 1.0, math.pi / 2],
    [-0.3, 0.1, 0.1, 0.0, 0.0, 1.0],
]


@pytest.mark.parametrize('x', JAC_STATES)
def test_A_is_the_jacobian_of_the_coupled_model(coupled, x):
    """v, r != 0 so the |v|, |r| terms (d(v|v|)/dv = 2|v|) are exercised."""
    A, _ = linearize(x, coupled)
    fd = _fd_jacobian(lambda z: derivatives(z, [5.0, 0.0], coupled), x, 1e-6)
    assert_allclose(A, fd, rtol=1e-6, atol=1e-7 * np.max(np.abs(A)))


@pytest.mark.parametrize('x', JAC_STATES)
def test_B_is_the_input_jacobian_of_the_coupled_model(coupled, x):
    _, B = linearize(x, coupled)
    fd = _fd_jacobian(lambda t: derivatives(x, t, coupled), [5.0, 0.05], 1e-6)
    assert_allclose(B, fd, rtol=1e-6, atol=1e-9)


def test_A_omits_the_rudder_term_of_d_du(coupled):
    """With a rudder angle the code's A lacks 2 [Y_deltar, N_deltar] u delta in d/du."""
    x = JAC_STATES[0]
    delta = 0.1
    A, _ = linearize(x, coupled)
    fd = _fd_jacobian(lambda z: derivatives(z, [5.0, delta], coupled), x, 1e-6)
    missing = np.linalg.solve(coupled.M[:3, :3],
                              [0.0, 2 * coupled.Y_deltar * x[0] * delta,
                               2 * coupled.N_deltar * x[0] * delta])
    assert np.max(np.abs(fd[:3, 0] - A[:3, 0])) > 0.1
    assert_allclose(fd[:3, 0] - A[:3, 0], missing, rtol=1e-6, atol=1e-8)


def test_seed_plant_differs_from_the_linearisation(seed, coupled):
    """The seed plant divides by the diagonal: A (full M) is not its Jacobian."""
    x = JAC_STATES[1]
    A, _ = linearize(x, seed)
    fd = _fd_jacobian(lambda z: derivatives(z, [5.0, 0.0], seed), x, 1e-6)
    assert np.max(np.abs(fd[1:3, :3] - A[1:3, :3])) > 1e-2
    assert_allclose(fd[[0, 3, 4, 5]], A[[0, 3, 4, 5]], rtol=1e-6, atol=1e-8)


# ------------------------------------------------------------------------------------------
# stability facts

@pytest.mark.parametrize('profile', ['seed', 'coupled'])
def test_open_loop_is_directionally_unstable_at_cruise(profile):
    """
    Sway/yaw block of A at u = 1.5 m/s, v = r = 0 has eigenvalues -2.27 and +0.995 1/s.

    (The seed plant's own Jacobian, diagonal mass only, is checked too.)  The open-loop
    radius measured with a 0.001 rad rudder is 1.34 m (see auv_dynamics_sim's
    test_open_loop_spirals_on_a_radius_near_1_m).
    """
    p = load_params(profile=profile)
    x = [1.5, 0.0, 0.0, 0.0, 0.0, 0.0]
    A, _ = linearize(x, p)
    eig = np.sort(np.linalg.eigvals(A[1:3, 1:3]).real)
    assert_allclose(eig, [-2.2737, 0.9952], atol=1e-3)
    plant = _fd_jacobian(lambda z: derivatives(z, [3.645, 0.0], p), x, 1e-6)
    assert np.max(np.linalg.eigvals(plant[1:3, 1:3]).real) > 0.5


def test_masked_gain_is_unstable_at_cruise_but_not_unmasked(seed):
    """Why the scheduled policy does not mask: K designed at 1.5 m/s minus K(2,3:5)."""
    A, B = linearize([1.5, 0, 0, 0, 0, 0], seed)
    full = lq_gain(A, B, Q_48, R_48, mask=False)
    masked = lq_gain(A, B, Q_48, R_48, mask=True)
    assert np.max(np.linalg.eigvals(A - B @ full).real) < -0.3
    assert np.max(np.linalg.eigvals(A - B @ masked).real) > 0.0


# ------------------------------------------------------------------------------------------
# gain error paths

def test_zero_speed_is_uncontrollable(seed):
    A, B = linearize([0.0, 0.0, 0.0, 0.0, 0.0, 0.3], seed)
    assert_allclose(B[:, 1], 0.0, atol=0.0)                  # rudder column ~ u^2
    assert np.linalg.matrix_rank(lq.controllability_matrix(A, B)) < 6
    with pytest.raises(ControllabilityError, match=r'rank.*7\.15'):
        lq_gain(A, B, Q_48, R_48)
    assert issubclass(ControllabilityError, ValueError)


def test_zero_B_is_uncontrollable(seed):
    A, _ = linearize(X_K, seed)
    with pytest.raises(ControllabilityError, match='= 0'):
        lq_gain(A, np.zeros((6, 2)), Q_48, R_48)


@pytest.mark.parametrize('q_diag', [[1, 0, 0, 0, 0, 0], [0, 0, 0, 0, 0, 1],
                                    [1, 1, 1, 0, 0, 0], [0, 0, 0, 0, 0, 0]])
def test_unobservable_Q_warns_and_still_returns_a_gain(seed, q_diag):
    A, B = linearize([1.5, 0, 0, 0, 0, 0.3], seed)
    with pytest.warns(ObservabilityWarning, match=r'7\.17'):
        K = lq_gain(A, B, np.diag(q_diag), R_48)
    assert K.shape == (2, 6) and np.all(np.isfinite(K))


def test_observable_Q_does_not_warn(seed):
    A, B = linearize(X_K, seed)
    with warnings.catch_warnings():
        warnings.simplefilter('error')
        lq_gain(A, B, Q_48, R_48)


def test_unsolvable_riccati_raises_value_error():
    """Undamped oscillators, controllable, Q = 0: the Hamiltonian has imaginary roots."""
    A = np.zeros((6, 6))
    for i, w in enumerate((1.0, 2.0, 3.0)):
        A[2 * i, 2 * i + 1] = w
        A[2 * i + 1, 2 * i] = -w
    B = np.zeros((6, 2))
    B[1::2, 0] = 1.0
    B[1, 1] = 1.0
    assert np.linalg.matrix_rank(lq.controllability_matrix(A, B)) == 6
    with pytest.warns(ObservabilityWarning):
        with pytest.raises(ValueError, match='no stabilising solution') as info:
            lq_gain(A, B, np.zeros((6, 6)), np.eye(2))
    assert not isinstance(info.value, ControllabilityError)


BAD_Q = [
    (np.diag([1.0, 1, 1, 1, 1, -1]), 'Q', 'semi-definite'),
    (np.ones((5, 5)), 'Q', 'shape'),
    (np.triu(np.ones((6, 6))), 'Q', 'symmetric'),
    (np.diag([1.0, 1, 1, 1, 1, np.nan]), 'Q', 'finite'),
    ('diag', 'Q', 'numeric'),
]
BAD_R = [
    (np.diag([5.0, 0.0]), 'R', 'positive definite'),
    (np.diag([5.0, -1.0]), 'R', 'positive definite'),
    (np.array([[1.0, 2.0], [0.0, 1.0]]), 'R', 'symmetric'),
    (np.eye(3), 'R', 'shape'),
]


@pytest.mark.parametrize('Q, name, what', BAD_Q)
def test_lq_gain_rejects_bad_Q(seed, Q, name, what):
    A, B = linearize(X_K, seed)
    with pytest.raises(ValueError, match=f'{name}.*{what}'):
        lq_gain(A, B, Q, R_48)


@pytest.mark.parametrize('R, name, what', BAD_R)
def test_lq_gain_rejects_bad_R(seed, R, name, what):
    A, B = linearize(X_K, seed)
    with pytest.raises(ValueError, match=f'{name}.*{what}'):
        lq_gain(A, B, Q_48, R)


def test_lq_gain_rejects_bad_A_B(seed):
    A, B = linearize(X_K, seed)
    with pytest.raises(ValueError, match='A: expected shape'):
        lq_gain(A[:5], B, Q_48, R_48)
    with pytest.raises(ValueError, match='B: expected shape'):
        lq_gain(A, B.T, Q_48, R_48)


# ------------------------------------------------------------------------------------------
# control law

K_FIX = K_THESIS


@pytest.mark.parametrize('x, x_ref, expected', [
    # exactly on the reference: only the feed-forward (0) -> thrust 0, rudder 0
    ([1.5, 0, 0, 5, 5, 0.3], [1.5, 0, 0, 5, 5, 0.3], [0.0, 0.0]),
    # large positive surge error: negative thrust clamps to 0 (printed code: 19.845)
    ([3.0, 0, 0, 0, 0, 0], [1.0, 0, 0, 0, 0, 0], [0.0, 0.0]),
    # large negative surge error: thrust clamps to 19.845 N
    ([0.0, 0, 0, 0, 0, 0], [2.0, 0, 0, 0, 0, 0], [19.845, 0.0]),
    # large heading errors: rudder clamps to +-15 deg
    ([1.0, 0, 0, 0, 0, 0.3], [1.0, 0, 0, 0, 0, 0.0], [0.0, math.radians(15.0)]),
    ([1.0, 0, 0, 0, 0, -0.3], [1.0, 0, 0, 0, 0, 0.0], [0.0, -math.radians(15.0)]),
])
def test_control_clamps(seed, x, x_ref, expected):
    assert_allclose(control(x, x_ref, K_FIX, seed), expected, atol=1e-12)


def test_control_seed_law_arithmetic(seed):
    x = np.array([1.2, 0.01, -0.02, 3.0, 4.0, 0.5])
    x_ref = np.array([1.5, 0.0, 0.0, 3.4, 4.3, 0.52])
    e = x - x_ref
    du = -K_FIX @ e
    thrust = du[0] + 0.0 + 5.0 * math.hypot(e[3], e[4])
    assert_allclose(control(x, x_ref, K_FIX, seed), [thrust, du[1]], rtol=1e-13)
    assert_allclose(control(x, x_ref, K_FIX, seed, range_gain=2.0, uss=1.0),
                    [du[0] + 1.0 + 2.0 * 0.5, du[1]], rtol=1e-13)


@pytest.mark.parametrize('psi, psi_ref, wrapped', [
    (3.0, -3.0, 6.0 - 2 * math.pi),
    (-3.0, 3.0, 2 * math.pi - 6.0),
    (0.1 + 4 * math.pi, 0.0, 0.1),
    (0.0, 0.05, -0.05),
])
def test_control_wraps_the_heading_error(seed, psi, psi_ref, wrapped):
    K = np.zeros((2, 6))
    K[1, 5] = -0.01                                # rudder = 0.01 * psi_err, unclamped
    tau = control([1.0, 0, 0, 0, 0, psi], [1.0, 0, 0, 0, 0, psi_ref], K, seed)
    assert_allclose(tau[1], 0.01 * wrapped, atol=1e-14)


def test_seed_range_term_is_unsigned_improved_is_signed(seed):
    """Ahead of or behind the reference, the seed law adds the same positive thrust."""
    K = np.zeros((2, 6))
    ref = [1.5, 0, 0, 10.0, 0.0, 0.0]
    ahead = [1.5, 0, 0, 11.0, 0.0, 0.0]
    behind = [1.5, 0, 0, 9.0, 0.0, 0.0]
    assert_allclose(control(ahead, ref, K, seed), [5.0, 0.0])
    assert_allclose(control(behind, ref, K, seed), [5.0, 0.0])
    ff = 1.62 * 1.5 ** 2
    assert_allclose(lq.drag_feedforward(1.5, seed), ff)
    assert_allclose(control_improved(behind, ref, K, seed, along_gain=2.0), [ff + 2.0, 0])
    assert_allclose(control_improved(ahead, ref, K, seed, along_gain=2.0), [ff - 2.0, 0])
    assert_allclose(lq.along_track_error(behind, ref), 1.0)
    assert_allclose(lq.along_track_error(ahead, ref), -1.0)
    rotated = [1.5, 0, 0, 0.0, 10.0, math.pi / 2]
    assert_allclose(lq.along_track_error([1.5, 0, 0, 0.0, 8.0, 0.0], rotated), 2.0)


# ------------------------------------------------------------------------------------------
# configuration

def test_default_config_is_section_4_8():
    cfg = ControllerConfig()
    assert_allclose(cfg.Q, Q_48)
    assert_allclose(cfg.R, R_48)
    assert (cfg.law, cfg.gain_policy, cfg.range_gain, cfg.uss) == ('seed', 'fixed', 5.0, 0.0)
    assert cfg.effective_mask is True
    assert ControllerConfig(gain_policy='scheduled').effective_mask is False
    assert ControllerConfig(gain_policy='scheduled', mask=True).effective_mask is True
    assert not cfg.Q.flags.writeable
    same = ControllerConfig.from_diag([0, 0, 0, 500, 500, 1500], [5, 500])
    assert_allclose(same.Q, cfg.Q)


@pytest.mark.parametrize('kwargs, field', [
    ({'Q': np.diag([1.0, 1, 1, 1, 1, -1])}, 'Q'),
    ({'Q': np.eye(5)}, 'Q'),
    ({'R': np.diag([1.0, 0.0])}, 'R'),
    ({'R': [[1.0, 0.5], [0.0, 1.0]]}, 'R'),
    ({'R': 'big'}, 'R'),
    ({'law': 'pid'}, 'law'),
    ({'gain_policy': 'adaptive'}, 'gain_policy'),
    ({'sched_on': 'target'}, 'sched_on'),
    ({'sched_heading_deg': 0.0}, 'sched_heading_deg'),
    ({'sched_speed': -0.1}, 'sched_speed'),
    ({'lin_speed_min': 0.0}, 'lin_speed_min'),
    ({'range_gain': -5.0}, 'range_gain'),
    ({'uss': float('inf')}, 'uss'),
    ({'along_gain': -1.0}, 'along_gain'),
    ({'ki': -0.1}, 'ki'),
    ({'integral_limit': -1.0}, 'integral_limit'),
    ({'range_gain': '5'}, 'range_gain'),
    ({'mask': 'yes'}, 'mask'),
])
def test_config_validation_names_the_field(kwargs, field):
    with pytest.raises(ValueError, match=f'ControllerConfig.{field}'):
        ControllerConfig(**kwargs)


def test_validate_controller_accepts_the_default():
    validate_controller(ControllerConfig())
    validate_controller(ControllerConfig(law='improved', gain_policy='scheduled'))


def test_from_diag_rejects_wrong_lengths():
    with pytest.raises(ValueError, match='Q_diag'):
        ControllerConfig.from_diag([1, 2, 3], [1, 1])
    with pytest.raises(ValueError, match='R_diag'):
        ControllerConfig.from_diag([1] * 6, [1])


# ------------------------------------------------------------------------------------------
# tracker

def test_fixed_policy_linearises_once_at_the_first_state(seed):
    tracker = LQTracker(ControllerConfig(), seed)
    assert tracker.K is None
    x_ref = np.array([1.5, 0, 0, 10.0, 10.0, X_K[5]])
    tau = tracker.step(0.0, X_K, x_ref)
    assert tracker.last_relinearized and tracker.n_relin == 1
    assert_allclose(tracker.x_lin, X_K)
    assert_allclose(tracker.K, K_THESIS, atol=1e-3)
    assert_allclose(tau, control(X_K, x_ref, tracker.K, seed))
    K0 = tracker.K.copy()
    for k in range(1, 20):
        x = np.array([0.1 + 0.1 * k, 0.01, 0.0, 0.0, 0.0, X_K[5] + 0.05 * k])
        tracker.step(0.1 * k, x, x_ref)
        assert not tracker.last_relinearized
    assert tracker.n_relin == 1
    assert_allclose(tracker.K, K0, rtol=0, atol=0)


@pytest.mark.parametrize('sched_on', ['reference', 'state'])
def test_scheduled_policy_relinearises_past_the_thresholds(seed, sched_on):
    cfg = ControllerConfig(gain_policy='scheduled', sched_on=sched_on,
                           sched_heading_deg=10.0, sched_speed=0.25)
    tracker = LQTracker(cfg, seed)
    x = np.array([0.05, 0.02, 0.01, 1.0, 2.0, 0.3])
    x_ref = np.array([0.05, 0.0, 0.0, 3.0, 2.0, 0.3])
    tracker.step(0.0, x, x_ref)
    assert tracker.last_relinearized
    # the straight-line point, speed floored at lin_speed_min
    assert_allclose(tracker.x_lin, [0.1, 0, 0, 1.0, 2.0, 0.3])
    assert np.all(np.abs(tracker.K[1, 2:5]) > 0.1)       # the scheduled gain is not masked

    def moved(dpsi=0.0, du=0.0):
        xs, rs = x.copy(), x_ref.copy()
        target = xs if sched_on == 'state' else rs
        target[5] += dpsi
        target[0] += du
        return xs, rs

    for dpsi, du, expect in [(math.radians(9.0), 0.0, False),
                             (math.radians(11.0), 0.0, True),
                             (math.radians(11.0), 0.2, False),
                             (math.radians(11.0), 0.4, True),
                             (math.radians(11.0) - 2 * math.pi, 0.4, False)]:
        tracker.step(1.0, *moved(dpsi, du))
        assert tracker.last_relinearized is expect, (dpsi, du)
    assert tracker.n_relin == 3
    assert_allclose(tracker.x_lin[[0, 5]], [0.05 + 0.4, 0.3 + math.radians(11.0)])


def test_fixed_policy_at_rest_falls_back_to_the_speed_floor(seed):
    tracker = LQTracker(ControllerConfig(), seed)
    with pytest.warns(GainWarning, match='failed'):
        tau = tracker.step(0.0, [0.0, 0, 0, 0, 0, 0.2], [1.5, 0, 0, 5.0, 0.0, 0.0])
    assert_allclose(tracker.x_lin, [0.1, 0, 0, 0, 0, 0.2])
    assert tau.shape == (2,) and 0.0 <= tau[0] <= 19.845


def test_scheduled_policy_keeps_the_last_good_gain(seed, monkeypatch):
    tracker = LQTracker(ControllerConfig(gain_policy='scheduled'), seed)
    x = np.array([1.5, 0, 0, 0, 0, 0.0])
    tracker.step(0.0, x, x)
    K0 = tracker.K.copy()
    real = lq.linearize

    def broken(point, params):
        A, B = real(point, params)
        return A, np.zeros_like(B)

    monkeypatch.setattr(lq, 'linearize', broken)
    turned = x.copy()
    turned[5] = 1.0
    with pytest.warns(GainWarning, match='keeping the last good gain'):
        tau = tracker.step(0.1, turned, turned)
    assert not tracker.last_relinearized and tracker.n_relin == 1
    assert_allclose(tracker.K, K0, rtol=0, atol=0)
    assert tau.shape == (2,)


def test_tracker_rejects_bad_shapes(seed):
    tracker = LQTracker(ControllerConfig(), seed)
    with pytest.raises(ValueError, match='shape'):
        tracker.step(0.0, np.zeros(5), np.zeros(6))


def test_improved_integral_has_anti_windup(seed):
    cfg = ControllerConfig(law='improved', gain_policy='scheduled', ki=0.5,
                           integral_limit=2.0)
    tracker = LQTracker(cfg, seed)
    x = np.array([1.5, 0, 0, 0.0, 0, 0.0])
    x_ref = np.array([1.5, 0, 0, 0.2, 0, 0.0])        # 0.2 m ahead: thrust not saturated
    for k in range(300):
        tracker.step(0.1 * k, x, x_ref)
    assert_allclose(tracker.integral, 2.0 / 0.5)        # clamped: |ki * I| <= 2 N
    far = np.array([1.5, 0, 0, 100.0, 0, 0.0])          # saturated: integral frozen
    tracker.reset()
    for k in range(50):
        tau = tracker.step(0.1 * k, x, far)
    assert tau[0] == pytest.approx(1.62 * 2.88 ** 2)     # the rated thrust (U_max)
    assert tracker.integral == 0.0


def test_mask_needs_the_low_speed_design():
    """
    README deviation 8: masked (7.23), only the gain designed at 0.1 m/s is stable.

    K(2,2) ~ 1/u (9.60 at 0.1 m/s, 0.64 at 1.5 m/s); masked (7.23), the gain designed
    at 0.1 m/s is stable at 1.5 m/s, the one designed at 1.5 m/s has a slowly growing
    oscillation there (+0.006 +- 3.15j 1/s), at 2.0 m/s design +0.070.
    """
    p = load_params(profile='seed', fins='code')
    Q, R = np.diag([0, 0, 0, 500, 500, 1500.0]), np.diag([5, 500.0])

    def design(u):
        A, B = lq.linearize([u, 0, 0, 0, 0, 0], p)
        return lq.lq_gain(A, B, Q, R, mask=True)

    A15, B15 = lq.linearize([1.5, 0, 0, 0, 0, 0], p)
    k01, k15, k20 = design(0.1), design(1.5), design(2.0)
    assert_allclose(k01[1, 1] / k15[1, 1], 15.0, rtol=1e-3)
    assert_allclose(k01[1, 1], 9.6012, atol=1e-3)
    worst = {name: max(np.linalg.eigvals(A15 - B15 @ K).real)
             for name, K in (('0.1', k01), ('1.5', k15), ('2.0', k20))}
    assert worst['0.1'] < 1e-9
    assert_allclose(worst['1.5'], 0.0059, atol=5e-4)
    assert_allclose(worst['2.0'], 0.070, atol=2e-3)
