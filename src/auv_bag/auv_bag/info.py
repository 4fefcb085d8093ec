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
``info``: what a bag holds, laid out like ``ros2 bag info`` (``auv bag info BAG``).

Usage::

    info BAG [--recover]

Prints files, size, storage, distro, duration, start and end (local time and epoch seconds),
message count and, per topic, type, count and serialization format, as ``ros2 bag info`` does;
then what this project adds: the MCAP chunk compression, the attachments (name, media type,
size) and the metadata records, and the integrity of the chunks: every chunk is read and
CRC-checked; corrupt ones are listed (``Corrupt chunks:``, where, why and the messages their
index says they held) and one ``info: warning:`` line goes to stderr.  ``--recover`` reads a
bag whose recorder was killed (its warnings go to stderr).  Errors: one line
``info: error: ...`` on stderr, exit 2.

Pure module (no ROS).
"""

from __future__ import annotations

import argparse
import sys
import time
from typing import Any, Dict, List

from auv_bag.base import BagError
from auv_bag.reader import BagReader

__all__ = ['bag_summary', 'format_summary', 'format_size', 'format_time', 'main']

_LABEL = 19                               # ros2 bag info's label column ('Topic information: ')


def format_size(n: int) -> str:
    """Bytes as ``ros2 bag info`` shows them: ``512 B``, ``27.4 KiB``, ``2.7 MiB``."""
    if n < 1024:
        return f'{n} B'
    value = float(n)
    for unit in ('KiB', 'MiB', 'GiB', 'TiB'):
        value /= 1024.0
        if value < 1024.0 or unit == 'TiB':
            return f'{value:.1f} {unit}'
    return f'{n} B'


def format_time(ns: int) -> str:
    """``Dec 15 2026 02:10:01.123456789 (1765764601.123456789)`` (local time, as ros2)."""
    sec, nsec = divmod(int(ns), 1_000_000_000)
    stamp = time.strftime('%b %d %Y %H:%M:%S', time.localtime(sec))
    return f'{stamp}.{nsec:09d} ({sec}.{nsec:09d})'


def bag_summary(reader: BagReader) -> Dict[str, Any]:
    """Return the facts :func:`format_summary` prints, as plain data (reads every chunk)."""
    corrupt = reader.check_chunks()
    info = reader.bag_metadata()
    files = reader.mcap_files
    compression = sorted({c or 'none' for f in files for c in f.compression}) or ['none']
    return {
        'files': [f.path.name for f in files],
        'size': sum(f.size for f in files),
        'storage': info.get('storage_identifier', 'mcap'),
        'ros_distro': info.get('ros_distro', ''),
        'duration_ns': reader.duration_ns,
        'start_ns': reader.start_time_ns,
        'end_ns': reader.end_time_ns,
        'messages': reader.message_count,
        'topics': [(t.name, t.type, t.count, t.serialization_format)
                   for t in sorted(reader.topics().values())],
        'compression': compression,
        'attachments': [(a.name, a.media_type, len(a.data)) for a in reader.attachments()],
        'metadata': reader.metadata(),
        'recovered': reader.recovered,
        'chunks': reader.chunk_count,
        'corrupt_chunks': [c.describe() for c in corrupt],
        'lost_messages': reader.lost_messages,
    }


def _short(value: str, most: int = 60) -> str:
    value = ' '.join(str(value).split())
    return value if len(value) <= most else value[:most - 3] + '...'


def _rows(label: str, lines: List[str]) -> List[str]:
    head = f'{label}:'.ljust(_LABEL)
    if not lines:
        return [head.rstrip()]
    return [head + lines[0]] + [' ' * _LABEL + line for line in lines[1:]]


def format_summary(s: Dict[str, Any]) -> str:
    """Return the text of :func:`bag_summary`, ``ros2 bag info``'s layout, then our additions."""
    duration = s['duration_ns'] / 1e9
    out = _rows('Files', s['files'])
    out += _rows('Bag size', [format_size(s['size'])])
    out += _rows('Storage id', [s['storage']])
    out += _rows('ROS Distro', [s['ros_distro'] or 'unknown'])
    out += _rows('Duration', [f'{duration:.9f}s'])
    out += _rows('Start', [format_time(s['start_ns'])])
    out += _rows('End', [format_time(s['end_ns'])])
    out += _rows('Messages', [str(s['messages'])])
    out += _rows('Topic information', [
        f'Topic: {name} | Type: {kind} | Count: {count} | Serialization Format: {fmt}'
        for name, kind, count, fmt in s['topics']])
    out += _rows('Service', ['0'])
    out += _rows('Compression', [', '.join(s['compression']) + ' (MCAP chunks)'])
    out += _rows('Attachments', [f'{name} ({media}, {format_size(size)})'
                                 for name, media, size in s['attachments']] or ['none'])
    out += _rows('Metadata', [
        f'{name}: ' + ', '.join(f'{k}={_short(v)}' for k, v in data.items())
        for name, data in sorted(s['metadata'].items())] or ['none'])
    chunks = s.get('chunks')
    if s.get('corrupt_chunks'):
        out += _rows('Corrupt chunks', [
            f'{len(s["corrupt_chunks"])}' + (f' of {chunks}' if chunks is not None else '')
            + f' skipped, {s["lost_messages"]} message(s) lost'] + s['corrupt_chunks'])
    elif chunks is not None:
        out += _rows('Chunks', [f'{chunks}, CRC checked'])
    if s['recovered']:
        out += _rows('Recovered', ['yes: read linearly, the unfinished tail is lost'])
    return '\n'.join(out)


def main(argv=None) -> int:
    """Return the ``info`` executable: exit 0, or 2 with one line on stderr."""
    ap = argparse.ArgumentParser(prog='info', description='Summary of a bag, like ros2 bag info.')
    ap.add_argument('bag', help='bag folder, its metadata.yaml or an .mcap file')
    ap.add_argument('--recover', action='store_true',
                    help='read a bag whose recorder was killed (linear read)')
    args = ap.parse_args(argv)
    try:
        reader = BagReader(args.bag, recover=args.recover)
    except BagError as exc:
        print(f'info: error: {str(exc).splitlines()[0]}', file=sys.stderr)
        return 2
    for warning in reader.warnings:
        print(f'info: warning: {warning}', file=sys.stderr)
    summary = bag_summary(reader)
    if reader.corrupt_chunks:
        print(f'info: warning: {args.bag}: {reader.integrity_line()}', file=sys.stderr)
    print(format_summary(summary))
    return 0


if __name__ == '__main__':
    sys.exit(main())
