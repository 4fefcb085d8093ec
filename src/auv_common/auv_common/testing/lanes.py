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
Two lanes for ``make test`` under pytest-xdist (``-n 2 --dist loadfile``).

xdist's ``loadfile`` sends each test file to one worker.  :class:`GraphLaneScheduling`
does the same, except that every file of node-graph tests (a module whose ``pytestmark``
is ``pytest.mark.graph``) belongs to one unit, :data:`GRAPH_LANE`, handed out first: one
worker runs the graph tests one after the other, as a serial run would (two graphs at once
on a 2-core machine only slow each other down and stretch their timeouts), while the other
runs every other file.

The scheduler runs in xdist's controller, which sees test ids and not markers, so a file's
lane comes from its source (:func:`is_graph_module`); ``test_lanes.py`` checks that this
agrees with the markers pytest collects.  (xdist's own ``loadgroup`` would do this with
``xdist_group`` marks, but its worker renames node ids through an attribute pytest 9 no
longer reads, so every test ends up in no group.)
"""

import ast
import functools
from pathlib import Path

from xdist.scheduler import LoadFileScheduling

GRAPH_LANE = 'node-graph tests'


def _is_graph_mark(node: ast.AST) -> bool:
    """Return True for the expression ``pytest.mark.graph``."""
    return (isinstance(node, ast.Attribute) and node.attr == 'graph'
            and isinstance(node.value, ast.Attribute) and node.value.attr == 'mark'
            and isinstance(node.value.value, ast.Name) and node.value.value.id == 'pytest')


def is_graph_module(source: str) -> bool:
    """Return True when a module's top-level ``pytestmark`` is or holds ``pytest.mark.graph``."""
    for stmt in ast.parse(source).body:
        if isinstance(stmt, ast.Assign) and any(
                isinstance(t, ast.Name) and t.id == 'pytestmark' for t in stmt.targets):
            value = stmt.value
            marks = value.elts if isinstance(value, (ast.List, ast.Tuple)) else [value]
            if any(_is_graph_mark(m) for m in marks):
                return True
    return False


@functools.lru_cache(maxsize=None)
def _file_is_graph(path: str) -> bool:
    try:
        return is_graph_module(Path(path).read_text(encoding='utf-8'))
    except (OSError, SyntaxError, UnicodeDecodeError):
        return False        # not a readable Python file: its own unit, as loadfile does


class GraphLaneScheduling(LoadFileScheduling):
    """``loadfile``, with every node-graph test file in one unit that is handed out first."""

    def __init__(self, config, log=None):
        super().__init__(config, log)
        self._root = Path(str(config.rootpath))

    def _split_scope(self, nodeid: str) -> str:
        path = super()._split_scope(nodeid)
        return GRAPH_LANE if _file_is_graph(str(self._root / path)) else path

    def _assign_work_unit(self, node) -> None:
        if GRAPH_LANE in self.workqueue:
            self.workqueue.move_to_end(GRAPH_LANE, last=False)
        super()._assign_work_unit(node)
