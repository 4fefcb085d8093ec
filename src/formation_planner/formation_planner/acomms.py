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
Acoustic channel between the vehicles: delay, range, loss, modem rate, size (pure, no ROS).

The thesis assumes perfect communication and names limited communication as the next
problem (sections 1.3, 5, 7.3).  This module is the seeded channel model that sits between
what every vehicle broadcasts (:class:`~formation_planner.planner.PeerMessage`, every
step) and what every other vehicle's planner hears.  One :class:`AcousticChannel` per
*receiver*; the runner and the planner node call :meth:`AcousticChannel.receive` once per
step with the raw messages of the other vehicles and pass the result to
:meth:`FormationPlanner.step` as ``peers``.

Fate of one raw message ``m`` of sender ``j`` (stamp ``s`` = sender's step time) at
receiver ``i``, decided once, when ``receive`` first sees it (later calls with the same
stamp are ignored):

1. Modem rate (``min_interval`` I > 0): a sender transmits the first message of every
   interval ``[n I, (n+1) I)`` of its stamps, i.e. ``s mod I < dt``, and nothing in
   between (counted ``not_sent``).  Decided from the stamp alone, so every receiver
   agrees on which messages were on the water.  A WHOI Micro-Modem sends one 32-byte
   FH-FSK frame at 80 bit/s (3.2 s per frame) or up to 8 x 256-byte PSK frames at 5400
   bit/s: ``min_interval = 3.2`` with ``max_bytes = 32`` is the rate-0 modem.
2. Size (``max_bytes`` > 0): :func:`encoded_size` estimates the packed message (header
   6 B + state 24 B = 30 B; a target estimate +20 B; its covariance +40 B).  Over the
   limit: ``oversize = 'truncate'`` (default) sends the state only (``target=None``,
   counted ``truncated``; the mode still travels, so the track-mode relay works) if that
   fits, else the message is dropped (``dropped.size``); ``oversize = 'drop'`` drops any
   message over the limit.
3. Range gate: range ``r`` = distance from the sender's position in the message (at
   ``s``) to the receiver's position passed to ``receive``; ``r > max_range`` -> dropped
   (``dropped.range``).
4. Loss: probability ``p = loss_prob + (1 - loss_prob) (r / max_range)^e`` with
   ``e = loss_range_exponent`` (``e = 0``: constant ``p = loss_prob``; needs a finite
   ``max_range`` when ``e > 0``; ``p`` reaches 1 at ``max_range``).  The uniform draw is
   ``numpy.random.default_rng((seed, j, i, k_m)).random()`` where ``k_m = round(s / dt)``
   is the message's own step (= k - 1 in the lockstep step semantics): counter-based,
   so the fate of a message depends only on (seed, sender, receiver, message step) and
   never on call order, on other links or on when the receiver ingested it.
5. Delay: ``d = r / sound_speed + modem_latency``; the message is in flight until the
   first ``receive`` at a time ``t >= s + d`` (1e-9 s tolerance for float stamps), then
   delivered.  ``receive`` returns the latest *delivered* message per sender (largest
   stamp; an older message overtaken in flight is counted delivered but does not replace
   a newer one).  Messages never delivered stay in the returned dict: their age ``t - s``
   grows, which is what the planner's stale/lost timeouts look at.

``enabled = False`` (default) is the perfect link of the thesis: every raw message is
delivered at once, whatever the other fields; ``receive`` then returns exactly the raw
messages (plus, for a sender that went silent, its last message), so the runner's
trajectories are bit for bit those without a channel.

Counters per link ``'j->i'`` (:meth:`AcousticChannel.counters`): ``offered`` (raw messages
seen), ``not_sent`` (modem interval), ``sent`` (on the water), ``delivered``,
``dropped`` by cause (``size``, ``range``, ``loss``, ``down``: in flight when the receiver
was reset), ``truncated``, ``in_flight``, ``mean_age_s`` / ``max_age_s`` (age ``t - s`` at
delivery).  Invariants: ``offered = not_sent + sent`` and ``sent = delivered +
sum(dropped) + in_flight``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from numbers import Integral, Real

import numpy as np

__all__ = ['ChannelConfig', 'validate_channel', 'AcousticChannel', 'encoded_size',
           'total_counters',
           'STATE_BYTES', 'TARGET_BYTES', 'COV_BYTES', 'OVERSIZE', 'DROP_CAUSES']

# packed size estimate (bytes): float32 values, 1-byte index and mode
STATE_BYTES = 1 + 4 + 1 + 6 * 4        # index, stamp, mode/flags, state (6 floats) = 30
TARGET_BYTES = 4 + 4 * 4               # estimate stamp, x, y, heading, speed = 20
COV_BYTES = 10 * 4                     # upper triangle of the 4x4 covariance = 40
OVERSIZE = ('truncate', 'drop')
DROP_CAUSES = ('size', 'range', 'loss', 'down')
_T_EPS = 1e-9                          # s, tolerance of time comparisons


def encoded_size(msg) -> int:
    """
    Estimated packed size (bytes) of a :class:`~formation_planner.planner.PeerMessage`.

    30 B for the state alone, 50 B with a target estimate, 90 B with its covariance.
    """
    n = STATE_BYTES
    target = msg.target
    if target is not None:
        n += TARGET_BYTES
        if target.cov is not None:
            n += COV_BYTES
    return n


@dataclass(frozen=True)
class ChannelConfig:
    """
    Parameters of the acoustic channel (the same for every link).

    Attributes
    ----------
    enabled : bool
        False: perfect links (every message delivered at once); the other fields unused.
    sound_speed : float
        Speed of sound (m/s, > 0), 1500 m/s.
    modem_latency : float
        Fixed latency added to the propagation delay (s, >= 0): modem processing and
        frame duration.
    max_range : float
        Maximum range of a link (m, > 0; ``math.inf`` = unlimited).
    loss_prob : float
        Packet loss probability at zero range, in [0, 1].
    loss_range_exponent : float
        ``e`` of the loss rising with range, ``p = loss_prob + (1 - loss_prob)
        (r / max_range)^e``; 0 = no range dependence (>= 0; > 0 needs a finite
        ``max_range``).
    min_interval : float
        Minimum interval (s, >= 0) between two transmissions of one sender (modem rate);
        0 = every message is sent.
    max_bytes : int
        Size limit (bytes) of one transmission (>= 0; 0 = unlimited), compared with
        :func:`encoded_size`.
    oversize : str
        ``'truncate'`` (send the state only) or ``'drop'``, for a message over ``max_bytes``.
    seed : int
        Seed of the loss draws (>= 0).
    dt : float
        Step of the stamps (s, > 0): stamps are ``k dt``; used for the modem interval
        and the message step of the loss draw.

    """

    enabled: bool = False
    sound_speed: float = 1500.0
    modem_latency: float = 0.0
    max_range: float = math.inf
    loss_prob: float = 0.0
    loss_range_exponent: float = 0.0
    min_interval: float = 0.0
    max_bytes: int = 0
    oversize: str = 'truncate'
    seed: int = 0
    dt: float = 0.1


def _num(v) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool) and not math.isnan(v)


def validate_channel(cfg: ChannelConfig) -> ChannelConfig:
    """Check a :class:`ChannelConfig`; raise ``ValueError`` naming the bad quantity."""
    def bad(name, expected):
        return ValueError(f'acomms.{name}: expected {expected}, found {getattr(cfg, name)!r}')

    if not isinstance(cfg.enabled, bool):
        raise bad('enabled', 'a bool')
    if not (_num(cfg.sound_speed) and math.isfinite(cfg.sound_speed)
            and cfg.sound_speed > 0.0):
        raise bad('sound_speed', 'a finite number > 0 m/s')
    if not (_num(cfg.modem_latency) and math.isfinite(cfg.modem_latency)
            and cfg.modem_latency >= 0.0):
        raise bad('modem_latency', 'a finite number >= 0 s')
    if not (_num(cfg.max_range) and cfg.max_range > 0.0):
        raise bad('max_range', 'a number > 0 m (inf = unlimited)')
    if not (_num(cfg.loss_prob) and 0.0 <= cfg.loss_prob <= 1.0):
        raise bad('loss_prob', 'a probability in [0, 1]')
    if not (_num(cfg.loss_range_exponent) and math.isfinite(cfg.loss_range_exponent)
            and cfg.loss_range_exponent >= 0.0):
        raise bad('loss_range_exponent', 'a finite number >= 0')
    if cfg.loss_range_exponent > 0.0 and not math.isfinite(cfg.max_range):
        raise bad('max_range', f'a finite range when loss_range_exponent > 0 '
                               f'({cfg.loss_range_exponent})')
    if not (_num(cfg.min_interval) and math.isfinite(cfg.min_interval)
            and cfg.min_interval >= 0.0):
        raise bad('min_interval', 'a finite number >= 0 s')
    if isinstance(cfg.max_bytes, bool) or not isinstance(cfg.max_bytes, Integral) \
            or cfg.max_bytes < 0:
        raise bad('max_bytes', 'an integer >= 0 (0 = unlimited)')
    if cfg.oversize not in OVERSIZE:
        raise bad('oversize', f'one of {OVERSIZE}')
    if isinstance(cfg.seed, bool) or not isinstance(cfg.seed, Integral) or cfg.seed < 0:
        raise bad('seed', 'an integer >= 0')
    if not (_num(cfg.dt) and math.isfinite(cfg.dt) and cfg.dt > 0.0):
        raise bad('dt', 'a finite number > 0 s')
    return cfg


class _Link:
    """State and counters of one sender -> this receiver."""

    __slots__ = ('offered', 'not_sent', 'sent', 'delivered', 'dropped', 'truncated',
                 'age_sum', 'age_max', 'last_seen', 'latest', 'flight')

    def __init__(self):
        self.offered = 0
        self.not_sent = 0
        self.sent = 0
        self.delivered = 0
        self.dropped = dict.fromkeys(DROP_CAUSES, 0)
        self.truncated = 0
        self.age_sum = 0.0
        self.age_max = 0.0
        self.last_seen: float | None = None     # stamp of the newest raw message seen
        self.latest = None                      # newest delivered message
        self.flight: list = []                  # (due, stamp, msg), in ingest order

    def as_dict(self) -> dict:
        return {
            'offered': self.offered, 'not_sent': self.not_sent, 'sent': self.sent,
            'delivered': self.delivered, 'dropped': dict(self.dropped),
            'dropped_total': sum(self.dropped.values()), 'truncated': self.truncated,
            'in_flight': len(self.flight),
            'mean_age_s': self.age_sum / self.delivered if self.delivered else None,
            'max_age_s': self.age_max if self.delivered else None,
        }


class AcousticChannel:
    """
    What vehicle ``receiver_index`` hears of the others; see the module docstring.

    Parameters
    ----------
    cfg : ChannelConfig
        Validated here.
    receiver_index : int
        Index of the receiving vehicle (>= 0).
    seed : int, optional
        Overrides ``cfg.seed`` (normally the scenario seed).

    """

    def __init__(self, cfg: ChannelConfig | None = None, receiver_index: int = 0,
                 seed: int | None = None):
        cfg = cfg if cfg is not None else ChannelConfig()
        if seed is not None:
            cfg = replace(cfg, seed=seed)
        self.cfg = validate_channel(cfg)
        if isinstance(receiver_index, bool) or not isinstance(receiver_index, Integral) \
                or receiver_index < 0:
            raise ValueError(f'AcousticChannel receiver_index: expected an integer >= 0, '
                             f'found {receiver_index!r}')
        self.index = int(receiver_index)
        self._links: dict[int, _Link] = {}

    # -- the parts of a message's fate ---------------------------------------------------
    def is_transmitted(self, stamp: float) -> bool:
        """Return True when a message stamped ``stamp`` gets a modem slot (``s mod I < dt``)."""
        interval = self.cfg.min_interval
        if not self.cfg.enabled or interval <= 0.0:
            return True
        s = stamp + _T_EPS * max(1.0, abs(stamp))
        return s - math.floor(s / interval) * interval < self.cfg.dt * (1.0 - 1e-6)

    def loss_probability(self, rng: float) -> float:
        """Loss probability at range ``rng`` (m)."""
        c = self.cfg
        p = c.loss_prob
        if c.loss_range_exponent > 0.0:
            p = p + (1.0 - p) * min(1.0, rng / c.max_range) ** c.loss_range_exponent
        return p

    def draw(self, sender: int, stamp: float) -> float:
        """Return the uniform draw in [0, 1) of the message of ``sender`` stamped ``stamp``."""
        k_m = int(round(stamp / self.cfg.dt))
        return float(np.random.default_rng(
            (self.cfg.seed, int(sender), self.index, max(k_m, 0))).random())

    def delay(self, rng: float) -> float:
        """Propagation delay plus modem latency (s) at range ``rng`` (m)."""
        return rng / self.cfg.sound_speed + self.cfg.modem_latency

    # -- the step --------------------------------------------------------------------------
    def _link(self, j: int) -> _Link:
        link = self._links.get(j)
        if link is None:
            link = self._links[j] = _Link()
        return link

    def _ingest(self, j: int, msg, t: float, own_xy) -> None:
        c = self.cfg
        link = self._link(j)
        link.offered += 1
        if not c.enabled:
            link.sent += 1
            link.flight.append((msg.stamp, msg.stamp, msg))
            return
        if not self.is_transmitted(msg.stamp):
            link.not_sent += 1
            return
        link.sent += 1
        if c.max_bytes > 0 and encoded_size(msg) > c.max_bytes:
            if c.oversize == 'truncate' and STATE_BYTES <= c.max_bytes:
                msg = replace(msg, target=None)
                link.truncated += 1
            else:
                link.dropped['size'] += 1
                return
        rng = math.hypot(float(msg.state[3]) - float(own_xy[0]),
                         float(msg.state[4]) - float(own_xy[1]))
        if rng > c.max_range:
            link.dropped['range'] += 1
            return
        p = self.loss_probability(rng)
        if p > 0.0 and self.draw(j, msg.stamp) < p:
            link.dropped['loss'] += 1
            return
        link.flight.append((msg.stamp + self.delay(rng), msg.stamp, msg))

    def receive(self, k: int, t: float, own_xy, raw: dict) -> dict:
        """
        Ingest this step's raw messages; return the latest delivered message per sender.

        Parameters
        ----------
        k : int
            Receiver's step number (>= 0); informational (the loss draw is keyed on the
            message's own step ``round(stamp / dt)``).
        t : float
            Receiver's step time (s).
        own_xy : (float, float)
            Receiver's position (m) at ``t`` (range of the messages ingested now).
        raw : dict int -> PeerMessage
            Latest message published by each other vehicle (an entry for the receiver
            itself, or a stamp already seen, or a stamp in the future, is ignored).

        Returns
        -------
        dict int -> PeerMessage
            For every sender ever delivered: its newest delivered message, senders in
            index order.

        """
        if isinstance(k, bool) or not isinstance(k, Integral) or k < 0:
            raise ValueError(f'AcousticChannel.receive: k expected an integer >= 0, '
                             f'found {k!r}')
        for j in sorted(raw):
            msg = raw[j]
            if j == self.index or msg is None:
                continue
            if msg.index != j:
                raise ValueError(f'AcousticChannel.receive: raw[{j!r}] expected a message '
                                 f'of vehicle {j}, found index {msg.index}')
            link = self._link(int(j))
            if link.last_seen is not None and msg.stamp <= link.last_seen:
                continue
            if msg.stamp > t + _T_EPS:
                continue
            link.last_seen = msg.stamp
            self._ingest(int(j), msg, t, own_xy)
        out = {}
        for j in sorted(self._links):
            link = self._links[j]
            if link.flight:
                keep = []
                for item in link.flight:
                    due, stamp, msg = item
                    if t + _T_EPS >= due:
                        age = t - stamp
                        link.delivered += 1
                        link.age_sum += age
                        link.age_max = max(link.age_max, age)
                        if link.latest is None or stamp > link.latest.stamp:
                            link.latest = msg
                    else:
                        keep.append(item)
                link.flight = keep
            if link.latest is not None:
                out[j] = link.latest
        return out

    def reset(self) -> None:
        """
        Forget the messages in flight and the delivered ones (receiver restarted).

        The in-flight ones are counted ``dropped.down``.  Counters are kept.
        """
        for link in self._links.values():
            link.dropped['down'] += len(link.flight)
            link.flight = []
            link.latest = None

    def counters(self) -> dict:
        """``{'j->i': counters}`` for every sender heard of so far (see module docstring)."""
        return {f'{j}->{self.index}': self._links[j].as_dict() for j in sorted(self._links)}


def total_counters(per_link: dict) -> dict:
    """Sum of :meth:`AcousticChannel.counters` dicts (mean age weighted by deliveries)."""
    tot = {'offered': 0, 'not_sent': 0, 'sent': 0, 'delivered': 0,
           'dropped': dict.fromkeys(DROP_CAUSES, 0), 'dropped_total': 0, 'truncated': 0,
           'in_flight': 0}
    age_sum = 0.0
    age_max = None
    for c in per_link.values():
        for key in ('offered', 'not_sent', 'sent', 'delivered', 'dropped_total', 'truncated',
                    'in_flight'):
            tot[key] += c[key]
        for cause, v in c['dropped'].items():
            tot['dropped'][cause] = tot['dropped'].get(cause, 0) + v
        if c['delivered']:
            age_sum += c['mean_age_s'] * c['delivered']
            age_max = c['max_age_s'] if age_max is None else max(age_max, c['max_age_s'])
    tot['mean_age_s'] = age_sum / tot['delivered'] if tot['delivered'] else None
    tot['max_age_s'] = age_max
    tot['delivery_ratio'] = tot['delivered'] / tot['sent'] if tot['sent'] else None
    return tot
