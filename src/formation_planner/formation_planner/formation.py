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
Formation shapes and slot assignment, thesis chapter 5 (pure, no ROS).

A :class:`Formation` is a list of slots ``(along, cross)`` in metres in the formation
frame: x along the formation heading (forward positive), y to port.  Slot 0 is the lead
at ``(0, 0)``.

Slot assignment (section 5: "each vehicle is given a unique number ... that allows for
the loss of a vehicle, even the 'center' vehicle"): the lowest-index alive vehicle is
the lead (slot 0) and the other alive vehicles take slots 1, 2, ... in index order, so a
lost lead is replaced by the next index and the formation stays compact
(:func:`assign_slots`, policy ``'index'``).

That literal rule makes survivors cross over: with the line abreast ``(0, 0), (0, +W),
(0, -W)``, losing the lead (or the port wing) sends the starboard wing from -W to +W,
straight through the new lead.  Policy ``'nearest'`` (:func:`reform_slots`) keeps the
compact set of slots 1 .. m-1 (m survivors) but also allows its mirror image (cross
offsets negated: the same shape, sides swapped) and assigns the wings to those slots so
that the sum of squared distances to their *nominal* offsets (full-roster slot i of
vehicle i, relative to the new lead's nominal slot) is smallest.  Losing the lead then
moves the port wing to the centre while the starboard wing stays where it is; losing a
wing moves nobody.  Both rules depend only on the alive set (not on positions), so every
planner with the same alive set computes the same assignment.
"""

from __future__ import annotations

from dataclasses import dataclass
from itertools import permutations
import math
from numbers import Integral
from typing import Iterable

import numpy as np

__all__ = ['Formation', 'search_triangle', 'line_abreast', 'assign_slots', 'reform_slots',
           'SLOT_POLICIES']

SLOT_POLICIES = ('index', 'nearest')


@dataclass(frozen=True)
class Formation:
    """
    A named set of slots.

    Attributes
    ----------
    name : str
        Used in error messages (e.g. ``'search'``, ``'track'``).
    slots : tuple of (float, float)
        ``(along, cross)`` offsets (m) from the lead in the formation frame; slot 0 must
        be ``(0, 0)``; slots must be distinct and finite.  A list is accepted and stored
        as a tuple.

    """

    name: str
    slots: tuple[tuple[float, float], ...]

    def __post_init__(self):
        slots = tuple((float(a), float(c)) for a, c in self.slots)
        if not slots:
            raise ValueError(f'formation {self.name!r}: expected at least 1 slot, found 0')
        for i, (a, c) in enumerate(slots):
            if not (math.isfinite(a) and math.isfinite(c)):
                raise ValueError(f'formation {self.name!r}: slot {i} expected finite '
                                 f'offsets, found {(a, c)}')
        if slots[0] != (0.0, 0.0):
            raise ValueError(f'formation {self.name!r}: slot 0 (lead) expected at (0, 0), '
                             f'found {slots[0]}')
        if len(set(slots)) != len(slots):
            raise ValueError(f'formation {self.name!r}: expected distinct slots, found '
                             f'{list(slots)}')
        object.__setattr__(self, 'slots', slots)

    def __len__(self) -> int:
        return len(self.slots)

    def require(self, n_vehicles: int) -> 'Formation':
        """Raise ``ValueError`` if the formation has fewer slots than ``n_vehicles``."""
        if len(self.slots) < n_vehicles:
            raise ValueError(f'formation {self.name!r}: expected at least {n_vehicles} slots '
                             f'(one per vehicle), found {len(self.slots)}')
        return self

    def assign_slots(self, alive_indices: Iterable[int]) -> dict[int, int]:
        """:func:`assign_slots`, checked against the number of slots of this formation."""
        assignment = assign_slots(alive_indices)
        self.require(len(assignment))
        return assignment

    def slot(self, k: int) -> tuple[float, float]:
        """Offset ``(along, cross)`` (m) of slot ``k``."""
        return self.slots[k]


def _check_n(n) -> int:
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise ValueError(f'formation size n: expected an integer >= 1, found {n!r}')
    return int(n)


def _rank_side(k: int) -> tuple[int, float]:
    """Slot k >= 1 -> (rank 1, 1, 2, 2, ..., side +1 port / -1 starboard alternating)."""
    return (k + 1) // 2, (1.0 if k % 2 == 1 else -1.0)


def search_triangle(n: int, along: float, cross: float, name: str = 'search') -> Formation:
    """
    Return the search formation of Fig 5.1: a V (triangle), the lead at the apex in front.

    Slot ``k >= 1`` has rank ``m = (k + 1) // 2`` and sits ``m * along`` behind the lead
    and ``m * cross`` to port (odd k) or starboard (even k): slots are
    ``(0, 0), (-along, +cross), (-along, -cross), (-2 along, +2 cross), ...``.

    Parameters
    ----------
    n : int
        Number of slots (>= 1).
    along : float
        Longitudinal spacing (m, >= 0; 0 gives a line abreast).
    cross : float
        Lateral spacing (m, > 0).
    name : str
        Name of the formation (also in the error messages).

    """
    n = _check_n(n)
    if not (math.isfinite(along) and along >= 0.0):
        raise ValueError(f'formation {name!r}: along spacing expected finite >= 0 m, '
                         f'found {along!r}')
    if not (math.isfinite(cross) and cross > 0.0):
        raise ValueError(f'formation {name!r}: cross spacing expected finite > 0 m, '
                         f'found {cross!r}')
    slots = [(0.0, 0.0)]
    for k in range(1, n):
        m, side = _rank_side(k)
        slots.append((-m * along, side * m * cross))
    return Formation(name, tuple(slots))


def line_abreast(n: int, spacing: float, name: str = 'track') -> Formation:
    """
    Tracking formation of Fig 5.2: line abreast, perpendicular to the formation heading.

    Slots ``(0, 0), (0, +W), (0, -W), (0, +2W), (0, -2W), ...`` (W = ``spacing`` m, > 0):
    the vehicles alternate port/starboard, so the line is ``..., -2W, -W, 0, +W, +2W, ...``
    with neighbours W apart and the lead in the centre.
    """
    n = _check_n(n)
    if not (math.isfinite(spacing) and spacing > 0.0):
        raise ValueError(f'formation {name!r}: spacing expected finite > 0 m, '
                         f'found {spacing!r}')
    slots = [(0.0, 0.0)]
    for k in range(1, n):
        m, side = _rank_side(k)
        slots.append((0.0, side * m * spacing))
    return Formation(name, tuple(slots))


def assign_slots(alive_indices: Iterable[int]) -> dict[int, int]:
    """
    Slot of every alive vehicle: ``{vehicle index: slot index}``.

    The lowest alive index is the lead (slot 0); the others take slots 1, 2, ... in index
    order.  Raises ``ValueError`` for a negative or non-integer index.
    """
    alive = set(alive_indices)
    for i in alive:
        if isinstance(i, bool) or not isinstance(i, Integral) or i < 0:
            raise ValueError(f'assign_slots: vehicle index expected an integer >= 0, '
                             f'found {i!r}')
    return {int(i): k for k, i in enumerate(sorted(alive))}


def reform_slots(formation: Formation, alive_indices: Iterable[int],
                 policy: str = 'index') -> dict[int, tuple[int, bool]]:
    """
    Slot of every alive vehicle under a re-forming policy (see the module docstring).

    Parameters
    ----------
    formation : Formation
        Full-roster formation: slot i is vehicle i's nominal slot (needs more slots than
        the largest alive index).
    alive_indices : iterable of int
        Alive vehicles.
    policy : str
        ``'index'`` (:func:`assign_slots`) or ``'nearest'`` (compact set or its mirror
        image, least squared displacement from the nominal offsets; ties go to the
        unmirrored set).

    Returns
    -------
    dict int -> (int, bool)
        ``{vehicle: (slot k, mirrored)}``; the offset is ``formation.slots[k]`` with the
        cross offset negated when ``mirrored``.  The lowest alive index has slot 0.

    """
    if policy not in SLOT_POLICIES:
        raise ValueError(f'reform_slots policy: expected one of {SLOT_POLICIES}, '
                         f'found {policy!r}')
    order = formation.assign_slots(alive_indices)
    alive = sorted(order)
    if policy == 'index' or len(alive) <= 1:
        return {i: (k, False) for i, k in order.items()}
    if alive[-1] >= len(formation):
        raise ValueError(f'formation {formation.name!r}: policy nearest expected a slot per '
                         f'roster vehicle (index {alive[-1]}), found {len(formation)} slots')
    slots = np.array(formation.slots, float)
    lead, wings = alive[0], alive[1:]
    nominal = slots[wings] - slots[lead]                      # (m-1, 2)
    best = None
    for mirrored in (False, True):
        cand = slots[1:len(alive)].copy()
        if mirrored:
            cand[:, 1] = -cand[:, 1]
        cost = ((nominal[:, None, :] - cand[None, :, :]) ** 2).sum(axis=2)
        if len(wings) <= 6:                                   # exact, lexicographic ties
            perm, total = None, math.inf
            for p in permutations(range(len(wings))):
                c = float(sum(cost[w, p[w]] for w in range(len(wings))))
                if c < total - 1e-9:
                    perm, total = p, c
            cols = list(perm)
        else:
            from scipy.optimize import linear_sum_assignment
            rows, cols = linear_sum_assignment(cost)
            cols = [int(c) for c in cols[np.argsort(rows)]]
            total = float(cost[np.arange(len(wings)), cols].sum())
        if best is None or total < best[0] - 1e-9:
            best = (total, mirrored, cols)
    _, mirrored, cols = best
    out = {lead: (0, False)}
    for w, c in zip(wings, cols):
        out[w] = (int(c) + 1, mirrored)
    return out
