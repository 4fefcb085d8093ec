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
Write rosbag2-shaped bags: a folder with ``metadata.yaml`` and one MCAP file, on ``mcap``.

Layout (what ``ros2 bag record -s mcap`` writes on Jazzy)::

    <bag>/metadata.yaml      rosbag2_bagfile_information, version 9 (auv_bag.metadata)
    <bag>/<bag>_0.mcap       profile ros2, channels cdr, schemas ros2msg ``pkg/msg/Type``

Why the ``mcap`` Writer and our own ``metadata.yaml`` rather than ``rosbags.rosbag2.Writer``
(``rosbags`` 0.11 is used in the tests as an independent reader of what we write):

* its layout differs from rosbag2's: the file is ``<bag>/<bag>.mcap`` (rosbag2: ``<bag>_0.mcap``)
  and ``ros_distro`` is hard-wired to ``rosbags`` (we need ``jazzy``);
* its MCAP writer has no attachments and no metadata records besides ``rosbag2``, and writes
  ``publish_time = log_time``; we store the run's configuration (scenario file, vehicle
  parameters, ``run.json``, seed, ``git describe``) as MCAP attachments and metadata records,
  and the recorder gives ``publish_time`` the DDS source timestamp, as rosbag2 does;
* crash safety: ``mcap.writer.Writer.flush()`` closes the open chunk and hands it to the OS, so
  the recorder calls it once a second and a SIGKILL loses at most that second; ``rosbags`` keeps
  up to 1 MiB of messages in memory with no way to flush them;
* it needs a typestore or the definition plus RIHS01 hash per topic; we read the definitions from
  the installed ``share/<pkg>/msg/*.msg`` (exactly as ``rosbag2_storage_mcap`` does,
  :mod:`auv_bag.schema`) and take the hash from the live publisher (or the installed ``.json``);
* the ``mcap`` Writer gives CRCs, chunk + message + attachment + metadata indexes, statistics and
  summary offsets by default, and zstd/lz4 chunk compression.

Compression: off by default, as rosbag2's.  ``compression='zstd'`` compresses each chunk with
zstd at the level of ``compression_preset`` (:data:`ZSTD_LEVELS`, the levels of the mcap C++
library that ``rosbag2_storage_mcap``'s ``zstd_fast`` / ``zstd_small`` presets use);
``'lz4'`` uses lz4's default.  A chunk is compressed when it is full or flushed.

Pure module: rclpy is imported only to serialize message objects (:meth:`write_message`).
"""

from __future__ import annotations

import json
from pathlib import Path
import threading
import time
from typing import Any, Dict, List, Optional

from auv_bag.base import BagError, ROSBAG2_RECORD, TopicInfo
from auv_bag.metadata import bag_information, serialized_metadata, write_metadata
from auv_bag.qos import dump_qos_profiles, parse_qos_profiles
from auv_bag.schema import message_definition, normalize_type, type_description_hash
from auv_bag.serialize import message_type_name, serialize

__all__ = ['BagWriter', 'COMPRESSIONS', 'ZSTD_LEVELS']

COMPRESSIONS = ('none', 'zstd', 'lz4')
# preset -> zstd level, as mcap's C++ CompressionLevel (Fastest .. Slowest)
ZSTD_LEVELS = {'fastest': -5, 'fast': -3, 'default': 3, 'slow': 5, 'slowest': 19}
_MCAP_ZSTD_LEVEL = 3            # what mcap-python's Writer uses (zstandard.compress default)


class _ZstdAtLevel:
    """
    Stands in for ``zstandard`` inside ``mcap.writer``.

    mcap-python's Writer compresses every chunk with ``zstandard.compress(data)`` (level 3, no
    option).  This proxy compresses at the level of the :class:`BagWriter` that is writing
    (a thread-local set around each call into its Writer), level 3 for any other writer.
    """

    def __init__(self, module):
        self._module = module
        self.current = threading.local()

    def compress(self, data, level=None):
        if level is None:
            level = getattr(self.current, 'level', _MCAP_ZSTD_LEVEL)
        return self._module.compress(data, level)

    def __getattr__(self, name):
        return getattr(self._module, name)


def _zstd_proxy() -> _ZstdAtLevel:
    import mcap.writer
    if not isinstance(mcap.writer.zstandard, _ZstdAtLevel):
        mcap.writer.zstandard = _ZstdAtLevel(mcap.writer.zstandard)
    return mcap.writer.zstandard


def _library_string() -> str:
    try:
        from importlib.metadata import version
        mcap_version = version('mcap')
    except Exception:  # noqa: BLE001
        mcap_version = '?'
    return f'auv_bag (rosbag2 jazzy layout); mcap-python/{mcap_version}'


def _check_compression(path: Path, compression: str, preset: str) -> None:
    if compression not in COMPRESSIONS + ('',):
        raise BagError(f'{path}: compression must be zstd, lz4 or none, found {compression!r}')
    if preset not in ZSTD_LEVELS:
        raise BagError(f'{path}: compression_preset must be one of '
                       f'{", ".join(ZSTD_LEVELS)}, found {preset!r}')
    if preset != 'default' and compression != 'zstd':
        raise BagError(f'{path}: compression_preset {preset!r} needs compression zstd, found '
                       f'{compression or "none"!r}')


def _create_folder(path: Path):
    """Create the bag folder (or take an empty one) and open ``<name>_0.mcap``."""
    if path.exists():
        if not path.is_dir():
            raise BagError(f'{path}: exists and is not a folder; refusing to overwrite')
        if any(path.iterdir()):
            raise BagError(f'{path}: folder exists and is not empty; refusing to '
                           'overwrite (choose another output)')
    try:
        path.mkdir(parents=True, exist_ok=True)
        mcap_path = path / f'{path.name}_0.mcap'
        return mcap_path, open(mcap_path, 'xb')
    except OSError as exc:
        raise BagError(f'{path}: cannot create bag: {exc.strerror or exc}') from None


class BagWriter:
    """
    Write a rosbag2 (Jazzy, MCAP storage) bag folder.

    Parameters
    ----------
    path : str or Path
        The bag folder; created, or an existing empty folder.  A non-empty one is refused.
    compression : {'none', 'zstd', 'lz4'}
        MCAP chunk compression; none by default, as rosbag2.
    compression_preset : {'fastest', 'fast', 'default', 'slow', 'slowest'}
        zstd level (:data:`ZSTD_LEVELS`); only with ``compression='zstd'``.
    chunk_size : int
        Bytes of messages per chunk before it is (compressed and) written.
    ros_distro : str
        Written to ``metadata.yaml``.

    Use as a context manager, or call :meth:`close` (idempotent).  :meth:`flush` writes the open
    chunk so that a killed writer loses only what came after the last flush.

    """

    def __init__(self, path, *, compression: str = 'none', compression_preset: str = 'default',
                 chunk_size: int = 1 << 20, ros_distro: str = 'jazzy'):
        from mcap.writer import CompressionType, Writer
        self.path = Path(path)
        _check_compression(self.path, compression, compression_preset)
        self.mcap_path, self._file = _create_folder(self.path)
        kind = {'zstd': CompressionType.ZSTD, 'lz4': CompressionType.LZ4}.get(
            compression, CompressionType.NONE)
        self.compression = compression or 'none'
        self.compression_preset = compression_preset
        self._zstd = None
        if compression == 'zstd' and ZSTD_LEVELS[compression_preset] != _MCAP_ZSTD_LEVEL:
            self._zstd = _zstd_proxy()
        self._writer = Writer(self._file, chunk_size=chunk_size, compression=kind)
        self._writer.start(profile='ros2', library=_library_string())
        self.ros_distro = ros_distro
        self._schemas: Dict[str, int] = {}
        self._topics: Dict[str, Dict[str, Any]] = {}      # name -> info incl. channel id
        self._channel_topic: Dict[int, Dict[str, Any]] = {}
        self._custom_data: Dict[str, str] = {}
        self._start = self._end = None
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

    def _call(self, method, *args, **kwargs):
        """Call into the mcap Writer (it may compress a chunk) at this bag's zstd level."""
        if self._zstd is None:
            return method(*args, **kwargs)
        self._zstd.current.level = ZSTD_LEVELS[self.compression_preset]
        try:
            return method(*args, **kwargs)
        finally:
            self._zstd.current.level = _MCAP_ZSTD_LEVEL

    def _schema_id(self, msgtype: str) -> int:
        schema_id = self._schemas.get(msgtype)
        if schema_id is None:
            encoding, text = message_definition(msgtype)
            schema_id = self._writer.register_schema(name=msgtype, encoding=encoding,
                                                     data=text.encode('utf-8'))
            self._schemas[msgtype] = schema_id
        return schema_id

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
        channel_id = self._writer.register_channel(
            topic=name, message_encoding=serialization_format,
            schema_id=self._schema_id(msgtype),
            metadata={'offered_qos_profiles': dump_qos_profiles(qos),
                      'topic_type_hash': type_hash})
        info = {'name': name, 'type': msgtype, 'qos': qos, 'type_hash': type_hash,
                'serialization_format': serialization_format, 'channel_id': channel_id,
                'count': 0}
        self._topics[name] = info
        self._channel_topic[channel_id] = info
        return channel_id

    def write(self, topic: str, data, log_time_ns: int,
              publish_time_ns: Optional[int] = None) -> None:
        """
        Write one message: serialized CDR bytes on a registered topic, or a ROS message.

        A ROS message object is serialized (:func:`auv_bag.serialize.serialize`) and its topic
        registered on first use, as :meth:`write_message`.  ``publish_time_ns`` (when it was
        sent; the recorder passes the DDS source timestamp) defaults to ``log_time_ns``.
        """
        if not isinstance(data, (bytes, bytearray, memoryview)):
            self.write_message(topic, data, log_time_ns, publish_time_ns=publish_time_ns)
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
        info['count'] += 1
        self._call(self._writer.add_message,
                   channel_id=channel_id, log_time=log_time_ns, data=bytes(data),
                   publish_time=log_time_ns if publish_time_ns is None else int(publish_time_ns),
                   sequence=info['count'])
        self.message_count += 1
        if self._start is None or log_time_ns < self._start:
            self._start = log_time_ns
        if self._end is None or log_time_ns > self._end:
            self._end = log_time_ns

    def write_message(self, topic: str, message, log_time_ns: int,
                      qos_profiles: Optional[List[Dict]] = None,
                      publish_time_ns: Optional[int] = None) -> None:
        """Serialize a ROS message object and write it (registers the topic on first use)."""
        if not hasattr(type(message), 'get_fields_and_field_types'):
            raise BagError(f'{self.path}: {topic}: expected CDR bytes or a ROS message, found '
                           f'{type(message).__name__}')
        if topic not in self._topics:
            self.add_topic(topic, message_type_name(message), qos_profiles=qos_profiles)
        self.write(topic, serialize(message), log_time_ns, publish_time_ns)

    def add_attachment(self, name: str, data, media_type: str = 'application/octet-stream',
                       create_time_ns: Optional[int] = None) -> None:
        """Store a file (scenario, parameter file, ...) in the MCAP as an attachment."""
        self._check_open()
        if isinstance(data, str):
            data = data.encode('utf-8')
        now = time.time_ns()
        self._call(self._writer.add_attachment, create_time=int(create_time_ns or now),
                   log_time=now, name=str(name), media_type=str(media_type), data=bytes(data))

    def add_metadata(self, name: str, data: Dict[str, Any]) -> None:
        """Store a named MCAP metadata record; non-string values are stored as JSON."""
        self._check_open()
        if not name or name == ROSBAG2_RECORD:
            raise BagError(f'{self.path}: metadata name {name!r} is empty or reserved')
        record = {str(k): (v if isinstance(v, str) else json.dumps(v, sort_keys=True))
                  for k, v in dict(data).items()}
        self._call(self._writer.add_metadata, name=name, data=record)

    def set_custom_data(self, key: str, value: str) -> None:
        """Return a ``custom_data`` entry of ``metadata.yaml`` (string to string, as rosbag2)."""
        self._custom_data[str(key)] = str(value)

    def flush(self) -> None:
        """Write the chunk in progress and flush the file (survives a SIGKILL, not power loss)."""
        if not self.closed:
            self._call(self._writer.flush)

    @property
    def topics(self) -> Dict[str, TopicInfo]:
        return {n: TopicInfo(n, t['type'], t['count'], t['qos'], t['type_hash'],
                             t['serialization_format'])
                for n, t in self._topics.items()}

    def bag_metadata(self) -> Dict[str, Any]:
        """Return the ``rosbag2_bagfile_information`` mapping for the current content."""
        return bag_information(self._topics.values(), self.mcap_path.name, self.message_count,
                               self._start, self._end, self._custom_data, self.ros_distro)

    def close(self) -> Dict[str, Any]:
        """
        Finish the MCAP (summary, indexes, footer) and write ``metadata.yaml``.

        Returns a small summary: path, messages, topics, duration_s, size_bytes.
        """
        if not self.closed:
            self.closed = True
            info = self.bag_metadata()
            try:
                self._writer.add_metadata(ROSBAG2_RECORD,
                                          {'serialized_metadata': serialized_metadata(info)})
                self._call(self._writer.finish)
            finally:
                self._file.close()
            write_metadata(self.path, info)
        duration = ((self._end - self._start) / 1e9) if self._start is not None else 0.0
        return {'path': str(self.path), 'messages': self.message_count,
                'topics': len(self._topics), 'duration_s': duration,
                'size_bytes': self.mcap_path.stat().st_size if self.mcap_path.exists() else 0}
