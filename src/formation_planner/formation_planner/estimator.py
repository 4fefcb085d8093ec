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
Target state estimation from sonar contacts (pure, no ROS).

Two methods, chosen by :class:`EstimatorConfig` ``method``:

``'finite_difference'``
    The thesis's method (section 4.7: "the translational velocity of the target can be
    determined by simple computation of subsequent positions and time between
    samples").  Velocity = (latest position - position ``fd_baseline`` contacts earlier)
    / (the actual time between those contacts), so a missed contact does not bias it.
    Between contacts the target is predicted at constant velocity.  With noise-free
    contacts of a constant-velocity target the velocity is exact.
``'kalman'``
    A constant-velocity Kalman filter on ``[x, y, vx, vy]`` with white-acceleration
    process noise of spectral density ``q`` (m^2/s^3) and a measurement covariance built
    from the sonar's range and bearing noise (see :func:`polar_measurement_cov`).  It
    coasts between contacts (the covariance grows) and reports its covariance.

Velocity is *unknown* until two contacts with different stamps have been received:
the estimate then has ``heading = None`` and ``speed = None``, and the planner falls
back to the line-of-sight heading and a configured speed.  A target whose velocity is
(numerically) zero also has ``heading = None`` (a stopped target has no heading) and
``speed = 0.0``.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from auv_common.core.frames import Contact  # noqa: F401 (re-exported: the planner's input)
from auv_common.core.lockstep import covariance_defect  # noqa: F401 (re-exported)
import numpy as np

__all__ = [
    'Contact', 'TargetEstimate', 'EstimatorConfig', 'validate_estimator',
    'polar_measurement_cov', 'TargetEstimator', 'METHODS',
]

METHODS = ('finite_difference', 'kalman')

# a speed below this (m/s) has no meaningful heading
_MIN_SPEED_FOR_HEADING = 1e-9


@dataclass(frozen=True, eq=False)
class TargetEstimate:
    """
    A target estimate valid at ``stamp``.

    Attributes
    ----------
    stamp : float
        Time (s) at which ``x, y`` apply.  The estimates a planner *broadcasts* are
        stamped with the time of the last contact that went into them, so that "fresher"
        means "newer information" (see :mod:`formation_planner.planner`).
    x, y : float
        Target position in ``map`` (m).
    heading : float or None
        Target course (rad, (-pi, pi]); None when unknown (fewer than two contacts, or
        target not moving).
    speed : float or None
        Target speed over ground (m/s); None when unknown (fewer than two contacts).
    cov : numpy.ndarray (4, 4) or None
        Covariance over ``[x, y, vx, vy]`` (m^2, m^2/s, m^2/s^2) from the Kalman filter;
        None for the finite-difference method.  Read-only.

    """

    stamp: float
    x: float
    y: float
    heading: float | None = None
    speed: float | None = None
    cov: np.ndarray | None = None

    def __post_init__(self):
        if self.cov is not None:
            c = np.array(self.cov, dtype=float)
            if c.shape != (4, 4):
                raise ValueError(f'TargetEstimate.cov: expected shape (4, 4), found {c.shape}')
            c.setflags(write=False)
            object.__setattr__(self, 'cov', c)

    @property
    def position_std(self) -> float | None:
        """
        Return the 1-sigma position uncertainty (m).

        The sqrt of the largest eigenvalue of the position block of ``cov``; None without
        a covariance (finite-difference estimates).
        """
        if self.cov is None:
            return None
        return float(math.sqrt(max(0.0, float(np.linalg.eigvalsh(self.cov[:2, :2])[-1]))))

    @property
    def velocity_known(self) -> bool:
        """Return True when ``speed`` is known (heading may still be None for speed 0)."""
        return self.speed is not None

    @property
    def velocity(self) -> tuple[float, float]:
        """``(vx, vy)`` in ``map`` (m/s); ``(0, 0)`` when unknown."""
        if self.speed is None or self.heading is None:
            return 0.0, 0.0
        return self.speed * math.cos(self.heading), self.speed * math.sin(self.heading)

    def extrapolate(self, t: float, q: float = 0.0) -> 'TargetEstimate':
        """
        Return the estimate moved to time ``t`` at constant velocity (position only if unknown).

        The covariance, if any, is propagated with the constant-velocity model and
        process noise density ``q`` (m^2/s^3) over ``t - stamp``.
        """
        dt = t - self.stamp
        if dt == 0.0:
            return self
        vx, vy = self.velocity
        cov = None
        if self.cov is not None:
            cov = _propagate_cov(self.cov, dt, q)
        return TargetEstimate(t, self.x + vx * dt, self.y + vy * dt, self.heading,
                              self.speed, cov)


@dataclass(frozen=True)
class EstimatorConfig:
    """
    Parameters of the target estimator.

    Attributes
    ----------
    method : str
        ``'finite_difference'`` (thesis, section 4.7) or ``'kalman'``.
    fd_baseline : int
        Finite difference: velocity from the latest contact and the one ``fd_baseline``
        contacts earlier (1 = successive contacts, the thesis); larger values average
        measurement noise over a longer baseline.  Until that many contacts exist the
        longest available baseline is used.
    q : float
        Kalman: white-acceleration spectral density (m^2/s^3).
    range_noise_std, bearing_noise_std : float
        Kalman: sonar noise (m, rad) used for the measurement covariance; normally the
        sonar's own values.
    min_meas_std : float
        Kalman: floor on the measurement standard deviation (m) so that noise-free
        contacts do not make the innovation covariance singular.
    init_vel_std : float
        Kalman: prior standard deviation (m/s) of each velocity component at the first
        contact.

    """

    method: str = 'finite_difference'
    fd_baseline: int = 1
    q: float = 0.01
    range_noise_std: float = 0.0
    bearing_noise_std: float = 0.0
    min_meas_std: float = 0.05
    init_vel_std: float = 3.0


def validate_estimator(cfg: EstimatorConfig) -> EstimatorConfig:
    """Check an :class:`EstimatorConfig`; raise ``ValueError`` naming the bad field."""
    if cfg.method not in METHODS:
        raise ValueError(f'estimator.method: expected one of {METHODS}, found {cfg.method!r}')
    if not isinstance(cfg.fd_baseline, int) or isinstance(cfg.fd_baseline, bool) \
            or cfg.fd_baseline < 1:
        raise ValueError(f'estimator.fd_baseline: expected an integer >= 1, '
                         f'found {cfg.fd_baseline!r}')
    for name, lo_strict in (('q', False), ('range_noise_std', False),
                            ('bearing_noise_std', False), ('min_meas_std', True),
                            ('init_vel_std', True)):
        v = getattr(cfg, name)
        ok = isinstance(v, (int, float)) and math.isfinite(v) and (v > 0 if lo_strict else v >= 0)
        if not ok:
            rel = '> 0' if lo_strict else '>= 0'
            raise ValueError(f'estimator.{name}: expected a finite number {rel}, found {v!r}')
    return cfg


def polar_measurement_cov(rng: float, phi_true: float, range_std: float, bearing_std: float,
                          min_std: float = 0.0) -> np.ndarray:
    """
    Cartesian covariance (2x2, m^2) of a position measured by range and bearing.

    Linearised: along the line of sight the std is ``range_std``, across it
    ``rng * bearing_std``; each is floored at ``min_std``.
    """
    s_r = max(range_std, min_std)
    s_b = max(rng * bearing_std, min_std)
    c = math.cos(phi_true)
    s = math.sin(phi_true)
    a = s_r * s_r
    b = s_b * s_b
    return np.array([[a * c * c + b * s * s, (a - b) * c * s],
                     [(a - b) * c * s, a * s * s + b * c * c]])


def _F(dt: float) -> np.ndarray:
    return np.array([[1.0, 0.0, dt, 0.0],
                     [0.0, 1.0, 0.0, dt],
                     [0.0, 0.0, 1.0, 0.0],
                     [0.0, 0.0, 0.0, 1.0]])


def _Qd(dt: float, q: float) -> np.ndarray:
    """Discrete process noise of the continuous white-acceleration CV model."""
    a = q * dt ** 3 / 3.0
    b = q * dt ** 2 / 2.0
    c = q * dt
    return np.array([[a, 0.0, b, 0.0],
                     [0.0, a, 0.0, b],
                     [b, 0.0, c, 0.0],
                     [0.0, b, 0.0, c]])


def _propagate_cov(P: np.ndarray, dt: float, q: float) -> np.ndarray:
    F = _F(dt)
    return F @ P @ F.T + _Qd(abs(dt), q)


def _heading_speed(vx: float, vy: float) -> tuple[float | None, float]:
    speed = math.hypot(vx, vy)
    if speed < _MIN_SPEED_FOR_HEADING:
        return None, speed
    return math.atan2(vy, vx), speed


class TargetEstimator:
    """
    Target position/velocity estimator fed with contact positions in ``map``.

    Parameters
    ----------
    cfg : EstimatorConfig
        Method and parameters (validated here).

    Notes
    -----
    ``update`` must be called with non-decreasing stamps (``ValueError`` otherwise).
    Two updates with the same stamp: the later position replaces the earlier one.

    """

    def __init__(self, cfg: EstimatorConfig | None = None):
        self.cfg = validate_estimator(cfg if cfg is not None else EstimatorConfig())
        self.n_updates = 0
        # finite difference: recent (stamp, x, y) samples, oldest first
        self._samples: list[tuple[float, float, float]] = []
        self._v: tuple[float, float] | None = None
        # kalman
        self._xk: np.ndarray | None = None
        self._P: np.ndarray | None = None
        self._tk: float | None = None
        self._t_first: float | None = None

    @property
    def has_contact(self) -> bool:
        """Return True once at least one contact has been received."""
        return self.n_updates > 0

    @property
    def last_stamp(self) -> float | None:
        """Stamp (s) of the latest contact, or None."""
        if self.cfg.method == 'kalman':
            return self._tk
        return self._samples[-1][0] if self._samples else None

    def update(self, contact_xy: tuple[float, float], stamp: float,
               meas_cov: np.ndarray | None = None) -> None:
        """
        Add a measured target position.

        Parameters
        ----------
        contact_xy : (float, float)
            Target position in ``map`` (m), e.g. from
            :func:`formation_planner.geometry.target_from_contact`.
        stamp : float
            Time of the contact (s).
        meas_cov : numpy.ndarray (2, 2), optional
            Kalman only: measurement covariance (m^2); default isotropic
            ``max(range_noise_std, min_meas_std)^2``.

        """
        last = self.last_stamp
        if last is not None and stamp < last:
            raise ValueError(f'TargetEstimator.update: stamp must not decrease, '
                             f'expected >= {last}, found {stamp}')
        xm = float(contact_xy[0])
        ym = float(contact_xy[1])
        if self.cfg.method == 'kalman':
            self._kalman_update(xm, ym, stamp, meas_cov)
        else:
            self._fd_update(xm, ym, stamp)
        self.n_updates += 1

    # -- finite difference -------------------------------------------------------------
    def _fd_update(self, xm: float, ym: float, stamp: float) -> None:
        s = self._samples
        if s and s[-1][0] == stamp:
            s[-1] = (stamp, xm, ym)
        else:
            s.append((stamp, xm, ym))
            if len(s) > self.cfg.fd_baseline + 1:
                del s[0]
        if len(s) >= 2:
            t0, x0, y0 = s[0]
            dt = stamp - t0
            self._v = ((xm - x0) / dt, (ym - y0) / dt)

    # -- kalman ------------------------------------------------------------------------
    def _kalman_update(self, xm: float, ym: float, stamp: float,
                       meas_cov: np.ndarray | None) -> None:
        if meas_cov is None:
            s = max(self.cfg.range_noise_std, self.cfg.min_meas_std)
            R = np.diag([s * s, s * s])
        else:
            R = np.asarray(meas_cov, dtype=float)
            if R.shape != (2, 2):
                raise ValueError(f'TargetEstimator.update: meas_cov expected shape (2, 2), '
                                 f'found {R.shape}')
            f2 = self.cfg.min_meas_std ** 2
            R = R.copy()
            R[0, 0] = max(R[0, 0], f2)
            R[1, 1] = max(R[1, 1], f2)
        if self._xk is None:
            v2 = self.cfg.init_vel_std ** 2
            self._xk = np.array([xm, ym, 0.0, 0.0])
            P = np.zeros((4, 4))
            P[:2, :2] = R
            P[2, 2] = P[3, 3] = v2
            self._P = P
            self._tk = stamp
            self._t_first = stamp
            return
        dt = stamp - self._tk
        if dt > 0.0:
            F = _F(dt)
            xp = F @ self._xk
            Pp = F @ self._P @ F.T + _Qd(dt, self.cfg.q)
        else:
            xp = self._xk
            Pp = self._P
        innov = np.array([xm - xp[0], ym - xp[1]])
        S = Pp[:2, :2] + R
        K = np.linalg.solve(S, Pp[:2, :]).T          # (4, 2) = Pp H^T S^-1 (S symmetric)
        self._xk = xp + K @ innov
        IKH = np.eye(4)
        IKH[:, :2] -= K
        P = IKH @ Pp @ IKH.T + K @ R @ K.T           # Joseph form
        self._P = 0.5 * (P + P.T)
        self._tk = stamp

    # -- outputs -----------------------------------------------------------------------
    def estimate(self) -> TargetEstimate | None:
        """Estimate at the time of the latest contact (the filter's posterior), or None."""
        if not self.has_contact:
            return None
        return self.predict(self.last_stamp)

    def predict(self, t: float) -> TargetEstimate | None:
        """
        Estimate at time ``t`` (s), predicted at constant velocity; None before any contact.

        Does not change the estimator.  For ``'kalman'`` the returned covariance grows
        with ``t - last contact`` (coasting).
        """
        if not self.has_contact:
            return None
        if self.cfg.method == 'kalman':
            dt = t - self._tk
            if dt == 0.0:
                xk, P = self._xk, self._P
            else:
                xk = _F(dt) @ self._xk
                P = _propagate_cov(self._P, dt, self.cfg.q)
            known = self._tk > self._t_first      # two different stamps seen
            if known:
                heading, speed = _heading_speed(float(xk[2]), float(xk[3]))
            else:
                heading, speed = None, None
            return TargetEstimate(t, float(xk[0]), float(xk[1]), heading, speed, P)
        t1, x1, y1 = self._samples[-1]
        if self._v is None:
            return TargetEstimate(t, x1, y1, None, None, None)
        vx, vy = self._v
        dt = t - t1
        heading, speed = _heading_speed(vx, vy)
        return TargetEstimate(t, x1 + vx * dt, y1 + vy * dt, heading, speed, None)
