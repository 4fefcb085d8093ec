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
``analyze`` on a bag with a corrupt chunk: one line saying what was lost, non-zero exit.

A runner run written as a real MCAP bag by the team's writer (small chunks, uncompressed as
recorded by default, and zstd), one byte flipped inside one chunk's data.  ``analyze``
refuses it (exit 2, one line: the chunk skipped, the messages lost, nothing written);
``--recover`` analyses the rest (exit 0, the loss as a note ``lost: ...``), and with
``--require-complete`` exits 1.
"""

from pathlib import Path
import sys

from auv_analysis import analyze
from auv_bag.writer import BagWriter
from auv_bringup import runner       # the reference histories (test only: bringup is above)
from auv_bringup.scenario import load_scenario
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: the helper

pytest.importorskip('nav_msgs.msg')

from test_liveness_bag import _messages  # noqa: E402,I100

BAD = 5                                 # the chunk (file order) whose data is damaged


@pytest.fixture(scope='module')
def histories():
    sc = load_scenario('scenario1', duration=10.0)
    return sc, runner.run(sc).histories


def _flip_in_chunk(mcap_path: Path, n: int) -> int:
    """Flip a byte in the middle of chunk ``n``'s data (mcap's own index); return its offset."""
    from mcap.reader import make_reader
    with open(mcap_path, 'rb') as f:
        cis = sorted(make_reader(f).get_summary().chunk_indexes,
                     key=lambda c: c.chunk_start_offset)
    ci = cis[n]
    at = (ci.chunk_start_offset + 1 + 8 + 8 + 8 + 8 + 4 + 4 + len(ci.compression) + 8
          + ci.compressed_size // 2)
    raw = bytearray(mcap_path.read_bytes())
    raw[at] ^= 0xA5
    mcap_path.write_bytes(bytes(raw))
    return ci.chunk_start_offset


@pytest.mark.parametrize('compression', ['none', 'zstd'])
def test_analyze_refuses_then_recovers(histories, compression, tmp_path, capsys):
    sc, h = histories
    bag = tmp_path / 'bag'
    with BagWriter(bag, compression=compression, chunk_size=32 * 1024) as w:
        for topic, log_time, msg in _messages(h, sc.dt):
            w.write(topic, msg, log_time)
    offset = _flip_in_chunk(next(bag.glob('*.mcap')), BAD)
    out = tmp_path / 'ana'
    assert analyze.main([str(bag), '--out', str(out), '--no-figures']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert err[0].startswith(f'analyze: {bag}: incomplete recording: skipped 1 of ')
    assert f'chunk at byte {offset}: ' in err[0] and 'message(s) lost' in err[0], err
    assert err[0].endswith('(--recover analyses the rest)'), err
    assert not out.exists()                         # nothing written from damaged data
    assert analyze.main([str(bag), '--out', str(out), '--no-figures', '--recover']) == 0
    err = capsys.readouterr().err
    assert 'analyze: note: lost: skipped 1 of ' in err, err
    assert (out / 'metrics.json').is_file()
    assert analyze.main([str(bag), '--out', str(out), '--no-figures', '--recover',
                         '--require-complete']) == 1
    last = capsys.readouterr().err.strip().splitlines()[-1]
    assert last.startswith(f'analyze: {bag}: incomplete recording: lost: skipped 1 of '), last
