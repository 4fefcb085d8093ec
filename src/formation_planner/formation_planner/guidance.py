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

r"""
Guidance in a current: integral line-of-sight (ILOS) for the planner's headings (no ROS).

Why
---
The planner's headings are line-of-sight laws: the lead's is its line of sight to the
target (eq 8.3), a wing's points at its slot moved ``lookahead`` ahead along the target's
heading (our reading of eq 6.12, :func:`formation_planner.geometry.lookahead_heading`).
In a cross current a vehicle whose heading points at its aim drifts sideways: the
controller has to hold a crab angle, and whatever part of it the loop does not supply
leaves a standing cross-track offset.  Integral LOS removes it.

The law (Borhaug, Pavlov and Pettersen 2008; MSS ``GNC/ILOSpsi.m``; Fossen's Handbook,
ch. 12)
-------------------------------------------------------------------------------------------
For a straight path through ``p`` with direction ``h`` and a vehicle at cross-track error
``y_e`` (positive to port of the path; ``map`` is counter-clockwise)::

    psi_d      = h - atan((y_e + kappa y_int) / Delta)
    y_int[k+1] = y_int[k] + dt Delta y_e / (Delta^2 + (y_e + kappa y_int)^2)

``kappa`` (m/s) is the integral gain, ``Delta`` (m) the look-ahead distance; ``y_int``
(s) is bounded here by ``|atan(kappa y_int / Delta)| <= max_correction`` (anti-windup).
In steady state ``y_e = 0`` and ``atan(kappa y_int / Delta)`` is the crab angle the loop
needs.  Applied as a shift of the aim point by ``kappa y_int`` across the path
(:meth:`ILOS.aim`), so that with ``y_int = 0`` every heading is exactly today's:

* a wing (and any vehicle in search mode): path through its slot point along the
  formation heading, ``Delta = lookahead``; its heading is ``lookahead_heading`` toward the
  shifted point, ``h - atan2(y_e + kappa y_int, lookahead + along error)``;
* the lead in track mode: path = the target's track (through the target estimate along
  its heading), ``Delta = L``; it pursues the target point shifted across its track, so
  its heading is the line of sight of eq (8.3) to that point (for a lead ``L`` behind the
  target this is the ILOS law with ``Delta = L``), and its reference point (8.1)-(8.2)
  lies on that line.

Linearised with a perfect heading loop at speed ``U`` the cross-track dynamics are
``y_e'' + (U/Delta) y_e' + (U kappa/Delta^2) y_e = 0``: damping ratio
``sqrt(U/kappa)/2``, critical at ``kappa = U/4`` (0.375 m/s at 1.5 m/s).

What the vehicle knows: only its own position and the target estimate -- the integral
estimates the crab from the cross-track error, no current measurement is needed.

"""

from __future__ import annotations

from dataclasses import dataclass
import math

from auv_common.core.util import check_number

__all__ = ['LAWS', 'GuidanceConfig', 'validate_guidance', 'cross_track_error', 'ILOS']

LAWS = ('lookahead', 'ilos')


@dataclass(frozen=True)
class GuidanceConfig:
    """
    Heading law of the planner.

    Attributes
    ----------
    law : {'lookahead', 'ilos'}
        ``'lookahead'``: the thesis reading (LOS to the aim point, no integral);
        ``'ilos'``: integral LOS (module docstring).
    kappa : float
        m/s, ILOS integral gain (> 0).
    max_correction : float
        rad, bound of the integral's heading correction ``atan(kappa y_int / Delta)``
        (0 < value < pi/2).
    band : float
        m, the integral runs only while ``|y_e| <= band`` (conditional integration,
        anti-windup: a large offset is a transient the LOS law handles, e.g. a vehicle
        catching up, not a crab to learn); ``math.inf``: always.

    """

    law: str = 'lookahead'
    kappa: float = 0.4
    max_correction: float = math.radians(30.0)
    band: float = 2.0


def validate_guidance(cfg: GuidanceConfig) -> GuidanceConfig:
    """Check a :class:`GuidanceConfig`; raise a one-line ``ValueError`` naming the field."""
    if cfg.law not in LAWS:
        raise ValueError(f'planner.guidance.law: expected one of {list(LAWS)}, found '
                         f'{cfg.law!r}')
    check_number('planner.guidance', 'kappa', cfg.kappa, 0.0, strict=True)
    check_number('planner.guidance', 'max_correction', cfg.max_correction, 0.0, strict=True)
    check_number('planner.guidance', 'band', cfg.band, 0.0, strict=True, allow_inf=True)
    if not cfg.max_correction < math.pi / 2.0:
        raise ValueError(f'planner.guidance.max_correction: expected < pi/2 rad, found '
                         f'{cfg.max_correction!r}')
    return cfg


def cross_track_error(X: float, Y: float, px: float, py: float, h: float) -> float:
    """
    Cross-track error (m) of ``(X, Y)`` from the path through ``(px, py)`` along ``h``.

    ``y_e = -(X - px) sin h + (Y - py) cos h``: positive to port (left) of the path.
    """
    return -(X - px) * math.sin(h) + (Y - py) * math.cos(h)


class ILOS:
    """
    The ILOS integral of one vehicle's planner.

    Parameters
    ----------
    cfg : GuidanceConfig
        Validated here.  With ``law == 'lookahead'`` :meth:`aim` returns its path point
        unchanged (today's guidance, bit for bit).

    Attributes
    ----------
    y_int : float
        s, the integral state.

    """

    def __init__(self, cfg: GuidanceConfig) -> None:
        self.cfg = validate_guidance(cfg)
        self.on = cfg.law == 'ilos'
        self.reset()

    def reset(self) -> None:
        """Forget the integral (a new path)."""
        self.y_int = 0.0
        self._key = None
        self._t = None
        self._rate = 0.0

    def aim(self, t: float, key, X: float, Y: float, px: float, py: float,
            h: float | None, delta: float) -> tuple[float, float]:
        """
        Return the path point to steer at, shifted across the path by ``kappa y_int``.

        Parameters
        ----------
        t : float
            s, step time (the integral is propagated over the time since the last call).
        key : hashable
            Identity of the path (e.g. mode, lead, slot); a new key resets the integral.
        X, Y : float
            m, the vehicle's position.
        px, py : float
            m, a point of the path (the wing's slot point, the target).
        h : float or None
            rad, the path direction; None (unknown): no guidance correction.
        delta : float
            m, look-ahead distance Delta (> 0).

        Returns
        -------
        (float, float)
            ``(px, py) - kappa y_int (-sin h, cos h)``, m.

        """
        if not self.on or h is None or not delta > 0.0:
            return px, py
        if key != self._key:
            self.reset()
            self._key = key
        elif self._t is not None:
            self.y_int += max(0.0, t - self._t) * self._rate
            lim = delta * math.tan(self.cfg.max_correction) / self.cfg.kappa
            self.y_int = min(max(self.y_int, -lim), lim)
        y_e = cross_track_error(X, Y, px, py, h)
        shift = self.cfg.kappa * self.y_int
        self._rate = (delta * y_e / (delta * delta + (y_e + shift) ** 2)
                      if abs(y_e) <= self.cfg.band else 0.0)
        self._t = t
        return px + shift * math.sin(h), py - shift * math.cos(h)
