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

"""``make test``'s two xdist lanes (auv_common.testing.lanes): real pytest runs."""

import os
from pathlib import Path
import re
import subprocess
import sys

from auv_common.testing.lanes import is_graph_module
import pytest

ROOT = Path(__file__).resolve().parents[3]


@pytest.mark.parametrize('source, graph', [
    ('import pytest\npytestmark = pytest.mark.graph\n', True),
    ('import pytest\npytestmark = [pytest.mark.slow, pytest.mark.graph]\n', True),
    ('import pytest\npytestmark = pytest.mark.linter\n', False),
    ('import pytest\n\n@pytest.mark.graph\ndef test_a():\n    pass\n', False),
    ('def f():\n    pytestmark = pytest.mark.graph\n', False),
    ('x = 1\n', False),
])
def test_is_graph_module(source, graph):
    assert is_graph_module(source) is graph


def _collect(*args) -> list[str]:
    out = subprocess.run([sys.executable, '-m', 'pytest', '--co', '-q', '-p', 'no:cacheprovider',
                          *args], cwd=ROOT, capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stdout[-2000:] + out.stderr[-2000:]
    return [ln for ln in out.stdout.splitlines() if '::' in ln]


def test_the_graph_lane_holds_exactly_the_graph_marked_tests():
    """The files the scheduler reads as graph modules hold exactly the ``graph`` tests."""
    everything = _collect()
    graph = set(_collect('-m', 'graph'))
    by_source = {n for n in everything
                 if is_graph_module((ROOT / n.split('::', 1)[0]).read_text(encoding='utf-8'))}
    assert len(graph) > 20
    assert by_source == graph, (sorted(by_source - graph)[:5], sorted(graph - by_source)[:5])


def test_two_workers_run_the_graph_files_on_one_worker_first(tmp_path):
    """Under ``-n 2 --dist loadfile`` both graph files run on one worker, before the rest."""
    for name, mark in [('test_g1.py', True), ('test_g2.py', True),
                       ('test_p1.py', False), ('test_p2.py', False), ('test_p3.py', False)]:
        head = 'import pytest\n' + ('pytestmark = pytest.mark.graph\n' if mark else '')
        (tmp_path / name).write_text(head + ''.join(
            f'\n\ndef test_{i}():\n    pass\n' for i in range(3)))
    (tmp_path / 'pytest.ini').write_text('[pytest]\nmarkers =\n    graph: node graphs\n')
    out = subprocess.run([sys.executable, '-m', 'pytest', '-n', '2', '--dist', 'loadfile', '-v',
                          '-p', 'no:cacheprovider'], cwd=tmp_path, capture_output=True,
                         text=True, timeout=120,
                         env={**os.environ, 'PYTHONDONTWRITEBYTECODE': '1'})
    assert out.returncode == 0, out.stdout[-3000:]
    runs = re.findall(r'\[(gw\d)\] \[\s*\d+%\] PASSED (test_\w+)\.py::', out.stdout)
    assert len(runs) == 15, out.stdout[-3000:]
    workers = {gw for gw, f in runs if f.startswith('test_g')}
    assert len(workers) == 1, runs
    lane = workers.pop()
    mine = [f for gw, f in runs if gw == lane]
    assert mine[:6] == sorted(mine[:6]) and set(mine[:6]) == {'test_g1', 'test_g2'}, runs
    assert any(gw != lane for gw, _ in runs), runs       # the other worker ran the rest
