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
CDR bytes: what DDS sends for a message object, and small readers of raw payloads.

DDS delivers and accepts CDR bytes, so the recorder stores and the player publishes raw bytes
(``Publisher.publish(bytes)``, raw subscriptions).  For message *objects* (tests, tools),
``rclpy.serialization.serialize_message`` with Fast DDS returns the *estimated* size, which for
empty or short sequences is up to 8 bytes longer than the message (the tail uninitialized) and
not padded to 4 bytes; DDS itself sends the exact length padded with zeros to a multiple of 4,
and strict readers (``rosbags``) reject the longer form.  :func:`serialize` returns what DDS
would send.

Pure module: rclpy and rosidl_parser are imported inside the functions that need them.
"""

from __future__ import annotations

import struct

__all__ = ['serialize', 'message_type_name', 'raw_string']

_BASIC_SIZES = {'boolean': 1, 'octet': 1, 'char': 1, 'int8': 1, 'uint8': 1, 'int16': 2,
                'uint16': 2, 'wchar': 2, 'int32': 4, 'uint32': 4, 'float': 4, 'int64': 8,
                'uint64': 8, 'double': 8}
_U32 = struct.Struct('<I')


def _align(offset: int, size: int) -> int:
    return (offset + size - 1) // size * size


def _sequence_end(value, slot, offset: int) -> int:
    from rosidl_parser import definition as d
    if isinstance(slot, d.AbstractSequence):
        offset = _align(offset, 4) + 4
    elif not isinstance(slot, d.Array):
        raise NotImplementedError(type(slot).__name__)
    element = slot.value_type
    if isinstance(element, d.BasicType):
        if len(value) == 0:
            return offset
        size = _BASIC_SIZES[element.typename]
        return _align(offset, size) + size * len(value)
    for item in value:
        offset = _cdr_end(item, element, offset)
    return offset


def _cdr_end(value, slot, offset: int) -> int:
    """Offset after ``value`` of rosidl type ``slot`` in plain (XCDR1) CDR starting at offset."""
    from rosidl_parser import definition as d
    if isinstance(slot, d.BasicType):
        size = _BASIC_SIZES[slot.typename]
        return _align(offset, size) + size
    if isinstance(slot, d.AbstractWString):
        raise NotImplementedError('wstring')
    if isinstance(slot, d.AbstractString):
        return _align(offset, 4) + 4 + len(value.encode('utf-8')) + 1
    if isinstance(slot, d.NamespacedType):
        for name, sub in zip(value.get_fields_and_field_types(), value.SLOT_TYPES):
            offset = _cdr_end(getattr(value, name), sub, offset)
        return offset
    return _sequence_end(value, slot, offset)


def _namespaced(cls):
    from rosidl_parser.definition import NamespacedType
    pkg, sub = cls.__module__.split('.')[:2]
    return NamespacedType([pkg, sub], cls.__name__)


def message_type_name(message) -> str:
    """``pkg/msg/Type`` of a ROS message object."""
    module = type(message).__module__.split('.')
    return f'{module[0]}/{module[1]}/{type(message).__name__}'


def serialize(message) -> bytes:
    """
    ``rclpy.serialization.serialize_message`` cut to the exact CDR length (what DDS sends).

    The exact form is checked by deserializing it; when the size cannot be computed the rclpy
    bytes are returned unchanged.
    """
    from rclpy.serialization import deserialize_message, serialize_message
    data = serialize_message(message)
    try:
        size = 4 + _cdr_end(message, _namespaced(type(message)), 0)
    except (NotImplementedError, AttributeError, KeyError, TypeError):
        return data
    if size > len(data):
        return data
    exact = data[:size] + b'\x00' * (_align(size, 4) - size)     # DDS pads the payload to 4
    if exact == data:
        return data
    try:
        if deserialize_message(exact, type(message)) == message:
            return exact
    except Exception:  # noqa: BLE001 - keep the original bytes
        pass
    return data


def raw_string(buf: bytes) -> str:
    """Return the ``data`` of a CDR-serialised ``std_msgs/String`` (little endian, as rclpy)."""
    (n,) = _U32.unpack_from(buf, 4)
    return bytes(buf[8:8 + max(0, n - 1)]).decode('utf-8', 'replace')
