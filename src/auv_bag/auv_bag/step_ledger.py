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
Which lockstep steps a recording holds, per topic (pure, no ROS).

The recorder feeds every message of the lockstep topics (stamped ``t_k = k dt``) into a
:class:`StepLedger`; once the clock reports the run done (``done: N steps``) the bag is
complete when every one of those topics holds every step ``0 .. N-1``.  That is what the
launcher waits for before it stops the publishers (a recorder that falls behind must not
lose the end of the run silently).  Steps at which the clock declared a vehicle down
(``/sim/alive``) are not expected on that vehicle's topics: it published nothing then.
"""

from __future__ import annotations

import re

from auv_bag._compat import raw_stamp_ns
from auv_bag.serialize import raw_string

__all__ = ['StepLedger', 'raw_stamp_ns', 'parse_done', 'raw_string', 'down_steps',
           'vehicle_of']

_DONE = re.compile(r'^done: (\d+) steps')


def parse_done(text: str) -> int | None:
    """Return N of a clock status ``done: N steps, ...``; None for any other status."""
    m = _DONE.match(text)
    return int(m.group(1)) if m else None


def down_steps(alive_json: str) -> dict[int, list[tuple[int, int | None]]]:
    """``/sim/alive`` JSON -> ``{vehicle: [(first down step, first step back or None)]}``."""
    import json
    events = sorted((int(k), int(j), bool(a)) for j, k, a in json.loads(alive_json)['events'])
    out: dict[int, list] = {}
    for k, j, alive in events:
        spans = out.setdefault(j, [])
        if not alive and (not spans or spans[-1][1] is not None):
            spans.append((k, None))
        elif alive and spans and spans[-1][1] is None:
            spans[-1] = (spans[-1][0], k)
    return out


def vehicle_of(topic: str) -> int | None:
    """Vehicle index of ``/auvN/...`` or ``/acomms/auvN/...``; None for shared topics."""
    m = re.match(r'^(?:/acomms)?/auv(\d+)/', topic)
    return int(m.group(1)) if m else None


class StepLedger:
    """
    Steps seen per topic.

    Parameters
    ----------
    topics : iterable of str
        The topics that carry one message per step.
    dt_ns : int
        Step length in ns (> 0): a stamp maps to ``k = round(stamp / dt_ns)``.

    """

    def __init__(self, topics, dt_ns: int):
        if dt_ns <= 0:
            raise ValueError(f'StepLedger.dt_ns: expected > 0, found {dt_ns}')
        self.dt_ns = int(dt_ns)
        self._seen: dict[str, bytearray] = {t: bytearray() for t in topics}
        self._n: int | None = None
        self._lacking: dict[str, int] = {}
        self._excused: dict[str, list] = {}

    @property
    def topics(self) -> list[str]:
        return sorted(self._seen)

    def add(self, topic: str, stamp_ns: int) -> None:
        """Note that ``topic`` holds the step of ``stamp_ns`` (other topics are ignored)."""
        seen = self._seen.get(topic)
        if seen is None:
            return
        k = (stamp_ns + self.dt_ns // 2) // self.dt_ns
        if k < 0:
            return
        if k >= len(seen):
            seen.extend(b'\0' * (k + 1 - len(seen) + 1024))
        if not seen[k]:
            seen[k] = 1
            if self._n is not None and k < self._n and not self._is_excused(topic, k):
                self._lacking[topic] -= 1

    def excuse_down(self, down: dict[int, list]) -> None:
        """Expect no message on a vehicle's topics at steps it was down (:func:`down_steps`)."""
        self._excused = {}
        for topic in self._seen:
            j = vehicle_of(topic)
            if j is not None and j in down:
                self._excused[topic] = list(down[j])
        if self._n is not None:
            self.expect(self._n)

    def _is_excused(self, topic: str, k: int) -> bool:
        for k0, k1 in self._excused.get(topic, ()):
            if k >= k0 and (k1 is None or k < k1):
                return True
        return False

    def _expected(self, topic: str, n: int) -> list[int]:
        return [k for k in range(n) if not self._is_excused(topic, k)]

    def expect(self, n_steps: int) -> None:
        """Return the run has ``n_steps`` steps: from now on :meth:`complete` is O(topics)."""
        self._n = int(n_steps)
        self._lacking = {}
        for t, s in self._seen.items():
            if t in self._excused:
                self._lacking[t] = sum(1 for k in self._expected(t, self._n)
                                       if k >= len(s) or not s[k])
            else:
                self._lacking[t] = self._n - sum(s[:self._n])

    def missing(self, n_steps: int) -> dict[str, list[int]]:
        """``{topic: missing steps of 0 .. n_steps-1}`` for the topics that lack any."""
        out = {}
        for topic, seen in self._seen.items():
            have = seen[:n_steps]
            gaps = [k for k in self._expected(topic, n_steps) if k >= len(have) or not have[k]]
            if gaps:
                out[topic] = gaps
        return out

    def complete(self, n_steps: int | None = None) -> bool:
        """
        Return True when every topic holds every step ``0 .. n_steps-1``.

        ``n_steps`` defaults to the expected count of :meth:`expect`.
        """
        if n_steps is not None and n_steps != self._n:
            self.expect(n_steps)
        if self._n is None:
            return False
        return not any(self._lacking.values())

    def describe_missing(self, n_steps: int, most: int = 3) -> str:
        """One line: which topics lack which steps (ranges), the ``most`` worst first."""
        miss = self.missing(n_steps)
        if not miss:
            return f'every step 0..{n_steps - 1} on {len(self._seen)} topics'
        parts = []
        for topic, gaps in sorted(miss.items(), key=lambda kv: -len(kv[1]))[:most]:
            parts.append(f'{topic} lacks {len(gaps)} of {n_steps} steps ({_ranges(gaps)})')
        more = len(miss) - most
        return '; '.join(parts) + (f'; and {more} more topics' if more > 0 else '')


def _ranges(ks: list[int], most: int = 3) -> str:
    out = []
    start = prev = ks[0]
    for k in ks[1:] + [None]:
        if k is not None and k == prev + 1:
            prev = k
            continue
        out.append(f'{start}' if start == prev else f'{start}..{prev}')
        if k is not None:
            start = prev = k
    return ', '.join(out[:most]) + (', ...' if len(out) > most else '')
