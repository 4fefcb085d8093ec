"""Rosbag2-shaped bags: a folder with ``metadata.yaml`` and one MCAP file, on the ``mcap`` library.

Layout (what ``ros2 bag record -s mcap`` writes on Jazzy)::

    <bag>/metadata.yaml      rosbag2_bagfile_information, version 9
    <bag>/<bag>_0.mcap       profile ros2, channels cdr, schemas ros2msg ``pkg/msg/Type``

Why the ``mcap`` Writer and our own ``metadata.yaml`` rather than ``rosbags.rosbag2.Writer``
-------------------------------------------------------------------------------------------
``rosbags`` (0.11) already writes rosbag2 folders with MCAP storage, and we use it in the tests as
an independent reader of what we write.  We do not write with it because:

* its layout differs from rosbag2's: the file is ``<bag>/<bag>.mcap`` (rosbag2: ``<bag>_0.mcap``)
  and ``ros_distro`` is hard-wired to ``rosbags`` (we need ``jazzy``);
* its MCAP writer has no attachments and no metadata records besides ``rosbag2``, and writes
  ``publish_time = log_time``; we store the run's configuration (scenario file, vehicle
  parameters, seed, ``git describe``) as MCAP attachments and metadata records and keep the
  header stamp as ``publish_time``;
* crash safety: ``mcap.writer.Writer.flush()`` closes the open chunk and hands it to the OS, so
  the recorder calls it once a second and a SIGKILL loses at most that second; ``rosbags`` keeps
  up to 1 MiB of messages in memory with no way to flush them;
* it needs a typestore or the definition plus RIHS01 hash per topic; we read the definitions from
  the installed ``share/<pkg>/msg/*.msg`` (exactly as ``rosbag2_storage_mcap`` does) and take the
  hash from the live publisher (or ``share/<pkg>/msg/<Type>.json``), so no second type system;
* the ``mcap`` Writer gives CRCs, chunk + message + attachment + metadata indexes, statistics and
  summary offsets by default, and zstd/lz4 chunk compression.

The price is owning ``metadata.yaml`` (about 60 lines here).  Its keys follow rosbag2 Jazzy's
``rosbag2_storage/yaml.hpp`` (version 9: ``offered_qos_profiles`` in ``metadata.yaml`` is a YAML
*sequence* of QoS mappings with enum names such as ``reliable`` / ``transient_local``; in the MCAP
channel metadata it is the same sequence dumped to a YAML *string*, as rosbag2's
``serialize_rclcpp_qos_vector`` does), and the tests read every bag back with ``rosbags`` and
``mcap_ros2`` to keep us honest.

Two facts about rclpy/Fast DDS that shape the API: DDS delivers and accepts CDR bytes, so the
recorder stores and the player publishes raw bytes (``Publisher.publish(bytes)``, raw
subscriptions); and ``rclpy.serialization.serialize_message`` returns a buffer up to 8 bytes longer
than the message (and not padded to 4 bytes like DDS payloads), which ``rosbags`` rejects, so
:meth:`BagWriter.write_message` uses :func:`serialize`, which cuts it to what DDS would send.
``rosidl_runtime_py`` is not among the wheels; :func:`get_message_class` stands in for its
``get_message``.

Crash behaviour: a bag whose writer was killed has no ``metadata.yaml`` and an MCAP file without
summary and footer.  :class:`BagReader` refuses it with a one-line :class:`BagError` that says so;
``BagReader(path, recover=True)`` (``player --recover``) reads every complete chunk linearly
without the index, sets ``.recovered`` and lists what was lost in ``.warnings``;
:func:`rewrite_bag` turns such a bag into a valid, indexed one.
"""

from __future__ import annotations

import functools
import heapq
import io
import json
import os
import re
import struct
import time
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, List, NamedTuple, Optional, Tuple

import yaml

__all__ = [
    'BagError', 'BagWriter', 'BagReader', 'TopicInfo', 'BagMessage', 'RawMessage', 'Attachment',
    'message_definition', 'type_description_hash', 'get_message_class', 'normalize_type',
    'header_stamp_reader', 'qos_to_dict', 'is_latched',
    'qos_from_dicts', 'dump_qos_profiles', 'parse_qos_profiles', 'rewrite_bag', 'serialize',
    'METADATA_VERSION', 'MCAP_MAGIC',
]

METADATA_VERSION = 9
MCAP_MAGIC = b'\x89MCAP0\r\n'
_FOOTER_SIZE = 1 + 8 + 8 + 8 + 4          # opcode, record length, summary start/offset start, crc
_INFINITE_NS = 2**63 - 1                  # RMW_DURATION_INFINITE = {9223372036, 854775807}
_DELIMITER = '=' * 80 + '\n'


class BagError(ValueError):
    """A bag cannot be written or read; the message names the path and what is wrong."""


class TopicInfo(NamedTuple):
    """One topic of a bag."""

    name: str
    type: str                   # ``pkg/msg/Type``
    count: int                  # messages in the bag
    qos: List[Dict[str, Any]]   # offered QoS profiles, rosbag2 v9 mappings
    type_hash: str              # RIHS01_... or ''


class BagMessage(NamedTuple):
    """A deserialized message as yielded by :meth:`BagReader.messages`."""

    topic: str
    msgtype: str
    log_time_ns: int
    message: Any


class RawMessage(NamedTuple):
    """A serialized (CDR) message as yielded by :meth:`BagReader.raw_messages`."""

    topic: str
    msgtype: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


class Attachment(NamedTuple):
    name: str
    media_type: str
    data: bytes
    log_time_ns: int
    create_time_ns: int


# ------------------------------------------------------------------------------------------------
# message definitions (as rosbag2_storage_mcap's message_definition_cache.cpp builds them)

_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'))
# the field-type regex rosbag2 uses on the raw .msg text (comment lines never match)
_MSG_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_TYPENAME = re.compile(r'^([a-zA-Z][a-zA-Z0-9_]*)/(?:(msg|srv|action)/)?([a-zA-Z][a-zA-Z0-9_]*)$')


def _split_type(msgtype: str) -> Tuple[str, str, str]:
    match = _TYPENAME.match(msgtype)
    if not match:
        raise BagError(f'message type {msgtype!r}: expected pkg/msg/Type or pkg/Type')
    return match.group(1), match.group(2) or 'msg', match.group(3)


def normalize_type(msgtype: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``."""
    pkg, sub, name = _split_type(msgtype)
    return f'{pkg}/{sub}/{name}'


@functools.lru_cache(maxsize=None)
def _share_dir(pkg: str) -> Optional[Path]:
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(pkg))
    except Exception:  # noqa: BLE001 - not indexed: fall back to scanning the prefixes
        pass
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix and (Path(prefix) / 'share' / pkg).is_dir():
            return Path(prefix) / 'share' / pkg
    return None


@functools.lru_cache(maxsize=None)
def _interface_text(pkg: str, sub: str, name: str, ext: str) -> Optional[str]:
    share = _share_dir(pkg)
    if share is None:
        return None
    path = share / sub / f'{name}{ext}'
    try:
        return path.read_text(encoding='utf-8')
    except OSError:
        return None


def _msg_dependencies(text: str, pkg: str) -> List[str]:
    deps = set()
    for match in _MSG_FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        deps.add(field_type if '/' in field_type else f'{pkg}/{field_type}')
    return sorted(deps)       # rosbag2 keeps them in a std::set


def _full_text(root: str, ext: str) -> str:
    seen = set()

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise BagError(f'message definition of {root}: recursion too deep at {type_name}')
        pkg, sub, name = _split_type(type_name)
        text = _interface_text(pkg, sub, name, ext)
        if text is None:
            raise FileNotFoundError(type_name)
        if ext == '.msg':
            deps = _msg_dependencies(text, pkg)
        else:
            deps = sorted(set(_IDL_INCLUDE.findall(text)))
        result = text
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                result += '\n' + _DELIMITER + ('MSG: ' if ext == '.msg' else 'IDL: ') + dep + '\n'
                result += append(dep, depth - 1)
        return result

    return append(root, 50)


@functools.lru_cache(maxsize=None)
def message_definition(msgtype: str) -> Tuple[str, str]:
    """Full concatenated definition of ``msgtype`` as rosbag2 stores it in an MCAP schema.

    The main ``.msg`` text, then for each dependency (sorted, depth first, each once) a line of 80
    ``=``, ``MSG: pkg/Type`` and that type's text.  Files are read from
    ``<prefix>/share/<pkg>/msg/<Type>.msg`` of the ament index / ``AMENT_PREFIX_PATH``.  Falls back
    to the ``.idl`` files (``ros2idl``) when there is no ``.msg``, like rosbag2.

    Returns
    -------
    (encoding, text) : (str, str)
        encoding is ``'ros2msg'``, ``'ros2idl'`` or ``''`` (definition not found: text empty).
    """
    pkg, sub, name = _split_type(msgtype)
    try:
        return 'ros2msg', _full_text(f'{pkg}/{name}' if sub == 'msg' else msgtype, '.msg')
    except FileNotFoundError:
        pass
    try:
        root = f'{pkg}/{sub}/{name}'
        return 'ros2idl', _DELIMITER + 'IDL: ' + root + '\n' + _full_text(root, '.idl')
    except FileNotFoundError:
        return '', ''


@functools.lru_cache(maxsize=None)
def type_description_hash(msgtype: str) -> str:
    """RIHS01 hash of ``msgtype`` from the installed ``share/<pkg>/msg/<Type>.json`` ('': none)."""
    pkg, sub, name = _split_type(msgtype)
    text = _interface_text(pkg, sub, name, '.json')
    if not text:
        return ''
    try:
        full = f'{pkg}/{sub}/{name}'
        for entry in json.loads(text).get('type_hashes', []):
            if entry.get('type_name') == full:
                return str(entry.get('hash_string', ''))
    except (ValueError, AttributeError):
        pass
    return ''


def _first_field_type(text: str, pkg: str) -> Optional[str]:
    for line in text.splitlines():
        line = line.split('#', 1)[0].strip()
        if not line:
            continue
        parts = line.split()
        if len(parts) < 2 or '=' in parts[1] or (len(parts) > 2 and parts[2].startswith('=')):
            continue        # a constant
        field_type = parts[0]
        if '[' in field_type or '<' in field_type:
            return None     # an array or bounded string first: no stamp at a fixed offset
        if field_type in _PRIMITIVES:
            return field_type
        return field_type if '/' in field_type else f'{pkg}/{field_type}'
    return None


@functools.lru_cache(maxsize=None)
def _stamp_is_first(msgtype: str) -> bool:
    type_name = msgtype
    for _ in range(10):
        pkg, sub, name = _split_type(type_name)
        if f'{pkg}/{name}' in ('std_msgs/Header', 'builtin_interfaces/Time'):
            return True
        text = _interface_text(pkg, sub, name, '.msg')
        if text is None:
            return False
        first = _first_field_type(text, pkg)
        if first is None or first in _PRIMITIVES:
            return False
        type_name = first
    return False


def header_stamp_reader(msgtype: str):
    """A function ``data -> stamp_ns | None`` reading the header stamp straight from CDR bytes.

    For types whose first field is ``std_msgs/Header`` or ``builtin_interfaces/Time`` (also
    nested as a first field, e.g. ``rosgraph_msgs/Clock``), the stamp is ``int32 sec, uint32
    nanosec`` right after the 4-byte encapsulation header.  Returns None for other types.
    """
    if not _stamp_is_first(msgtype):
        return None
    unpack_le = struct.Struct('<iI').unpack_from
    unpack_be = struct.Struct('>iI').unpack_from

    def read(data: bytes) -> Optional[int]:
        if len(data) < 12 or data[0] != 0:
            return None
        if data[1] == 1:
            sec, nsec = unpack_le(data, 4)
        elif data[1] == 0:
            sec, nsec = unpack_be(data, 4)
        else:
            return None
        stamp = sec * 1_000_000_000 + nsec
        return stamp if stamp >= 0 else None

    return read


@functools.lru_cache(maxsize=None)
def get_message_class(msgtype: str):
    """The Python class of ``pkg/msg/Type`` (``rosidl_runtime_py.utilities.get_message``).

    ``rosidl_runtime_py`` is not among the PyPI wheels used here, so without it the class is
    imported from ``<pkg>.msg`` the same way.  Raises :class:`BagError` when not installed.
    """
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        get_message = None
    if get_message is not None:
        try:
            return get_message(msgtype)
        except (AttributeError, ModuleNotFoundError, ValueError):
            raise BagError(f'message type {msgtype}: not installed') from None
    pkg, sub, name = _split_type(msgtype)
    try:
        import importlib
        cls = getattr(importlib.import_module(f'{pkg}.{sub}'), name)
    except (ImportError, AttributeError):
        raise BagError(f'message type {msgtype}: not installed') from None
    if not hasattr(cls, '_TYPE_SUPPORT') and not hasattr(type(cls), '__import_type_support__'):
        raise BagError(f'message type {msgtype}: {pkg}.{sub}.{name} is not a ROS message')
    return cls


_BASIC_SIZES = {'boolean': 1, 'octet': 1, 'char': 1, 'int8': 1, 'uint8': 1, 'int16': 2,
                'uint16': 2, 'wchar': 2, 'int32': 4, 'uint32': 4, 'float': 4, 'int64': 8,
                'uint64': 8, 'double': 8}


def _align(offset: int, size: int) -> int:
    return (offset + size - 1) // size * size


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


def serialize(message) -> bytes:
    """``rclpy.serialization.serialize_message`` cut to the exact CDR length.

    With Fast DDS, ``serialize_message`` returns the *estimated* size, which for empty or short
    sequences is up to 8 bytes longer than the message, the tail uninitialized, and is not padded
    to 4 bytes; DDS itself sends the exact length padded with zeros to a multiple of 4, and strict
    readers (``rosbags``) reject the longer form.  This returns what DDS would send (checked by
    deserializing it); when the size cannot be computed the rclpy bytes are returned unchanged.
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


def _namespaced(cls):
    from rosidl_parser.definition import NamespacedType
    pkg, sub = cls.__module__.split('.')[:2]
    return NamespacedType([pkg, sub], cls.__name__)


# ------------------------------------------------------------------------------------------------
# QoS profiles in rosbag2's version-9 form

_TIME_KEYS = ('deadline', 'lifespan', 'liveliness_lease_duration')
# the "infinite" values older RMWs reported (rosbag2_storage/qos.cpp)
_FOXY_INFINITE = {(0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF), (9223372036, 854775807)}
# rmw enum values, for the integer form (metadata version <= 8)
_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_LIVELINESS = ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
               'best_available')


def _time_dict(duration_ns: int) -> Dict[str, int]:
    if duration_ns >= _INFINITE_NS:
        return {'sec': 9223372036, 'nsec': 854775807}
    return {'sec': duration_ns // 1_000_000_000, 'nsec': duration_ns % 1_000_000_000}


def qos_to_dict(profile) -> Dict[str, Any]:
    """An ``rclpy.qos.QoSProfile`` as rosbag2 (metadata version 9) serializes it."""
    def name(policy, table):
        value = int(policy)
        return table[value] if 0 <= value < len(table) else 'unknown'

    return {
        'history': name(profile.history, _HISTORY),
        'depth': int(profile.depth),
        'reliability': name(profile.reliability, _RELIABILITY),
        'durability': name(profile.durability, _DURABILITY),
        'deadline': _time_dict(profile.deadline.nanoseconds),
        'lifespan': _time_dict(profile.lifespan.nanoseconds),
        'liveliness': name(profile.liveliness, _LIVELINESS),
        'liveliness_lease_duration': _time_dict(profile.liveliness_lease_duration.nanoseconds),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def _policy_name(value, table) -> str:
    if isinstance(value, int):
        return table[value] if 0 <= value < len(table) else 'unknown'
    return str(value).lower()


def parse_qos_profiles(value) -> List[Dict[str, Any]]:
    """QoS profiles from ``metadata.yaml`` (a sequence) or from MCAP channel metadata (a string).

    Accepts both the version-9 form (enum names) and the older integer form; returns v9 mappings.
    """
    if value is None or value == '':
        return []
    if isinstance(value, str):
        try:
            value = yaml.safe_load(value)
        except yaml.YAMLError as exc:
            raise BagError(f'offered_qos_profiles is not YAML: {exc}'.splitlines()[0]) from None
    if value is None:
        return []
    if not isinstance(value, list):
        raise BagError(f'offered_qos_profiles: expected a sequence, found {type(value).__name__}')
    out = []
    for item in value:
        if not isinstance(item, dict):
            raise BagError(f'offered_qos_profiles: expected mappings, found {item!r}')
        qos = dict(item)
        qos['history'] = _policy_name(item.get('history', 'unknown'), _HISTORY)
        qos['reliability'] = _policy_name(item.get('reliability', 'unknown'), _RELIABILITY)
        qos['durability'] = _policy_name(item.get('durability', 'unknown'), _DURABILITY)
        qos['liveliness'] = _policy_name(item.get('liveliness', 'unknown'), _LIVELINESS)
        qos['depth'] = int(item.get('depth', 0))
        for key in _TIME_KEYS:
            t = item.get(key) or {'sec': 0, 'nsec': 0}
            pair = (int(t.get('sec', 0)), int(t.get('nsec', 0)))
            qos[key] = ({'sec': 9223372036, 'nsec': 854775807} if pair in _FOXY_INFINITE
                        else {'sec': pair[0], 'nsec': pair[1]})
        qos['avoid_ros_namespace_conventions'] = bool(
            item.get('avoid_ros_namespace_conventions', False))
        out.append(qos)
    return out


def dump_qos_profiles(profiles: List[Dict[str, Any]]) -> str:
    """The YAML string rosbag2 puts in the MCAP channel metadata ``offered_qos_profiles``."""
    if not profiles:
        return ''
    return yaml.safe_dump(list(profiles), default_flow_style=False, sort_keys=False)


def qos_from_dicts(profiles: List[Dict[str, Any]], depth: int = 10, keep_all: bool = False):
    """An ``rclpy.qos.QoSProfile`` to offer when replaying a topic recorded with ``profiles``.

    Reliable unless every recorded offer was best effort; transient local when any offer was
    (a reliable / transient-local publisher matches every subscriber the original one matched).
    History is not recorded by DDS (``unknown``), so it is ``keep_last(depth)`` or keep-all.
    """
    from rclpy.qos import (DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy)
    best_effort = bool(profiles) and all(p.get('reliability') == 'best_effort' for p in profiles)
    latched = any(p.get('durability') == 'transient_local' for p in profiles)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=max(1, int(depth)),
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


def is_latched(profiles: List[Dict[str, Any]]) -> bool:
    return any(p.get('durability') == 'transient_local' for p in profiles)


# ------------------------------------------------------------------------------------------------
# writer

def _library_string() -> str:
    try:
        from importlib.metadata import version
        mcap_version = version('mcap')
    except Exception:  # noqa: BLE001
        mcap_version = '?'
    return f'auv_bringup.bag (rosbag2 jazzy layout); mcap-python/{mcap_version}'


class BagWriter:
    """Write a rosbag2 (Jazzy, MCAP storage) bag folder.

    Parameters
    ----------
    path : str or Path
        The bag folder; created, or an existing empty folder.  A non-empty one is refused.
    compression : {'zstd', 'lz4', 'none'}
        MCAP chunk compression (zstd by default, like ``ros2 bag record -s mcap`` presets).
    chunk_size : int
        Bytes of messages per chunk before it is compressed and written.
    ros_distro : str
        Written to ``metadata.yaml``.

    Use as a context manager, or call :meth:`close` (idempotent).  :meth:`flush` writes the open
    chunk so that a killed writer loses only what came after the last flush.
    """

    def __init__(self, path, *, compression: str = 'zstd', chunk_size: int = 1 << 20,
                 ros_distro: str = 'jazzy'):
        from mcap.writer import CompressionType, Writer
        self.path = Path(path)
        compressions = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4,
                        'none': CompressionType.NONE, '': CompressionType.NONE}
        if compression not in compressions:
            raise BagError(f'{self.path}: compression must be zstd, lz4 or none, '
                           f'found {compression!r}')
        if self.path.exists():
            if not self.path.is_dir():
                raise BagError(f'{self.path}: exists and is not a folder; refusing to overwrite')
            if any(self.path.iterdir()):
                raise BagError(f'{self.path}: folder exists and is not empty; refusing to '
                               'overwrite (choose another output)')
        try:
            self.path.mkdir(parents=True, exist_ok=True)
            self.mcap_path = self.path / f'{self.path.name}_0.mcap'
            self._file = open(self.mcap_path, 'xb')
        except OSError as exc:
            raise BagError(f'{self.path}: cannot create bag: {exc.strerror or exc}') from None
        self._writer = Writer(self._file, chunk_size=chunk_size,
                              compression=compressions[compression])
        self._writer.start(profile='ros2', library=_library_string())
        self.ros_distro = ros_distro
        self._schemas: Dict[str, int] = {}
        self._topics: Dict[str, Dict[str, Any]] = {}      # name -> info incl. channel id
        self._channel_topic: Dict[int, Dict[str, Any]] = {}
        self._custom_data: Dict[str, str] = {}
        self._start = None
        self._end = None
        self.message_count = 0
        self.closed = False

    # -- context manager
    def __enter__(self) -> 'BagWriter':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def _check_open(self) -> None:
        if self.closed:
            raise BagError(f'{self.path}: bag is closed')

    def add_topic(self, name: str, msgtype: str, qos_profiles: Optional[List[Dict]] = None,
                  type_hash: Optional[str] = None, serialization_format: str = 'cdr') -> int:
        """Register a topic (a channel); returns its channel id.  Idempotent for the same type."""
        self._check_open()
        msgtype = normalize_type(msgtype)
        if name in self._topics:
            known = self._topics[name]
            if known['type'] != msgtype:
                raise BagError(f'{self.path}: topic {name} already recorded as {known["type"]}, '
                               f'cannot add it as {msgtype}')
            return known['channel_id']
        qos = parse_qos_profiles(qos_profiles or [])
        if type_hash is None or not str(type_hash).startswith('RIHS'):
            type_hash = type_description_hash(msgtype)
        schema_id = self._schemas.get(msgtype)
        if schema_id is None:
            encoding, text = message_definition(msgtype)
            schema_id = self._writer.register_schema(name=msgtype, encoding=encoding,
                                                     data=text.encode('utf-8'))
            self._schemas[msgtype] = schema_id
        channel_id = self._writer.register_channel(
            topic=name, message_encoding=serialization_format, schema_id=schema_id,
            metadata={'offered_qos_profiles': dump_qos_profiles(qos),
                      'topic_type_hash': type_hash})
        info = {'name': name, 'type': msgtype, 'qos': qos, 'type_hash': type_hash,
                'serialization_format': serialization_format, 'channel_id': channel_id,
                'count': 0, 'stamp': header_stamp_reader(msgtype)}
        self._topics[name] = info
        self._channel_topic[channel_id] = info
        return channel_id

    def write(self, topic: str, data, log_time_ns: int,
              publish_time_ns: Optional[int] = None) -> None:
        """Write one message: serialized CDR bytes on a registered topic, or a ROS message.

        A ROS message object is serialized (:func:`serialize`) and its topic registered on first
        use, as :meth:`write_message`.  ``publish_time_ns`` defaults to the header stamp in the
        data when the type has one, else to ``log_time_ns``.
        """
        if not isinstance(data, (bytes, bytearray, memoryview)):
            self.write_message(topic, data, log_time_ns)
            return
        info = self._topics.get(topic)
        if info is None:
            raise BagError(f'{self.path}: topic {topic} is not registered (call add_topic first)')
        self.write_channel(info['channel_id'], data, log_time_ns, publish_time_ns)

    def write_channel(self, channel_id: int, data: bytes, log_time_ns: int,
                      publish_time_ns: Optional[int] = None) -> None:
        """:meth:`write` by channel id (the recorder's fast path)."""
        if self.closed:
            raise BagError(f'{self.path}: bag is closed')
        info = self._channel_topic[channel_id]
        log_time_ns = int(log_time_ns)
        if publish_time_ns is None:
            stamp = info['stamp']
            publish_time_ns = stamp(data) if stamp is not None else None
            if publish_time_ns is None:
                publish_time_ns = log_time_ns
        info['count'] += 1
        self._writer.add_message(channel_id=channel_id, log_time=log_time_ns, data=bytes(data),
                                 publish_time=int(publish_time_ns), sequence=info['count'])
        self.message_count += 1
        if self._start is None or log_time_ns < self._start:
            self._start = log_time_ns
        if self._end is None or log_time_ns > self._end:
            self._end = log_time_ns

    def write_message(self, topic: str, message, log_time_ns: int,
                      qos_profiles: Optional[List[Dict]] = None) -> None:
        """Serialize a ROS message object and write it (registers the topic on first use)."""
        if not hasattr(type(message), 'get_fields_and_field_types'):
            raise BagError(f'{self.path}: {topic}: expected CDR bytes or a ROS message, found '
                           f'{type(message).__name__}')
        if topic not in self._topics:
            module = type(message).__module__.split('.')
            self.add_topic(topic, f'{module[0]}/{module[1]}/{type(message).__name__}',
                           qos_profiles=qos_profiles)
        self.write(topic, serialize(message), log_time_ns)

    def add_attachment(self, name: str, data, media_type: str = 'application/octet-stream',
                       create_time_ns: Optional[int] = None) -> None:
        """Store a file (scenario, parameter file, ...) in the MCAP as an attachment."""
        self._check_open()
        if isinstance(data, str):
            data = data.encode('utf-8')
        now = time.time_ns()
        self._writer.add_attachment(create_time=int(create_time_ns or now), log_time=now,
                                    name=str(name), media_type=str(media_type), data=bytes(data))

    def add_metadata(self, name: str, data: Dict[str, Any]) -> None:
        """Store a named MCAP metadata record; non-string values are stored as JSON."""
        self._check_open()
        if not name or name == 'rosbag2':
            raise BagError(f'{self.path}: metadata name {name!r} is empty or reserved')
        record = {str(k): (v if isinstance(v, str) else json.dumps(v, sort_keys=True))
                  for k, v in dict(data).items()}
        self._writer.add_metadata(name=name, data=record)

    def set_custom_data(self, key: str, value: str) -> None:
        """A ``custom_data`` entry of ``metadata.yaml`` (string to string, as rosbag2)."""
        self._custom_data[str(key)] = str(value)

    def flush(self) -> None:
        """Write the chunk in progress and flush the file (survives a SIGKILL, not power loss)."""
        if not self.closed:
            self._writer.flush()

    @property
    def topics(self) -> Dict[str, TopicInfo]:
        return {n: TopicInfo(n, t['type'], t['count'], t['qos'], t['type_hash'])
                for n, t in self._topics.items()}

    def bag_metadata(self) -> Dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping for the current content."""
        start = self._start or 0
        duration = (self._end - self._start) if self._start is not None else 0
        topics = [{
            'topic_metadata': {
                'name': t['name'],
                'type': t['type'],
                'serialization_format': t['serialization_format'],
                'offered_qos_profiles': [dict(q) for q in t['qos']],
                'type_description_hash': t['type_hash'],
            },
            'message_count': t['count'],
        } for t in self._topics.values()]
        return {
            'version': METADATA_VERSION,
            'storage_identifier': 'mcap',
            'duration': {'nanoseconds': duration},
            'starting_time': {'nanoseconds_since_epoch': start},
            'message_count': self.message_count,
            'topics_with_message_count': topics,
            'compression_format': '',
            'compression_mode': '',
            'relative_file_paths': [self.mcap_path.name],
            'files': [{
                'path': self.mcap_path.name,
                'starting_time': {'nanoseconds_since_epoch': start},
                'duration': {'nanoseconds': duration},
                'message_count': self.message_count,
            }],
            'custom_data': dict(self._custom_data),
            'ros_distro': self.ros_distro,
        }

    def close(self) -> Dict[str, Any]:
        """Finish the MCAP (summary, indexes, footer) and write ``metadata.yaml``.

        Returns a small summary: path, messages, topics, duration_s, size_bytes.
        """
        if not self.closed:
            self.closed = True
            info = self.bag_metadata()
            try:
                self._writer.add_metadata(
                    'rosbag2', {'serialized_metadata': yaml.safe_dump(info, sort_keys=False)})
                self._writer.finish()
            finally:
                self._file.close()
            text = yaml.safe_dump({'rosbag2_bagfile_information': info}, sort_keys=False,
                                  default_flow_style=False)
            tmp = self.path / 'metadata.yaml.tmp'
            tmp.write_text(text, encoding='utf-8')
            os.replace(tmp, self.path / 'metadata.yaml')
        duration = ((self._end - self._start) / 1e9) if self._start is not None else 0.0
        return {'path': str(self.path), 'messages': self.message_count,
                'topics': len(self._topics), 'duration_s': duration,
                'size_bytes': self.mcap_path.stat().st_size if self.mcap_path.exists() else 0}


# ------------------------------------------------------------------------------------------------
# reader

def _check_mcap(path: Path) -> Optional[str]:
    """None when ``path`` is a complete MCAP file, else what is wrong.  Raises for non-MCAP."""
    try:
        size = path.stat().st_size
        with open(path, 'rb') as f:
            head = f.read(len(MCAP_MAGIC))
            if head != MCAP_MAGIC:
                what = 'empty file' if not head else f'starts with {head[:8]!r}'
                raise BagError(f'{path}: not a bag: expected an MCAP file (magic '
                               f'{MCAP_MAGIC!r}) or a rosbag2 folder, found {what}')
            if size < 2 * len(MCAP_MAGIC) + _FOOTER_SIZE:
                return f'file is {size} bytes, too short for a footer'
            f.seek(-len(MCAP_MAGIC), io.SEEK_END)
            if f.read(len(MCAP_MAGIC)) != MCAP_MAGIC:
                return 'no footer/closing magic at the end'
    except OSError as exc:
        raise BagError(f'{path}: cannot read: {exc.strerror or exc}') from None
    try:
        from mcap.reader import make_reader
        with open(path, 'rb') as f:
            make_reader(f).get_summary()
    except Exception as exc:  # noqa: BLE001 - any parse failure means corrupt
        return f'summary unreadable ({type(exc).__name__}: {str(exc).splitlines()[0][:80]})'
    return None


class _McapFile:
    """What we know about one MCAP file of a bag."""

    def __init__(self, path: Path, recover: bool):
        self.path = path
        self.problem = _check_mcap(path)
        self.linear = self.problem is not None
        if self.linear and not recover:
            raise BagError(
                f'{path}: truncated or corrupt MCAP ({self.problem}); its writer did not finish '
                'it (killed?). BagReader(path, recover=True) or player --recover reads the '
                'complete chunks without the index')
        self.channels: Dict[int, Any] = {}
        self.schemas: Dict[int, Any] = {}
        self.counts: Dict[int, int] = {}
        self.metadata: Dict[str, Dict[str, str]] = {}
        self.attachments: List[Attachment] = []
        self.start = None
        self.end = None
        self.recovered_messages = 0
        self.scan_error = None
        if self.linear:
            self._scan()
        else:
            self._summary()

    def _summary(self) -> None:
        from mcap.reader import make_reader
        with open(self.path, 'rb') as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if summary is None:        # valid, but written without summary: scan it
                self.linear = True
            else:
                self.channels = dict(summary.channels)
                self.schemas = dict(summary.schemas)
                stats = summary.statistics
                if stats is not None:
                    self.counts = dict(stats.channel_message_counts)
                    if stats.message_count:
                        self.start, self.end = stats.message_start_time, stats.message_end_time
                else:
                    self.linear = True
                for record in reader.iter_metadata():
                    self.metadata[record.name] = dict(record.metadata)
                for a in reader.iter_attachments():
                    self.attachments.append(
                        Attachment(a.name, a.media_type, bytes(a.data), a.log_time, a.create_time))
        if self.linear:
            self._scan()

    def _scan(self) -> None:
        """Read linearly (no index), stopping at the first incomplete record."""
        from mcap.records import Attachment as A, Channel, Message, Metadata, Schema
        from mcap.stream_reader import StreamReader
        self.counts = {}
        self.start = self.end = None
        with open(self.path, 'rb') as f:
            try:
                for record in StreamReader(f, skip_magic=False).records:
                    if isinstance(record, Message):
                        self.counts[record.channel_id] = self.counts.get(record.channel_id, 0) + 1
                        t = record.log_time
                        self.start = t if self.start is None else min(self.start, t)
                        self.end = t if self.end is None else max(self.end, t)
                        self.recovered_messages += 1
                    elif isinstance(record, Channel):
                        self.channels[record.id] = record
                    elif isinstance(record, Schema):
                        self.schemas[record.id] = record
                    elif isinstance(record, Metadata):
                        self.metadata[record.name] = dict(record.metadata)
                    elif isinstance(record, A):
                        self.attachments.append(Attachment(record.name, record.media_type,
                                                           bytes(record.data), record.log_time,
                                                           record.create_time))
            except Exception:  # noqa: BLE001 - truncation ends the readable part
                size = self.path.stat().st_size
                self.scan_error = (f'an incomplete record near byte {f.tell()} of {size}; the '
                                   'messages of the chunk being written when it stopped are lost')

    def iter_raw(self, topics: Optional[set], start_ns: Optional[int], end_ns: Optional[int]):
        """(log_time, publish_time, channel, data) in log-time order (file order when linear)."""
        if not self.linear:
            from mcap.reader import make_reader
            with open(self.path, 'rb') as f:
                reader = make_reader(f)
                for _, channel, msg in reader.iter_messages(
                        topics=sorted(topics) if topics is not None else None,
                        start_time=start_ns, end_time=end_ns, log_time_order=True):
                    yield msg.log_time, msg.publish_time, channel, msg.data
            return
        from mcap.records import Channel, Message
        from mcap.stream_reader import StreamReader
        channels = {}
        with open(self.path, 'rb') as f:
            try:
                for record in StreamReader(f, skip_magic=False).records:
                    if isinstance(record, Channel):
                        channels[record.id] = record
                    elif isinstance(record, Message):
                        channel = channels.get(record.channel_id) or self.channels.get(
                            record.channel_id)
                        if channel is None or (topics is not None and channel.topic not in topics):
                            continue
                        if start_ns is not None and record.log_time < start_ns:
                            continue
                        if end_ns is not None and record.log_time >= end_ns:
                            continue
                        yield record.log_time, record.publish_time, channel, record.data
            except Exception:  # noqa: BLE001 - the truncated tail, reported in __init__
                return


class BagReader:
    """Read a bag written by :class:`BagWriter` or by ``ros2 bag record -s mcap``.

    Parameters
    ----------
    path : str or Path
        The bag folder (with ``metadata.yaml``), its ``metadata.yaml``, or one ``.mcap`` file.
    recover : bool
        Read a bag whose writer was killed (no ``metadata.yaml``, MCAP without summary) linearly,
        up to the last complete chunk.  ``.recovered`` is then True and ``.warnings`` says what
        was missing.  Without it such a bag raises :class:`BagError`.

    Raises
    ------
    BagError
        one line naming the path: not found, not a bag, truncated/corrupt, unsupported storage.
    """

    def __init__(self, path, *, recover: bool = False):
        self.path = Path(path)
        self.recovered = False
        self.warnings: List[str] = []
        self._info: Optional[Dict[str, Any]] = None
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag (path not found)')
        folder = None
        if self.path.is_dir():
            folder = self.path
        elif self.path.name == 'metadata.yaml':
            folder = self.path.parent
        if folder is not None:
            files = self._from_folder(folder, recover)
        else:
            files = [self.path]
        self._files = [_McapFile(p, recover) for p in files]
        for f in self._files:
            if f.problem is not None:
                self.recovered = True
                self.warnings.append(
                    f'{f.path}: {f.problem}; recovered {f.recovered_messages} messages by a '
                    'linear read' + (f', stopped at {f.scan_error}' if f.scan_error else ''))
        if self._info is None:
            self._info = self._info_from_files()
        self._topics = self._topic_table()
        self._classes: Dict[str, Any] = {}

    # -- opening
    def _from_folder(self, folder: Path, recover: bool) -> List[Path]:
        meta = folder / 'metadata.yaml'
        mcaps = sorted(folder.glob('*.mcap'))
        if not meta.exists():
            if not mcaps:
                raise BagError(f'{folder}: not a bag (no metadata.yaml and no .mcap file)')
            if not recover:
                problems = [p for p in mcaps if _check_mcap(p) is not None]
                state = (f'{problems[0].name} is truncated' if problems
                         else 'the MCAP file looks complete')
                raise BagError(
                    f'{folder}: no metadata.yaml ({state}: the recorder did not close the bag, '
                    'killed?); BagReader(path, recover=True) or player --recover reads what '
                    'is complete')
            self.warnings.append(f'{folder}: no metadata.yaml; topics taken from the MCAP file')
            return mcaps
        try:
            doc = yaml.safe_load(meta.read_text(encoding='utf-8'))
        except (OSError, yaml.YAMLError) as exc:
            raise BagError(f'{meta}: unreadable metadata.yaml ({str(exc).splitlines()[0]})') \
                from None
        info = doc.get('rosbag2_bagfile_information') if isinstance(doc, dict) else None
        if not isinstance(info, dict):
            raise BagError(f'{meta}: not a rosbag2 metadata file (expected key '
                           'rosbag2_bagfile_information)')
        storage = info.get('storage_identifier')
        if storage != 'mcap':
            raise BagError(f'{meta}: storage_identifier {storage!r} is not supported '
                           '(expected mcap)')
        if info.get('compression_mode'):
            raise BagError(f'{meta}: compression_mode {info["compression_mode"]!r} is not '
                           'supported (expected none; MCAP chunk compression is)')
        rel = info.get('relative_file_paths') or []
        if not rel:
            raise BagError(f'{meta}: relative_file_paths is empty')
        paths = [folder / r for r in rel]
        missing = [p.name for p in paths if not p.exists()]
        if missing:
            raise BagError(f'{folder}: metadata.yaml lists {missing[0]}, which does not exist')
        self._info = info
        return paths

    def _info_from_files(self) -> Dict[str, Any]:
        for f in self._files:
            text = f.metadata.get('rosbag2', {}).get('serialized_metadata')
            if text and not self.recovered:
                try:
                    info = yaml.safe_load(text)
                    if isinstance(info, dict):
                        return info
                except yaml.YAMLError:
                    pass
        return {}

    def _topic_table(self) -> Dict[str, TopicInfo]:
        topics: Dict[str, TopicInfo] = {}
        counts: Dict[str, int] = {}
        for f in self._files:
            for cid, channel in f.channels.items():
                schema = f.schemas.get(channel.schema_id)
                msgtype = schema.name if schema is not None else ''
                counts[channel.topic] = counts.get(channel.topic, 0) + f.counts.get(cid, 0)
                if channel.topic not in topics:
                    topics[channel.topic] = TopicInfo(
                        channel.topic, msgtype, 0,
                        parse_qos_profiles(channel.metadata.get('offered_qos_profiles', '')),
                        channel.metadata.get('topic_type_hash', ''))
        # metadata.yaml wins for type and QoS (it is what rosbag2 reads)
        for entry in (self._info or {}).get('topics_with_message_count') or []:
            meta = entry.get('topic_metadata', {})
            name = meta.get('name')
            if not name:
                continue
            old = topics.get(name)
            topics[name] = TopicInfo(
                name, meta.get('type') or (old.type if old else ''), 0,
                parse_qos_profiles(meta.get('offered_qos_profiles')) or (old.qos if old else []),
                meta.get('type_description_hash') or (old.type_hash if old else ''))
            counts.setdefault(name, int(entry.get('message_count', 0)))
        return {n: t._replace(count=counts.get(n, 0)) for n, t in topics.items()}

    # -- files are opened per call, so there is nothing to release; kept for with-statements
    def close(self) -> None:
        """Nothing to release (files are opened per call); for symmetry with BagWriter."""

    def __enter__(self) -> 'BagReader':
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    # -- queries
    def topics(self) -> Dict[str, TopicInfo]:
        """Topic name -> :class:`TopicInfo` (type, count, offered QoS, type hash)."""
        return dict(self._topics)

    @property
    def message_count(self) -> int:
        return sum(t.count for t in self._topics.values())

    @property
    def start_time_ns(self) -> int:
        starts = [f.start for f in self._files if f.start is not None]
        return min(starts) if starts else 0

    @property
    def end_time_ns(self) -> int:
        ends = [f.end for f in self._files if f.end is not None]
        return max(ends) if ends else 0

    @property
    def duration_ns(self) -> int:
        return self.end_time_ns - self.start_time_ns

    @property
    def files(self) -> List[Path]:
        return [f.path for f in self._files]

    def bag_metadata(self) -> Dict[str, Any]:
        """The ``rosbag2_bagfile_information`` mapping (from metadata.yaml or the MCAP)."""
        return dict(self._info or {})

    def metadata(self) -> Dict[str, Dict[str, str]]:
        """MCAP metadata records: name -> {key: value} (rosbag2's own record excluded)."""
        out: Dict[str, Dict[str, str]] = {}
        for f in self._files:
            for name, data in f.metadata.items():
                if name != 'rosbag2':
                    out[name] = dict(data)
        return out

    def attachments(self) -> List[Attachment]:
        """MCAP attachments (name, media_type, data, log_time_ns, create_time_ns)."""
        return [a for f in self._files for a in f.attachments]

    def _check_topics(self, topics) -> Optional[set]:
        if topics is None:
            return None
        if isinstance(topics, str):
            topics = [topics]
        wanted = set(topics)
        unknown = sorted(wanted - set(self._topics))
        if unknown:
            raise BagError(f'{self.path}: no such topic {unknown[0]!r} in the bag (topics: '
                           f'{", ".join(sorted(self._topics)) or "none"})')
        return wanted

    def raw_messages(self, topics: Optional[Iterable[str]] = None,
                     start_ns: Optional[int] = None,
                     end_ns: Optional[int] = None) -> Iterator[RawMessage]:
        """Serialized messages in log-time order, optionally for some topics / [start, end)."""
        wanted = self._check_topics(topics)
        types = {n: t.type for n, t in self._topics.items()}
        streams = [f.iter_raw(wanted, start_ns, end_ns) for f in self._files]
        merged = streams[0] if len(streams) == 1 else heapq.merge(*streams, key=lambda m: m[0])
        for log_time, publish_time, channel, data in merged:
            yield RawMessage(channel.topic, types.get(channel.topic, ''), log_time, publish_time,
                             bytes(data))

    def message_class(self, msgtype: str):
        """The installed Python class of ``msgtype``, or None when it is not installed."""
        if msgtype not in self._classes:
            try:
                self._classes[msgtype] = get_message_class(msgtype)
            except BagError:
                self._classes[msgtype] = None
        return self._classes[msgtype]

    def messages(self, topics: Optional[Iterable[str]] = None, start_ns: Optional[int] = None,
                 end_ns: Optional[int] = None) -> Iterator[BagMessage]:
        """``(topic, msgtype, log_time_ns, message)`` deserialized with rclpy.

        Types that are not installed are decoded from the schema stored in the bag
        (``mcap_ros2``), giving plain attribute objects instead of ROS message classes.
        """
        from rclpy.serialization import deserialize_message
        dynamic: Dict[str, Any] = {}
        for raw in self.raw_messages(topics, start_ns, end_ns):
            cls = self.message_class(raw.msgtype)
            try:
                if cls is not None:
                    msg = deserialize_message(raw.data, cls)
                else:
                    decoder = dynamic.get(raw.topic) or self._dynamic_decoder(raw.topic)
                    dynamic[raw.topic] = decoder
                    msg = decoder(raw.data)
            except BagError:
                raise
            except Exception as exc:  # noqa: BLE001
                raise BagError(f'{self.path}: cannot deserialize a {raw.msgtype} message on '
                               f'{raw.topic} ({type(exc).__name__})') from None
            yield BagMessage(raw.topic, raw.msgtype, raw.log_time_ns, msg)

    def _dynamic_decoder(self, topic: str):
        from mcap_ros2.decoder import DecoderFactory
        for f in self._files:
            for channel in f.channels.values():
                if channel.topic == topic:
                    schema = f.schemas.get(channel.schema_id)
                    decoder = DecoderFactory().decoder_for(channel.message_encoding, schema)
                    if decoder is not None:
                        return decoder
        raise BagError(f'{self.path}: type of {topic} is not installed and the bag has no '
                       'usable schema for it')


def rewrite_bag(src, dst, *, recover: bool = True, compression: str = 'zstd') -> Dict[str, Any]:
    """Copy ``src`` (e.g. a bag whose recorder was killed) into a new, complete bag ``dst``.

    Topics, QoS, attachments and metadata records are carried over; returns the new bag's summary.
    """
    reader = BagReader(src, recover=recover)
    with BagWriter(dst, compression=compression) as writer:
        for name, topic in reader.topics().items():
            writer.add_topic(name, topic.type, topic.qos, topic.type_hash)
        for a in reader.attachments():
            writer.add_attachment(a.name, a.data, a.media_type, a.create_time_ns)
        for name, data in reader.metadata().items():
            writer.add_metadata(name, data)
        for key, value in (reader.bag_metadata().get('custom_data') or {}).items():
            writer.set_custom_data(key, value)
        if reader.recovered:
            writer.set_custom_data('auv_bringup.recovered_from', str(Path(src)))
        for m in reader.raw_messages():
            writer.write(m.topic, m.data, m.log_time_ns, m.publish_time_ns)
        return writer.close()
