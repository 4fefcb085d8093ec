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
Frames of the graph and the sonar contact geometry, eqs (6.1)-(6.3) (pure, no ROS).

``map``: the thesis's local flat-earth frame; headings are measured from +X toward +Y
(counter-clockwise) and wrapped to (-pi, pi].  ``auvN/base_link``: FLU body frame (x
forward, y to port).  A *relative bearing* is measured from the vehicle's bow, positive
clockwise (toward starboard), which is what makes eq (6.1) ``phi_true = psi - phi_rel``
hold in a counter-clockwise map frame.

Shared by the sonar model (target_sim, which makes contacts) and the formation planner
(which turns them back into target positions), and by their message codecs.
"""

from __future__ import annotations

from dataclasses import dataclass
import math

from auv_common.core.util import wrap_scalar

__all__ = ['Contact', 'target_from_contact', 'contact_from_target', 'contact_to_base_link',
           'base_link_to_contact']


@dataclass(frozen=True)
class Contact:
    """
    One sonar contact.

    Attributes
    ----------
    stamp : float
        Sim time of the ping (s).
    rng : float
        Measured range to the target (m).
    rel_bearing : float
        Measured relative bearing from the bow (rad, positive to starboard, eq (6.1)).

    """

    stamp: float
    rng: float
    rel_bearing: float


def target_from_contact(X: float, Y: float, psi: float, rng: float,
                        rel_bearing: float) -> tuple[float, float]:
    """
    Earth-fixed target position from a sonar contact, eqs (6.1)-(6.3).

    Parameters
    ----------
    X, Y : float
        Tracking vehicle position in ``map`` (m).
    psi : float
        Tracking vehicle heading (rad).
    rng : float
        Range to the target (m), >= 0.
    rel_bearing : float
        Relative bearing of the target from the bow (rad, positive to starboard).

    Returns
    -------
    (xt, yt) : tuple of float
        Target position in ``map`` (m):
        ``phi_true = psi - rel_bearing`` (6.1), ``xt = X + R cos(phi_true)`` (6.2),
        ``yt = Y + R sin(phi_true)`` (6.3).

    """
    phi_true = psi - rel_bearing
    return X + rng * math.cos(phi_true), Y + rng * math.sin(phi_true)


def contact_from_target(X: float, Y: float, psi: float, xt: float,
                        yt: float) -> tuple[float, float]:
    """
    Range and relative bearing of a target seen from a vehicle; inverse of (6.1)-(6.3).

    Returns
    -------
    (rng, rel_bearing) : tuple of float
        Range (m) and relative bearing ``wrap(psi - atan2(yt - Y, xt - X))`` (rad, in
        (-pi, pi], positive to starboard).  When the target coincides with the vehicle
        (range 0) the bearing is undefined and 0.0 is returned.

    """
    dx = xt - X
    dy = yt - Y
    rng = math.hypot(dx, dy)
    if rng == 0.0:
        return 0.0, 0.0
    return rng, wrap_scalar(psi - math.atan2(dy, dx))


def contact_to_base_link(rng: float, rel_bearing: float) -> tuple[float, float]:
    """
    Contact (range m, relative bearing rad) -> point in the FLU ``base_link`` frame (m).

    ``bx = rng cos(rel)``, ``by = -rng sin(rel)`` (a positive relative bearing is to
    starboard, i.e. negative y in FLU).
    """
    return rng * math.cos(rel_bearing), -rng * math.sin(rel_bearing)


def base_link_to_contact(bx: float, by: float) -> tuple[float, float]:
    """
    Point in the FLU ``base_link`` frame (m) -> (range m, relative bearing rad).

    Inverse of :func:`contact_to_base_link`; the bearing is 0.0 for the origin.
    """
    rng = math.hypot(bx, by)
    if rng == 0.0:
        return 0.0, 0.0
    return rng, math.atan2(-by, bx)
