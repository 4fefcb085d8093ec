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
Every package's package.xml declares what its code imports (ROS 2 packaging).

The Python sources of each package under ``src/`` are parsed (``ast``, so imports inside
functions count too) and every imported top-level module that is not the standard
library and not the package itself is mapped to its rosdep key (:data:`KEYS`; a
workspace package's key is its name).  Package code (the module folder, ``launch/``)
needs the key as ``exec_depend`` or ``depend``; test code (``test/``) as one of those or
``test_depend``.  ``setup.py`` is the build's own and is skipped.

A module missing from :data:`KEYS` fails the test by name, so a new dependency cannot
slip in without a key.  Keys that rosdep's public rules lack (``python3-mcap``,
``python3-dask``, ``python3-distributed``, ``python3-zstandard``) are defined in the
repository's ``rosdep.yaml``; this test checks that file too.  A test's helper module
next to it (in the package's ``test/``) is not a dependency; a package's ``testing``
subpackage (``auv_common.testing``) is test support, so its imports are test dependencies.
A package's tests never import the workspace's own ``test/`` helpers: ``colcon test``
runs a package without them.
"""

from __future__ import annotations

import ast
import os
from pathlib import Path
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import pytest
import yaml

WS = Path(__file__).resolve().parents[1]
SRC = WS / 'src'
PACKAGES = sorted(p.parent for p in SRC.glob('*/package.xml'))

# top-level module -> rosdep key (ROS packages: their own name)
KEYS = {
    'numpy': 'python3-numpy',
    'scipy': 'python3-scipy',
    'yaml': 'python3-yaml',
    'matplotlib': 'python3-matplotlib',
    'mcap': 'python3-mcap',
    'mcap_ros2': 'mcap-ros2-support',
    'rosbags': 'python3-rosbags-pip',
    'dask': 'python3-dask',
    'distributed': 'python3-distributed',
    'tqdm': 'python3-tqdm',
    'pytest': 'python3-pytest',
    'xdist': 'python3-pytest-xdist',
    'psutil': 'python3-psutil',
    'zstandard': 'python3-zstandard',
    **{name: name for name in (
        'rclpy', 'rcl_interfaces', 'std_msgs', 'geometry_msgs', 'nav_msgs', 'sensor_msgs',
        'builtin_interfaces', 'rosgraph_msgs', 'diagnostic_msgs', 'visualization_msgs',
        'ament_index_python', 'rosidl_parser', 'rosidl_runtime_py', 'launch', 'launch_ros',
        'ament_flake8', 'ament_pep257')},
}
# keys the public rosdep rules do not define (rosdep.yaml in the repository does)
LOCAL_KEYS = {'python3-mcap', 'python3-dask', 'python3-distributed', 'python3-zstandard'}
# the workspace's own test helpers (test/ at the root): for the root tests only
ROOT_TEST_MODULES = {p.stem for p in (WS / 'test').glob('*.py')} | {'conftest'}


# workspace dependencies a package needs at run time without importing them
RUNTIME_ONLY = {
    ('auv_bringup', 'auv_bag'): 'nodes.txt and the launcher start its recorder',
    ('auv_cli', 'auv_bag'): 'auv bag ... imports it by name (importlib)',
    ('auv_cli', 'auv_analysis'): 'auv analyze imports it by name (importlib)',
    ('auv_cli', 'auv_bringup'): 'auv run-scenario ... import it by name (importlib)',
    ('auv_cli', 'auv_sweep'): 'auv sweep and auv evaluate import it by name (importlib)',
    **{('auv_sweep', p): 'its sources enter every case key (backends.CODE_PACKAGES)'
       for p in ('auv_dynamics_sim', 'auv_lq_controller', 'formation_planner', 'target_sim')},
}
# test code that imports a package above its own: declaring it would make a cycle that colcon
# cannot order (test_depend counts), so it is allowed here, by name and reason, instead
TEST_ONLY_UPWARD = {
    ('auv_analysis', 'auv_bringup'): 'the reference histories come from the runner',
}


def _stdlib(mod: str) -> bool:
    return mod in sys.stdlib_module_names or mod == '__future__'


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text(encoding='utf-8'), filename=str(path))
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Import):
            out |= {a.name.split('.')[0] for a in node.names}
        elif isinstance(node, ast.ImportFrom) and node.level == 0 and node.module:
            out.add(node.module.split('.')[0])
    return out


def _declared(pkg: Path) -> tuple[set[str], set[str]]:
    """(run-time keys, test keys) of a package.xml."""
    root = ET.parse(pkg / 'package.xml').getroot()
    run = {e.text.strip() for tag in ('depend', 'exec_depend') for e in root.iter(tag)}
    test = run | {e.text.strip() for e in root.iter('test_depend')}
    return run, test


def _sources(pkg: Path) -> tuple[list[Path], list[Path]]:
    """(package code, test code) of a package (no setup.py, no build output)."""
    code, tests = [], []
    for f in sorted(pkg.rglob('*.py')):
        rel = f.relative_to(pkg)
        if rel.name == 'setup.py' or rel.parts[0] in ('build', 'install'):
            continue
        is_test = rel.parts[0] == 'test' or rel.parts[:2] == (pkg.name, 'testing')
        (tests if is_test else code).append(f)
    return code, tests


def _missing(pkg: Path) -> list[str]:
    workspace = {p.name for p in PACKAGES}
    run, test = _declared(pkg)
    code, tests = _sources(pkg)
    problems = []
    local = {f.stem for f in tests}
    for files, have, kind in ((code, run, 'exec_depend'), (tests, test, 'test_depend')):
        for f in files:
            for mod in sorted(_imports(f)):
                if _stdlib(mod) or mod == pkg.name:
                    continue
                if kind == 'test_depend' and mod in local:
                    continue
                if kind == 'test_depend' and mod in ROOT_TEST_MODULES:
                    problems.append(f"{f.relative_to(pkg.parent)}: imports the workspace's "
                                    f'test helper {mod!r}; expected auv_common.testing '
                                    '(colcon test runs a package without the root test/)')
                    continue
                if mod in workspace:
                    key = mod
                elif mod in KEYS:
                    key = KEYS[mod]
                else:
                    problems.append(f'{f.relative_to(pkg.parent)}: imports {mod!r}, which has no '
                                    f'rosdep key in test_package_deps.KEYS')
                    continue
                if key not in have and (
                        kind == 'exec_depend' or (pkg.name, key) not in TEST_ONLY_UPWARD):
                    problems.append(f'{pkg.name}/package.xml: expected <{kind}>{key}</{kind}> '
                                    f'(imported by {f.relative_to(pkg)}), found none')
    return sorted(set(problems))


@pytest.mark.parametrize('pkg', PACKAGES, ids=lambda p: p.name)
def test_package_xml_declares_every_import(pkg):
    assert _missing(pkg) == []


def _unused(pkg: Path) -> list[str]:
    """
    Return the workspace packages declared as run-time dependencies the code never imports.

    A sideways dependency that is not there misstates the architecture.
    """
    workspace = {p.name for p in PACKAGES}
    run, _ = _declared(pkg)
    code, _ = _sources(pkg)
    used = set().union(*(_imports(f) for f in code)) if code else set()
    return [f'{pkg.name}/package.xml: declares {k} but nothing imports it'
            for k in sorted(run & workspace)
            if k not in used and (pkg.name, k) not in RUNTIME_ONLY]


@pytest.mark.parametrize('pkg', PACKAGES, ids=lambda p: p.name)
def test_package_xml_declares_no_unused_workspace_package(pkg):
    assert _unused(pkg) == []


def test_the_audit_sees_a_missing_dependency(tmp_path):
    """The check itself: an import without its key is reported, with the key named."""
    pkg = tmp_path / 'demo_pkg'
    (pkg / 'demo_pkg').mkdir(parents=True)
    (pkg / 'test').mkdir()
    (pkg / 'package.xml').write_text(
        '<package format="3"><name>demo_pkg</name><exec_depend>python3-numpy</exec_depend>'
        '</package>')
    (pkg / 'demo_pkg' / 'a.py').write_text(
        'import os\nimport numpy\n\ndef f():\n    from scipy import linalg\n    return linalg\n')
    (pkg / 'test' / 'test_a.py').write_text('import pytest\nimport demo_pkg\n')
    assert _missing(pkg) == [
        'demo_pkg/package.xml: expected <exec_depend>python3-scipy</exec_depend> (imported '
        'by demo_pkg/a.py), found none',
        'demo_pkg/package.xml: expected <test_depend>python3-pytest</test_depend> (imported '
        'by test/test_a.py), found none']


def test_keys_rosdep_lacks_are_defined_in_the_repository():
    rules = yaml.safe_load((WS / 'rosdep.yaml').read_text())
    assert set(rules) >= LOCAL_KEYS
    for key in LOCAL_KEYS:
        assert rules[key]['ubuntu']['pip']['packages'], key


def test_colcon_can_order_the_workspace():
    """
    Every dependency kind counts for colcon's order (test_depend too).

    A cycle stops ``colcon build`` on a fresh clone before anything is built, so it is
    checked with the real colcon, not with a copy of its rules.
    """
    colcon = shutil.which('colcon') or str(Path(sys.executable).parent / 'colcon')
    out = subprocess.run([colcon, 'list', '--topological-order', '--names-only',
                          '--base-paths', str(SRC)],
                         capture_output=True, text=True, cwd=WS, timeout=120,
                         env={**os.environ, 'COLCON_LOG_PATH': os.devnull})
    assert out.returncode == 0, out.stderr.strip()
    assert sorted(out.stdout.split()) == sorted(p.name for p in PACKAGES)


def test_upward_test_imports_are_not_declared():
    """An allowed upward test import is not also declared (that is the cycle itself)."""
    for (pkg, dep), why in TEST_ONLY_UPWARD.items():
        _, test = _declared(SRC / pkg)
        assert dep not in test, f'{pkg}/package.xml declares {dep} ({why}): a colcon cycle'
