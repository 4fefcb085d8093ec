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
A corrupt MCAP chunk is skipped with a count: never a raw exception, never silent wrong data.

Bags written by the team's writer (uncompressed, as recorded by default, and zstd), small
chunks; one byte inside one chunk's data is flipped.  The reader checks the chunk CRCs the
writer stores, skips that chunk and counts it and the messages its index says it held (those
whose log times fall in the chunk: the writer writes in log-time order); every other message
is read, in order.  ``info`` lists the corrupt chunk; a linear (recover) read skips it too.
"""

import subprocess
import sys

from auv_bag.reader import BagReader
from auv_bag.writer import BagWriter
import pytest
from std_msgs.msg import String

T0 = 1_700_000_000_000_000_000
N = 400
BAD = 3                                 # the chunk (in file order) whose data is damaged


def _chunk_indexes(mcap_path):
    """Return the chunk indexes of a file, read with the mcap library (not our reader)."""
    from mcap.reader import make_reader
    with open(mcap_path, 'rb') as f:
        return sorted(make_reader(f).get_summary().chunk_indexes,
                      key=lambda c: c.chunk_start_offset)


def _flip_in_chunk(mcap_path, n, payload=False):
    """
    Flip one byte in the middle of chunk ``n``'s data; return that chunk's index.

    ``payload``: the first byte of a message's text from the middle on (uncompressed).
    """
    ci = _chunk_indexes(mcap_path)[n]
    # chunk record: opcode, length, start, end, uncompressed size, crc, compression, data
    data_at = ci.chunk_start_offset + 1 + 8 + 8 + 8 + 8 + 4 + 4 + len(ci.compression) + 8
    at = data_at + ci.compressed_size // 2
    raw = bytearray(mcap_path.read_bytes())
    if payload:
        at = raw.index(b'x' * 8, at)
    raw[at] ^= 0x5A
    mcap_path.write_bytes(bytes(raw))
    return ci


def _write(path, compression):
    with BagWriter(path, compression=compression, chunk_size=2048) as w:
        for k in range(N):
            w.write('/a' if k % 3 else '/b', String(data=f'message {k:04d} ' + 'x' * 40),
                    T0 + k * 1_000_000)
    return path


@pytest.fixture(params=['none', 'zstd'])
def damaged(request, tmp_path):
    path = _write(tmp_path / f'bag_{request.param}', request.param)
    mcap_path = next(path.glob('*.mcap'))
    assert len(_chunk_indexes(mcap_path)) > BAD + 1
    ci = _flip_in_chunk(mcap_path, BAD)
    lost = [k for k in range(N)
            if ci.message_start_time <= T0 + k * 1_000_000 <= ci.message_end_time]
    return path, ci, lost


def test_reader_skips_and_counts_the_corrupt_chunk(damaged):
    path, ci, lost = damaged
    reader = BagReader(path)
    got = [m.log_time_ns for m in reader.raw_messages()]
    assert got == [T0 + k * 1_000_000 for k in range(N) if k not in lost]
    (bad,) = reader.corrupt_chunks
    assert bad.offset == ci.chunk_start_offset and bad.messages == len(lost) > 0
    assert bad.topics == {'/a': sum(1 for k in lost if k % 3),
                          '/b': sum(1 for k in lost if not k % 3)}
    assert reader.lost_messages == len(lost)
    line = reader.integrity_line()
    assert line.startswith(f'skipped 1 of {reader.chunk_count} MCAP chunk(s) as corrupt, '
                           f'{len(lost)} message(s) lost: ')
    assert f'chunk at byte {ci.chunk_start_offset}: ' in line
    if ci.compression == '':
        assert 'CRC mismatch (stored 0x' in line, line
    # file order and a topic subset skip it the same way
    assert len(list(BagReader(path).raw_messages(order='file'))) == N - len(lost)
    assert len(list(BagReader(path).raw_messages('/b'))) == sum(
        1 for k in range(N) if k % 3 == 0 and k not in lost)


def test_without_crc_check_the_damage_is_read_silently(tmp_path):
    """Why the check is on by default: an uncompressed chunk has nothing else to catch it."""
    path = _write(tmp_path / 'bag', 'none')
    _flip_in_chunk(next(path.glob('*.mcap')), BAD, payload=True)
    reader = BagReader(path, validate_crcs=False)
    data = [m.data for m in reader.raw_messages()]
    assert len(data) == N and reader.corrupt_chunks == []
    want = [m.data for m in BagReader(_write(tmp_path / 'clean', 'none')).raw_messages()]
    assert sum(a != b for a, b in zip(data, want)) == 1
    assert len(list(BagReader(path).raw_messages())) < N       # checked: the chunk is skipped


def test_linear_read_skips_it_too(damaged, tmp_path):
    """A bag whose writer was killed (no footer), read linearly with --recover."""
    path, ci, lost = damaged
    mcap_path = next(path.glob('*.mcap'))
    cut = tmp_path / 'cut.mcap'
    cut.write_bytes(mcap_path.read_bytes()[:_chunk_indexes(mcap_path)[-1].chunk_start_offset])
    reader = BagReader(cut, recover=True)
    got = [m.log_time_ns for m in reader.raw_messages()]
    (bad,) = reader.corrupt_chunks
    assert bad.offset == ci.chunk_start_offset and bad.messages == len(lost)
    assert lost[0] > 0 and got[:lost[0]] == [T0 + k * 1_000_000 for k in range(lost[0])]
    assert T0 + lost[0] * 1_000_000 not in got and len(got) > lost[-1] - len(lost)


def test_info_lists_the_corrupt_chunk(damaged):
    path, ci, lost = damaged
    p = subprocess.run([sys.executable, '-m', 'auv_bag.info', str(path)],
                       capture_output=True, text=True, timeout=60)
    assert p.returncode == 0, p.stderr
    warn = [ln for ln in p.stderr.splitlines() if ln.startswith('info: warning:')]
    assert len(warn) == 1 and f'{len(lost)} message(s) lost' in warn[0], p.stderr
    rows = [ln for ln in p.stdout.splitlines() if ln.startswith('Corrupt chunks:')]
    assert rows and rows[0].endswith(f'skipped, {len(lost)} message(s) lost'), p.stdout
    assert f'chunk at byte {ci.chunk_start_offset}' in p.stdout


def test_rewrite_keeps_the_rest_and_notes_the_loss(damaged, tmp_path):
    from auv_bag.rewrite import rewrite_bag
    path, ci, lost = damaged
    rewrite_bag(path, tmp_path / 'copy')
    copy = BagReader(tmp_path / 'copy')
    assert copy.message_count == N - len(lost) and copy.check_chunks() == []
    note = copy.bag_metadata()['custom_data']['auv_bag.corrupt_chunks_skipped']
    assert note.startswith('skipped 1 of ') and f'{len(lost)} message(s) lost' in note
