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
A small little-endian XCDR1 (plain CDR) writer and reader, for hand-encoded messages.

Pure module (standard library only).  The bytes are what rmw_fastrtps puts on the wire
and what ``rclpy.serialization`` takes and gives (see
:mod:`auv_common.core.codecs`, "Serialized (CDR) fast path"):

* a 4-byte encapsulation header ``00 01 00 00`` (CDR, little endian, options 0);
* then the fields in declaration order, nested messages inlined (a message has no
  alignment or padding of its own);
* each primitive aligned to its size (1, 2, 4 or 8 bytes) *relative to the start of the
  body* (the byte after the encapsulation header), the padding bytes written as zeros
  (Fast CDR leaves them uninitialised, so never compare bytes, compare decoded values);
* ``bool`` and ``uint8`` one byte; ``string`` = ``uint32`` length including the
  terminating NUL, the UTF-8 bytes, the NUL;
* a fixed array ``T[n]``: the n elements, no count; a sequence ``T[]``: ``uint32`` count,
  then the elements (an empty sequence of doubles adds no alignment after its count).

:class:`Writer` appends to a bytearray and :class:`Reader` walks a buffer; both keep the
offset themselves, so callers write the fields in order and alignment follows.  A run of
primitive fields with no string or sequence in it can be compiled into a :class:`Record`
(one :mod:`struct` format per start alignment, padding included) and written or read in
one call, which is several times faster than field by field.  Values
out of range for their type raise :class:`struct.error` (or ValueError for u8) in the
writer; a short or malformed buffer makes :meth:`Reader.checked` raise :class:`CdrError`.
"""

from __future__ import annotations

import struct

__all__ = ['ENCAPSULATION', 'CdrError', 'Record', 'Writer', 'Reader']

ENCAPSULATION = b'\x00\x01\x00\x00'      # CDR_LE, options 0
_HEAD = len(ENCAPSULATION)

_U16 = struct.Struct('<H')
_I16 = struct.Struct('<h')
_I32 = struct.Struct('<i')
_U32 = struct.Struct('<I')
_F64 = struct.Struct('<d')
_ZEROS = tuple(b'\x00' * n for n in range(8))
_F64N: dict[int, struct.Struct] = {}


def _f64n(n: int) -> struct.Struct:
    s = _F64N.get(n)
    if s is None:
        s = _F64N[n] = struct.Struct(f'<{n}d')
    return s


class CdrError(ValueError):
    """A buffer that is not the CDR encoding of the expected type (short, bad header, ...)."""


_KINDS = {'bool': ('?', 1), 'u8': ('B', 1), 'u16': ('H', 2), 'i16': ('h', 2),
          'i32': ('i', 4), 'u32': ('I', 4), 'f64': ('d', 8)}


class Record:
    """
    A fixed run of primitive fields, e.g. ``Record('u16', 'u8', ('f64', 3), 'bool')``.

    Each item is a kind (``bool u8 u16 i16 i32 u32 f64``) or ``(kind, n)`` for a fixed
    array ``kind[n]``.  The fields are laid out as CDR does, with the padding that their
    start offset needs: one :class:`struct.Struct` per start offset mod 8.  Values are
    the fields in order, one per array element (bools as bool).
    """

    __slots__ = ('kinds', 'structs', 'count')

    def __init__(self, *kinds):
        items = []
        for k in kinds:
            kind, n = (k, 1) if isinstance(k, str) else k
            if kind not in _KINDS or int(n) < 1:
                raise ValueError(f'cdr.Record: unknown field {k!r} (kinds: {sorted(_KINDS)})')
            items.append((kind, int(n)))
        self.kinds = tuple(items)
        self.count = sum(n for _, n in items)
        structs = []
        for start in range(8):
            fmt, off = ['<'], start
            for kind, n in items:
                code, size = _KINDS[kind]
                pad = (-off) % size
                fmt.append('x' * pad + (f'{n}{code}' if n > 1 else code))
                off += pad + size * n
            structs.append(struct.Struct(''.join(fmt)))
        self.structs = tuple(structs)

    def size_at(self, offset: int) -> int:
        """Bytes the record takes when it starts at body offset ``offset``."""
        return self.structs[offset & 7].size


class Writer:
    """Serialize fields in declaration order; :meth:`getvalue` returns header + body."""

    __slots__ = ('_b',)

    def __init__(self):
        self._b = bytearray(ENCAPSULATION)

    def align(self, n: int) -> None:
        """Pad with zeros to a multiple of ``n`` (1, 2, 4, 8) from the body start."""
        pad = (_HEAD - len(self._b)) % n
        if pad:
            self._b += _ZEROS[pad]

    def u8(self, v: int) -> None:
        self._b.append(v)

    # named after the CDR type, like u8 and u16 (Writer's public API)
    def bool(self, v) -> None:  # noqa: A003
        self._b.append(1 if v else 0)

    def u16(self, v: int) -> None:
        b = self._b
        if (len(b) - _HEAD) & 1:
            b.append(0)
        b += _U16.pack(v)

    def i16(self, v: int) -> None:
        b = self._b
        if (len(b) - _HEAD) & 1:
            b.append(0)
        b += _I16.pack(v)

    def i32(self, v: int) -> None:
        self.align(4)
        self._b += _I32.pack(v)

    def u32(self, v: int) -> None:
        self.align(4)
        self._b += _U32.pack(v)

    def f64(self, v: float) -> None:
        self.align(8)
        self._b += _F64.pack(v)

    def string(self, s: str) -> None:
        data = s.encode()
        self.align(4)
        self._b += _U32.pack(len(data) + 1)
        self._b += data
        self._b.append(0)

    def f64_array(self, values) -> None:
        """Write a fixed array ``float64[n]`` (n = len(values)): the doubles, no count."""
        n = len(values)
        if n:
            self.align(8)
            self._b += _f64n(n).pack(*values)

    def sequence(self, n: int) -> None:
        """Write the ``uint32`` count that starts a sequence; the caller writes the n elements."""
        self.align(4)
        self._b += _U32.pack(n)

    def f64_sequence(self, values) -> None:
        """Write a sequence ``float64[]``: count, then the doubles."""
        self.sequence(len(values))
        self.f64_array(values)

    def record(self, rec: Record, values) -> None:
        """Write the fields of ``rec`` (values in order) at the current offset."""
        b = self._b
        b += rec.structs[(len(b) - _HEAD) & 7].pack(*values)

    def raw(self, data: bytes) -> None:
        """Append bytes already encoded for the current offset (see :meth:`offset`)."""
        self._b += data

    def offset(self) -> int:
        """Return the current body offset, in bytes after the encapsulation header."""
        return len(self._b) - _HEAD

    def getvalue(self) -> bytes:
        return bytes(self._b)


class Reader:
    """
    Deserialize fields in declaration order from a CDR buffer (header checked).

    Reads past the end raise ``struct.error`` / ``IndexError``; wrap a whole decode in
    :meth:`checked` to turn those (and bad UTF-8) into :class:`CdrError`.
    """

    __slots__ = ('buf', 'pos')

    def __init__(self, buf):
        if len(buf) < _HEAD:
            raise CdrError(f'CDR buffer of {len(buf)} bytes: shorter than the '
                           f'{_HEAD}-byte encapsulation header')
        if buf[0] != 0 or buf[1] != 1:
            raise CdrError(f'CDR encapsulation {bytes(buf[:2]).hex()}: expected 0001 '
                           f'(plain CDR, little endian)')
        self.buf = buf
        self.pos = _HEAD

    def align(self, n: int) -> None:
        self.pos += (_HEAD - self.pos) % n

    def u8(self) -> int:
        v = self.buf[self.pos]
        self.pos += 1
        return v

    # named after the CDR type, like u8 and u16 (Reader's public API)
    def bool(self) -> bool:  # noqa: A003
        v = self.buf[self.pos]
        self.pos += 1
        return v != 0

    def u16(self) -> int:
        self.pos += (self.pos - _HEAD) & 1
        (v,) = _U16.unpack_from(self.buf, self.pos)
        self.pos += 2
        return v

    def i16(self) -> int:
        self.pos += (self.pos - _HEAD) & 1
        (v,) = _I16.unpack_from(self.buf, self.pos)
        self.pos += 2
        return v

    def i32(self) -> int:
        self.pos += (_HEAD - self.pos) % 4
        (v,) = _I32.unpack_from(self.buf, self.pos)
        self.pos += 4
        return v

    def u32(self) -> int:
        self.pos += (_HEAD - self.pos) % 4
        (v,) = _U32.unpack_from(self.buf, self.pos)
        self.pos += 4
        return v

    def f64(self) -> float:
        self.pos += (_HEAD - self.pos) % 8
        (v,) = _F64.unpack_from(self.buf, self.pos)
        self.pos += 8
        return v

    def string(self) -> str:
        n = self.u32()
        start = self.pos
        end = start + n
        if end > len(self.buf):
            raise CdrError(f'CDR string of {n} bytes at offset {start - _HEAD}: past the end '
                           f'of the {len(self.buf)}-byte buffer')
        self.pos = end
        if n == 0:
            return ''
        if self.buf[end - 1] != 0:
            raise CdrError(f'CDR string at offset {start - _HEAD}: not NUL-terminated')
        return bytes(self.buf[start:end - 1]).decode()

    def f64_array(self, n: int) -> tuple:
        """Read a fixed array ``float64[n]`` as a tuple of floats."""
        if not n:
            return ()
        self.pos += (_HEAD - self.pos) % 8
        values = _f64n(n).unpack_from(self.buf, self.pos)
        self.pos += 8 * n
        return values

    def record(self, rec: Record) -> tuple:
        """Read the fields of ``rec`` at the current offset, as a tuple."""
        s = rec.structs[(self.pos - _HEAD) & 7]
        values = s.unpack_from(self.buf, self.pos)
        self.pos += s.size
        return values

    def sequence(self, min_element_size: int = 1) -> int:
        """Read the count of a sequence; refuse counts that cannot fit in what is left."""
        n = self.u32()
        if n * min_element_size > len(self.buf) - self.pos:
            raise CdrError(f'CDR sequence of {n} elements at offset {self.pos - 4 - _HEAD}: '
                           f'more than the {len(self.buf) - self.pos} bytes left can hold')
        return n

    def f64_sequence(self) -> tuple:
        return self.f64_array(self.sequence(8))

    def offset(self) -> int:
        """Return the current body offset."""
        return self.pos - _HEAD

    def remaining(self) -> int:
        return len(self.buf) - self.pos

    def checked(self, decode, what: str):
        """``decode(self)``, with a short or malformed buffer reported as :class:`CdrError`."""
        try:
            return decode(self)
        except CdrError:
            raise
        except (struct.error, IndexError, UnicodeDecodeError) as exc:
            raise CdrError(f'{what}: malformed CDR ({len(self.buf)} bytes): {exc}') from None
