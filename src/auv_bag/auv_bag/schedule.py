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
When the player publishes what: its timeline as a pure function of the bag (no DDS).

Paced (``rate`` R): a message logged at ``t`` is due ``(t - start) / R`` of wall time after
the start; with a synthesized clock, a ``/clock`` tick is due every ``clock period`` of wall
time, stamped with the bag time of that instant (``start + wall * R``), until the last
message.  Fast (burst): every message at once, and a ``/clock`` tick stamped with a message's
log time before it whenever a clock period of bag time has passed since the last tick.
A tick that is already a full period late when its turn comes is :func:`superseded` by the
next one (a starved player does not burst stale clock values).

Pure module.
"""

from __future__ import annotations

from typing import Iterable, Iterator, NamedTuple, Optional, Union

__all__ = ['Tick', 'Send', 'paced', 'burst', 'timeline', 'superseded', 'last_per_topic']


class Tick(NamedTuple):
    """Publish ``/clock`` = ``bag_ns``, ``due_ns`` of wall time after the start."""

    due_ns: int
    bag_ns: int


class Send(NamedTuple):
    """Publish ``message`` (a :class:`~auv_bag.base.RawMessage`) ``due_ns`` after the start."""

    due_ns: int
    message: object


Event = Union[Tick, Send]


def paced(messages: Iterable, start_ns: int, rate: float,
          clock_period_ns: Optional[int] = None) -> Iterator[Event]:
    """Yield the paced timeline: messages at their log-time spacing / ``rate``, ticks between."""
    next_tick = 0 if clock_period_ns else None
    for m in messages:
        due = int((m.log_time_ns - start_ns) / rate)
        while next_tick is not None and next_tick <= due:
            yield Tick(next_tick, start_ns + int(next_tick * rate))
            next_tick += clock_period_ns
        yield Send(due, m)


def burst(messages: Iterable, clock_period_ns: Optional[int] = None) -> Iterator[Event]:
    """Yield the fast timeline: everything due at once, a tick per clock period of bag time."""
    last = None
    for m in messages:
        if clock_period_ns and (last is None or m.log_time_ns - last >= clock_period_ns):
            last = m.log_time_ns
            yield Tick(0, last)
        yield Send(0, m)


def timeline(messages: Iterable, start_ns: int, rate: float, fast: bool,
             clock_period_ns: Optional[int] = None) -> Iterator[Event]:
    """:func:`burst` when ``fast``, else :func:`paced`."""
    if fast:
        return burst(messages, clock_period_ns)
    return paced(messages, start_ns, rate, clock_period_ns)


def superseded(event: Event, now_ns: int, clock_period_ns: Optional[int]) -> bool:
    """Return True for a paced tick whose successor is already due at ``now_ns`` (skip it)."""
    return (isinstance(event, Tick) and bool(clock_period_ns)
            and now_ns >= event.due_ns + clock_period_ns)


def last_per_topic(messages: Iterable) -> dict:
    """``{topic: last message}`` of a log-time ordered stream (latched values before a start)."""
    last = {}
    for m in messages:
        last[m.topic] = m
    return last
