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
Serialized messages <-> core objects for the formation planner (pure, no ROS).

Struct and the core only, so that the monolithic runner can push its values through
exactly the encoding the graph uses (:class:`GraphWire`).  The bytes are the standard CDR
of the message types (the lockstep codecs of :mod:`auv_common.core.codecs` and
:mod:`auv_common.core.acoustic`), so every other reader sees ordinary messages.

Vehicle state and reference (nav_msgs/Odometry): pose X, Y, psi in ``map``; twist u, v,
r (:class:`~auv_common.core.codecs.OdomCodec`).

Sonar contacts (``/auvN/sonar/contacts``, geometry_msgs/PoseArray, frame
``auvN/base_link``): :func:`auv_common.core.codecs.contacts_poses` /
:func:`~auv_common.core.codecs.raw_contacts`.

The acoustic packet of vehicle N at step k (what :class:`PeerMessage` holds, plus the
lead, slot and slot offset the sender steers to) is ONE ``auv_interfaces/msg/AcousticPacket``
on ``/acomms/auvN/state`` stamped with the broadcast step ``t_k`` (the lockstep key):
sender, mode (``MODE_SEARCH`` / ``MODE_TRACK``), the sender's state as pose and twist,
and its best target estimate (``target.valid`` false: none; heading, speed and covariance
each with a ``*_known`` flag).  Stamps inside the packet (the estimate's time of its last
contact) travel as integer nanoseconds; one that falls on the step grid is read back as
exactly ``k * dt``, the float the core computed, so relayed and own estimates of the same
contact compare equal.
"""

from __future__ import annotations

from auv_common.core import acoustic as A
from auv_common.core.codecs import (contacts_poses, OdomCodec, PoseArrayCodec,  # noqa: F401
                                    raw_contacts, wire_state)
from auv_common.core.lockstep import bad_numbers, RejectInput
from formation_planner.estimator import TargetEstimate
from formation_planner.modes import MODES, SEARCH, TRACK
from formation_planner.planner import PeerMessage
import numpy as np

MODE_CODES = {SEARCH: A.MODE_SEARCH, TRACK: A.MODE_TRACK}
_CODE_MODES = {c: m for m, c in MODE_CODES.items()}
assert set(MODE_CODES) == set(MODES)


class StampCodec:
    """Float sim times <-> integer ns, exact on the step grid ``k * dt``."""

    def __init__(self, dt: float):
        self.dt = float(dt)
        self.dt_ns = int(round(dt * 1e9))

    def to_ns(self, t: float) -> int:
        return int(round(t * 1e9))

    def to_time(self, ns: int) -> float:
        k = (ns + self.dt_ns // 2) // self.dt_ns
        return k * self.dt if k * self.dt_ns == ns else ns / 1e9


def _target_fields(est: TargetEstimate | None, stamps: StampCodec) -> A.TargetFields | None:
    if est is None:
        return None
    return A.TargetFields(stamps.to_ns(est.stamp), float(est.x), float(est.y),
                          None if est.heading is None else float(est.heading),
                          None if est.speed is None else float(est.speed),
                          None if est.cov is None else np.asarray(est.cov, float).ravel())


def _estimate(t: A.TargetFields | None, stamps: StampCodec) -> TargetEstimate | None:
    if t is None:
        return None
    cov = None if t.covariance is None else np.array(t.covariance).reshape(4, 4)
    return TargetEstimate(stamps.to_time(t.stamp_ns), t.x, t.y, t.heading, t.speed, cov)


class PacketCodec:
    """The acoustic packets of a graph with step ``dt``: PeerMessage <-> AcousticPacket."""

    def __init__(self, dt: float):
        self.stamps = StampCodec(dt)

    def encode(self, ns: int, msg: PeerMessage, lead: int = A.NO_LEAD, slot: int = 0,
               slot_offset=(0.0, 0.0)) -> bytes:
        """``/acomms/auvN/state`` of ``msg.index`` stamped ``ns``."""
        return A.encode_packet(A.Packet(
            ns, msg.index, MODE_CODES[msg.mode], int(lead), int(slot),
            (float(slot_offset[0]), float(slot_offset[1])),
            tuple(float(v) for v in msg.state), _target_fields(msg.target, self.stamps)))

    def decode(self, index: int, stamp: float, buf: bytes) -> PeerMessage:
        """
        Decode a serialized ``/acomms/auvN/state`` of vehicle ``index`` to a PeerMessage.

        ``stamp`` is the broadcast time as the core computes it (``k * dt``).  Raises
        ValueError for a packet of another sender or an unknown mode code.
        """
        p = A.decode_packet(buf)
        if p.sender != index:
            raise ValueError(f'/acomms/auv{index}/state: sender expected {index}, found '
                             f'{p.sender}')
        mode = _CODE_MODES.get(p.mode)
        if mode is None:
            raise ValueError(f'/acomms/auv{index}/state: mode expected one of '
                             f'{sorted(_CODE_MODES)}, found {p.mode}')
        return PeerMessage(index, stamp, p.state, mode, _estimate(p.target, self.stamps))

    def peer(self, p: A.Packet) -> PeerMessage:
        """Turn a decoded packet into the :class:`PeerMessage` it carries (its own stamp)."""
        mode = _CODE_MODES.get(p.mode)
        if mode is None:
            raise ValueError(f'/acomms/auv{p.sender}/state: mode expected one of '
                             f'{sorted(_CODE_MODES)}, found {p.mode}')
        return PeerMessage(p.sender, self.stamps.to_time(p.stamp_ns), p.state, mode,
                           _estimate(p.target, self.stamps))

    def packet(self, ns: int, msg: PeerMessage) -> A.Packet:
        """Turn ``msg`` into the packet :meth:`encode` serializes (no lead or slot)."""
        return A.Packet(ns, msg.index, MODE_CODES[msg.mode], A.NO_LEAD, 0, (0.0, 0.0),
                        tuple(float(v) for v in msg.state),
                        _target_fields(msg.target, self.stamps))


# (dt ns, packet bytes) -> (sender, PeerMessage or None, reason or None): what a packet
# decodes to does not depend on who hears it, so the planners of one process (the single
# layout: every receiver gets the same packet) decode each packet once.  PeerMessages are
# immutable.  Emptied when full (the packets of a step are heard within a few steps).
_PEERS: dict = {}
PEER_CACHE_SIZE = 4096


def _peer_of(codec: PacketCodec, p: A.Packet, covariance_defect) -> tuple:
    """``(sender, PeerMessage, None)`` or ``(sender, None, reason)`` of one packet."""
    if p.mode not in _CODE_MODES:
        return p.sender, None, 'malformed'
    m = codec.peer(p)
    bad = bad_numbers(peer_numbers(m))
    if bad:
        return p.sender, None, bad
    est = m.target
    defect = None if est is None or est.cov is None else covariance_defect(est.cov)
    return (p.sender, None, defect) if defect else (p.sender, m, None)


def delivery_peers(codec: PacketCodec, index: int, n_vehicles: int, buf: bytes,
                   covariance_defect) -> list:
    """
    Decode ``/acomms/auvN/delivery`` of receiver ``index``: ``[(sender, PeerMessage)]``.

    Raises :class:`~auv_common.core.lockstep.RejectInput` for a delivery to another
    receiver (``receiver``), a packet of the receiver itself or of no vehicle (``sender``),
    an unknown mode code (``malformed``), a NaN, infinite or absurd number in what a
    packet carries (``nan``, ``inf``, ``huge``: :func:`peer_numbers`, the screen a node
    gives its inputs, one flat check per packet) or an unusable covariance (its defect).
    """
    _stamp, receiver, parts = A.delivery_parts(buf)
    if receiver != index:
        raise RejectInput('receiver')
    out = []
    for part in parts:
        if type(part) is bytes:
            key = (codec.stamps.dt_ns, part)
            got = _PEERS.get(key)
            if got is None:
                got = _peer_of(codec, A.map_packet(part), covariance_defect)
                if len(_PEERS) >= PEER_CACHE_SIZE:
                    _PEERS.clear()
                _PEERS[key] = got
        else:
            got = _peer_of(codec, part, covariance_defect)
        sender, m, reason = got
        if sender == index or sender >= n_vehicles:
            raise RejectInput('sender')
        if reason:
            raise RejectInput(reason)
        out.append((sender, m))
    return out


def peer_numbers(m: PeerMessage) -> tuple:
    """Every number a :class:`PeerMessage` holds, flat (what ``bad_numbers`` would walk)."""
    out = (m.index, m.stamp, *m.state.tolist())
    t = m.target
    if t is None:
        return out
    out += (t.stamp, t.x, t.y)
    if t.heading is not None:
        out += (t.heading,)
    if t.speed is not None:
        out += (t.speed,)
    if t.cov is not None:
        out += tuple(t.cov.ravel().tolist())
    return out


def packet_numbers(buf: bytes) -> list:
    """Every float an AcousticPacket carries (for the NaN / Inf / absurd-value screen)."""
    p = A.decode_packet(buf)
    out = list(p.state) + list(p.slot_offset)
    t = p.target
    if t is not None:
        out += [t.x, t.y, t.heading, t.speed] + list(t.covariance or ())
    return out


# ---- the graph's transport as a pure function, for the monolithic runner --------------------
class GraphWire:
    """
    What a value looks like after one trip over a graph topic (same codecs as the nodes).

    The graph carries headings as quaternions (wrapped to (-pi, pi], sometimes 1 ulp off)
    and contacts as base_link points; with the closed loop's sensitivity (a 1e-16
    difference at the first contact grows to ~0.3 m over scenario 1) the runner must feed
    its core the same numbers to match the graph to 1e-6 m.  Where the graph sends a
    value over a topic, the runner applies the matching method:

    ``state(x)``       /auvN/odom -> planner, controller; and the pose target_sim senses
    ``reference(r)``   /auvN/reference -> controller
    ``contacts(cs)``   /auvN/sonar/contacts -> planner
    ``peer(msg)``      /acomms/auvN/state (the packet) -> the other planners
    """

    def __init__(self, dt: float):
        self._pc = PoseArrayCodec('wire')
        self._packets = PacketCodec(dt)

    @staticmethod
    def state(x) -> list:
        return wire_state(x)

    reference = state

    def contacts(self, contacts, stamp: float) -> list:
        if not contacts:
            return []
        return raw_contacts(self._pc.encode(0, contacts_poses(contacts)), stamp)

    def peer(self, msg: PeerMessage) -> PeerMessage:
        pc = self._packets
        return pc.decode(msg.index, msg.stamp, pc.encode(0, msg))
