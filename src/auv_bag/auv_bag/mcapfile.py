"""
One MCAP file of a bag: checked, summarised, and read (indexed, or linearly to recover).

A file whose writer was killed has no summary and no footer; :class:`McapFile` refuses it
unless asked to ``recover``, then reads it linearly (``mcap.stream_reader``) up to the last
complete record: every chunk the writer flushed.

Pure module (mcap and the bag modules; no ROS).
"""

from __future__ import annotations

import io
from pathlib import Path
from typing import Any, Dict, List, Optional

from auv_bag.base import Attachment, BagError, MCAP_MAGIC

__all__ = ['check_mcap', 'McapFile']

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

    def __init__(self, path: Path, recover: bool):
        self.path = path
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

    def _scan(self) -> None:
        """Read linearly (no index), stopping at the first incomplete record."""
        from mcap import records
        from mcap.stream_reader import StreamReader
        kinds = {k: getattr(records, k) for k in ('Message', 'Channel', 'Schema', 'Metadata',
                                                  'Attachment', 'Header')}
        self.counts, self.start, self.end = {}, None, None
        with open(self.path, 'rb') as f:
            try:
                for record in StreamReader(f, skip_magic=False).records:
                    self._note(record, kinds)
            except Exception:  # noqa: BLE001 - truncation ends the readable part
                self.scan_error = (f'an incomplete record near byte {f.tell()} of {self.size}; '
                                   'the messages of the chunk being written when it stopped '
                                   'are lost')

    def _iter_indexed(self, topics, start_ns, end_ns, log_time_order):
        from mcap.reader import make_reader
        with open(self.path, 'rb') as f:
            for _, channel, msg in make_reader(f).iter_messages(
                    topics=sorted(topics) if topics is not None else None,
                    start_time=start_ns, end_time=end_ns, log_time_order=log_time_order):
                yield msg.log_time, msg.publish_time, channel, msg.data

    def _iter_linear(self, topics, start_ns, end_ns):
        from mcap.records import Channel, Message
        from mcap.stream_reader import StreamReader
        channels = {}
        with open(self.path, 'rb') as f:
            try:
                for record in StreamReader(f, skip_magic=False).records:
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
