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
Random acoustic packets and deliveries for the codec tests, and their rclpy twins.

Shared by the test modules and by ``acoustic_peer.py`` (the processes of the DDS test), so
that both sides of a test build the very same values from a seed.  The generated message
classes are imported only by the functions that need them.
"""

import math
import random

from auv_common.core.acoustic import (
    Delivery, MODE_SEARCH, MODE_TRACK, NS_PER_S, Packet, TargetFields)

I32_MIN, I32_MAX = -2**31, 2**31 - 1
EXTREME_FLOATS = (0.0, -0.0, 1e-300, 5e-324, -1e308, 1.7976931348623157e308, math.inf,
                  -math.inf, math.pi, 1.0 / 3.0)


def _float(rng: random.Random, extremes: bool) -> float:
    if extremes and rng.random() < 0.1:
        return rng.choice(EXTREME_FLOATS)
    return rng.uniform(-1e4, 1e4)


def _stamp(rng: random.Random) -> int:
    if rng.random() < 0.1:
        return rng.choice((0, 1, NS_PER_S - 1, I32_MIN * NS_PER_S,
                           I32_MAX * NS_PER_S + NS_PER_S - 1))
    return rng.randrange(0, 10**6 * NS_PER_S)


def random_target(rng: random.Random, extremes: bool = True) -> TargetFields | None:
    """
    Return random target fields, or None (no estimate) about a quarter of the time.

    Else heading, speed and covariance are each unknown about a third of the time.
    """
    if rng.random() < 0.25:
        return None
    return TargetFields(
        _stamp(rng), _float(rng, extremes), _float(rng, extremes),
        None if rng.random() < 0.35 else rng.uniform(-math.pi, math.pi),
        None if rng.random() < 0.35 else rng.uniform(0.0, 5.0),
        None if rng.random() < 0.35 else tuple(_float(rng, extremes) for _ in range(16)))


def random_packet(rng: random.Random, extremes: bool = True) -> Packet:
    """Any value each field can hold (uint16 sender, int16 lead/slot, any heading)."""
    return Packet(
        _stamp(rng), rng.randrange(0, 2**16), rng.choice((MODE_SEARCH, MODE_TRACK)),
        rng.randrange(-2**15, 2**15), rng.randrange(-2**15, 2**15),
        (_float(rng, extremes), _float(rng, extremes)),
        tuple(_float(rng, extremes) for _ in range(5)) + (rng.uniform(-20.0, 20.0),),
        random_target(rng, extremes))


def random_delivery(rng: random.Random, n_packets: int, extremes: bool = True) -> Delivery:
    return Delivery(_stamp(rng), rng.randrange(0, 2**16),
                    tuple(random_packet(rng, extremes) for _ in range(n_packets)))


def wire_heading(psi: float) -> float:
    """Return what a receiver reads for heading psi (as OdomCodec / quat_to_yaw do)."""
    from auv_common.core.codecs import quat_to_yaw, yaw_to_quat
    return quat_to_yaw(*yaw_to_quat(psi))


def as_received(p: Packet) -> Packet:
    """``p`` as the decoder returns it: the heading through its quaternion."""
    u, v, r, X, Y, psi = p.state
    return Packet(p.stamp_ns, p.sender, p.mode, p.lead, p.slot, p.slot_offset,
                  (u, v, r, X, Y, wire_heading(psi)), p.target)


def delivery_as_received(d: Delivery) -> Delivery:
    return Delivery(d.stamp_ns, d.receiver, tuple(as_received(p) for p in d.packets))


# ---- the generated message classes (rclpy) -------------------------------------------------
def _set_time(t, ns: int) -> None:
    t.sec, t.nanosec = divmod(ns, NS_PER_S)


def packet_msg(p: Packet, frame_id: str = 'map'):
    """Return the auv_interfaces/msg/AcousticPacket that ``p`` stands for, built field by field."""
    from auv_interfaces.msg import AcousticPacket
    m = AcousticPacket()
    _set_time(m.header.stamp, p.stamp_ns)
    m.header.frame_id = frame_id
    m.sender, m.mode, m.lead, m.slot = p.sender, p.mode, p.lead, p.slot
    m.slot_offset.x, m.slot_offset.y = p.slot_offset
    u, v, r, X, Y, psi = p.state
    m.pose.position.x, m.pose.position.y = X, Y
    m.pose.orientation.z, m.pose.orientation.w = math.sin(0.5 * psi), math.cos(0.5 * psi)
    m.twist.linear.x, m.twist.linear.y, m.twist.angular.z = u, v, r
    t = p.target
    if t is not None:
        m.target.valid = True
        _set_time(m.target.stamp, t.stamp_ns)
        m.target.position.x, m.target.position.y = t.x, t.y
        if t.heading is not None:
            m.target.heading_known, m.target.heading = True, t.heading
        if t.speed is not None:
            m.target.speed_known, m.target.speed = True, t.speed
        if t.covariance is not None:
            m.target.covariance_known, m.target.covariance = True, list(t.covariance)
    return m


def delivery_msg(d: Delivery, frame_id: str = 'map'):
    from auv_interfaces.msg import AcousticDelivery
    m = AcousticDelivery()
    _set_time(m.header.stamp, d.stamp_ns)
    m.header.frame_id = frame_id
    m.receiver = d.receiver
    m.packets = [packet_msg(p) for p in d.packets]
    return m


def packet_from_msg(m) -> Packet:
    """Decode a generated AcousticPacket into :class:`Packet`, field by field (reference)."""
    from auv_common.core.codecs import quat_to_yaw
    t = m.target
    target = None
    if t.valid:
        target = TargetFields(
            t.stamp.sec * NS_PER_S + t.stamp.nanosec, t.position.x, t.position.y,
            t.heading if t.heading_known else None, t.speed if t.speed_known else None,
            tuple(float(c) for c in t.covariance) if t.covariance_known else None)
    o = m.pose.orientation
    return Packet(m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec, m.sender, m.mode,
                  m.lead, m.slot, (m.slot_offset.x, m.slot_offset.y),
                  (m.twist.linear.x, m.twist.linear.y, m.twist.angular.z,
                   m.pose.position.x, m.pose.position.y, quat_to_yaw(o.z, o.w)), target)


def delivery_from_msg(m) -> Delivery:
    return Delivery(m.header.stamp.sec * NS_PER_S + m.header.stamp.nanosec, m.receiver,
                    tuple(packet_from_msg(p) for p in m.packets))


def peer_deliveries(seed: int, count: int) -> list:
    """Return the deliveries the DDS test sends: sizes 0, 1, 30, then random 0..30."""
    rng = random.Random(seed)
    sizes = [0, 1, 30] + [rng.randint(0, 30) for _ in range(count - 3)]
    return [random_delivery(rng, n) for n in sizes[:count]]
