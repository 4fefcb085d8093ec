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
Read a bag written by :class:`auv_bag.writer.BagWriter` or by ``ros2 bag record -s mcap``.

Crash behaviour: a bag whose writer was killed has no ``metadata.yaml`` and an MCAP file without
summary and footer.  :class:`BagReader` refuses it with a one-line :class:`BagError` that says so;
``BagReader(path, recover=True)`` (``--recover`` of ``play`` and ``info``) reads every complete
chunk linearly without the index, sets ``.recovered`` and lists what was lost in ``.warnings``;
:func:`auv_bag.rewrite.rewrite_bag` turns such a bag into a valid, indexed one.

Corrupt chunks: every chunk is CRC-checked as it is read (``validate_crcs``, on by default);
a chunk that fails the check, does not decompress or does not parse is skipped, not read as
data, and listed in :attr:`BagReader.corrupt_chunks` (with the messages its index says it
held: :attr:`BagReader.lost_messages`); :meth:`BagReader.check_chunks` reads every chunk
once to find them all up front (``info`` does).

Pure module: rclpy and mcap_ros2 are imported only by :meth:`BagReader.messages`.
"""

from __future__ import annotations

import heapq
from pathlib import Path
from typing import Any, Dict, Iterable, Iterator, List, Optional

from auv_bag.base import (
    Attachment, BagError, BagMessage, load_yaml, RawMessage, ROSBAG2_RECORD, TopicInfo)
from auv_bag.mcapfile import check_mcap, CorruptChunk, McapFile
from auv_bag.metadata import FILE_NAME, read_metadata
from auv_bag.qos import parse_qos_profiles
from auv_bag.schema import get_message_class
import yaml

__all__ = ['BagReader']


def _unfinished_folder(folder: Path, recover: bool, warnings: List[str]) -> List[Path]:
    """Return the MCAP files of a folder with no metadata.yaml (a killed writer), if recovering."""
    mcaps = sorted(folder.glob('*.mcap'))
    if not mcaps:
        raise BagError(f'{folder}: not a bag (no metadata.yaml and no .mcap file)')
    if not recover:
        problems = [p for p in mcaps if check_mcap(p) is not None]
        state = (f'{problems[0].name} is truncated' if problems
                 else 'the MCAP file looks complete')
        raise BagError(
            f'{folder}: no metadata.yaml ({state}: the recorder did not close the bag, '
            'killed?); BagReader(path, recover=True) or --recover reads what is complete')
    warnings.append(f'{folder}: no metadata.yaml; topics taken from the MCAP file')
    return mcaps


class BagReader:
    """
    A rosbag2 (MCAP storage) bag: its topics, attachments, metadata and messages.

    Parameters
    ----------
    path : str or Path
        The bag folder (with ``metadata.yaml``), its ``metadata.yaml``, or one ``.mcap`` file.
    recover : bool
        Read a bag whose writer was killed (no ``metadata.yaml``, MCAP without summary) linearly,
        up to the last complete chunk.  ``.recovered`` is then True and ``.warnings`` says what
        was missing.  Without it such a bag raises :class:`BagError`.
    validate_crcs : bool
        Check each chunk's CRC when it is read (default); a mismatch skips the chunk
        (:attr:`corrupt_chunks`).  False reads a chunk without checking it.

    Raises
    ------
    BagError
        one line naming the path: not found, not a bag, truncated/corrupt, unsupported storage.

    """

    def __init__(self, path, *, recover: bool = False, validate_crcs: bool = True):
        self.path = Path(path)
        self.recovered = False
        self.warnings: List[str] = []
        self._info: Optional[Dict[str, Any]] = None
        if not self.path.exists():
            raise BagError(f'{self.path}: no such bag (path not found)')
        self._files = [McapFile(p, recover, validate_crcs) for p in self._file_paths(recover)]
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
    def _file_paths(self, recover: bool) -> List[Path]:
        folder = None
        if self.path.is_dir():
            folder = self.path
        elif self.path.name == FILE_NAME:
            folder = self.path.parent
        if folder is None:
            return [self.path]
        if not (folder / FILE_NAME).exists():
            return _unfinished_folder(folder, recover, self.warnings)
        self._info, paths = read_metadata(folder)
        return paths

    def _info_from_files(self) -> Dict[str, Any]:
        """Return the ``rosbag2`` record of the MCAP file (a lone ``.mcap``), if readable."""
        for f in self._files:
            text = f.metadata.get(ROSBAG2_RECORD, {}).get('serialized_metadata')
            if text and not self.recovered:
                try:
                    info = load_yaml(text)
                    if isinstance(info, dict):
                        return info
                except yaml.YAMLError:
                    pass
        return {}

    def _topics_from_files(self) -> tuple[Dict[str, TopicInfo], Dict[str, int]]:
        topics: Dict[str, TopicInfo] = {}
        counts: Dict[str, int] = {}
        for f in self._files:
            for cid, channel in f.channels.items():
                schema = f.schemas.get(channel.schema_id)
                counts[channel.topic] = counts.get(channel.topic, 0) + f.counts.get(cid, 0)
                if channel.topic not in topics:
                    topics[channel.topic] = TopicInfo(
                        channel.topic, schema.name if schema is not None else '', 0,
                        parse_qos_profiles(channel.metadata.get('offered_qos_profiles', '')),
                        channel.metadata.get('topic_type_hash', ''), channel.message_encoding)
        return topics, counts

    def _topic_table(self) -> Dict[str, TopicInfo]:
        topics, counts = self._topics_from_files()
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
                meta.get('type_description_hash') or (old.type_hash if old else ''),
                meta.get('serialization_format') or (old.serialization_format if old
                                                     else 'cdr'))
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
        """Topic name -> :class:`TopicInfo` (type, count, offered QoS, type hash, format)."""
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

    @property
    def mcap_files(self) -> List[McapFile]:
        """Return the :class:`~auv_bag.mcapfile.McapFile` of each file (size, compression, lib)."""
        return list(self._files)

    @property
    def corrupt_chunks(self) -> List[CorruptChunk]:
        """Return the chunks skipped as corrupt so far (all of them after check_chunks)."""
        return [c for f in self._files for c in f.corrupt.values()]

    @property
    def lost_messages(self) -> int:
        """Return the messages of the corrupt chunks (their indexes' count; unknown as 0)."""
        return sum(max(c.messages, 0) for c in self.corrupt_chunks)

    @property
    def chunk_count(self) -> Optional[int]:
        """Return the chunks of the bag's files (None when not known before a full read)."""
        counts = [f.n_chunks for f in self._files]
        return None if any(c is None for c in counts) else sum(counts)

    def check_chunks(self) -> List[CorruptChunk]:
        """Read every chunk once (decompress, CRC, parse); return the corrupt ones."""
        for f in self._files:
            f.check_chunks()
        return self.corrupt_chunks

    def integrity_line(self) -> Optional[str]:
        """Return one line on the corrupt chunks skipped so far, or None when there are none."""
        bad = self.corrupt_chunks
        if not bad:
            return None
        of = f' of {self.chunk_count}' if self.chunk_count is not None else ''
        return (f'skipped {len(bad)}{of} MCAP chunk(s) as corrupt, {self.lost_messages} '
                f'message(s) lost: ' + '; '.join(c.describe() for c in bad))

    def bag_metadata(self) -> Dict[str, Any]:
        """Return the ``rosbag2_bagfile_information`` mapping (from metadata.yaml or the MCAP)."""
        return dict(self._info or {})

    def metadata(self) -> Dict[str, Dict[str, str]]:
        """MCAP metadata records: name -> {key: value} (rosbag2's own record excluded)."""
        out: Dict[str, Dict[str, str]] = {}
        for f in self._files:
            for name, data in f.metadata.items():
                if name != ROSBAG2_RECORD:
                    out[name] = dict(data)
        return out

    def attachments(self) -> List[Attachment]:
        """Return the MCAP attachments: (name, media_type, data, log_time_ns, create_time_ns)."""
        return [a for f in self._files for a in f.attachments]

    def attachment(self, name: str) -> Optional[Attachment]:
        """Return the first attachment called ``name``, or None."""
        return next((a for a in self.attachments() if a.name == name), None)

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
                     start_ns: Optional[int] = None, end_ns: Optional[int] = None,
                     order: str = 'log_time') -> Iterator[RawMessage]:
        """
        Yield the serialized messages, optionally for some topics / log times in [start, end).

        ``order``: ``'log_time'`` (ties in file order), or ``'file'``, the order the writer wrote
        them in: faster, and the same order for a bag recorded in log-time order.
        """
        if order not in ('log_time', 'file'):
            raise ValueError(f"order: expected 'log_time' or 'file', found {order!r}")
        wanted = self._check_topics(topics)
        types = {n: t.type for n, t in self._topics.items()}
        streams = [f.iter_raw(wanted, start_ns, end_ns, order == 'log_time')
                   for f in self._files]
        if len(streams) == 1:
            merged = streams[0]
        elif order == 'file':
            merged = (m for stream in streams for m in stream)
        else:
            merged = heapq.merge(*streams, key=lambda m: m[0])
        for log_time, publish_time, channel, data in merged:
            yield RawMessage(channel.topic, types.get(channel.topic, ''), log_time, publish_time,
                             bytes(data))

    def message_class(self, msgtype: str):
        """Return the installed Python class of ``msgtype``, or None when it is not installed."""
        if msgtype not in self._classes:
            try:
                self._classes[msgtype] = get_message_class(msgtype)
            except BagError:
                self._classes[msgtype] = None
        return self._classes[msgtype]

    def _decoder(self, topic: str, msgtype: str):
        """Return the ``data -> message`` of a topic: rclpy for installed types, else mcap_ros2."""
        cls = self.message_class(msgtype)
        if cls is None:
            return self._dynamic_decoder(topic)
        from rclpy.serialization import deserialize_message
        return lambda data: deserialize_message(data, cls)

    def messages(self, topics: Optional[Iterable[str]] = None, start_ns: Optional[int] = None,
                 end_ns: Optional[int] = None) -> Iterator[BagMessage]:
        """
        ``(topic, msgtype, log_time_ns, message)`` deserialized with rclpy.

        Types that are not installed are decoded from the schema stored in the bag
        (``mcap_ros2``), giving plain attribute objects instead of ROS message classes.
        """
        decoders: Dict[str, Any] = {}
        for raw in self.raw_messages(topics, start_ns, end_ns):
            decode = decoders.get(raw.topic)
            if decode is None:
                decode = decoders[raw.topic] = self._decoder(raw.topic, raw.msgtype)
            try:
                msg = decode(raw.data)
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
