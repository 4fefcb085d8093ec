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
The lockstep core of a graph node: step inbox, input screening, live set (pure, no ROS).

Every lockstep node computes step k only when each input stamped for step k has arrived
(docs/INTERFACES.md, "Step semantics").  This module holds that logic once, for every
node, as plain Python that tests drive without DDS:

* :func:`screen_message`: the checks every serialized input goes through (stamp in the
  window of acceptable steps, frame id, malformed fields, NaN / Inf / absurd values).
* :class:`StepInbox`: inputs buffered by step; a rejected message marks its step
  :data:`REJECTED` and the step is computed with the input's last good value (or a
  stated substitute), a good message never loses its place to a rejected one.
* The live set of the sim clock (``/sim/alive``): :func:`parse_alive`, :func:`alive_at`.

The sim clock's barrier and its down/rejoin policy are in :mod:`auv_common.core.barrier`.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import struct
from typing import Any, Callable, Iterable

from auv_common.core.codecs import raw_step
import numpy as np

__all__ = ['REJECTED', 'RejectInput', 'covariance_defect', 'MAX_ABS', 'FUTURE_STEPS', 'Screened',
           'screen_message', 'bad_numbers', 'raw_frame_id', 'StepInbox', 'parse_alive',
           'alive_at']

FUTURE_STEPS = 100_000          # lockstep: an input stamped further ahead is rejected
MAX_ABS = 1e7                   # |value| above this in an input field: rejected ('huge')
_isnan = math.isnan


class _Rejected:
    """The value of a step whose message was rejected (stamp usable, content not)."""

    _instance = None

    def __new__(cls):
        if cls._instance is None:
            cls._instance = super().__new__(cls)
        return cls._instance

    def __repr__(self) -> str:
        return 'REJECTED'


REJECTED = _Rejected()


class RejectInput(ValueError):
    """Raised by an input decoder: the message is rejected for ``reason``."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


# ---- screening ----------------------------------------------------------------------------

@dataclass(frozen=True)
class Screened:
    """
    Result of :func:`screen_message`.

    ``k`` None: the message is dropped (no usable stamp, or outside the step window);
    ``value`` :data:`REJECTED`: step k is known but the content is not usable;
    ``reason``: why it was dropped or rejected (counted by the node), else None.
    """

    k: int | None
    value: Any
    reason: str | None = None


def raw_frame_id(buf: bytes) -> str:
    """``header.frame_id`` of a serialized message starting with a std_msgs/Header."""
    (n,) = struct.unpack_from('<I', buf, 12)
    if n == 0 or 16 + n > len(buf):
        raise ValueError('bad string')
    return bytes(buf[16:16 + n - 1]).decode()


def _bad_flat(values) -> str | None:
    """:func:`bad_numbers` of a flat sequence of numbers (C loops; TypeError otherwise)."""
    if any(map(_isnan, values)):
        return 'nan'
    m = max(map(abs, values), default=0.0)
    if m > MAX_ABS:
        return 'inf' if m == math.inf else 'huge'
    return None


def _bad_array(a: np.ndarray) -> str | None:
    if a.dtype.kind == 'f':
        if np.isnan(a).any():
            return 'nan'
        if a.size and np.abs(a).max() > MAX_ABS:
            return 'inf' if np.isinf(a).any() else 'huge'
        return None
    if a.dtype.kind in 'iub':
        return 'huge' if a.size and np.abs(a).max() > MAX_ABS else None
    return bad_numbers(a.tolist())


def bad_numbers(values) -> str | None:
    """
    'nan', 'inf', 'huge' (|x| > MAX_ABS) for a bad number of a (nested) structure, else None.

    Numbers (int, float, numpy arrays) are checked wherever they are: in sequences, in
    objects' attributes (dataclasses); strings and None are skipped.  When a flat
    sequence holds more than one defect, 'nan' is named first, then 'inf', then 'huge'.
    """
    stack = [values]
    while stack:
        v = stack.pop()
        if isinstance(v, (float, int)):
            if v != v:
                return 'nan'
            if abs(v) > MAX_ABS:
                return 'inf' if math.isinf(v) else 'huge'
        elif v is None or isinstance(v, str):
            continue
        elif isinstance(v, np.ndarray):
            reason = _bad_array(v)
            if reason:
                return reason
        elif isinstance(v, (tuple, list)):
            try:
                reason = _bad_flat(v)   # the usual case: a flat tuple of floats
            except TypeError:           # nested, strings, None ...: one element at a time
                stack.extend(v)
                continue
            if reason:
                return reason
        else:
            try:
                stack.extend(v)
            except TypeError:
                f = getattr(v, '__dict__', None)
                if f is not None:
                    stack.extend(f.values())
    return None


def _content(buf: bytes, decode: Callable, frame: str | None,
             numbers: Callable | None) -> tuple[Any, str | None]:
    """Decode and check the content: ``(value, None)`` or ``(REJECTED, reason)``."""
    if frame is not None:
        try:
            f = raw_frame_id(buf)
        except Exception:               # noqa: BLE001 - any malformed buffer
            f = None
        if f != frame:
            return REJECTED, 'frame'
    try:
        value = decode(buf)
        reason = bad_numbers(numbers(buf) if numbers is not None else value)
    except RejectInput as exc:
        return REJECTED, exc.reason
    except Exception:                   # noqa: BLE001 - wrong lengths, bad codes ...
        return REJECTED, 'malformed'
    return (REJECTED, reason) if reason else (value, None)


def screen_message(buf: bytes, decode: Callable, dt_ns: int, k_min: int, k_max: int,
                   frame: str | None = None, numbers: Callable | None = None) -> Screened:
    """
    Return the checks of one serialized input.

    Parameters
    ----------
    buf : bytes
        The CDR message (stamped: a std_msgs/Header or a Clock first).
    decode : callable
        ``buf -> value``; may raise :class:`RejectInput` (its reason is counted) or any
        exception ('malformed').
    dt_ns : int
        Step (ns): the stamp maps to ``k = round(stamp / dt_ns)``.
    k_min, k_max : int
        Acceptable steps: below ``k_min`` is 'past', above ``k_max`` 'future' (dropped).
    frame : str, optional
        Expected ``header.frame_id`` ('frame' when different).
    numbers : callable, optional
        ``buf -> floats`` to check for NaN / Inf / absurd values (default: the decoded value).

    """
    try:
        k = raw_step(buf, dt_ns)
    except Exception:                   # noqa: BLE001 - any malformed buffer
        return Screened(None, None, 'malformed')
    if k < k_min:
        return Screened(None, None, 'past')
    if k > k_max:
        return Screened(None, None, 'future')
    value, reason = _content(buf, decode, frame, numbers)
    return Screened(k, value, reason)


# ---- the inbox ----------------------------------------------------------------------------

_NOTHING = object()


@dataclass
class _Input:
    on_reject: str                      # 'hold' (last good value) | 'substitute'
    substitute: Any                     # value of a rejected step ('substitute')
    good: Any                           # last good value taken (or the initial one)
    steps: dict


class StepInbox:
    """
    The lockstep inputs of one node, buffered by the step they are stamped with.

    Each named input holds at most one value per step.  :meth:`put` stores a screened
    value: a good message replaces a :data:`REJECTED` mark, a rejected one never replaces
    a good message.  :meth:`take` removes and returns a step's value; for a
    :data:`REJECTED` step it returns the input's last good value (``on_reject='hold'``,
    counted in :attr:`held`) or a fixed ``substitute`` (``on_reject='substitute'``, e.g.
    "no contacts", "not received").  A held input with no good value yet (and no
    ``initial``) is not usable: the step waits for a good message.
    """

    def __init__(self) -> None:
        self._inputs: dict[str, _Input] = {}
        self.held = 0

    def add(self, name: str, on_reject: str = 'hold', initial: Any = _NOTHING,
            substitute: Any = None) -> None:
        """Declare an input.  ``initial``: the value held before any good one arrived."""
        if on_reject not in ('hold', 'substitute'):
            raise ValueError(f'StepInbox.add({name!r}): on_reject expected hold or '
                             f'substitute, found {on_reject!r}')
        self._inputs[name] = _Input(on_reject, substitute, initial, {})

    @property
    def names(self) -> list[str]:
        return list(self._inputs)

    def put(self, name: str, k: int, value: Any) -> None:
        steps = self._inputs[name].steps
        if value is REJECTED:
            steps.setdefault(k, REJECTED)
        else:
            steps[k] = value

    def has(self, name: str, k: int) -> bool:
        return k in self._inputs[name].steps

    def usable(self, name: str, k: int) -> bool:
        """Step k of ``name`` has arrived and can be used (see the class docstring)."""
        inp = self._inputs[name]
        v = inp.steps.get(k, _NOTHING)
        if v is _NOTHING:
            return False
        return v is not REJECTED or inp.on_reject == 'substitute' or inp.good is not _NOTHING

    def ready(self, k: int, names: Iterable[str]) -> bool:
        """Return whether step k of every input in ``names`` is usable."""
        return all(self.usable(n, k) for n in names)

    def ready_at(self, needs: Iterable[tuple[str, int]]) -> bool:
        """
        Return whether every ``(input, step)`` of ``needs`` is usable.

        The inputs may be of different steps, e.g. own odometry of step k and the peers'
        packets of step k-1.
        """
        return all(self.usable(n, k) for n, k in needs)

    def missing(self, k: int, names: Iterable[str]) -> list[str]:
        return [n for n in names if not self.has(n, k)]

    def take(self, name: str, k: int) -> Any:
        """Remove step k of ``name``; a rejected step gives the held or substitute value."""
        inp = self._inputs[name]
        v = inp.steps.pop(k)
        if v is REJECTED:
            if inp.on_reject == 'substitute':
                return inp.substitute
            self.held += 1
            return inp.good
        if inp.on_reject == 'hold':
            inp.good = v
        return v

    def discard(self, name: str, k: int) -> None:
        self._inputs[name].steps.pop(k, None)

    def discard_before(self, name: str, k: int) -> None:
        steps = self._inputs[name].steps
        for old in [kk for kk in steps if kk < k]:
            del steps[old]

    def steps(self, name: str) -> list[int]:
        """Return the buffered steps of ``name`` (sorted)."""
        return sorted(self._inputs[name].steps)

    def buffered(self, name: str | None = None) -> int:
        if name is not None:
            return len(self._inputs[name].steps)
        return sum(len(i.steps) for i in self._inputs.values())

    def good(self, name: str) -> Any:
        """Return the input's last good value taken (None before any)."""
        g = self._inputs[name].good
        return None if g is _NOTHING else g


# ---- the live set -------------------------------------------------------------------------

def parse_alive(text: str) -> dict[int, list]:
    """``/sim/alive`` JSON -> ``{vehicle: [(from step, alive), ...]}`` (sorted)."""
    import json
    doc = json.loads(text)
    out: dict[int, list] = {}
    for j, k, a in doc['events']:
        out.setdefault(int(j), []).append((int(k), bool(a)))
    for v in out.values():
        v.sort()
    return out


def alive_at(hist: dict[int, list], j: int, k: int) -> bool:
    """Return whether vehicle j is part of the run at step k (its step-k outputs count)."""
    alive = True
    for k_from, a in hist.get(j, ()):
        if k_from <= k:
            alive = a
        else:
            break
    return alive


def covariance_defect(cov) -> str | None:
    """
    Return why a received estimate covariance is unusable, or None (a screen check).

    'nan' (non-finite entries), 'bad_cov' (not symmetric positive semi-definite, to a
    relative 1e-6 / 1e-9), or None.
    """
    import numpy as np
    c = np.asarray(cov, dtype=float)
    if not np.all(np.isfinite(c)):
        return 'nan'
    scale = max(1.0, float(np.abs(c).max()))
    if (np.abs(c - c.T).max() > 1e-6 * scale
            or np.linalg.eigvalsh(0.5 * (c + c.T)).min() < -1e-9 * scale):
        return 'bad_cov'
    return None
