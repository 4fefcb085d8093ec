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
auv_interfaces/msg/AcousticPacket and AcousticDelivery <-> plain Python values.

Pure module (standard library only, :mod:`auv_common.core.cdr`): nodes publish the bytes
with ``Publisher.publish(bytes)`` and take them from ``raw=True`` subscriptions; every
other reader (recorder, tools) sees ordinary messages of the generated classes.

Field mapping (``src/auv_interfaces/msg/*.msg``), :class:`Packet` -> AcousticPacket:

* ``stamp_ns`` -> ``header.stamp`` (integer ns of t_k); ``header.frame_id`` is the
  encoder's ``frame_id`` (``'map'``) and is not returned by the decoder;
* ``sender`` (uint16), ``mode`` (uint8, :data:`MODE_SEARCH` or :data:`MODE_TRACK`),
  ``lead`` (int16, :data:`NO_LEAD` = -1: none), ``slot`` (int16, 0 = lead) -> the fields
  of the same names;
* ``slot_offset`` (along, cross) m -> ``slot_offset`` = (along, cross, 0);
* ``state`` (u, v, r, X, Y, psi) -> ``pose.position`` = (X, Y, 0), ``pose.orientation`` =
  (0, 0, sin(psi/2), cos(psi/2)), ``twist.linear`` = (u, v, 0), ``twist.angular`` =
  (0, 0, r);
* ``target`` None -> ``target.valid`` false and every other target field zero;
  a :class:`TargetFields` -> ``valid`` true, ``stamp``, ``position`` = (x, y, 0), and for
  each of heading, speed and covariance its ``*_known`` flag and value (None: flag false,
  value zero).

The heading is read back as ``2 atan2(qz, qw)`` wrapped to (-pi, pi], exactly as
:func:`auv_common.core.codecs.quat_to_yaw` does (so it may differ from the psi sent
by a wrap of 2 pi and by about 1 ulp); every other value round-trips exactly.  Decoding
ignores what the encoder writes as zero (z components, orientation x, y, twist linear.z,
angular x, y) and the values behind a false ``*_known`` flag.

:class:`Delivery` is an AcousticDelivery: the receiver's step stamp, its index and the
packets it hears in that step (each keeps its own stamp).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
import struct

from auv_common.core.cdr import CdrError, ENCAPSULATION, Reader, Record, Writer

__all__ = [
    'MODE_SEARCH', 'MODE_TRACK', 'NO_LEAD', 'TargetFields', 'Packet', 'Delivery',
    'encode_packet', 'decode_packet', 'encode_delivery', 'decode_delivery',
    'write_packet', 'read_packet', 'packet_body', 'splice_delivery', 'CdrError',
    'MIN_PACKET_SIZE',
]

MODE_SEARCH = 0
MODE_TRACK = 1
NO_LEAD = -1
NS_PER_S = 1_000_000_000
_ZERO16 = (0.0,) * 16
_PI = math.pi
_TWO_PI = 2.0 * math.pi


@dataclass(frozen=True)
class TargetFields:
    """
    A target estimate as the packet carries it (auv_interfaces/msg/TargetEstimate).

    ``stamp_ns``: sim time (integer ns) of the last contact that went into it; ``x, y``:
    position in map (m); ``heading`` (rad, counter-clockwise from +x), ``speed`` (m/s) and
    ``covariance`` (16 floats: 4x4 over (x, y, vx, vy), row-major): None when not known.
    """

    stamp_ns: int
    x: float
    y: float
    heading: float | None = None
    speed: float | None = None
    covariance: tuple | None = None

    def __post_init__(self):
        cov = self.covariance
        if cov is not None:
            if type(cov) is not tuple:
                cov = tuple(map(float, _flat(cov)))
                object.__setattr__(self, 'covariance', cov)
            if len(cov) != 16:
                raise ValueError(f'TargetFields.covariance: expected 16 values (4x4 '
                                 f'row-major), found {len(cov)}')


@dataclass(frozen=True)
class Packet:
    """
    One acoustic packet (auv_interfaces/msg/AcousticPacket) as plain values.

    ``state`` = (u, v, r, X, Y, psi); ``slot_offset`` = (along, cross) m; ``target`` None:
    no estimate.
    """

    stamp_ns: int
    sender: int
    mode: int
    lead: int
    slot: int
    slot_offset: tuple
    state: tuple
    target: TargetFields | None = None

    def __post_init__(self):
        off, state = self.slot_offset, self.state
        if type(off) is not tuple:
            off = tuple(map(float, off))
            object.__setattr__(self, 'slot_offset', off)
        if type(state) is not tuple:
            state = tuple(map(float, state))
            object.__setattr__(self, 'state', state)
        if len(off) != 2:
            raise ValueError(f'Packet.slot_offset: expected (along, cross), found {len(off)} '
                             f'values')
        if len(state) != 6:
            raise ValueError(f'Packet.state: expected (u, v, r, X, Y, psi), found {len(state)} '
                             f'values')


@dataclass(frozen=True)
class Delivery:
    """What one receiver hears in one step (auv_interfaces/msg/AcousticDelivery)."""

    stamp_ns: int
    receiver: int
    packets: tuple = ()

    def __post_init__(self):
        object.__setattr__(self, 'packets', tuple(self.packets))


def _flat(values):
    """Return the 16 values of a 4x4 nested sequence (or numpy array) or of 16 values."""
    values = list(values)
    if values and not isinstance(values[0], (int, float)) and hasattr(values[0], '__len__'):
        return [v for row in values for v in row]
    return values


def _yaw(qz: float, qw: float) -> float:
    psi = 2.0 * math.atan2(qz, qw)
    if psi > _PI:
        psi -= _TWO_PI
    elif psi <= -_PI:
        psi += _TWO_PI
    return psi


def _write_header(w: Writer, ns: int, frame_id: str) -> None:
    sec, nsec = divmod(int(ns), NS_PER_S)
    w.i32(sec)
    w.u32(nsec)
    w.string(frame_id)


def _read_stamp(r: Reader) -> int:
    sec = r.i32()
    return sec * NS_PER_S + r.u32()


# Everything of an AcousticPacket after header.frame_id: a fixed run of primitives.
_BODY = Record(
    'u16', 'u8', 'i16', 'i16',                     # sender, mode, lead, slot
    ('f64', 16),                                   # slot_offset, pose, twist
    'bool', 'i32', 'u32', ('f64', 3),              # target: valid, stamp, position
    'bool', 'f64', 'bool', 'f64',                  # heading_known, heading, speed_known, speed
    'bool', ('f64', 16))                           # covariance_known, covariance
_NO_TARGET = (False, 0, 0, 0.0, 0.0, 0.0, False, 0.0, False, 0.0, False) + _ZERO16


def write_packet(w: Writer, p: Packet, frame_id: str = 'map') -> None:
    """Append ``p`` as an AcousticPacket at the writer's offset (also inside a delivery)."""
    _write_header(w, p.stamp_ns, frame_id)
    u, v, r, X, Y, psi = p.state
    half = 0.5 * psi
    along, cross = p.slot_offset
    head = (p.sender, p.mode, p.lead, p.slot,
            along, cross, 0.0, X, Y, 0.0, 0.0, 0.0, math.sin(half), math.cos(half),
            u, v, 0.0, 0.0, 0.0, r)
    t = p.target
    if t is None:
        w.record(_BODY, head + _NO_TARGET)
        return
    t_sec, t_nsec = divmod(int(t.stamp_ns), NS_PER_S)
    h, sp, c = t.heading, t.speed, t.covariance
    w.record(_BODY, head + (
        True, t_sec, t_nsec, t.x, t.y, 0.0,
        h is not None, 0.0 if h is None else h,
        sp is not None, 0.0 if sp is None else sp,
        c is not None) + (_ZERO16 if c is None else c))


# A packet with header.frame_id 'map' that starts 8-aligned (every packet of a delivery
# the graph sends, see splice_delivery): one struct for all of it, the header included.
_MAP_FRAME = struct.pack('<I', 4) + b'map\0'
_MAP_PACKET = struct.Struct('<iI8s' + _BODY.structs[0].format.lstrip('<'))
_HEAD_SIZE = len(ENCAPSULATION)


def _take_map_packet(r: Reader) -> bytes | None:
    """Take the bytes of a 'map' packet that starts 8-aligned at the reader's offset, else None."""
    pos, buf = r.pos, r.buf
    end = pos + _MAP_PACKET.size
    if (pos - _HEAD_SIZE) & 7 or end > len(buf) or buf[pos + 8:pos + 16] != _MAP_FRAME:
        return None
    r.pos = end
    return bytes(buf[pos:end])


def map_packet(raw: bytes) -> Packet:
    """Decode the bytes of a 'map' packet that :func:`delivery_parts` left serialized."""
    v = _MAP_PACKET.unpack(raw)
    return _packet(v[0] * NS_PER_S + v[1], v[3:])


def read_packet(r: Reader) -> Packet:
    """Read one AcousticPacket at the reader's offset."""
    raw = _take_map_packet(r)
    return map_packet(raw) if raw is not None else _read_fields(r)


def _read_part(r: Reader) -> bytes | Packet:
    """Read a packet of a delivery: its bytes if a 'map' one 8-aligned, else decoded."""
    raw = _take_map_packet(r)
    return raw if raw is not None else _read_fields(r)


def _read_fields(r: Reader) -> Packet:
    """Read an AcousticPacket field by field (any frame id, any alignment)."""
    stamp = _read_stamp(r)
    r.string()                                    # header.frame_id
    return _packet(stamp, r.record(_BODY))


def _packet(stamp: int, d: tuple) -> Packet:
    target = None
    if d[20]:
        target = TargetFields(d[21] * NS_PER_S + d[22], d[23], d[24],
                              d[27] if d[26] else None, d[29] if d[28] else None,
                              d[31:47] if d[30] else None)
    return Packet(stamp, d[0], d[1], d[2], d[3], d[4:6],
                  (d[14], d[15], d[19], d[7], d[8], _yaw(d[12], d[13])), target)


# A lower bound of the size of one AcousticPacket (37 doubles alone take 296 bytes), so
# that a corrupt count cannot make the decoder loop: the tests check it against the real
# smallest size at either alignment.
MIN_PACKET_SIZE = 320


def encode_packet(p: Packet, frame_id: str = 'map') -> bytes:
    """
    Serialize an auv_interfaces/msg/AcousticPacket.

    Raises ValueError when a value does not fit its field (e.g. sender outside uint16).
    """
    w = Writer()
    try:
        write_packet(w, p, frame_id)
    except struct.error as exc:
        raise ValueError(f'AcousticPacket of sender {p.sender}: {exc}') from None
    return w.getvalue()


def decode_packet(buf) -> Packet:
    """Deserialize an AcousticPacket to a :class:`Packet` (:class:`CdrError` if malformed)."""
    return Reader(buf).checked(read_packet, 'auv_interfaces/msg/AcousticPacket')


def encode_delivery(stamp_ns: int, receiver: int, packets, frame_id: str = 'map',
                    packet_frame_id: str = 'map') -> bytes:
    """
    Serialize an auv_interfaces/msg/AcousticDelivery of ``packets`` (:class:`Packet`).

    Raises ValueError when a value does not fit its field.
    """
    w = Writer()
    try:
        _write_header(w, stamp_ns, frame_id)
        w.u16(receiver)
        packets = tuple(packets)
        w.sequence(len(packets))
        for p in packets:
            write_packet(w, p, packet_frame_id)
    except struct.error as exc:
        raise ValueError(f'AcousticDelivery to receiver {receiver}: {exc}') from None
    return w.getvalue()


def packet_body(buf) -> bytes:
    """Strip a serialized AcousticPacket of its 4-byte header (for :func:`splice_delivery`)."""
    return bytes(buf[4:])


def splice_delivery(stamp_ns: int, receiver: int, bodies, frame_id: str = 'map') -> bytes:
    """
    Serialize an AcousticDelivery of packets that are serialized already.

    ``bodies``: each packet's CDR without its encapsulation header (:func:`packet_body`).
    CDR aligns every field to its size from the start of the body, at most to 8 bytes, so
    a packet serialized on its own has the same bytes inside a delivery wherever it
    starts 8-aligned; with the ``'map'`` frame ids the delivery's packets start at body
    offset 24 and each is 360 bytes, so the delivery is its head and the bodies
    concatenated (the same message as :func:`encode_delivery`, without decoding or
    encoding a packet).  Any other layout is decoded and written field by field.
    """
    w = Writer()
    try:
        _write_header(w, stamp_ns, frame_id)
        w.u16(receiver)
        bodies = list(bodies)
        w.sequence(len(bodies))
    except struct.error as exc:
        raise ValueError(f'AcousticDelivery to receiver {receiver}: {exc}') from None
    if w.offset() % 8 == 0 and all(len(b) % 8 == 0 for b in bodies):
        return w.getvalue() + b''.join(bodies)
    for b in bodies:
        write_packet(w, decode_packet(ENCAPSULATION + bytes(b)), _frame_of(b))
    return w.getvalue()


def _frame_of(body) -> str:
    r = Reader(ENCAPSULATION + bytes(body))
    _read_stamp(r)
    return r.string()


def _read_delivery(r: Reader) -> Delivery:
    stamp, receiver, parts = _read_delivery_parts(r)
    return Delivery(stamp, receiver, tuple(
        map_packet(p) if type(p) is bytes else p for p in parts))


def _read_delivery_parts(r: Reader) -> tuple:
    stamp = _read_stamp(r)
    r.string()                                    # header.frame_id
    receiver = r.u16()
    n = r.sequence(MIN_PACKET_SIZE)
    return stamp, receiver, [_read_part(r) for _ in range(n)]


def delivery_parts(buf) -> tuple:
    """
    Split an AcousticDelivery: ``(stamp_ns, receiver, parts)`` (:class:`CdrError` if malformed).

    A part is the serialized bytes of a 'map' packet that starts 8-aligned (every packet
    the graph sends; :func:`map_packet` decodes it, and a receiver may cache what it
    decodes by those bytes), else the decoded :class:`Packet`.
    """
    return Reader(buf).checked(_read_delivery_parts, 'auv_interfaces/msg/AcousticDelivery')


def decode_delivery(buf) -> Delivery:
    """Deserialize an AcousticDelivery to a :class:`Delivery` (:class:`CdrError` if malformed)."""
    return Reader(buf).checked(_read_delivery, 'auv_interfaces/msg/AcousticDelivery')
