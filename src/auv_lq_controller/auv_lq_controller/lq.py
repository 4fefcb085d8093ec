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
Linearisation, LQR gain and the LQ tracking control law of the thesis (no ROS).

State ``x = [u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad), input
``tau = [thrust N, rudder rad]``.  Chapter 4 of the thesis and ``auvControl.m``:

* :func:`linearize`: ``A = inv(M) A_0``, ``B = inv(M) B_0`` (eqs 7.24-7.25) with the full
  6x6 mass matrix ``M`` of ``auvDynamics.m`` and ``B_0``'s rudder column
  ``[Y_deltar, N_deltar] u^2`` (the code's; eq 7.25 prints ``2u``, a misprint).
* :func:`lq_gain`: ``K = R^-1 B^T P`` with ``P`` the stabilising solution of the ARE
  (7.12)-(7.13), after the rank tests (7.15) and (7.17); ``K[1, 2:5] = 0`` (eq 7.23).
* :func:`control`: the seed law ``tau = -K (x - x_ref) + [Uss + 5 |range error|, 0]``,
  heading error wrapped, then clamped to the actuator limits.
* :class:`LQTracker`: the per-vehicle controller (the gain printed in section 4.8, a
  fixed gain computed at the first step as ``auvControl.m``'s ``ii == 1``, or a scheduled
  gain), with the ``'seed'`` law or the ``'improved'`` law (drag feed-forward, signed
  along-track term, integral action, thrust limited to the rated speed U_max), which
  removes the seed law's steady-state range error.

Why the seed law leaves a range error: at steady speed ``u = u_ref`` the only thrust
left is the position feedback, so the drag ``-X_uu u_ref^2`` = 1.62 u_ref^2 N must be
produced by ``(K[0,3] + range_gain) e``: ``e = 1.62 u_ref^2 / (K[0,3] + 5)``
(0.243 m at 1.5 m/s for K[0,3] = 10, the magnitude of the position gain ``sqrt(q_x /
r_1)`` of section 4.8's weights; for the printed K the position gain acting along the
track is ``K[0,3:5] . (cos h, sin h)`` for a track heading h).  Its range term is also
unsigned: a vehicle ahead of its reference is pushed further ahead.

On the ``'fossen'`` plant (:mod:`auv_dynamics_sim.fossen`, ``params.profile == 'fossen'``)
the same functions use that plant's model: :func:`linearize` is its analytic Jacobian
(ideal actuators, checked against finite differences), :func:`drag_feedforward` its drag
curve, :func:`rated_thrust` the thrust that holds its rated 2.5 m/s; its rudder sign
(positive rudder, positive yaw rate: the opposite of the thesis plant) is in ``B``, so an
LQ gain designed on it has the right sign.  The printed gain of section 4.8 does not:
on the fossen plant it is positive feedback in yaw (README, "A REMUS 100 in a current").
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import numbers
from typing import Any, Sequence
import warnings

from auv_common.core.util import wrap_scalar
from auv_dynamics_sim.model import RemusParams
import numpy as np
import scipy.linalg

N_STATES = 6
N_INPUTS = 2
LAWS = ('seed', 'improved')
GAIN_POLICIES = ('printed', 'fixed', 'scheduled')
# The steady-state gain printed in section 4.8 ("will be used for further simulation of this
# thesis work"); K(2,3:5) are already zero there (eq 7.23).
PRINTED_K = ((24.7417, 0.0, 0.0, 6.3298, 7.7417, 0.0),
             (0.0, 9.6012, 0.0, 0.0, 0.0, -3.0132))
# K(2,3), K(2,4), K(2,5) (1-based, eq 7.23; auvControl.m gain(2,3:5) = 0)
MASKED_ENTRIES = ((1, 2), (1, 3), (1, 4))


class ControllabilityError(ValueError):
    """The linearised pair (A, B) is not controllable: rank of (7.15) < 6."""


class ObservabilityWarning(UserWarning):
    """The pair (A, sqrt(Q)) is not observable: rank of (7.17) < 6."""


class GainWarning(UserWarning):
    """A re-linearisation failed and the tracker kept its last good gain."""


# ------------------------------------------------------------------------------------------
# linearisation and gain

def linearize(x: Sequence[float], params: RemusParams) -> tuple[np.ndarray, np.ndarray]:
    """
    Linearise the 3-DOF model at a state, exactly as ``auvControl.m``.

    ``A_0`` holds the partial derivatives of the right-hand sides of (5.18)-(5.23)
    (coefficients a_ij under eq 7.24, code signs ``(Y_ur - m)``, ``Y_uv``);
    ``B_0 = [[1, 0], [0, Y_deltar u^2], [0, N_deltar u^2], 0, 0, 0]``.  Then
    ``A = inv(M) A_0`` and ``B = inv(M) B_0`` (eqs 7.24-7.25) with the full mass matrix,
    whatever ``params.profile`` is (the seed controller did this too).

    ``A`` is the exact Jacobian of the ``'coupled'`` model at zero rudder; with a rudder
    angle ``delta`` it omits the term ``2 [Y_deltar, N_deltar] u delta`` of the column
    d/du (as the code does).

    Parameters
    ----------
    x : array_like, shape (6,)
        Linearisation point ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).
    params : RemusParams
        The vehicle model (coefficients, mass matrix, ``profile``).

    Returns
    -------
    A : numpy.ndarray, shape (6, 6)
    B : numpy.ndarray, shape (6, 2)

    For the fossen plant: :func:`auv_dynamics_sim.fossen.linearize` (``x`` 6 or 8 states;
    the first six are linearised, thrust and rudder act ideally).

    """
    if params.profile == 'fossen':
        from auv_dynamics_sim.fossen import linearize as fossen_linearize
        return fossen_linearize(x, params)
    xa = np.asarray(x, dtype=float)
    if xa.shape != (N_STATES,):
        raise ValueError(f'linearize: x: expected shape (6,), found {xa.shape}')
    u, v, r, _, _, psi = xa.tolist()
    p = params
    m = p.m
    cp = math.cos(psi)
    sp = math.sin(psi)
    a0 = np.array([
        [2 * p.X_uu * abs(u), (p.X_vr + m) * r, (p.X_vr + m) * v + 2 * p.X_rr * r, 0, 0, 0],
        [(p.Y_ur - m) * r + p.Y_uv * v, 2 * p.Y_vv * abs(v) + p.Y_uv * u,
         2 * p.Y_rr * abs(r) + (p.Y_ur - m) * u, 0, 0, 0],
        [p.N_ur * r + p.N_uv * v, 2 * p.N_vv * abs(v) + p.N_uv * u,
         2 * p.N_rr * abs(r) + p.N_ur * u, 0, 0, 0],
        [cp, -sp, 0, 0, 0, -u * sp - v * cp],
        [sp, cp, 0, 0, 0, u * cp - v * sp],
        [0, 0, 1, 0, 0, 0],
    ], dtype=float)
    b0 = np.zeros((N_STATES, N_INPUTS))
    b0[0, 0] = 1.0
    b0[1, 1] = p.Y_deltar * u ** 2
    b0[2, 1] = p.N_deltar * u ** 2
    m_inv = np.linalg.inv(p.M)
    return m_inv @ a0, m_inv @ b0


def controllability_matrix(A: np.ndarray, B: np.ndarray) -> np.ndarray:
    """``[B, AB, ..., A^(n-1) B]`` (eq 7.15); shape (n, n m)."""
    blocks = [B]
    for _ in range(A.shape[0] - 1):
        blocks.append(A @ blocks[-1])
    return np.hstack(blocks)


def observability_matrix(A: np.ndarray, C: np.ndarray) -> np.ndarray:
    """``[C; CA; ...; C A^(n-1)]`` (eq 7.17); shape (n p, n)."""
    blocks = [C]
    for _ in range(A.shape[0] - 1):
        blocks.append(blocks[-1] @ A)
    return np.vstack(blocks)


def psd_sqrt(Q: np.ndarray) -> np.ndarray:
    """
    Return a factor ``C`` with ``C^T C = Q`` of a symmetric PSD ``Q`` (the sqrt(Q) of 7.17).

    For a diagonal ``Q`` this is ``diag(sqrt(q_ii))``, MATLAB's ``sqrt(Q)`` of
    ``auvControl.m``; for a general PSD ``Q`` it is ``diag(sqrt(w)) V^T`` from the
    eigendecomposition (observability of (A, C) does not depend on the factor).
    """
    Q = np.asarray(Q, dtype=float)
    if np.count_nonzero(Q - np.diag(np.diagonal(Q))) == 0:
        return np.diag(np.sqrt(np.clip(np.diagonal(Q), 0.0, None)))
    w, V = np.linalg.eigh(Q)
    return np.diag(np.sqrt(np.clip(w, 0.0, None))) @ V.T


def _check_matrix(name: str, mat: Any, shape: tuple[int, int], definite: str) -> np.ndarray:
    """
    Return ``mat`` as a float array after checking shape, finiteness, symmetry, sign.

    ``definite`` is ``'psd'`` (Q) or ``'pd'`` (R).  Raises ValueError naming ``name``.
    """
    try:
        a = np.array(mat, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'{name}: expected a {shape[0]}x{shape[1]} numeric matrix, '
                         f'found {mat!r}') from None
    if a.shape != shape:
        raise ValueError(f'{name}: expected shape {shape}, found {a.shape}')
    if not np.all(np.isfinite(a)):
        raise ValueError(f'{name}: expected finite entries, found {a.tolist()}')
    scale = max(1.0, float(np.max(np.abs(a))))
    if not np.allclose(a, a.T, rtol=0.0, atol=1e-12 * scale):
        raise ValueError(f'{name}: expected a symmetric matrix, found {a.tolist()}')
    w = np.linalg.eigvalsh(0.5 * (a + a.T))
    tol = 1e-12 * scale
    if definite == 'psd' and w.min() < -tol:
        raise ValueError(f'{name}: expected positive semi-definite (eigenvalues >= 0), '
                         f'found min eigenvalue {w.min():.6g}')
    if definite == 'pd' and w.min() <= tol:
        raise ValueError(f'{name}: expected positive definite (eigenvalues > 0), '
                         f'found min eigenvalue {w.min():.6g}')
    return a


def lq_gain(A: np.ndarray, B: np.ndarray, Q: Any, R: Any, mask: bool = True) -> np.ndarray:
    """
    Steady-state LQR gain ``K = R^-1 B^T P`` (eqs 7.12-7.13), masked as eq (7.23).

    Parameters
    ----------
    A : numpy.ndarray, shape (6, 6)
        State matrix of the linearisation (:func:`linearize`).
    B : numpy.ndarray, shape (6, 2)
        Input matrix of the linearisation (:func:`linearize`).
    Q : array_like, shape (6, 6)
        State weight, symmetric positive semi-definite (eq 7.26).
    R : array_like, shape (2, 2)
        Input weight, symmetric positive definite (eq 7.27).
    mask : bool
        Zero ``K[1, 2]``, ``K[1, 3]``, ``K[1, 4]`` (K(2,3), K(2,4), K(2,5) 1-based), as
        ``auvControl.m`` does after ``lqr``.

    Returns
    -------
    numpy.ndarray, shape (2, 6)
        ``u = -K x``; thrust row 0 (N per unit error), rudder row 1 (rad per unit error).

    Raises
    ------
    ControllabilityError
        ``rank [B AB ... A^5 B] < 6`` (eq 7.15).
    ValueError
        Bad shapes, Q not symmetric PSD, R not symmetric PD, or (after an
        :class:`ObservabilityWarning`) the ARE has no stabilising solution.

    Warns
    -----
    ObservabilityWarning
        ``rank [C; CA; ...; C A^5] < 6`` with ``C = sqrt(Q)`` (eq 7.17; the test
        ``auvControl.m`` actually performs, under the name "controllable").  The gain is
        still returned when the ARE solves.

    """
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if A.shape != (N_STATES, N_STATES):
        raise ValueError(f'A: expected shape (6, 6), found {A.shape}')
    if B.shape != (N_STATES, N_INPUTS):
        raise ValueError(f'B: expected shape (6, 2), found {B.shape}')
    if not (np.all(np.isfinite(A)) and np.all(np.isfinite(B))):
        raise ValueError('A, B: expected finite entries, found NaN or inf')
    Q = _check_matrix('Q', Q, (N_STATES, N_STATES), 'psd')
    R = _check_matrix('R', R, (N_INPUTS, N_INPUTS), 'pd')
    rank_c = int(np.linalg.matrix_rank(controllability_matrix(A, B)))
    if rank_c < N_STATES:
        raise ControllabilityError(
            f'(A, B) is not controllable: rank [B AB ... A^5 B] (eq 7.15) = {rank_c}, '
            f'expected 6 (B = {np.round(B, 6).tolist()}; the rudder column of B ~ u^2 '
            'vanishes at u = 0)')
    rank_o = int(np.linalg.matrix_rank(observability_matrix(A, psd_sqrt(Q))))
    unobservable = rank_o < N_STATES
    if unobservable:
        warnings.warn(
            f'(A, sqrt(Q)) is not observable: rank [C; CA; ...; CA^5] (eq 7.17) = {rank_o}, '
            f'expected 6 (Q diagonal = {np.diagonal(Q).tolist()}); some states carry no '
            'weight, the closed loop may not be asymptotically stable',
            ObservabilityWarning, stacklevel=2)
    try:
        P = scipy.linalg.solve_continuous_are(A, B, Q, R)
    except (np.linalg.LinAlgError, ValueError) as exc:
        why = ' (A, sqrt(Q)) is not observable (eq 7.17) and' if unobservable else ''
        raise ValueError(f'lq_gain: the Riccati equation (7.13) has no stabilising solution:'
                         f'{why} scipy reports: {exc}') from exc
    if not np.all(np.isfinite(P)):
        raise ValueError('lq_gain: the Riccati equation (7.13) returned a non-finite P')
    K = np.linalg.solve(R, B.T @ P)
    if unobservable:
        worst = float(np.max(np.linalg.eigvals(A - B @ K).real))
        if worst > -1e-9:
            warnings.warn(f'lq_gain: (A, sqrt(Q)) is not observable (eq 7.17) and the '
                          f'(unmasked) closed loop A - BK is not asymptotically stable: '
                          f'max Re(eig) = {worst:.3g} 1/s',
                          ObservabilityWarning, stacklevel=2)
    if mask:
        for i, j in MASKED_ENTRIES:
            K[i, j] = 0.0
    return K


# ------------------------------------------------------------------------------------------
# control laws

def _errors(x: Sequence[float], x_ref: Sequence[float]) -> list:
    xs = x.tolist() if type(x) is np.ndarray else [float(e) for e in x]
    rs = x_ref.tolist() if type(x_ref) is np.ndarray else [float(e) for e in x_ref]
    if len(xs) != N_STATES or len(rs) != N_STATES:
        raise ValueError(f'control: x, x_ref: expected 6 elements each, found {len(xs)} '
                         f'and {len(rs)}')
    e = [xs[i] - rs[i] for i in range(N_STATES)]
    # wrap to (-pi, pi] only when needed: wrap_scalar's (e + pi) - pi is not exact for
    # small e, and auvControl.m's while loop leaves an error inside the interval untouched
    if not -math.pi < e[5] <= math.pi:
        e[5] = wrap_scalar(e[5])
    return e


def _feedback(K: np.ndarray, e: list) -> tuple[float, float]:
    k0, k1 = K.tolist() if type(K) is np.ndarray else K
    return (-(k0[0] * e[0] + k0[1] * e[1] + k0[2] * e[2] + k0[3] * e[3] + k0[4] * e[4]
              + k0[5] * e[5]),
            -(k1[0] * e[0] + k1[1] * e[1] + k1[2] * e[2] + k1[3] * e[3] + k1[4] * e[4]
              + k1[5] * e[5]))


def rated_thrust(params: RemusParams) -> float:
    """
    Thrust (N) that holds the rated speed ``U_max`` (Table 2.1): ``-X_uu U_max^2``.

    From eq (5.18) at ``v = r = 0``, ``u_dot = 0``: with at most this thrust the vehicle
    never exceeds ``U_max`` (13.44 N for 2.88 m/s; the thesis's clamp of 19.845 N holds
    3.50 m/s).  Fossen plant: :func:`auv_dynamics_sim.fossen.rated_thrust` (38.18 N, the
    drag at its rated 2.5 m/s through the water).
    """
    if params.profile == 'fossen':
        from auv_dynamics_sim.fossen import rated_thrust as fossen_rated
        return fossen_rated(params)
    return min(-params.X_uu * params.U_max * params.U_max, params.thrust_max)


def _clamp(thrust: float, rudder: float, params: RemusParams,
           t_max: float | None = None) -> np.ndarray:
    t_max = params.thrust_max if t_max is None else t_max
    r_max = params.rudder_max
    # proper clamp: a large negative thrust gives 0 N (the printed code gives +19.845 N)
    thrust = 0.0 if thrust < 0.0 else (t_max if thrust > t_max else thrust)
    rudder = -r_max if rudder < -r_max else (r_max if rudder > r_max else rudder)
    return np.array((thrust, rudder))


def control(x: Sequence[float], x_ref: Sequence[float], K: np.ndarray, params: RemusParams,
            range_gain: float = 5.0, uss: float = 0.0) -> np.ndarray:
    """
    Apply the seed control law of ``auvControl.m``.

    ``err = x - x_ref`` with the heading error wrapped to (-pi, pi];
    ``deltaU = -K err``; ``thrust = deltaU[0] + uss + range_gain sqrt(ex^2 + ey^2)``
    (eq 6.11; always >= 0: the range term is unsigned), ``rudder = deltaU[1]``; then
    rudder clamped to +-rudder_max (eq 7.30) and thrust to [0, thrust_max] (eq 7.29).

    Parameters
    ----------
    x, x_ref : array_like, shape (6,)
        State and reference ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).
    K : numpy.ndarray, shape (2, 6)
        The LQ gain (:func:`lq_gain`).
    params : RemusParams
        The vehicle model (thrust and rudder limits).
    range_gain : float
        N/m, gain of the range error (``auvControl.m`` range_gain = 5).
    uss : float
        N, thrust feed-forward (``auvControl.m`` computes ``0.7938 speed^2`` then sets 0).

    Returns
    -------
    numpy.ndarray, shape (2,)
        ``[thrust N, rudder rad]``.

    """
    e = _errors(x, x_ref)
    du0, du1 = _feedback(K, e)
    range_error = math.sqrt(e[3] ** 2 + e[4] ** 2)
    range_comp = 0.0 if range_error == 0 else range_gain * range_error
    return _clamp(du0 + uss + range_comp, du1, params)


def along_track_error(x: Sequence[float], x_ref: Sequence[float]) -> float:
    """
    Signed along-track error, m: ``(p_ref - p) . (cos psi_ref, sin psi_ref)``.

    Positive when the reference point is ahead of the vehicle along the reference
    heading.
    """
    psi_ref = float(x_ref[5])
    return ((float(x_ref[3]) - float(x[3])) * math.cos(psi_ref)
            + (float(x_ref[4]) - float(x[4])) * math.sin(psi_ref))


def drag_feedforward(u_ref: float, params: RemusParams) -> float:
    """
    Thrust that balances the axial drag at speed ``u_ref``: ``-X_uu u_ref |u_ref|``, N.

    From eq (5.18) at ``v = r = 0``, ``u_dot = 0``.  Fossen plant: its drag curve,
    :func:`auv_dynamics_sim.fossen.drag_thrust` (13.77 N at 1.5 m/s).
    """
    if params.profile == 'fossen':
        from auv_dynamics_sim.fossen import drag_thrust
        return drag_thrust(u_ref, params)
    return -params.X_uu * u_ref * abs(u_ref)


def control_improved(x: Sequence[float], x_ref: Sequence[float], K: np.ndarray,
                     params: RemusParams, along_gain: float = 5.0,
                     integral_thrust: float = 0.0) -> np.ndarray:
    """
    Apply the improved law: seed feedback, drag feed-forward, signed along-track term.

    ``thrust = -K[0] err - X_uu u_ref |u_ref| + along_gain e_at + integral_thrust``,
    ``rudder = -K[1] err``, with ``e_at`` = :func:`along_track_error` (m, positive when
    the reference is ahead), then clamped like :func:`control` except that the thrust is
    limited to :func:`rated_thrust` (the law never drives the vehicle above its rated
    speed ``U_max``).  At steady speed the feed-forward carries the drag, so no position
    error is needed to hold the speed.

    Parameters
    ----------
    x, x_ref : array_like, shape (6,)
        State and reference ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).
    K : numpy.ndarray, shape (2, 6)
        The LQ gain (:func:`lq_gain`).
    params : RemusParams
        The vehicle model (drag, thrust and rudder limits).
    along_gain : float
        N/m.
    integral_thrust : float
        N, the integral action ``ki * integral(e_at dt)`` (already clamped).

    Returns
    -------
    numpy.ndarray, shape (2,)

    """
    return _clamp(*_improved_unclamped(x, x_ref, K, params, along_gain, integral_thrust),
                  params, rated_thrust(params))


def _improved_unclamped(x: Sequence[float], x_ref: Sequence[float], K: np.ndarray,
                        params: RemusParams, along_gain: float,
                        integral_thrust: float) -> tuple[float, float]:
    e = _errors(x, x_ref)
    du0, du1 = _feedback(K, e)
    thrust = (du0 + drag_feedforward(float(x_ref[0]), params)
              + along_gain * along_track_error(x, x_ref) + integral_thrust)
    return thrust, du1


# ------------------------------------------------------------------------------------------
# configuration and tracker

SCHED_ON = ('reference', 'state', 'mixed')


@dataclass(frozen=True, eq=False)
class ControllerConfig:
    """
    Configuration of one vehicle's LQ tracker (frozen; validated on construction).

    Attributes
    ----------
    Q : numpy.ndarray, shape (6, 6)
        State weight, symmetric PSD (eq 7.26); default diag(0, 0, 0, 500, 500, 1500)
        (section 4.8).  Stored read-only.
    R : numpy.ndarray, shape (2, 2)
        Input weight, symmetric PD (eq 7.27); default diag(5, 500) (section 4.8).
    law : {'seed', 'improved'}
        ``'seed'``: :func:`control` (``auvControl.m``); ``'improved'``:
        :func:`control_improved` plus integral action.
    gain_policy : {'printed', 'fixed', 'scheduled'}
        ``'printed'``: the gain ``K_printed`` (default: the K printed in section 4.8) at
        every step, no linearisation (``x_lin`` is NaN).  ``'fixed'``: linearise once, at
        the first step, at the current state, and keep the gain (``auvControl.m``,
        ``ii == 1``).  ``'scheduled'``: linearise at the
        straight-line point ``[max(u_op, lin_speed_min), 0, 0, X, Y, psi_op]`` and again
        whenever ``|wrap(psi_op - psi_lin)| > sched_heading_deg`` or
        ``|u_op - u_lin| > sched_speed``.
    sched_on : {'reference', 'state', 'mixed'}
        Operating point ``(u_op, psi_op)`` of the scheduled policy: ``'reference'`` uses
        the reference ``(u_ref, psi_ref)`` (linearisation about the commanded straight
        line, the default: it re-linearises rarely and survives larger transients);
        ``'state'`` uses the vehicle's current ``(u, psi)``; ``'mixed'`` the vehicle's
        speed and the reference's heading ``(u, psi_ref)``: the rudder authority
        (``~ u^2``) of the speed the vehicle actually runs at -- a vehicle sprinting at
        2.5 m/s to its slot with a gain designed at the reference's 1.5 m/s limit-cycles
        its rudder on the fossen plant -- and the position gains along the commanded
        line (oriented along a crabbing hull they turn along-track errors into rudder).
    sched_heading_deg : float
        deg, heading change that triggers a new gain (scheduled policy).
    sched_speed : float
        m/s, speed change that triggers a new gain (scheduled policy).
    lin_speed_min : float
        m/s, floor on the linearisation speed (B's rudder column is ``~ u^2``: zero at
        rest); also used when the fixed policy's first linearisation is uncontrollable.
    range_gain : float
        N/m, seed law's range-error gain (``auvControl.m``: 5).
    uss : float
        N, seed law's thrust feed-forward (``auvControl.m``: 0, Uss off).
    mask : bool or None
        Zero K(2,3), K(2,4), K(2,5) (eq 7.23).  None (default): True for the fixed policy
        (the seed), False for the scheduled one -- the masked gain designed at cruise
        speed is unstable (it drops the yaw-rate feedback of a directionally unstable
        vehicle); the seed's masked gain works only because it was computed at 0.1 m/s.
    along_gain : float
        N/m, improved law's signed along-track gain.
    ki : float
        N/(m s), improved law's integral gain on the along-track error (0: off).
    integral_limit : float
        N, anti-windup clamp on the integral thrust ``|ki * integral| <= integral_limit``;
        the integral also stops while the thrust saturates in the direction of the error.
    position_error_max : float
        m, bound on the length of the position error ``(X - X_ref, Y - Y_ref)`` the law
        sees (the reference point is moved toward the vehicle; ``math.inf``: none, the
        thesis).  The LQ gain is a small-error design: on the fossen plant its rudder
        position gain (0.83 rad/m) saturates the rudder for errors above 0.3 m, and a
        wing tens of metres from its slot, with that error not along its reference
        heading, circled at full rudder in scenario 3 in a current; bounded, large errors
        are left to the planner's line-of-sight heading, which is designed for them.
    K_printed : numpy.ndarray, shape (2, 6)
        The gain of the ``'printed'`` policy (default :data:`PRINTED_K`, section 4.8).
        Stored read-only.

    """

    Q: Any = ((0.0, 0, 0, 0, 0, 0), (0, 0.0, 0, 0, 0, 0), (0, 0, 0.0, 0, 0, 0),
              (0, 0, 0, 500.0, 0, 0), (0, 0, 0, 0, 500.0, 0), (0, 0, 0, 0, 0, 1500.0))
    R: Any = ((5.0, 0.0), (0.0, 500.0))
    law: str = 'seed'
    gain_policy: str = 'fixed'
    sched_on: str = 'reference'
    sched_heading_deg: float = 10.0
    sched_speed: float = 0.25
    lin_speed_min: float = 0.1
    range_gain: float = 5.0
    uss: float = 0.0
    mask: bool | None = None
    along_gain: float = 5.0
    ki: float = 0.5
    integral_limit: float = 5.0
    position_error_max: float = math.inf
    K_printed: Any = PRINTED_K

    def __post_init__(self) -> None:
        for name in ('Q', 'R', 'K_printed'):
            try:
                a = np.array(getattr(self, name), dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f'ControllerConfig.{name}: expected a numeric matrix, '
                                 f'found {getattr(self, name)!r}') from None
            a.setflags(write=False)
            object.__setattr__(self, name, a)
        validate_controller(self)

    @property
    def effective_mask(self) -> bool:
        """Return the mask actually applied: ``mask``, or (None) True iff the policy is fixed."""
        if self.mask is None:
            return self.gain_policy == 'fixed'
        return bool(self.mask)

    @classmethod
    def from_diag(cls, Q_diag: Sequence[float], R_diag: Sequence[float],
                  **kwargs: Any) -> 'ControllerConfig':
        """Build from the diagonals of Q (6 values) and R (2 values); other fields by name."""
        q = np.asarray(Q_diag, dtype=float)
        r = np.asarray(R_diag, dtype=float)
        if q.shape != (N_STATES,):
            raise ValueError(f'ControllerConfig.Q_diag: expected 6 values, found shape '
                             f'{q.shape}')
        if r.shape != (N_INPUTS,):
            raise ValueError(f'ControllerConfig.R_diag: expected 2 values, found shape '
                             f'{r.shape}')
        return cls(Q=np.diag(q), R=np.diag(r), **kwargs)


def validate_controller(cfg: ControllerConfig) -> None:
    """
    Check a :class:`ControllerConfig`; raise ValueError naming the field.

    Q must be 6x6 symmetric PSD, R 2x2 symmetric PD, ``law``, ``gain_policy`` and
    ``sched_on`` known, ``mask`` a bool or None, the thresholds and ``lin_speed_min``
    positive, the gains and the integral limit >= 0, ``uss`` finite.
    """
    _check_matrix('ControllerConfig.Q', cfg.Q, (N_STATES, N_STATES), 'psd')
    _check_matrix('ControllerConfig.R', cfg.R, (N_INPUTS, N_INPUTS), 'pd')
    K = np.asarray(cfg.K_printed)
    if K.shape != (N_INPUTS, N_STATES) or not np.all(np.isfinite(K)):
        raise ValueError(f'ControllerConfig.K_printed: expected a finite 2x6 matrix, found '
                         f'shape {K.shape}' + ('' if K.shape != (N_INPUTS, N_STATES)
                                               else ' with non-finite entries'))
    for name, choices in (('law', LAWS), ('gain_policy', GAIN_POLICIES),
                          ('sched_on', SCHED_ON)):
        val = getattr(cfg, name)
        if val not in choices:
            raise ValueError(f'ControllerConfig.{name}: expected one of {list(choices)}, '
                             f'found {val!r}')
    if cfg.mask is not None and not isinstance(cfg.mask, (bool, np.bool_)):
        raise ValueError(f'ControllerConfig.mask: expected True, False or None, '
                         f'found {cfg.mask!r}')
    for name, sign in (('sched_heading_deg', '>0'), ('sched_speed', '>0'),
                       ('lin_speed_min', '>0'), ('range_gain', '>=0'), ('uss', ''),
                       ('along_gain', '>=0'), ('ki', '>=0'), ('integral_limit', '>=0')):
        val = getattr(cfg, name)
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Real) \
                or not math.isfinite(val):
            raise ValueError(f'ControllerConfig.{name}: expected a finite number, '
                             f'found {val!r}')
        if sign == '>0' and not val > 0.0:
            raise ValueError(f'ControllerConfig.{name}: expected > 0, found {val!r}')
        if sign == '>=0' and val < 0.0:
            raise ValueError(f'ControllerConfig.{name}: expected >= 0, found {val!r}')
    val = cfg.position_error_max
    if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Real) \
            or not val > 0.0:
        raise ValueError(f'ControllerConfig.position_error_max: expected a positive number '
                         f'(m) or inf, found {val!r}')


class LQTracker:
    """
    The LQ tracker of one vehicle: gain policy + control law (chapter 4).

    Parameters
    ----------
    cfg : ControllerConfig
    params : RemusParams

    Attributes
    ----------
    K : numpy.ndarray, shape (2, 6), or None
        Current gain (read-only; None before the first step).
    x_lin : numpy.ndarray, shape (6,), or None
        Linearisation point of ``K``.
    last_relinearized : bool
        True when a new gain was computed during the last :meth:`step`.
    n_relin : int
        Number of gains computed so far.
    integral : float
        m s, integral of the along-track error (improved law).

    Warns
    -----
    GainWarning
        When a re-linearisation is uncontrollable and the last good gain is kept, or when
        the fixed policy's first point (e.g. a vehicle at rest) is uncontrollable and the
        straight-line point with ``u = lin_speed_min`` is used instead.

    """

    def __init__(self, cfg: ControllerConfig, params: RemusParams) -> None:
        validate_controller(cfg)
        self.cfg = cfg
        self.params = params
        self._mask = cfg.effective_mask
        self._heading_th = math.radians(cfg.sched_heading_deg)
        self.reset()

    def reset(self) -> None:
        """Forget the gain and the integral state (the next step linearises again)."""
        self.K: np.ndarray | None = None
        self.x_lin: np.ndarray | None = None
        self.last_relinearized = False
        self.n_relin = 0
        self.integral = 0.0
        self._t_prev: float | None = None

    def restart(self, x: Sequence[float], x_ref: Sequence[float]) -> bool:
        """
        Take over a vehicle in motion (a controller started after t = 0).

        The first state such a controller sees can be a drifting, spinning hull, so the
        gain is not linearised there: a ``'fixed'`` policy becomes ``'scheduled'`` (measured
        in scenario 1 with a restart at t = 40 s: a fixed gain at the straight-line point
        ends about 100 m off its slot, the scheduled one recovers) and the first gain is
        linearised at the straight-line point ``[max(u_op, lin_speed_min), 0, 0, X, Y,
        psi_op]``.  A ``'printed'`` policy keeps the printed gain.

        Returns
        -------
        bool
            True when a gain was set here (then ``K`` and ``x_lin`` hold it and
            ``last_relinearized`` is True); False when the straight-line gain failed and
            the next :meth:`step` linearises as usual, or for the printed policy.

        """
        import dataclasses
        if self.cfg.gain_policy == 'printed':
            return False
        if self.cfg.gain_policy == 'fixed':
            self.cfg = dataclasses.replace(self.cfg, gain_policy='scheduled')
            self._mask = self.cfg.effective_mask
        xa, ra = np.asarray(x, dtype=float), np.asarray(x_ref, dtype=float)
        point = self._straight_point(xa, ra)
        try:
            K = self._gain_at(point)
        except ValueError:
            return False
        self._set_gain(K, point)
        return True

    def _operating_point(self, x: np.ndarray, x_ref: np.ndarray) -> tuple[float, float]:
        if self.cfg.sched_on == 'reference':
            return float(x_ref[0]), float(x_ref[5])
        if self.cfg.sched_on == 'mixed':
            return float(x[0]), float(x_ref[5])
        return float(x[0]), float(x[5])

    def _straight_point(self, x: np.ndarray, x_ref: np.ndarray) -> np.ndarray:
        u_op, psi_op = self._operating_point(x, x_ref)
        return np.array([max(u_op, self.cfg.lin_speed_min), 0.0, 0.0,
                         float(x[3]), float(x[4]), psi_op])

    def _gain_at(self, point: np.ndarray) -> np.ndarray:
        A, B = linearize(point, self.params)
        return lq_gain(A, B, self.cfg.Q, self.cfg.R, mask=self._mask)

    def _relinearize(self, x: np.ndarray, x_ref: np.ndarray) -> None:
        if self.cfg.gain_policy == 'printed':
            self._set_gain(np.array(self.cfg.K_printed), np.full(N_STATES, np.nan))
            return
        if self.cfg.gain_policy == 'fixed':
            point = x.copy()
        else:
            point = self._straight_point(x, x_ref)
        try:
            K = self._gain_at(point)
        except ControllabilityError as exc:
            if self.K is not None:
                warnings.warn(f'LQTracker: re-linearisation at x = {point.tolist()} failed '
                              f'({exc}); keeping the last good gain', GainWarning,
                              stacklevel=3)
                return
            fallback = np.array([self.cfg.lin_speed_min, 0.0, 0.0,
                                 float(x[3]), float(x[4]), float(x[5])])
            if np.array_equal(fallback, point):
                raise
            warnings.warn(f'LQTracker: linearisation at x = {point.tolist()} failed ({exc}); '
                          f'linearising at {fallback.tolist()} instead', GainWarning,
                          stacklevel=3)
            K = self._gain_at(fallback)
            point = fallback
        self._set_gain(K, point)

    def _set_gain(self, K: np.ndarray, point: np.ndarray) -> None:
        K.setflags(write=False)
        point.setflags(write=False)
        self.K = K
        self.x_lin = point
        self.n_relin += 1
        self.last_relinearized = True

    def _needs_gain(self, x: np.ndarray, x_ref: np.ndarray) -> bool:
        if self.K is None:
            return True
        if self.cfg.gain_policy in ('fixed', 'printed'):
            return False
        u_op, psi_op = self._operating_point(x, x_ref)
        xl = self.x_lin
        return (abs(wrap_scalar(psi_op - float(xl[5]))) > self._heading_th
                or abs(u_op - float(xl[0])) > self.cfg.sched_speed)

    def step(self, t: float, x: Sequence[float], x_ref: Sequence[float]) -> np.ndarray:
        """
        Compute this step's input (eqs 7.21-7.23 and the chosen law).

        Parameters
        ----------
        t : float
            s, time of the step (the integral action uses the difference to the previous
            step's time).
        x, x_ref : array_like, shape (6,)
            State and reference ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).

        Returns
        -------
        numpy.ndarray, shape (2,)
            ``[thrust N, rudder rad]`` within the actuator limits.

        """
        xa = np.array(x, dtype=float)
        ra = np.array(x_ref, dtype=float)
        if xa.shape != (N_STATES,) or ra.shape != (N_STATES,):
            raise ValueError(f'LQTracker.step: x, x_ref: expected shape (6,), found '
                             f'{xa.shape} and {ra.shape}')
        self.last_relinearized = False
        if self._needs_gain(xa, ra):
            self._relinearize(xa, ra)
        cfg = self.cfg
        if cfg.position_error_max < math.inf:
            ex, ey = float(ra[3] - xa[3]), float(ra[4] - xa[4])
            dist = math.hypot(ex, ey)
            if dist > cfg.position_error_max:
                f = cfg.position_error_max / dist
                ra[3] = xa[3] + f * ex
                ra[4] = xa[4] + f * ey
        if cfg.law == 'seed':
            tau = control(xa, ra, self.K, self.params, cfg.range_gain, cfg.uss)
        else:
            dt = 0.0 if self._t_prev is None else max(0.0, float(t) - self._t_prev)
            e_at = along_track_error(xa, ra)
            integral = self.integral
            if cfg.ki > 0.0:
                lim = cfg.integral_limit / cfg.ki
                integral = min(max(integral + e_at * dt, -lim), lim)
            thrust, rudder = _improved_unclamped(xa, ra, self.K, self.params,
                                                 cfg.along_gain, cfg.ki * integral)
            # anti-windup: clamp (above) and no integration while the thrust saturates in
            # the direction the error pushes it (conditional integration)
            t_rated = rated_thrust(self.params)
            if not ((thrust > t_rated and e_at > 0.0)
                    or (thrust < 0.0 and e_at < 0.0)):
                self.integral = integral
            tau = _clamp(thrust, rudder, self.params, t_rated)
        self._t_prev = float(t)
        return tau
