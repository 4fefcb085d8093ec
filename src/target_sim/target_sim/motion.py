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
Target motion models (pure, no ROS): constant course, one turn, waypoints.

The target is a kinematic point moving at constant speed with a heading whose rate is
bounded (thesis section 6.4: "There must be some length of time in which the heading is
either increasing or decreasing, that is, the target vehicle will possess some bearing
rate").  Within a step the turn rate is piecewise constant and the position is
integrated *exactly* along each arc (chord form, no cancellation for small angles), so
results do not depend on how the time is cut into steps except where the model itself
decides at step boundaries (the waypoint bearing, see below).

Modes
-----
``'constant'``
    heading0 and speed forever.
``'turn'``
    heading0 until ``t_turn``, then the heading moves toward ``heading2`` the shortest
    way (an exact half turn goes counter-clockwise) at ``max_turn_rate`` until reached,
    then holds.  ``max_turn_rate = inf`` is an instantaneous heading change (the
    thesis's "abrupt" change).  ``t_turn`` falling inside a step is honoured exactly.
``'waypoints'``
    at the start of each step the bearing to the current waypoint is computed; the
    heading turns toward it at up to ``max_turn_rate`` and then goes straight for the
    rest of the step.  A waypoint within ``waypoint_radius`` after a step is reached and
    the next one becomes current; after the last one the target holds its heading.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from numbers import Real

from auv_common.core.util import check_number, wrap_scalar

__all__ = ['TargetConfig', 'validate_target', 'TargetModel', 'MOTION_MODES']

MOTION_MODES = ('constant', 'turn', 'waypoints')
_EPS_T = 1e-9          # s: time tolerance (t_turn against an accumulated t)
_EPS_PSI = 1e-12       # rad: heading reached


@dataclass(frozen=True)
class TargetConfig:
    """
    Target motion parameters.

    Attributes
    ----------
    x0, y0 : float
        Initial position in ``map`` (m).
    heading0 : float
        Initial heading (rad).
    speed : float
        Speed over ground (m/s, >= 0).
    mode : str
        ``'constant'``, ``'turn'`` or ``'waypoints'``.
    t_turn : float
        ``'turn'``: start of the heading change (s).
    heading2 : float
        ``'turn'``: final heading (rad).
    max_turn_rate : float
        Bound on |heading rate| (rad/s, > 0; inf = instantaneous).
    waypoints : tuple of (float, float)
        ``'waypoints'``: positions (m) visited in order.
    waypoint_radius : float
        Acceptance radius of a waypoint (m, > 0).

    """

    x0: float = 0.0
    y0: float = 0.0
    heading0: float = 0.0
    speed: float = 1.5
    mode: str = 'constant'
    t_turn: float = 0.0
    heading2: float = 0.0
    max_turn_rate: float = math.radians(5.0)
    waypoints: tuple[tuple[float, float], ...] = ()
    waypoint_radius: float = 5.0

    def __post_init__(self):
        try:
            wps = tuple((float(a), float(b)) for a, b in self.waypoints)
        except (TypeError, ValueError) as exc:
            raise ValueError(f'target.waypoints: expected a list of (x, y) pairs in m, '
                             f'found {self.waypoints!r}') from exc
        object.__setattr__(self, 'waypoints', wps)


def _num(name: str, v, lo: float | None = None, strict: bool = False,
         allow_inf: bool = False) -> None:
    check_number('target', name, v, lo, strict, allow_inf)


def validate_target(cfg: TargetConfig) -> TargetConfig:
    """Check a :class:`TargetConfig`; raise ``ValueError`` naming the bad quantity."""
    if cfg.mode not in MOTION_MODES:
        raise ValueError(f'target.mode: expected one of {MOTION_MODES}, found {cfg.mode!r}')
    for name in ('x0', 'y0', 'heading0', 'heading2', 't_turn'):
        _num(name, getattr(cfg, name))
    _num('speed', cfg.speed, 0.0)
    _num('max_turn_rate', cfg.max_turn_rate, 0.0, strict=True, allow_inf=True)
    _num('waypoint_radius', cfg.waypoint_radius, 0.0, strict=True)
    for i, (a, b) in enumerate(cfg.waypoints):
        if not (math.isfinite(a) and math.isfinite(b)):
            raise ValueError(f'target.waypoints[{i}]: expected finite (x, y) m, '
                             f'found {(a, b)}')
    if cfg.mode == 'waypoints' and not cfg.waypoints:
        raise ValueError('target.waypoints: expected at least 1 waypoint for mode '
                         "'waypoints', found 0")
    return cfg


def _wrap(a: float) -> float:
    """Wrap to (-pi, pi], leaving an angle already in range bit-for-bit unchanged."""
    if -math.pi < a <= math.pi:
        return a
    return wrap_scalar(a)


class TargetModel:
    """
    Kinematic target; ``step(dt)`` advances it, ``state`` reads it.

    Attributes
    ----------
    t : float
        Current time (s), starts at 0.
    r : float
        Heading rate (rad/s) of the last piece of the last step (for odometry).
    waypoint_index : int
        Index of the current waypoint (``len(waypoints)`` when all were reached).

    """

    def __init__(self, cfg: TargetConfig):
        self.cfg = validate_target(cfg)
        self.t = 0.0
        self.x = float(cfg.x0)
        self.y = float(cfg.y0)
        self.psi = _wrap(float(cfg.heading0))
        self.r = 0.0
        self.waypoint_index = 0
        self._heading2 = _wrap(float(cfg.heading2))
        self._advance_waypoints()

    @property
    def state(self) -> tuple[float, float, float, float]:
        """``(x, y, psi, speed)``: m, m, rad in (-pi, pi], m/s."""
        return self.x, self.y, self.psi, self.cfg.speed

    @property
    def velocity(self) -> tuple[float, float]:
        """``(vx, vy)`` in ``map`` (m/s)."""
        v = self.cfg.speed
        return v * math.cos(self.psi), v * math.sin(self.psi)

    def _arc(self, rate: float, dur: float) -> None:
        """Move exactly along an arc of constant ``rate`` (rad/s) for ``dur`` (s)."""
        if dur <= 0.0:
            return
        half = 0.5 * rate * dur
        k = math.sin(half) / half if half != 0.0 else 1.0
        chord = self.cfg.speed * dur * k
        mid = self.psi + half
        self.x += chord * math.cos(mid)
        self.y += chord * math.sin(mid)
        self.psi = _wrap(self.psi + rate * dur)
        self.r = rate

    def _turn_toward(self, goal: float, remaining: float) -> float:
        """Turn toward ``goal`` (rad) for at most ``remaining`` s; return the time used."""
        err = wrap_scalar(goal - self.psi)
        w = self.cfg.max_turn_rate
        if abs(err) <= _EPS_PSI or math.isinf(w):
            self.psi = goal
            return 0.0
        t_reach = abs(err) / w
        if t_reach <= remaining:
            self._arc(math.copysign(w, err), t_reach)
            self.psi = goal                  # reached: remove rounding drift
            return t_reach
        self._arc(math.copysign(w, err), remaining)
        return remaining

    def _advance_waypoints(self) -> None:
        wps = self.cfg.waypoints
        if self.cfg.mode != 'waypoints':
            return
        while self.waypoint_index < len(wps):
            wx, wy = wps[self.waypoint_index]
            if math.hypot(wx - self.x, wy - self.y) <= self.cfg.waypoint_radius:
                self.waypoint_index += 1
            else:
                break

    def step(self, dt: float) -> tuple[float, float, float, float]:
        """Advance by ``dt`` (s, >= 0); return the new :attr:`state`."""
        if not (isinstance(dt, Real) and math.isfinite(dt) and dt >= 0.0):
            raise ValueError(f'TargetModel.step: dt expected a finite number >= 0 s, '
                             f'found {dt!r}')
        cfg = self.cfg
        t0 = self.t
        remaining = float(dt)
        self.r = 0.0
        if cfg.mode == 'turn':
            if t0 < cfg.t_turn - _EPS_T:           # straight until t_turn
                d = min(remaining, cfg.t_turn - t0)
                self._arc(0.0, d)
                remaining -= d
            if remaining > 0.0:                     # now at or after t_turn
                remaining -= self._turn_toward(self._heading2, remaining)
        elif cfg.mode == 'waypoints' and self.waypoint_index < len(cfg.waypoints):
            wx, wy = cfg.waypoints[self.waypoint_index]
            goal = math.atan2(wy - self.y, wx - self.x)
            remaining -= self._turn_toward(goal, remaining)
        if remaining > 0.0:
            self._arc(0.0, remaining)
        self.t = t0 + dt
        self._advance_waypoints()
        return self.state
