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
The acoustic channel between the vehicles (pure, no ROS).

The thesis assumes perfect communication and names limited communication as the next
problem (sections 1.3, 5, 7.3).  This module is the seeded model of the water between the
vehicles: what every vehicle broadcasts (one ``auv_interfaces/msg/AcousticPacket`` per
step, as the plain :class:`auv_common.core.acoustic.Packet`) and what every other
vehicle hears of it.  One :class:`AcousticChannel` per *receiver*; the acoustic channel
node (:mod:`auv_acomms.channel_node`) and the monolithic runner call
:meth:`AcousticChannel.deliver` once per step with the packets of the previous step and
hand the receiver's planner what it returns.  The node is the one authority on who hears
what (the MOOS-IvP ``uFldNodeComms`` pattern): every vehicle publishes its packet once,
the channel publishes to each receiver, per step, the packets it hears then.

Fate of one packet ``m`` of sender ``j`` (stamp ``s`` = sender's step time) at receiver
``i``, decided once, when ``deliver`` first sees it (later calls with the same stamp are
ignored):

1. Modem rate (``min_interval`` I > 0): a sender transmits the first packet of every
   interval ``[n I, (n+1) I)`` of its stamps, i.e. ``s mod I < dt``, and nothing in
   between (counted ``not_sent``).  Decided from the stamp alone, so every receiver
   agrees on which packets were on the water.  A WHOI Micro-Modem sends one 32-byte
   FH-FSK frame at 80 bit/s (3.2 s per frame) or up to 8 x 256-byte PSK frames at 5400
   bit/s: ``min_interval = 3.2`` with ``max_bytes = 32`` is the rate-0 modem.
   TDMA (``tdma_slot`` > 0): sender ``j`` owns the slots starting at ``c T + j slot``
   (``T = n_vehicles slot``, ``c = 0, 1, ...``) and transmits at each slot start the
   newest packet it has; a packet with a newer one before its slot starts is not sent.
2. Size (``max_bytes`` > 0, and with TDMA and a ``bit_rate`` what fits in ``slot -
   guard``): :func:`encoded_size` estimates the packed message (header 6 B + state 24 B =
   30 B; a target estimate +20 B; its covariance +40 B).  Over the limit: ``oversize =
   'truncate'`` (default) sends the state only (``target`` None, counted ``truncated``;
   the mode still travels, so the track-mode relay works) if that fits, else the packet
   is dropped (``dropped.size``); ``oversize = 'drop'`` drops any packet over the limit.
3. Transmission: it starts at ``s`` (TDMA: the slot start; plus a uniform random
   ``tx_jitter`` draw) and lasts ``D = 8 size / bit_rate`` (0 without a ``bit_rate``).
4. Range gate: range ``r`` = distance from the sender's position in the packet (at ``s``)
   to the receiver's position passed to ``deliver``; ``r > max_range`` ->
   ``dropped.range`` (too weak to be heard or to interfere).
5. Loss: probability ``p = loss_prob + (1 - loss_prob) (r / max_range)^e`` with
   ``e = loss_range_exponent`` (``e = 0``: constant ``p = loss_prob``; needs a finite
   ``max_range`` when ``e > 0``; ``p`` reaches 1 at ``max_range``).  The uniform draw is
   ``numpy.random.default_rng((seed, j, i, k_m)).random()`` where ``k_m = round(s / dt)``
   is the packet's own step: counter-based, so the fate of a packet depends only on
   (seed, sender, receiver, packet step) and never on call order, on other links or on
   when the receiver ingested it.  ``dropped.loss``.
6. Half-duplex medium (``half_duplex``): the packet reaches ``i`` during ``[a, b] = [tx +
   r / sound_speed, tx + r / sound_speed + D]``.  A receiver cannot hear while it
   transmits: ``[a, b]`` overlapping one of ``i``'s own transmissions ->
   ``dropped.half_duplex``; two packets overlapping at ``i`` collide, both are lost ->
   ``dropped.collision`` (a packet lost to the draw of 5 still interferes; one out of
   range does not).  Every vehicle transmitting at its step time, all at once, hears
   nothing: TDMA with ``guard >= max range / sound_speed`` gives every packet the water
   to itself.  Decided when the packet is due: every transmission that can overlap it has
   started by then, so every receiver's ``deliver`` knows it.
7. Delay: due at ``d = s + r / sound_speed + modem_latency`` (TDMA, jitter or a
   ``bit_rate``: ``tx + r / sound_speed + D + modem_latency``, the last bit plus the
   modem's processing); in flight until the first ``deliver`` at a time ``t >= d`` (1e-9 s
   tolerance), then delivered.  The latest *delivered* packet per sender (largest stamp)
   is what the receiver knows; an older packet overtaken in flight is counted delivered
   but does not replace a newer one.

``enabled = False`` (default) is the perfect link of the thesis: every packet is
delivered at once, whatever the other fields, and :meth:`AcousticChannel.deliver`
returns exactly the packets passed to it (the very objects), so the runner's trajectories
are bit for bit those without a channel.  With every medium option off (no ``bit_rate``,
``half_duplex``, ``tx_jitter`` or TDMA) a transmission starts at ``s`` and takes no time,
there is no overlap test (6), and a packet is due at ``s + r / sound_speed +
modem_latency``.

Counters per link ``'j->i'`` (:meth:`AcousticChannel.counters`): ``offered`` (packets
seen), ``not_sent`` (modem interval, TDMA), ``sent`` (on the water), ``delivered``,
``dropped`` by cause (:data:`DROP_CAUSES`: ``size``, ``range``, ``loss``,
``half_duplex``, ``collision``, ``down``: in flight when the receiver was reset),
``truncated``, ``in_flight``, ``mean_age_s`` / ``max_age_s`` (age ``t - s`` at delivery).
Invariants: ``offered = not_sent + sent`` and ``sent = delivered + sum(dropped) +
in_flight``.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
import math
from numbers import Integral, Real

import numpy as np

__all__ = ['ChannelConfig', 'validate_channel', 'AcousticChannel', 'encoded_size',
           'total_counters', 'frame_duration', 'tdma_capacity', 'STATE_BYTES', 'TARGET_BYTES',
           'COV_BYTES', 'OVERSIZE', 'DROP_CAUSES']

# packed size estimate (bytes): float32 values, 1-byte index and mode
STATE_BYTES = 1 + 4 + 1 + 6 * 4        # index, stamp, mode/flags, state (6 floats) = 30
TARGET_BYTES = 4 + 4 * 4               # estimate stamp, x, y, heading, speed = 20
COV_BYTES = 10 * 4                     # upper triangle of the 4x4 covariance = 40
OVERSIZE = ('truncate', 'drop')
DROP_CAUSES = ('size', 'range', 'loss', 'half_duplex', 'collision', 'down')
_T_EPS = 1e-9                          # s, tolerance of time comparisons
_JITTER_KEY = 1 << 16                  # the 'receiver' of the jitter draws (> any uint16)


def encoded_size(packet) -> int:
    """
    Estimated packed size (bytes) of an acoustic packet (a ``Packet``).

    30 B for the state alone, 50 B with a target estimate, 90 B with its covariance.
    """
    n = STATE_BYTES
    target = packet.target
    if target is not None:
        n += TARGET_BYTES
        if target.covariance is not None:
            n += COV_BYTES
    return n


@dataclass(frozen=True)
class ChannelConfig:
    """
    Parameters of the acoustic channel (the same for every link).

    Attributes
    ----------
    enabled : bool
        False: perfect links (every packet delivered at once); the other fields unused.
    sound_speed : float
        Speed of sound (m/s, > 0), 1500 m/s.
    modem_latency : float
        Fixed latency added to the propagation delay (s, >= 0): modem processing (and,
        without a ``bit_rate``, the frame duration).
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
        0 = every packet is sent.
    max_bytes : int
        Size limit (bytes) of one transmission (>= 0; 0 = unlimited), compared with
        :func:`encoded_size`.
    oversize : str
        ``'truncate'`` (send the state only) or ``'drop'``, for a packet over the limit.
    seed : int
        Seed of the loss and jitter draws (>= 0).
    dt : float
        Step of the stamps (s, > 0): stamps are ``k dt``; used for the modem interval
        and the packet step of the draws.
    bit_rate : float
        Modem bit rate (bit/s, >= 0): a frame lasts ``8 encoded_size / bit_rate``; 0 =
        frames take no time (the delay is ``modem_latency`` alone).
    half_duplex : bool
        A vehicle cannot hear while it transmits, and packets overlapping at a receiver
        collide (needs ``bit_rate`` > 0).
    tx_jitter : float
        Each transmission starts a uniform random ``[0, tx_jitter)`` s late (s, >= 0):
        unslotted random access.
    tdma_slot : float
        TDMA slot length (s, >= 0; 0 = no TDMA): vehicle ``j`` transmits only at the
        starts of its slots ``c n_vehicles tdma_slot + j tdma_slot``.
    tdma_guard : float
        The end of each slot kept silent (s, in [0, tdma_slot)): with a ``bit_rate`` a
        frame must fit in ``tdma_slot - tdma_guard``; ``>= max_range / sound_speed``
        keeps a slot's packets out of the next slot everywhere.
    n_vehicles : int
        Vehicles sharing the water (the TDMA frame has one slot each; >= 1 with TDMA).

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
    bit_rate: float = 0.0
    half_duplex: bool = False
    tx_jitter: float = 0.0
    tdma_slot: float = 0.0
    tdma_guard: float = 0.0
    n_vehicles: int = 0

    @property
    def tdma(self) -> bool:
        return self.tdma_slot > 0.0

    @property
    def medium(self) -> bool:
        """Any medium option on (frame durations, half-duplex, jitter or TDMA)."""
        return (self.bit_rate > 0.0 or self.half_duplex or self.tx_jitter > 0.0
                or self.tdma_slot > 0.0)


def _num(v) -> bool:
    return isinstance(v, Real) and not isinstance(v, bool) and not math.isnan(v)


def _finite_nonneg(v) -> bool:
    return _num(v) and math.isfinite(v) and v >= 0.0


def frame_duration(size: int, bit_rate: float) -> float:
    """Seconds a frame of ``size`` bytes takes at ``bit_rate`` bit/s (0 without a rate)."""
    return 8.0 * size / bit_rate if bit_rate > 0.0 else 0.0


def tdma_capacity(cfg: ChannelConfig) -> int:
    """Bytes that fit in one TDMA slot (``slot - guard`` at ``bit_rate``); 0 = no limit."""
    if cfg.tdma_slot <= 0.0 or cfg.bit_rate <= 0.0:
        return 0
    return int(math.floor((cfg.tdma_slot - cfg.tdma_guard) * cfg.bit_rate / 8.0 + 1e-9))


def validate_channel(cfg: ChannelConfig) -> ChannelConfig:
    """Check a :class:`ChannelConfig`; raise ``ValueError`` naming the bad quantity."""
    def bad(name, expected):
        return ValueError(f'acomms.{name}: expected {expected}, found {getattr(cfg, name)!r}')

    if not isinstance(cfg.enabled, bool):
        raise bad('enabled', 'a bool')
    if not (_num(cfg.sound_speed) and math.isfinite(cfg.sound_speed)
            and cfg.sound_speed > 0.0):
        raise bad('sound_speed', 'a finite number > 0 m/s')
    if not _finite_nonneg(cfg.modem_latency):
        raise bad('modem_latency', 'a finite number >= 0 s')
    if not (_num(cfg.max_range) and cfg.max_range > 0.0):
        raise bad('max_range', 'a number > 0 m (inf = unlimited)')
    if not (_num(cfg.loss_prob) and 0.0 <= cfg.loss_prob <= 1.0):
        raise bad('loss_prob', 'a probability in [0, 1]')
    if not _finite_nonneg(cfg.loss_range_exponent):
        raise bad('loss_range_exponent', 'a finite number >= 0')
    if cfg.loss_range_exponent > 0.0 and not math.isfinite(cfg.max_range):
        raise bad('max_range', f'a finite range when loss_range_exponent > 0 '
                               f'({cfg.loss_range_exponent})')
    if not _finite_nonneg(cfg.min_interval):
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
    if not _finite_nonneg(cfg.bit_rate):
        raise bad('bit_rate', 'a finite number >= 0 bit/s (0 = frames take no time)')
    if not isinstance(cfg.half_duplex, bool):
        raise bad('half_duplex', 'a bool')
    if cfg.half_duplex and cfg.bit_rate <= 0.0:
        raise bad('bit_rate', 'a bit rate > 0 bit/s when half_duplex is true (a frame '
                              'needs a duration to overlap another)')
    if not _finite_nonneg(cfg.tx_jitter):
        raise bad('tx_jitter', 'a finite number >= 0 s')
    if not _finite_nonneg(cfg.tdma_slot):
        raise bad('tdma_slot', 'a finite number >= 0 s (0 = no TDMA)')
    if not _finite_nonneg(cfg.tdma_guard):
        raise bad('tdma_guard', 'a finite number >= 0 s')
    if isinstance(cfg.n_vehicles, bool) or not isinstance(cfg.n_vehicles, Integral) \
            or cfg.n_vehicles < 0:
        raise bad('n_vehicles', 'an integer >= 0')
    if cfg.tdma_slot > 0.0:
        if cfg.tdma_guard >= cfg.tdma_slot:
            raise bad('tdma_guard', f'less than tdma_slot ({cfg.tdma_slot} s)')
        if cfg.n_vehicles < 1:
            raise bad('n_vehicles', 'an integer >= 1 with TDMA (one slot per vehicle)')
        cap = tdma_capacity(cfg)
        if cfg.bit_rate > 0.0 and cap < STATE_BYTES:
            raise bad('tdma_slot', f'a slot whose tdma_slot - tdma_guard holds a '
                                   f'{STATE_BYTES}-byte state frame at {cfg.bit_rate:g} '
                                   f'bit/s (>= '
                                   f'{STATE_BYTES * 8.0 / cfg.bit_rate + cfg.tdma_guard:g} s)')
    return cfg


class _Link:
    """State and counters of one sender -> this receiver."""

    __slots__ = ('offered', 'not_sent', 'sent', 'delivered', 'dropped', 'truncated',
                 'age_sum', 'age_max', 'last_seen', 'latest', 'latest_s', 'flight')

    def __init__(self):
        self.offered = 0
        self.not_sent = 0
        self.sent = 0
        self.delivered = 0
        self.dropped = dict.fromkeys(DROP_CAUSES, 0)
        self.truncated = 0
        self.age_sum = 0.0
        self.age_max = 0.0
        self.last_seen: float | None = None     # stamp (s) of the newest packet seen
        self.latest = None                      # newest delivered packet
        self.latest_s = -math.inf               # its stamp (s)
        self.flight: list = []                  # (due, stamp, packet, a, b), ingest order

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
        self._dt = float(self.cfg.dt)
        self._dt_ns = int(round(self._dt * 1e9))
        cap = tdma_capacity(self.cfg)
        mb = self.cfg.max_bytes
        self._max_bytes = min(mb, cap) if mb > 0 and cap > 0 else (mb or cap)
        self._medium = self.cfg.enabled and self.cfg.medium
        self._own_seen: float | None = None     # stamp (s) of the newest own packet seen
        self._own_tx: list = []                 # (start, end) of own transmissions
        self._arrivals: list = []               # (a, b, sender, stamp) heard here
        self.delivered: list = []               # packets newly latest in the last deliver

    # -- the parts of a packet's fate -----------------------------------------------------
    def stamp_of(self, packet) -> float:
        """Return the packet's stamp in s: ``k dt`` exactly when it is on the step grid."""
        ns = packet.stamp_ns
        d = self._dt_ns
        k = (ns + d // 2) // d
        return k * self._dt if k * d == ns else ns / 1e9

    def is_transmitted(self, stamp: float, sender: int | None = None) -> bool:
        """
        Tell whether a packet stamped ``stamp`` gets on the water.

        It does in a modem slot (``s mod I < dt``) and, with TDMA, when it is the newest
        packet of ``sender`` at its slot start.
        """
        c = self.cfg
        if not c.enabled:
            return True
        interval = c.min_interval
        if interval > 0.0:
            s = stamp + _T_EPS * max(1.0, abs(stamp))
            if not s - math.floor(s / interval) * interval < c.dt * (1.0 - 1e-6):
                return False
        if c.tdma_slot > 0.0 and sender is not None:
            return self.slot_start(sender, stamp) < stamp + c.dt * (1.0 - 1e-6)
        return True

    def slot_start(self, sender: int, stamp: float) -> float:
        """TDMA: the first start of ``sender``'s slot at or after ``stamp`` (s)."""
        c = self.cfg
        cycle = c.n_vehicles * c.tdma_slot
        off = (int(sender) % c.n_vehicles) * c.tdma_slot
        n = math.ceil((stamp - off - _T_EPS * max(1.0, abs(stamp))) / cycle)
        return n * cycle + off

    def tx_start(self, sender: int, stamp: float) -> float:
        """When the transmission of the packet stamped ``stamp`` starts (s)."""
        c = self.cfg
        t0 = self.slot_start(sender, stamp) if c.tdma_slot > 0.0 else stamp
        if c.tx_jitter > 0.0:
            k_m = int(round(stamp / c.dt))
            u = float(np.random.default_rng((c.seed, int(sender), _JITTER_KEY,
                                             max(k_m, 0))).random())
            t0 = t0 + u * c.tx_jitter
        return t0

    def loss_probability(self, rng: float) -> float:
        """Loss probability at range ``rng`` (m)."""
        c = self.cfg
        p = c.loss_prob
        if c.loss_range_exponent > 0.0:
            p = p + (1.0 - p) * min(1.0, rng / c.max_range) ** c.loss_range_exponent
        return p

    def draw(self, sender: int, stamp: float) -> float:
        """Return the loss draw in [0, 1) of ``sender``'s packet stamped ``stamp``."""
        k_m = int(round(stamp / self.cfg.dt))
        return float(np.random.default_rng(
            (self.cfg.seed, int(sender), self.index, max(k_m, 0))).random())

    def delay(self, rng: float) -> float:
        """Propagation delay plus modem latency (s) at range ``rng`` (m)."""
        return rng / self.cfg.sound_speed + self.cfg.modem_latency

    def sized(self, packet):
        """``(packet to send or None, its size, truncated)`` after the size limit."""
        size = encoded_size(packet)
        mb = self._max_bytes
        if mb > 0 and size > mb:
            if self.cfg.oversize == 'truncate' and STATE_BYTES <= mb:
                return replace(packet, target=None), STATE_BYTES, True
            return None, size, False
        return packet, size, False

    # -- the step --------------------------------------------------------------------------
    def _link(self, j: int) -> _Link:
        link = self._links.get(j)
        if link is None:
            link = self._links[j] = _Link()
        return link

    def _own(self, packet, s: float) -> None:
        """Note this receiver's own packet (half-duplex: when it keeps it from hearing)."""
        if self._own_seen is not None and s <= self._own_seen:
            return
        self._own_seen = s
        if not (self._medium and self.cfg.half_duplex):
            return
        if not self.is_transmitted(s, self.index):
            return
        sent, size, _ = self.sized(packet)
        if sent is None:
            return
        start = self.tx_start(self.index, s)
        self._own_tx.append((start, start + frame_duration(size, self.cfg.bit_rate)))

    def _ingest(self, j: int, packet, s: float, own_xy) -> None:
        c = self.cfg
        link = self._link(j)
        link.offered += 1
        if not c.enabled:
            link.sent += 1
            link.flight.append((s, s, packet, s, s))
            return
        if not self.is_transmitted(s, j):
            link.not_sent += 1
            return
        link.sent += 1
        packet, size, truncated = self.sized(packet)
        if truncated:
            link.truncated += 1
        elif packet is None:
            link.dropped['size'] += 1
            return
        rng = math.hypot(float(packet.state[3]) - float(own_xy[0]),
                         float(packet.state[4]) - float(own_xy[1]))
        if rng > c.max_range:
            link.dropped['range'] += 1
            return
        if self._medium:
            tx = self.tx_start(j, s)
            dur = frame_duration(size, c.bit_rate)
            a = tx + rng / c.sound_speed
            b = a + dur
            if c.half_duplex:
                self._arrivals.append((a, b, j, s))
            due = tx + (rng / c.sound_speed + dur + c.modem_latency)
        else:
            a = b = due = s + self.delay(rng)
        p = self.loss_probability(rng)
        if p > 0.0 and self.draw(j, s) < p:
            link.dropped['loss'] += 1
            return
        link.flight.append((due, s, packet, a, b))

    def _fate(self, j: int, s: float, a: float, b: float) -> str | None:
        """Half-duplex: the cause that kills the packet of j stamped s, or None."""
        lim_b = b - _T_EPS
        for u, v in self._own_tx:
            if u < lim_b and a < v - _T_EPS:
                return 'half_duplex'
        for a2, b2, j2, s2 in self._arrivals:
            if a2 < lim_b and a < b2 - _T_EPS and (j2 != j or s2 != s):
                return 'collision'
        return None

    def deliver(self, k: int, t: float, own_xy, raw: dict) -> list:
        """
        Ingest this step's packets; return those that became the newest of their sender.

        Parameters
        ----------
        k : int
            Receiver's step number (>= 0); informational (the draws are keyed on the
            packet's own step ``round(stamp / dt)``).
        t : float
            Receiver's step time (s).
        own_xy : (float, float)
            Receiver's position (m) at ``t`` (range of the packets ingested now).
        raw : dict int -> Packet
            Latest packet published by each vehicle (the receiver's own: its
            transmissions, for the half-duplex medium; a stamp already seen or in the
            future is ignored).

        Returns
        -------
        list of Packet
            This step's delivery: per sender whose newest delivered packet changed, that
            packet (the object passed in ``raw``, or a copy without its target when it
            was truncated), in sender order.  Also kept in :attr:`delivered`.

        """
        if isinstance(k, bool) or not isinstance(k, Integral) or k < 0:
            raise ValueError(f'AcousticChannel.deliver: k expected an integer >= 0, '
                             f'found {k!r}')
        me = self.index
        t_lim = t + _T_EPS
        enabled = self.cfg.enabled
        out = []
        for j in sorted(raw):
            packet = raw[j]
            if packet is None:
                continue
            if packet.sender != j:
                raise ValueError(f'AcousticChannel.deliver: raw[{j!r}] expected a packet '
                                 f'of vehicle {j}, found sender {packet.sender}')
            s = self.stamp_of(packet)
            if s > t_lim:
                continue
            if j == me:
                self._own(packet, s)
                continue
            link = self._links.get(j)
            if link is None:
                link = self._links[j] = _Link()
            if link.last_seen is not None and s <= link.last_seen:
                continue
            link.last_seen = s
            if not enabled:                     # perfect link: delivered now
                link.offered += 1
                link.sent += 1
                link.delivered += 1
                age = t - s
                link.age_sum += age
                if age > link.age_max:
                    link.age_max = age
                if s > link.latest_s:
                    link.latest, link.latest_s = packet, s
                    out.append(packet)
                continue
            self._ingest(j, packet, s, own_xy)
        if not enabled:
            self.delivered = out
            return out
        half = self.cfg.half_duplex
        for j in sorted(self._links):
            link = self._links[j]
            if not link.flight:
                continue
            keep = []
            newest = None
            for item in link.flight:
                due, s, packet, a, b = item
                if t_lim < due:
                    keep.append(item)
                    continue
                cause = self._fate(j, s, a, b) if half else None
                if cause is not None:
                    link.dropped[cause] += 1
                    continue
                age = t - s
                link.delivered += 1
                link.age_sum += age
                link.age_max = max(link.age_max, age)
                if s > link.latest_s:
                    link.latest, link.latest_s = packet, s
                    newest = packet
            link.flight = keep
            if newest is not None:
                out.append(newest)
        if half:
            self._prune(t)
        self.delivered = out
        return out

    def _prune(self, t: float) -> None:
        """Forget transmissions that can no longer overlap a packet in flight or to come."""
        lo = t
        for link in self._links.values():
            for item in link.flight:
                if item[3] < lo:
                    lo = item[3]
        lo -= _T_EPS
        self._arrivals = [x for x in self._arrivals if x[1] > lo]
        self._own_tx = [x for x in self._own_tx if x[1] > lo]

    def receive(self, k: int, t: float, own_xy, raw: dict) -> dict:
        """
        Run :meth:`deliver`; return what the receiver knows after step k.

        That is the newest delivered packet of every sender ever heard, in index order.
        """
        self.deliver(k, t, own_xy, raw)
        return self.latest()

    def latest(self) -> dict:
        """``{sender: newest delivered packet}`` of every sender heard so far."""
        links = self._links
        return {j: links[j].latest for j in sorted(links) if links[j].latest is not None}

    def oldest_in_flight_ns(self) -> int | None:
        """Smallest stamp (ns) of a packet still in flight to this receiver, or None."""
        lo = None
        for link in self._links.values():
            for item in link.flight:
                ns = item[2].stamp_ns
                if lo is None or ns < lo:
                    lo = ns
        return lo

    def reset(self) -> None:
        """
        Forget the packets in flight and the delivered ones (receiver restarted).

        The in-flight ones are counted ``dropped.down``.  Counters are kept.
        """
        for link in self._links.values():
            link.dropped['down'] += len(link.flight)
            link.flight = []
            link.latest = None
            link.latest_s = -math.inf
        self._own_tx = []
        self._arrivals = []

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
