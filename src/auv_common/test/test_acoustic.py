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
auv_common.core.acoustic round trips and errors, without ROS.

See test_acoustic_ros.py for the comparison with the generated message classes, bags and
DDS.
"""

import math
import random

from auv_common.core import acoustic as A
from auv_common.core.cdr import CdrError, Writer
from auv_common.testing.acoustic_samples import (as_received, delivery_as_received,
                                                 random_delivery, random_packet)
import pytest


def test_every_field_round_trips():
    t = A.TargetFields(12_345_678_901, 110.25, -240.5, 0.75, 1.25,
                       tuple(0.5 * i - 3.0 for i in range(16)))
    p = A.Packet(9_900_000_000, 2, A.MODE_TRACK, 0, 2, (-10.0, 7.5),
                 (1.5, -0.125, 0.01, 101.0, -202.0, 1.0), t)
    back = A.decode_packet(A.encode_packet(p))
    assert back == p
    assert (back.stamp_ns, back.sender, back.mode, back.lead, back.slot) == \
        (9_900_000_000, 2, 1, 0, 2)
    assert back.slot_offset == (-10.0, 7.5)
    assert back.state == (1.5, -0.125, 0.01, 101.0, -202.0, 1.0)
    assert back.target == t and back.target.covariance[15] == 4.5
    assert isinstance(back.target.covariance, tuple)


@pytest.mark.parametrize('target', [
    None,
    A.TargetFields(1, 2.0, 3.0),                                   # position only
    A.TargetFields(1, 2.0, 3.0, heading=-1.0),                     # no speed, no covariance
    A.TargetFields(1, 2.0, 3.0, speed=0.0),                        # stopped: no heading
    A.TargetFields(1, 2.0, 3.0, covariance=[[float(4 * r + c) for c in range(4)]
                                            for r in range(4)]),   # 4x4 nested
])
def test_partial_targets(target):
    p = A.Packet(0, 1, A.MODE_SEARCH, A.NO_LEAD, 1, (0.0, 5.0), (0.0,) * 6, target)
    back = A.decode_packet(A.encode_packet(p))
    assert back.target == target
    if target is not None and target.covariance is not None:
        assert back.target.covariance == tuple(float(i) for i in range(16))


def test_numpy_inputs():
    np = pytest.importorskip('numpy')
    cov = np.arange(16.0).reshape(4, 4)
    t = A.TargetFields(5, np.float64(1.0), 2.0, None, None, cov)
    assert t.covariance == tuple(float(i) for i in range(16))
    p = A.Packet(0, 1, 0, 0, 1, np.array([1.0, 2.0]), np.array([1, 0, 0, 5, 6, 0.5]), t)
    assert p.state == (1.0, 0.0, 0.0, 5.0, 6.0, 0.5)
    assert A.decode_packet(A.encode_packet(p)) == p


@pytest.mark.parametrize('psi', [0.0, 0.5, -0.5, math.pi, -math.pi, 3.0, 3.2, -3.2, 7.0,
                                 -7.0, 100.0, 2 * math.pi, -2 * math.pi])
def test_heading_through_the_quaternion(psi):
    """Read back as 2 atan2(qz, qw) in (-pi, pi], bit for bit as OdomCodec does."""
    from auv_common.core.codecs import OdomCodec, raw_odom_state
    p = A.Packet(0, 0, 0, 0, 0, (0.0, 0.0), (1.0, 0.0, 0.0, 0.0, 0.0, psi))
    got = A.decode_packet(A.encode_packet(p)).state[5]
    assert -math.pi < got <= math.pi
    assert got == raw_odom_state(OdomCodec('map', 'x').encode_state(0, p.state))[5]
    assert abs(math.remainder(got - psi, 2 * math.pi)) < 1e-12


def test_random_packets_and_deliveries_round_trip():
    rng = random.Random(20240611)
    for _ in range(300):
        p = random_packet(rng)
        assert A.decode_packet(A.encode_packet(p)) == as_received(p)
    for n in [0, 1, 2, 3, 30] + [rng.randint(0, 30) for _ in range(40)]:
        d = random_delivery(rng, n)
        back = A.decode_delivery(A.encode_delivery(d.stamp_ns, d.receiver, d.packets))
        assert back == delivery_as_received(d)
        assert len(back.packets) == n


def test_empty_delivery_bytes():
    data = A.encode_delivery(1_500_000_000, 3, [])
    # header (stamp 1 s + 0.5 s, 'map'), receiver 3, pad, count 0
    assert data == (b'\x00\x01\x00\x00' + b'\x01\x00\x00\x00' + b'\x00\x65\xcd\x1d'
                    + b'\x04\x00\x00\x00map\x00' + b'\x03\x00' + b'\x00\x00' + b'\x00' * 4)
    assert A.decode_delivery(data) == A.Delivery(1_500_000_000, 3, ())


def test_frame_ids():
    p = random_packet(random.Random(1))
    for frame in ('', 'map', 'a/much/longer/frame_id'):
        d = A.encode_delivery(0, 1, [p, p], frame_id=frame, packet_frame_id=frame[::-1])
        assert A.decode_delivery(d).packets == (as_received(p),) * 2


def test_min_packet_size_is_a_lower_bound():
    empty = A.Packet(0, 0, 0, 0, 0, (0.0, 0.0), (0.0,) * 6)
    for lead in (0, 4):
        w = Writer()
        for _ in range(lead):
            w.u8(0)
        A.write_packet(w, empty, '')
        assert w.offset() - lead >= A.MIN_PACKET_SIZE


def test_values_that_do_not_fit_are_refused():
    ok = A.Packet(0, 0, 0, 0, 0, (0.0, 0.0), (0.0,) * 6)
    for bad in ({'sender': 2**16}, {'sender': -1}, {'mode': 256}, {'lead': 2**15},
                {'slot': -2**15 - 1}, {'stamp_ns': 2**31 * 10**9}):
        with pytest.raises(ValueError):
            A.encode_packet(A.Packet(**{**ok.__dict__, **bad}))
    with pytest.raises(ValueError, match='receiver'):
        A.encode_delivery(0, 70000, [])
    with pytest.raises(ValueError, match=r'slot_offset: expected \(along, cross\)'):
        A.Packet(0, 0, 0, 0, 0, (0.0, 0.0, 0.0), (0.0,) * 6)
    with pytest.raises(ValueError, match='state: expected'):
        A.Packet(0, 0, 0, 0, 0, (0.0, 0.0), (0.0,) * 5)
    with pytest.raises(ValueError, match='covariance: expected 16 values'):
        A.TargetFields(0, 0.0, 0.0, covariance=(0.0,) * 9)


def test_truncated_or_corrupt_buffers_raise_cdr_errors():
    rng = random.Random(5)
    d = random_delivery(rng, 3)
    data = A.encode_delivery(d.stamp_ns, d.receiver, d.packets)
    for cut in range(len(data)):
        with pytest.raises(CdrError):
            A.decode_delivery(data[:cut])
    one = A.encode_packet(d.packets[0])
    for cut in range(len(one)):
        with pytest.raises(CdrError):
            A.decode_packet(one[:cut])
    # a count far beyond what the buffer holds is refused before any packet is read
    huge = bytearray(A.encode_delivery(0, 1, []))
    huge[-4:] = (10**6).to_bytes(4, 'little')
    with pytest.raises(CdrError, match='sequence of 1000000 elements'):
        A.decode_delivery(bytes(huge))
    with pytest.raises(CdrError, match='expected 0001'):
        A.decode_delivery(b'\x00\x00' + data[2:])


def test_decoding_accepts_bytes_bytearray_memoryview_and_trailing_padding():
    p = random_packet(random.Random(8))
    data = A.encode_packet(p)
    for buf in (data, bytearray(data), memoryview(data), data + b'\x00' * 7):
        assert A.decode_packet(buf) == as_received(p)


def test_one_unpack_path_reads_what_the_field_by_field_path_reads():
    """A 'map' packet 8-aligned is read with one struct; any other layout field by field."""
    rng = random.Random(7)
    for _ in range(200):
        p = random_packet(rng)
        fast = A.encode_packet(p)                       # 'map': the one-unpack path
        slow = A.encode_packet(p, frame_id='world')     # another frame: field by field
        assert fast[12:20] == A._MAP_FRAME
        assert A.decode_packet(fast) == A.decode_packet(slow) == as_received(p)
    # in a delivery whose frame ids put the packets off the 8-byte grid
    d = random_delivery(rng, 5)
    for frame, packet_frame in (('map', 'map'), ('m', 'map'), ('map', 'mapx'), ('', '')):
        data = A.encode_delivery(d.stamp_ns, d.receiver, d.packets, frame_id=frame,
                                 packet_frame_id=packet_frame)
        assert A.decode_delivery(data) == delivery_as_received(d), (frame, packet_frame)


def test_delivery_parts_keep_the_graph_packets_serialized():
    rng = random.Random(8)
    d = random_delivery(rng, 4)
    stamp, receiver, parts = A.delivery_parts(A.encode_delivery(d.stamp_ns, d.receiver,
                                                                d.packets))
    assert (stamp, receiver) == (d.stamp_ns, d.receiver)
    assert all(type(x) is bytes and len(x) == 360 for x in parts)
    assert tuple(A.map_packet(x) for x in parts) == delivery_as_received(d).packets
    # the bytes are the packet's own serialization (a receiver may key a cache on them)
    assert [A.ENCAPSULATION + x for x in parts] == [A.encode_packet(p) for p in d.packets]
    for frame, packet_frame in (('map', 'world'), ('m', 'map')):   # not one struct's layout
        _s, _r, parts = A.delivery_parts(A.encode_delivery(0, 1, d.packets, frame_id=frame,
                                                           packet_frame_id=packet_frame))
        assert isinstance(parts[0], A.Packet)
        assert tuple(x if isinstance(x, A.Packet) else A.map_packet(x) for x in parts) == \
            delivery_as_received(d).packets
    with pytest.raises(CdrError):
        A.delivery_parts(A.encode_delivery(0, 1, d.packets)[:-8])
