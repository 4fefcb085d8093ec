# Copyright 2026 AUV formation team  # noqa: A005 (not the builtin)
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
The graph's wire format: stamps, headings and the CDR codecs of the lockstep messages.

Pure module (struct and math only, no ROS import), shared by every node, the monolithic
runner (which applies the very same wire encoding, :func:`wire_state`), the recorder's
completeness check and the bag analysis.

Stamps: every lockstep message of step k carries ``t_k = k * dt`` as an exact integer
number of nanoseconds, ``k * dt_ns`` with ``dt_ns = round(dt * 1e9)``; receivers recover
``k`` with :func:`step_of`.  The core always gets the float time ``k * dt`` (what the
monolithic runner uses), never a value converted back from a stamp.

Odometry of a vehicle (``/auvN/odom``, and the reference ``/auvN/reference``): ``header.frame_id
'map'``, ``child_frame_id 'auvN/base_link'``, pose position ``(X, Y, 0)``, orientation a
quaternion about z from ``psi``, twist (body frame) ``linear = (u, v, 0)``,
``angular.z = r``.  The heading read back is ``2 atan2(qz, qw)``, in (-pi, pi] (the
integrator does not wrap psi; the core only uses it through sin, cos and wrapped
differences).
"""

from __future__ import annotations

import math
import struct as _struct

NS_PER_S = 1_000_000_000


def dt_to_ns(dt: float) -> int:
    """Step in integer nanoseconds (``round(dt * 1e9)``)."""
    return int(round(dt * 1e9))


def set_time(msg_time, ns: int) -> None:
    """Write ``ns`` nanoseconds into a builtin_interfaces/Time (in place)."""
    sec, nsec = divmod(ns, NS_PER_S)
    msg_time.sec = sec
    msg_time.nanosec = nsec


def time_ns(msg_time) -> int:
    """builtin_interfaces/Time -> integer nanoseconds."""
    return msg_time.sec * NS_PER_S + msg_time.nanosec


def step_of(msg_time, dt_ns: int) -> int:
    """Step index k of a stamp (nearest multiple of dt)."""
    ns = msg_time.sec * NS_PER_S + msg_time.nanosec
    return (ns + dt_ns // 2) // dt_ns


def yaw_to_quat(psi: float) -> tuple[float, float]:
    """Heading (rad) -> quaternion ``(z, w)`` of the rotation about z."""
    half = 0.5 * psi
    return math.sin(half), math.cos(half)


def quat_to_yaw(z: float, w: float) -> float:
    """Quaternion about z ``(z, w)`` -> heading in (-pi, pi] (rad)."""
    psi = 2.0 * math.atan2(z, w)
    if psi > math.pi:
        psi -= 2.0 * math.pi
    elif psi <= -math.pi:
        psi += 2.0 * math.pi
    return psi


# ------------------------------------------------------------------------------------------
# Serialized (CDR) fast path.
#
# rclpy's conversion between Python message objects and the C structs costs far more
# than the transport for these small messages (an Odometry: ~11 nested Python objects and
# two 36-element arrays per message, ~100 us to receive and ~35 us to publish here, vs
# ~20 us and ~7 us for the serialized bytes).  The lockstep topics are therefore
# published as pre-serialized bytes (``Publisher.publish(bytes)``) and received with
# ``raw=True`` subscriptions, encoded/decoded below with :mod:`struct`.  The bytes are
# exactly the standard CDR encoding of the standard message types (XCDR1, little endian,
# as rmw_fastrtps writes them; tests compare with ``rclpy.serialization``), so every other
# subscriber (recorder, tools) sees ordinary messages.


_ENCAP = b'\x00\x01\x00\x00'            # CDR little endian
_TIME = _struct.Struct('<iI')
_U32 = _struct.Struct('<I')
_ODOM_DOUBLES = _struct.Struct('<85d')   # pose 7, pose cov 36, twist 6, twist cov 36
_ZERO36 = (0.0,) * 36


def _cdr_string(s: str, offset: int) -> bytes:
    """CDR string (uint32 length incl. NUL, chars, NUL) at body ``offset`` (aligned 4)."""
    b = s.encode() + b'\x00'
    pad = (-offset) % 4
    return b'\x00' * pad + _U32.pack(len(b)) + b


def _header_tail(frame_id: str) -> bytes:
    """Bytes of ``header.frame_id`` after the stamp (body offset 8)."""
    return _cdr_string(frame_id, 8)


def _pad(offset: int, align: int) -> bytes:
    return b'\x00' * ((-offset) % align)


class OdomCodec:
    """
    Serialize / parse nav_msgs/Odometry with fixed frame ids.

    ``encode(ns, pose7, cov36, twist6, tcov36)`` -> bytes; :func:`odom_fields` parses any
    Odometry.
    """

    def __init__(self, frame_id: str, child_frame_id: str):
        mid = _header_tail(frame_id)
        off = 8 + len(mid)
        child = _cdr_string(child_frame_id, off)
        off += len(child)
        mid += child + _pad(off, 8)
        self._mid = mid

    def encode(self, ns: int, pose, cov=_ZERO36, twist=(0.0,) * 6, tcov=_ZERO36) -> bytes:
        sec, nsec = divmod(ns, NS_PER_S)
        return b''.join((_ENCAP, _TIME.pack(sec, nsec), self._mid,
                         _ODOM_DOUBLES.pack(*pose, *cov, *twist, *tcov)))

    def encode_state(self, ns: int, x, cov=_ZERO36) -> bytes:
        """State ``[u, v, r, X, Y, psi]`` as the Odometry of :func:`fill_odom`."""
        u, v, r, X, Y, psi = x
        half = 0.5 * float(psi)
        return self.encode(ns, (float(X), float(Y), 0.0, 0.0, 0.0, math.sin(half),
                                math.cos(half)), cov,
                           (float(u), float(v), 0.0, 0.0, 0.0, float(r)))


def raw_stamp_ns(buf: bytes) -> int:
    """Stamp (ns) of a serialized message that starts with a std_msgs/Header or a Time."""
    sec, nsec = _TIME.unpack_from(buf, 4)
    return sec * NS_PER_S + nsec


def raw_step(buf: bytes, dt_ns: int) -> int:
    """Step index k of a serialized stamped message (or rosgraph_msgs/Clock)."""
    sec, nsec = _TIME.unpack_from(buf, 4)
    return (sec * NS_PER_S + nsec + dt_ns // 2) // dt_ns


def _skip_string(buf: bytes, off: int) -> int:
    """Body-relative alignment: ``off`` is an absolute offset into ``buf`` (4 = body 0)."""
    off += (-(off - 4)) % 4
    (n,) = _U32.unpack_from(buf, off)
    return off + 4 + n


def odom_fields(buf: bytes) -> tuple:
    """
    Decode a serialized Odometry into its 85 doubles.

    Pose (7: x y z qx qy qz qw), pose covariance (36), twist (6: linear xyz, angular xyz),
    twist covariance (36).
    """
    off = _skip_string(buf, 12)           # header.frame_id
    off = _skip_string(buf, off)          # child_frame_id
    off += (-(off - 4)) % 8
    return _ODOM_DOUBLES.unpack_from(buf, off)


def raw_odom_state(buf: bytes) -> list:
    """Decode a serialized Odometry into ``[u, v, r, X, Y, psi]`` (as :func:`odom_to_state`)."""
    d = odom_fields(buf)
    return [d[43], d[44], d[48], d[0], d[1], quat_to_yaw(d[5], d[6])]


class CmdCodec:
    """sensor_msgs/JointState ``[propeller, rudder]``: effort[0] thrust, position[1] rudder."""

    def __init__(self, frame_id: str = ''):
        head = _header_tail(frame_id)
        off = 8 + len(head)
        names = _pad(off, 4) + _U32.pack(2)
        off += len(names)
        for n in ('propeller', 'rudder'):
            s = _cdr_string(n, off)
            names += s
            off += len(s)
        self._pre = head + names
        self._off = off                   # body offset where `position` starts

    def encode(self, ns: int, thrust: float, rudder: float) -> bytes:
        sec, nsec = divmod(ns, NS_PER_S)
        off = self._off
        out = [_ENCAP, _TIME.pack(sec, nsec), self._pre]
        for values in ((0.0, float(rudder)), (), (float(thrust), 0.0)):
            p = _pad(off, 4)
            off += len(p) + 4
            out += [p, _U32.pack(len(values))]
            if values:
                p = _pad(off, 8)
                off += len(p) + 8 * len(values)
                out += [p, _struct.pack(f'<{len(values)}d', *values)]
        return b''.join(out)


def _double_seq(buf: bytes, off: int) -> tuple:
    off += (-(off - 4)) % 4
    (n,) = _U32.unpack_from(buf, off)
    off += 4
    if n:
        off += (-(off - 4)) % 8
    vals = _struct.unpack_from(f'<{n}d', buf, off)
    return vals, off + 8 * n


def raw_cmd(buf: bytes) -> tuple[float, float]:
    """Decode a serialized JointState into ``(thrust N, rudder rad)`` (effort[0], position[1])."""
    off = _skip_string(buf, 12)           # header.frame_id
    off += (-(off - 4)) % 4
    (n,) = _U32.unpack_from(buf, off)
    off += 4
    for _ in range(n):
        off = _skip_string(buf, off)
    position, off = _double_seq(buf, off)
    _velocity, off = _double_seq(buf, off)
    effort, off = _double_seq(buf, off)
    return effort[0], position[1]


class PoseArrayCodec:
    """geometry_msgs/PoseArray with a fixed frame: encode/decode (x, y, qz, qw) poses."""

    def __init__(self, frame_id: str):
        head = _header_tail(frame_id)
        off = 8 + len(head)
        self._head = head + _pad(off, 4)
        self._off = off + len(_pad(off, 4)) + 4   # body offset after the count

    def encode(self, ns: int, poses) -> bytes:
        """``poses``: iterable of ``(x, y, qz, qw)``."""
        sec, nsec = divmod(ns, NS_PER_S)
        poses = list(poses)
        out = [_ENCAP, _TIME.pack(sec, nsec), self._head, _U32.pack(len(poses))]
        if poses:
            out.append(_pad(self._off, 8))
            for x, y, qz, qw in poses:
                out.append(_struct.pack('<7d', x, y, 0.0, 0.0, 0.0, qz, qw))
        return b''.join(out)


def raw_pose_array_xy(buf: bytes) -> list[tuple[float, float]]:
    """Decode a serialized PoseArray into ``[(x, y), ...]`` of its poses."""
    off = _skip_string(buf, 12)
    off += (-(off - 4)) % 4
    (n,) = _U32.unpack_from(buf, off)
    off += 4
    if not n:
        return []
    off += (-(off - 4)) % 8
    out = []
    for i in range(n):
        x, y = _struct.unpack_from('<2d', buf, off + 56 * i)
        out.append((x, y))
    return out


def encode_clock(ns: int) -> bytes:
    """rosgraph_msgs/Clock serialized."""
    sec, nsec = divmod(ns, NS_PER_S)
    return _ENCAP + _TIME.pack(sec, nsec)


_TWIST_DOUBLES = _struct.Struct('<6d')  # twist: linear xyz, angular xyz


class TwistStampedCodec:
    """
    Serialize geometry_msgs/TwistStamped with a fixed frame (``/ocean/current``).

    ``encode_current(ns, vx, vy)``: ``twist.linear = (vx, vy, 0)``, angular 0;
    :func:`raw_twist_linear_xy` parses any TwistStamped.
    """

    def __init__(self, frame_id: str):
        head = _header_tail(frame_id)
        self._head = head + _pad(8 + len(head), 8)

    def encode(self, ns: int, linear, angular=(0.0, 0.0, 0.0)) -> bytes:
        sec, nsec = divmod(ns, NS_PER_S)
        return b''.join((_ENCAP, _TIME.pack(sec, nsec), self._head,
                         _TWIST_DOUBLES.pack(*linear, *angular)))

    def encode_current(self, ns: int, vx: float, vy: float) -> bytes:
        """Encode the current ``(Vx, Vy)`` m/s (map frame) of the step stamped ``ns``."""
        return self.encode(ns, (float(vx), float(vy), 0.0))


def raw_twist_linear_xy(buf: bytes) -> tuple[float, float]:
    """Return ``(twist.linear.x, twist.linear.y)`` of a serialized TwistStamped."""
    off = _skip_string(buf, 12)           # header.frame_id
    off += (-(off - 4)) % 8
    return _TWIST_DOUBLES.unpack_from(buf, off)[:2]


_WIRE_ODOM = None


def wire_state(x) -> list:
    """
    Return the state ``x`` as a subscriber of ``/auvN/odom`` (or ``/auvN/reference``) gets it.

    Encodes and decodes with the nodes' own codec: u, v, r, X, Y are exact; the heading
    becomes ``2 atan2(qz, qw)`` of its quaternion, i.e. wrapped to (-pi, pi] and possibly
    1 ulp off.  The monolithic runner applies this where the graph sends a state over a
    topic so that both feed the core bit-identical numbers.
    """
    global _WIRE_ODOM
    if _WIRE_ODOM is None:
        _WIRE_ODOM = OdomCodec('map', 'wire')
    return raw_odom_state(_WIRE_ODOM.encode_state(0, x))


# ---- sonar contacts (PoseArray in auvN/base_link) ---------------------------------------------
def contacts_poses(contacts) -> list:
    """
    Turn contacts into ``[(bx, by, qz, qw), ...]`` for :class:`PoseArrayCodec`.

    The target's position in the vehicle's FLU frame, orientation = the line of sight
    about z.
    """
    from auv_common.core.frames import contact_to_base_link
    out = []
    for c in contacts:
        bx, by = contact_to_base_link(c.rng, c.rel_bearing)
        half = 0.5 * math.atan2(by, bx)
        out.append((bx, by, math.sin(half), math.cos(half)))
    return out


def raw_contacts(buf: bytes, stamp: float) -> list:
    """Decode a PoseArray into :class:`~auv_common.core.frames.Contact` s at ``stamp``."""
    from auv_common.core.frames import Contact, base_link_to_contact
    out = []
    for bx, by in raw_pose_array_xy(buf):
        rng, rel = base_link_to_contact(bx, by)
        out.append(Contact(stamp, rng, rel))
    return out


# ---- /tf (tf2_msgs/TFMessage) ----------------------------------------------------------------
def encode_tf(ns: int, transforms) -> bytes:
    """
    Return a TFMessage of planar transforms stamped ``ns``.

    ``transforms`` is a sequence of ``(parent, child, x, y, psi)`` (m, m, rad; z = 0,
    rotation about z).
    """
    from auv_common.core.cdr import Writer
    w = Writer()
    w.sequence(len(transforms))
    sec, nsec = divmod(int(ns), NS_PER_S)
    for parent, child, x, y, psi in transforms:
        w.i32(sec)
        w.u32(nsec)
        w.string(parent)
        w.string(child)
        qz, qw = yaw_to_quat(float(psi))
        w.f64_array((float(x), float(y), 0.0, 0.0, 0.0, qz, qw))
    return w.getvalue()
