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
One MCAP file of a bag: checked, summarised, and read (indexed, or linearly to recover).

A file whose writer was killed has no summary and no footer; :class:`McapFile` refuses it
unless asked to ``recover``, then reads it linearly (``mcap.stream_reader``) up to the last
complete record: every chunk the writer flushed.

A corrupt chunk (its CRC does not match its data, or it does not decompress, or its records
do not parse) is skipped, never read as data: :attr:`McapFile.corrupt` lists it
(:class:`CorruptChunk`: where, why, and the messages its index says it held, per topic).
Chunk CRCs are checked by default (``validate_crcs``; the ``mcap`` Writer, and so
:class:`auv_bag.writer.BagWriter`, writes them; a chunk whose stored CRC is 0 has none).

Pure module (mcap and the bag modules; no ROS).
"""

from __future__ import annotations

import heapq
import io
from pathlib import Path
from typing import Any, Dict, List, NamedTuple, Optional

from auv_bag.base import Attachment, BagError, MCAP_MAGIC

__all__ = ['check_mcap', 'CorruptChunk', 'McapFile']

_FOOTER_SIZE = 1 + 8 + 8 + 8 + 4          # opcode, record length, summary start/offset start, crc


def _check_ends(path: Path) -> Optional[str]:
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
    return None


def check_mcap(path: Path) -> Optional[str]:
    """None when ``path`` is a complete MCAP file, else what is wrong.  Raises for non-MCAP."""
    try:
        problem = _check_ends(path)
    except OSError as exc:
        raise BagError(f'{path}: cannot read: {exc.strerror or exc}') from None
    if problem is not None:
        return problem
    try:
        from mcap.reader import make_reader
        with open(path, 'rb') as f:
            make_reader(f).get_summary()
    except Exception as exc:  # noqa: BLE001 - any parse failure means corrupt
        return f'summary unreadable ({type(exc).__name__}: {str(exc).splitlines()[0][:80]})'
    return None


class CorruptChunk(NamedTuple):
    """A chunk that was skipped: file, byte offset, why, and what its index says it held."""

    path: Path
    offset: int                 # byte offset of the chunk record in the file
    reason: str                 # 'CRC mismatch (stored 0x..., computed 0x...)', ...
    messages: int               # messages the chunk's message indexes list (-1: unknown)
    topics: Dict[str, int]      # topic -> messages (from the message indexes)
    start_ns: int               # log time span of the chunk (its header / index)
    end_ns: int

    def describe(self) -> str:
        """Return one line: where, why, what was lost."""
        held = (f'held {self.messages} message(s)' if self.messages >= 0
                else 'held an unknown number of messages')
        topics = ', '.join(f'{t} {n}' for t, n in sorted(self.topics.items()))
        return (f'{self.path.name} chunk at byte {self.offset}: {self.reason}; {held}'
                + (f' ({topics})' if topics else '')
                + f', log time {self.start_ns / 1e9:.3f}-{self.end_ns / 1e9:.3f} s')


def _why(exc: BaseException) -> str:
    """Return why a chunk could not be read, in a few words."""
    from mcap.stream_reader import CRCValidationError
    if isinstance(exc, CRCValidationError):
        return (f'CRC mismatch (stored 0x{exc.expected:08x}, computed '
                f'0x{exc.actual:08x})')
    text = ' '.join(str(exc).split())[:80]
    return f'unreadable ({type(exc).__name__}{": " + text if text else ""})'


def _attachment(record) -> Attachment:
    return Attachment(record.name, record.media_type, bytes(record.data), record.log_time,
                      record.create_time)


class McapFile:
    """
    What we know about one MCAP file of a bag (channels, schemas, counts, times, extras).

    Attributes: ``path``, ``size``, ``problem`` (None or what is wrong), ``linear`` (read
    without the index), ``channels`` / ``schemas`` (id -> mcap record), ``counts`` (channel id
    -> messages), ``start`` / ``end`` (log times), ``metadata`` (name -> dict),
    ``attachments``, ``compression`` (set of chunk compressions), ``library``,
    ``recovered_messages`` and ``scan_error`` (linear reads).
    """

    def __init__(self, path: Path, recover: bool, validate_crcs: bool = True):
        self.path = path
        self.validate_crcs = validate_crcs
        self.corrupt: Dict[int, CorruptChunk] = {}      # chunk offset -> what was skipped
        self.n_chunks: Optional[int] = None
        self.problem = check_mcap(path)
        self.linear = self.problem is not None
        if self.linear and not recover:
            raise BagError(
                f'{path}: truncated or corrupt MCAP ({self.problem}); its writer did not finish '
                'it (killed?). BagReader(path, recover=True) or --recover reads the '
                'complete chunks without the index')
        self.size = path.stat().st_size
        self.channels: Dict[int, Any] = {}
        self.schemas: Dict[int, Any] = {}
        self.counts: Dict[int, int] = {}
        self.metadata: Dict[str, Dict[str, str]] = {}
        self.attachments: List[Attachment] = []
        self.compression: set = set()
        self.library = ''
        self.start = self.end = None
        self.recovered_messages = 0
        self.scan_error = None
        if not self.linear:
            self._summary()
        if self.linear:
            self._scan()

    def _summary(self) -> None:
        from mcap.reader import make_reader
        with open(self.path, 'rb') as f:
            reader = make_reader(f)
            self.library = reader.get_header().library
            summary = reader.get_summary()
            if summary is None or summary.statistics is None:
                self.linear = True         # valid, but written without summary: scan it
                return
            self.channels = dict(summary.channels)
            self.schemas = dict(summary.schemas)
            stats = summary.statistics
            self.counts = dict(stats.channel_message_counts)
            if stats.message_count:
                self.start, self.end = stats.message_start_time, stats.message_end_time
            self.compression = {c.compression for c in summary.chunk_indexes}
            self.n_chunks = len(summary.chunk_indexes)
            for record in reader.iter_metadata():
                self.metadata[record.name] = dict(record.metadata)
            self.attachments = [_attachment(a) for a in reader.iter_attachments()]

    def _note(self, record, kinds) -> None:
        """Take one record of a linear read into the tables."""
        if isinstance(record, kinds['Message']):
            self.counts[record.channel_id] = self.counts.get(record.channel_id, 0) + 1
            t = record.log_time
            self.start = t if self.start is None else min(self.start, t)
            self.end = t if self.end is None else max(self.end, t)
            self.recovered_messages += 1
        elif isinstance(record, kinds['Channel']):
            self.channels[record.id] = record
        elif isinstance(record, kinds['Schema']):
            self.schemas[record.id] = record
        elif isinstance(record, kinds['Metadata']):
            self.metadata[record.name] = dict(record.metadata)
        elif isinstance(record, kinds['Attachment']):
            self.attachments.append(_attachment(record))
        elif isinstance(record, kinds['Header']):
            self.library = record.library

    def _skip(self, offset: int, exc: BaseException, start_ns: int, end_ns: int,
              held: Dict[int, int]) -> CorruptChunk:
        """Record the corrupt chunk at ``offset`` (``held``: channel id -> messages)."""
        known = self.corrupt.get(offset)
        if known is not None:
            return known
        topics: Dict[str, int] = {}
        for cid, n in held.items():
            channel = self.channels.get(cid)
            name = channel.topic if channel is not None else f'channel {cid}'
            topics[name] = topics.get(name, 0) + n
        bad = CorruptChunk(self.path, offset, _why(exc),
                           sum(held.values()) if held else -1, topics, start_ns, end_ns)
        self.corrupt[offset] = bad
        return bad

    def _linear_records(self, f):
        """
        Yield the records of a linear read; a corrupt chunk is skipped and recorded.

        A chunk's message indexes follow it in the file: those after a corrupt chunk give the
        messages it held.  Stops (raises) at the first incomplete record, as a truncation.
        """
        from mcap.records import Chunk, MessageIndex
        from mcap.stream_reader import breakup_chunk, StreamReader
        n_chunks, bad, held = 0, None, {}
        for record in StreamReader(f, skip_magic=False, emit_chunks=True).records:
            if isinstance(record, MessageIndex):
                if bad is not None:
                    held[record.channel_id] = held.get(record.channel_id, 0) + len(
                        record.records)
                continue
            if bad is not None:
                self._skip(*bad, held)
                bad, held = None, {}
            if not isinstance(record, Chunk):
                yield record
                continue
            n_chunks += 1
            offset = f.tell() - len(record.data) - 9 - 8 * 4 - 4 - 4 - len(record.compression)
            try:
                chunk_records = breakup_chunk(record, validate_crc=self.validate_crcs)
            except Exception as exc:  # noqa: BLE001 - CRC, decompression, parse: skip it
                bad = (offset, exc, record.message_start_time, record.message_end_time)
                continue
            yield from chunk_records
        if bad is not None:
            self._skip(*bad, held)
        self.n_chunks = n_chunks

    def _scan(self) -> None:
        """Read linearly (no index), stopping at the first incomplete record."""
        from mcap import records
        kinds = {k: getattr(records, k) for k in ('Message', 'Channel', 'Schema', 'Metadata',
                                                  'Attachment', 'Header')}
        self.counts, self.start, self.end = {}, None, None
        with open(self.path, 'rb') as f:
            try:
                for record in self._linear_records(f):
                    self._note(record, kinds)
            except Exception:  # noqa: BLE001 - truncation ends the readable part
                self.scan_error = (f'an incomplete record near byte {f.tell()} of {self.size}; '
                                   'the messages of the chunk being written when it stopped '
                                   'are lost')

    def _held(self, f, chunk_index) -> Dict[int, int]:
        """Return channel id -> messages of a chunk, from its message indexes (may be {})."""
        from mcap.records import MessageIndex
        from mcap.stream_reader import StreamReader
        held: Dict[int, int] = {}
        try:
            for cid, offset in chunk_index.message_index_offsets.items():
                f.seek(offset)
                record = next(StreamReader(f, skip_magic=True).records)
                if isinstance(record, MessageIndex):
                    held[cid] = len(record.records)
        except Exception:  # noqa: BLE001 - the index is damaged too: count unknown
            return {}
        return held

    def _chunk_records(self, f, chunk_index) -> list:
        """Return the records of one indexed chunk, or [] (recorded) when it is corrupt."""
        from mcap.data_stream import ReadDataStream
        from mcap.records import Chunk
        from mcap.stream_reader import breakup_chunk
        offset = chunk_index.chunk_start_offset
        if offset in self.corrupt:
            return []
        try:
            f.seek(offset + 1 + 8)
            chunk = Chunk.read(ReadDataStream(f))
            return breakup_chunk(chunk, validate_crc=self.validate_crcs)
        except Exception as exc:  # noqa: BLE001 - CRC, decompression, parse: skip it
            self._skip(offset, exc, chunk_index.message_start_time,
                       chunk_index.message_end_time, self._held(f, chunk_index))
            return []

    def check_chunks(self) -> List[CorruptChunk]:
        """Read (decompress, CRC-check, parse) every chunk; return the corrupt ones."""
        if self.linear:
            with open(self.path, 'rb') as f:
                try:
                    for _ in self._linear_records(f):
                        pass
                except Exception:  # noqa: BLE001 - the truncated tail, reported in __init__
                    pass
        else:
            from mcap.reader import make_reader
            with open(self.path, 'rb') as f:
                for chunk_index in make_reader(f).get_summary().chunk_indexes:
                    self._chunk_records(f, chunk_index)
        return list(self.corrupt.values())

    def _iter_indexed(self, topics, start_ns, end_ns, log_time_order):
        """
        Yield the messages through the chunk index, skipping corrupt chunks.

        Log-time order as ``mcap``'s SeekingReader: a heap of chunks (by their start time) and
        of the messages of the chunks opened so far, ties by chunk offset then position.
        """
        from mcap.reader import make_reader
        from mcap.records import Message
        with open(self.path, 'rb') as f:
            reader = make_reader(f)
            summary = reader.get_summary()
            if not summary.chunk_indexes:           # no chunks: nothing to skip
                for _, channel, msg in reader.iter_messages(
                        topics=sorted(topics) if topics is not None else None,
                        start_time=start_ns, end_time=end_ns,
                        log_time_order=log_time_order):
                    yield msg.log_time, msg.publish_time, channel, msg.data
                return
            channels = summary.channels
            heap = []
            for ci in summary.chunk_indexes:
                if start_ns is not None and ci.message_end_time < start_ns:
                    continue
                if end_ns is not None and ci.message_start_time >= end_ns:
                    continue
                if topics is not None and ci.message_index_offsets and not any(
                        channels[c].topic in topics for c in ci.message_index_offsets):
                    continue
                key = ci.message_start_time if log_time_order else 0
                heap.append((key, ci.chunk_start_offset, -1, ci))
            heapq.heapify(heap)
            while heap:
                key, offset, index, item = heapq.heappop(heap)
                if index >= 0:
                    yield item
                    continue
                for j, record in enumerate(self._chunk_records(f, item)):
                    if not isinstance(record, Message):
                        continue
                    channel = channels[record.channel_id]
                    if topics is not None and channel.topic not in topics:
                        continue
                    t = record.log_time
                    if (start_ns is not None and t < start_ns) or (
                            end_ns is not None and t >= end_ns):
                        continue
                    heapq.heappush(heap, (t if log_time_order else 0, offset, j,
                                          (t, record.publish_time, channel, record.data)))

    def _iter_linear(self, topics, start_ns, end_ns):
        from mcap.records import Channel, Message
        channels = {}
        with open(self.path, 'rb') as f:
            try:
                for record in self._linear_records(f):
                    if isinstance(record, Channel):
                        channels[record.id] = record
                        continue
                    if not isinstance(record, Message):
                        continue
                    channel = channels.get(record.channel_id) or self.channels.get(
                        record.channel_id)
                    if channel is None or (topics is not None and channel.topic not in topics):
                        continue
                    if (start_ns is not None and record.log_time < start_ns) or (
                            end_ns is not None and record.log_time >= end_ns):
                        continue
                    yield record.log_time, record.publish_time, channel, record.data
            except Exception:  # noqa: BLE001 - the truncated tail, reported in __init__
                return

    def iter_raw(self, topics: Optional[set], start_ns: Optional[int], end_ns: Optional[int],
                 log_time_order: bool = True):
        """
        Yield (log_time, publish_time, channel, data) in log-time or in file order.

        File order always when linear; faster: no merge of the chunks' messages.
        """
        if self.linear:
            return self._iter_linear(topics, start_ns, end_ns)
        return self._iter_indexed(topics, start_ns, end_ns, log_time_order)
