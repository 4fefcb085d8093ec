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
Every Python file carries the Apache-2.0 header that its package.xml names.

``ament_copyright`` (the ROS 2 template's copyright linter) is not among the installable
wheels, so this test stands in for it: every ``.py`` file of the workspace (packages,
launch files, tests, scripts) starts, after an optional shebang, with the copyright line
and the Apache-2.0 notice of :data:`HEADER`, every package.xml names ``Apache-2.0``
(``tf2_msgs``, ROS's own definitions built here, keeps its BSD licence and has no Python),
and the repository's LICENSE is the Apache License 2.0 text.
"""

from pathlib import Path
import re
import xml.etree.ElementTree as ET

import pytest

WS = Path(__file__).resolve().parents[1]
HOLDER = re.compile(r'^# Copyright (19|20)\d\d(-(19|20)\d\d)? \S.*$')
NOTICE = [
    '#',
    '# Licensed under the Apache License, Version 2.0 (the "License");',
    '# you may not use this file except in compliance with the License.',
    '# You may obtain a copy of the License at',
    '#',
    '#     http://www.apache.org/licenses/LICENSE-2.0',
    '#',
    '# Unless required by applicable law or agreed to in writing, software',
    '# distributed under the License is distributed on an "AS IS" BASIS,',
    '# WITHOUT WARRANTIES OR CONDITIONS OF ANY KIND, either express or implied.',
    '# See the License for the specific language governing permissions and',
    '# limitations under the License.',
]
FOREIGN = {'tf2_msgs': 'BSD'}       # ROS's own package, built here from its definitions


def _python_files(root: Path) -> list[Path]:
    skip = {'build', 'install', 'log', '.venv', '__pycache__'}
    out = [root / 'conftest.py'] if (root / 'conftest.py').exists() else []
    for top in ('src', 'test', 'scripts'):
        out += [p for p in sorted((root / top).rglob('*.py'))
                if not skip & set(p.relative_to(root).parts)]
    return out


def header_problem(path: Path) -> str | None:
    """None if ``path`` starts with the header, else a one-line description."""
    lines = path.read_text(encoding='utf-8').splitlines()
    if lines and lines[0].startswith('#!'):
        lines = lines[1:]
    if not lines or not HOLDER.match(lines[0]):
        found = lines[0] if lines else '(empty file)'
        return f'{path}: expected "# Copyright <year> <holder>" as the first line, found {found!r}'
    for i, want in enumerate(NOTICE, start=1):
        got = lines[i] if i < len(lines) else '(end of file)'
        if got.rstrip() != want:
            return (f'{path}: line {i + 1} of the Apache-2.0 notice: expected {want!r}, '
                    f'found {got!r}')
    return None


def test_every_python_file_has_the_header():
    files = _python_files(WS)
    assert len(files) > 100                  # the scan sees the workspace
    problems = [p for p in map(header_problem, files) if p]
    assert problems == []


def test_every_package_names_the_licence():
    for xml in sorted((WS / 'src').glob('*/package.xml')):
        name = xml.parent.name
        found = [e.text.strip() for e in ET.parse(xml).getroot().iter('license')]
        assert found == [FOREIGN.get(name, 'Apache-2.0')], f'{xml}: licence {found}'


def test_license_file_is_apache_2():
    text = (WS / 'LICENSE').read_text(encoding='utf-8')
    assert 'Apache License' in text and 'Version 2.0, January 2004' in text
    assert 'TERMS AND CONDITIONS FOR USE, REPRODUCTION, AND DISTRIBUTION' in text


@pytest.mark.parametrize('text, found', [
    ('"""No header."""\n', 'expected "# Copyright <year> <holder>"'),
    ('# Copyright 2026 Someone\n#\n# Licensed under the MIT License\n', 'line 3 of the Apache'),
    ('#!/usr/bin/env python3\n# Copyright 2026 X\n' + '\n'.join(NOTICE) + '\n', None),
])
def test_the_check_itself(tmp_path, text, found):
    f = tmp_path / 'a.py'
    f.write_text(text)
    problem = header_problem(f)
    if found is None:
        assert problem is None
    else:
        assert problem is not None and found in problem


def test_the_project_cites_only_its_own_files():
    """The README, docs and sources name no file outside the repository (a design brief)."""
    texts = [WS / 'README.md', *sorted((WS / 'docs').glob('*.md')), *_python_files(WS)]
    outside = ('DESIGN' + '.md', '../' + 'shared')       # split: this file is scanned too
    bad = [f'{p.relative_to(WS)}:{i}: {line.strip()[:80]}'
           for p in texts
           for i, line in enumerate(p.read_text(encoding='utf-8').splitlines(), start=1)
           if any(name in line for name in outside)]
    assert bad == []
