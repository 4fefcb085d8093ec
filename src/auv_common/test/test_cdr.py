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
auv_common.core.cdr: the generic XCDR1 writer and reader (pure, no ROS).

Byte layouts are checked by hand here; that they are the layouts rclpy / Fast DDS use is
checked with real messages in test_acoustic_ros.py.
"""

import random
import struct

from auv_common.core.cdr import CdrError, ENCAPSULATION, Reader, Record, Writer
import pytest


def body(w: Writer) -> bytes:
    data = w.getvalue()
    assert data[:4] == ENCAPSULATION == b'\x00\x01\x00\x00'
    return data[4:]


def test_alignment_is_relative_to_the_body_and_padding_is_zero():
    w = Writer()
    w.u8(7)          # 0
    w.u16(0x0102)    # pad 1, at 2
    w.bool(True)     # 4
    w.i32(-2)        # pad 3, at 8
    w.u8(1)          # 12
    w.f64(1.5)       # pad 3, at 16
    w.i16(-3)        # 24
    w.u32(9)         # pad 2, at 28
    assert body(w) == (b'\x07\x00' + b'\x02\x01' + b'\x01\x00\x00\x00' + struct.pack('<i', -2)
                       + b'\x01' + b'\x00' * 3 + struct.pack('<d', 1.5) + struct.pack('<h', -3)
                       + b'\x00\x00' + struct.pack('<I', 9))
    r = Reader(w.getvalue())
    assert (r.u8(), r.u16(), r.bool(), r.i32(), r.u8(), r.f64(), r.i16(), r.u32()) == \
        (7, 0x0102, True, -2, 1, 1.5, -3, 9)
    assert r.remaining() == 0 and r.offset() == 32


def test_strings():
    w = Writer()
    w.u8(1)
    w.string('map')
    w.string('')
    w.string('ümlaut/ß')
    b = body(w)
    assert b[:12] == b'\x01\x00\x00\x00' + b'\x04\x00\x00\x00' + b'map\x00'
    assert b[12:17] == b'\x01\x00\x00\x00\x00'          # '' = length 1, the NUL
    r = Reader(w.getvalue())
    r.u8()
    assert (r.string(), r.string(), r.string()) == ('map', '', 'ümlaut/ß')
    assert r.remaining() == 0


def test_arrays_and_sequences():
    w = Writer()
    w.u8(0)
    w.f64_array((1.0, 2.0, 3.0))       # fixed: no count, aligned 8
    w.u8(0)
    w.f64_sequence(())                 # count only: no alignment after it
    w.u8(5)
    w.f64_sequence((4.0, -5.0))        # count at 4-aligned, doubles 8-aligned
    w.sequence(2)
    w.string('a')
    w.string('bc')
    b = body(w)
    assert b[8:32] == struct.pack('<3d', 1.0, 2.0, 3.0)
    assert b[32:40] == b'\x00\x00\x00\x00' + b'\x00\x00\x00\x00'
    assert b[40:41] == b'\x05' and b[44:48] == b'\x02\x00\x00\x00'
    assert b[48:64] == struct.pack('<2d', 4.0, -5.0)
    r = Reader(w.getvalue())
    r.u8()
    assert r.f64_array(3) == (1.0, 2.0, 3.0)
    r.u8()
    assert r.f64_sequence() == ()
    assert r.u8() == 5
    assert r.f64_sequence() == (4.0, -5.0)
    assert [r.string() for _ in range(r.sequence(5))] == ['a', 'bc']
    assert r.remaining() == 0


RECORD = Record('u16', 'u8', 'i16', ('f64', 3), 'bool', 'i32', 'u32', 'f64', ('bool', 2))


def _field_by_field(w: Writer, values) -> None:
    it = iter(values)
    w.u16(next(it))
    w.u8(next(it))
    w.i16(next(it))
    w.f64_array([next(it) for _ in range(3)])
    w.bool(next(it))
    w.i32(next(it))
    w.u32(next(it))
    w.f64(next(it))
    w.bool(next(it))
    w.bool(next(it))


@pytest.mark.parametrize('lead', range(8))
def test_record_equals_field_by_field_at_every_alignment(lead):
    rng = random.Random(lead)
    values = (rng.randrange(2**16), rng.randrange(256), rng.randrange(-2**15, 2**15),
              rng.random(), -rng.random(), 1e300, True, -rng.randrange(2**31),
              rng.randrange(2**32), rng.random(), False, True)
    a, b = Writer(), Writer()
    for w in (a, b):
        for _ in range(lead):
            w.u8(0xAA)
    a.record(RECORD, values)
    _field_by_field(b, values)
    assert a.getvalue() == b.getvalue()
    assert RECORD.size_at(lead) == len(a.getvalue()) - 4 - lead
    r = Reader(a.getvalue())
    for _ in range(lead):
        r.u8()
    assert r.record(RECORD) == values and r.remaining() == 0


def test_record_refuses_unknown_kinds():
    with pytest.raises(ValueError, match='unknown field'):
        Record('f32')
    with pytest.raises(ValueError, match='unknown field'):
        Record(('f64', 0))


@pytest.mark.parametrize('data, words', [
    (b'\x00\x01\x00', 'shorter than the 4-byte encapsulation header'),
    (b'\x00\x00\x00\x00' + b'\x00' * 8, 'encapsulation 0000: expected 0001'),
    (b'\x00\x03\x00\x00' + b'\x00' * 8, 'encapsulation 0003'),
])
def test_reader_refuses_other_encapsulations(data, words):
    with pytest.raises(CdrError, match=words):
        Reader(data)


def test_reader_errors_are_cdr_errors():
    w = Writer()
    w.string('frame')
    data = w.getvalue()
    with pytest.raises(CdrError, match='past the end'):
        Reader(data[:-2]).string()
    with pytest.raises(CdrError, match='not NUL-terminated'):
        Reader(data[:-1] + b'x').string()
    w = Writer()
    w.sequence(1000)
    with pytest.raises(CdrError, match='sequence of 1000 elements'):
        Reader(w.getvalue()).f64_sequence()
    with pytest.raises(CdrError, match='what: malformed CDR'):
        Reader(ENCAPSULATION + b'\x01').checked(lambda r: r.f64(), 'what')
    with pytest.raises(CdrError, match='malformed CDR'):
        Reader(ENCAPSULATION + b'\x02\x00\x00\x00\xff\x00').checked(Reader.string, 'str')


def test_writer_range_errors():
    w = Writer()
    with pytest.raises(struct.error):
        w.u16(2**16)
    with pytest.raises(struct.error):
        w.i16(2**15)
    with pytest.raises(struct.error):
        w.record(Record('u8'), (256,))
    with pytest.raises(ValueError):
        w.u8(-1)
