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
Target and formation geometry of the thesis, chapters 3 and 5 (pure, no ROS).

Frames and conventions
----------------------
``map``: the thesis's local flat-earth frame; headings are measured from +X toward +Y
(counter-clockwise) and wrapped to (-pi, pi].  ``auvN/base_link``: FLU body frame (x
forward, y to port).  A *relative bearing* is measured from the vehicle's bow, positive
clockwise (toward starboard), which is what makes eq (6.1) ``phi_true = psi - phi_rel``
hold in a counter-clockwise map frame.

Everything here works on plain floats with :mod:`math`: these functions run once per
vehicle per 0.1 s step for thousands of steps, and numpy's per-call overhead on
2-vectors would dominate.

Reading of the printed equations
--------------------------------
*atan as atan2.*  Eqs (6.6)-(6.7), (6.12) and (8.1)-(8.3) print
``atan((y_t - y) / (x_t - x))``.  Read literally that angle lives in (-pi/2, pi/2) and
points the wrong way whenever the target is in the left half-plane (``x_t < x``) and is
undefined for ``x_t == x``.  The geometry of Figs 3.3 and 5.2 is the line-of-sight
angle, so every ``atan(dy/dx)`` of the thesis is read here as ``atan2(dy, dx)``, which
is correct in all four quadrants.

*The dots.*  The left-hand sides of (6.4)-(6.7) and (8.1)-(8.6) carry a dot
(``\dot x_lead``) but the right-hand sides are positions and angles, not rates; the
dots are typesetting debris and the equations define reference *positions/headings*.

*The wings, (8.4)-(8.6), are garbled.*  As printed::

    x_ix   = x_lead - (-1)^ix W sin(psi_target - psi_ix)          (8.4)
    y_ix   = y_lead - (-1)^ix W cos(psi_target - psi_ix)          (8.5)
    psi_ix = psi_target - atan((y_lead - y_ix) / (x_lead - x_ix)) (8.6)

They are circular (``psi_ix`` is defined from ``x_ix, y_ix`` which are defined from
``psi_ix``), and even with ``psi_ix`` dropped the offset ``(-sin psi_t, -cos psi_t)`` is
perpendicular to the target heading only for psi_t = 0 or pi/2 multiples: the sign of
one term is lost.  The intended geometry (Fig 5.2, text of section 5.2, docs/THESIS_NOTES.md)
is a line-abreast formation:

- wing ``ix`` sits at ``W`` (times its rank) to one side of the lead, on the line
  through the lead perpendicular to the target heading::

      x_ix = x_lead - s * W * sin(psi_target)
      y_ix = y_lead + s * W * cos(psi_target)        s = +1 port, -1 starboard

  which is :func:`slot_reference` with ``along = 0`` and ``cross = s * W``; the
  ``(-1)^ix`` of the print is the alternation port/starboard by index, encoded here in
  :func:`formation_planner.formation.line_abreast` (slot 1 port, slot 2 starboard, ...);
- the wing's desired heading is the lead's line-of-sight heading to the target,
  ``atan2(y_t - y_lead, x_t - x_lead)``, i.e. the heading (8.3) the lead is given, so
  that the formation moves parallel instead of converging on the target;
- every vehicle's desired velocities are (8.7)-(8.9): ``u = speed_target``, ``v = r = 0``.

``x_lead, y_lead`` is read as the lead's *actual* (communicated) position, not its
reference: the text of scenario 2 explains the wings' oscillations by "trying to account
for the position of the other vehicles", and Fig 5.3 has the lead's state flowing to the
wings.  See :func:`wing_reference`.

"""

from __future__ import annotations

import math

from auv_common.core.frames import (base_link_to_contact, contact_from_target,  # noqa: F401
                                    contact_to_base_link, target_from_contact)
from auv_common.core.util import wrap_scalar

__all__ = [
    'target_from_contact', 'contact_from_target', 'contact_to_base_link',
    'base_link_to_contact', 'los_angle', 'lead_reference', 'slot_reference',
    'wing_reference', 'search_path_point', 'tracking_errors', 'range_error',
    'cte_heading',
]


def los_angle(x_from: float, y_from: float, x_to: float, y_to: float,
              default: float = 0.0) -> float:
    """
    Line-of-sight angle (rad, (-pi, pi]) from one point to another in ``map``.

    The ``atan(dy/dx)`` of eqs (6.6), (6.12), (8.3), read as ``atan2(dy, dx)``.
    ``default`` is returned when the two points coincide (the angle is undefined).
    """
    dx = x_to - x_from
    dy = y_to - y_from
    if dx == 0.0 and dy == 0.0:
        return default
    return math.atan2(dy, dx)


def lead_reference(xt: float, yt: float, X_lead: float, Y_lead: float,
                   L: float) -> tuple[float, float, float]:
    """
    Return the reference of the formation lead, eqs (8.1)-(8.3) (same as (6.6)-(6.7)).

    The point at distance ``L`` short of the target on the line of sight from the lead::

        theta  = atan2(yt - Y_lead, xt - X_lead)     (the printed atan read as atan2,
        x_ref  = xt - L cos(theta)         (8.1)      so that all four quadrants work)
        y_ref  = yt - L sin(theta)         (8.2)
        psi_ref = theta                    (8.3)

    Parameters
    ----------
    xt, yt : float
        Target position in ``map`` (m) at the time of the reference.
    X_lead, Y_lead : float
        Lead vehicle's (actual) position (m).
    L : float
        Desired lead-to-target distance (m).

    Returns
    -------
    (x_ref, y_ref, psi_ref) : tuple of float
        m, m, rad in (-pi, pi].  If the lead is exactly on the target, theta = 0.

    """
    theta = los_angle(X_lead, Y_lead, xt, yt)
    return xt - L * math.cos(theta), yt - L * math.sin(theta), theta


def slot_reference(anchor_x: float, anchor_y: float, heading: float, along: float,
                   cross: float) -> tuple[float, float]:
    """
    Position of a formation slot: ``anchor + R(heading) [along, cross]``.

    Parameters
    ----------
    anchor_x, anchor_y : float
        Formation origin in ``map`` (m), normally the lead's position.
    heading : float
        Formation heading (rad): the slot frame's x axis.
    along, cross : float
        Slot offset (m) in the formation frame: ``along`` forward, ``cross`` to port.

    Returns
    -------
    (x, y) : tuple of float
        ``x = ax + along cos h - cross sin h``, ``y = ay + along sin h + cross cos h``.

    """
    c = math.cos(heading)
    s = math.sin(heading)
    return anchor_x + along * c - cross * s, anchor_y + along * s + cross * c


def wing_reference(X_lead: float, Y_lead: float, xt: float, yt: float,
                   target_heading: float | None, along: float,
                   cross: float) -> tuple[float, float, float]:
    """
    Return the reference position and heading of a wing vehicle: the reading of (8.4)-(8.6).

    See the module docstring for why the printed equations cannot be used as they stand.
    The slot frame is aligned with the target heading, anchored at the lead::

        (x_ref, y_ref) = slot_reference(X_lead, Y_lead, psi_target, along, cross)
        psi_ref        = atan2(yt - Y_lead, xt - X_lead)   (the lead's LOS, eq (8.3))

    For a line-abreast slot ``(0, +-k W)`` this puts the wing at ``k W`` from the lead on
    the line perpendicular to the target heading.  When the target heading is unknown
    (``None``, fewer than two contacts) the LOS angle is used for the slot frame too.

    Returns
    -------
    (x_ref, y_ref, psi_ref) : tuple of float
        m, m, rad.

    """
    los = los_angle(X_lead, Y_lead, xt, yt,
                    default=0.0 if target_heading is None else target_heading)
    frame = los if target_heading is None else target_heading
    x, y = slot_reference(X_lead, Y_lead, frame, along, cross)
    return x, y, los


def lookahead_heading(X: float, Y: float, x_ref: float, y_ref: float, heading: float,
                      lookahead: float, default: float = 0.0) -> float:
    """
    Desired heading (rad) toward the reference point moved ahead along ``heading``.

    Our reading of eq (6.12), ``psi_des = atan(y_error / x_error)``, with a look-ahead
    distance D (m) so that the law stays defined on the reference point:
    ``psi_des = atan2(y_ref + D sin(heading) - Y, x_ref + D cos(heading) - X)``.
    With the vehicle on its reference point this is ``heading``; a cross-track error e
    turns the vehicle toward the path by ``atan(e / D)``.
    """
    dx = x_ref + lookahead * math.cos(heading) - X
    dy = y_ref + lookahead * math.sin(heading) - Y
    if dx * dx + dy * dy < 1e-18:
        return default
    return math.atan2(dy, dx)


def search_path_point(x0: float, y0: float, heading: float, speed: float,
                      t: float) -> tuple[float, float]:
    """Point of the straight search path ``p(t) = p0 + speed t (cos h, sin h)`` (m)."""
    d = speed * t
    return x0 + d * math.cos(heading), y0 + d * math.sin(heading)


def tracking_errors(X: float, Y: float, psi: float, X_des: float, Y_des: float,
                    psi_des: float) -> tuple[float, float, float, float]:
    """
    Errors of a vehicle against its reference, eqs (6.8)-(6.11).

    Returns
    -------
    (x_error, y_error, psi_error, range_error) : tuple of float
        ``x_des - x`` (6.8), ``y_des - y`` (6.9), ``wrap(psi_des - psi)`` (6.10, wrapped
        to (-pi, pi]) and ``sqrt(x_error^2 + y_error^2)`` (6.11); m, m, rad, m.

    """
    ex = X_des - X
    ey = Y_des - Y
    return ex, ey, wrap_scalar(psi_des - psi), math.hypot(ex, ey)


def range_error(X: float, Y: float, X_des: float, Y_des: float) -> float:
    """Straight-line distance (m) from the vehicle to its reference point, eq (6.11)."""
    return math.hypot(X_des - X, Y_des - Y)


def cte_heading(x_error: float, y_error: float, default: float = 0.0) -> float:
    """
    Heading (rad) that points at the reference point, eq (6.12) read with atan2.

    ``default`` is returned when both errors are zero.
    """
    if x_error == 0.0 and y_error == 0.0:
        return default
    return math.atan2(y_error, x_error)
