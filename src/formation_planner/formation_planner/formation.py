"""Formation shapes and slot assignment, thesis chapter 5 (pure, no ROS).

A :class:`Formation` is a list of slots ``(along, cross)`` in metres in the formation
frame: x along the formation heading (forward positive), y to port.  Slot 0 is the lead
at ``(0, 0)``.

Slot assignment (section 5: "each vehicle is given a unique number ... that allows for
the loss of a vehicle, even the 'center' vehicle"): the lowest-index alive vehicle is
the lead (slot 0) and the other alive vehicles take slots 1, 2, ... in index order, so a
lost lead is replaced by the next index and the formation stays compact.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from numbers import Integral
from typing import Iterable

__all__ = ['Formation', 'search_triangle', 'line_abreast', 'assign_slots']


@dataclass(frozen=True)
class Formation:
    """A named set of slots.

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
    """Search formation of Fig 5.1: a V (triangle) with the lead at the apex in front.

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
    """Tracking formation of Fig 5.2: line abreast, perpendicular to the formation heading.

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
    """Slot of every alive vehicle: ``{vehicle index: slot index}``.

    The lowest alive index is the lead (slot 0); the others take slots 1, 2, ... in index
    order.  Raises ``ValueError`` for a negative or non-integer index.
    """
    alive = set(alive_indices)
    for i in alive:
        if isinstance(i, bool) or not isinstance(i, Integral) or i < 0:
            raise ValueError(f'assign_slots: vehicle index expected an integer >= 0, '
                             f'found {i!r}')
    return {int(i): k for k, i in enumerate(sorted(alive))}
