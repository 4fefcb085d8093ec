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
Every YAML file the project reads refuses duplicate keys and non-UTF-8 bytes in one line.

The readers: scenarios (auv_bringup.scenario), sweep specs and conditions files
(auv_sweep), vehicle parameter files (auv_dynamics_sim, both plants), the Table 4.1 set-up
and ``analyze --scenario FILE``.  Each goes through ``auv_common.core.util.load_yaml_strict``;
here each is fed a copy of a shipped file with one key repeated, and one with a Latin-1 byte,
and must fail with one line naming the file, the key and the line (the byte offset).
Pure: no ROS, no processes except the ``analyze`` and ``run_scenario`` command lines.
"""

from pathlib import Path
import subprocess
import sys

from auv_common.core.util import find_config
import pytest

WS = Path(__file__).resolve().parents[1]


def _dup_key(path: Path, out: Path) -> tuple[Path, str, int]:
    """``out``: ``path`` with its first ``key: scalar`` line (any depth) written twice."""
    lines = path.read_text().splitlines()
    for i, line in enumerate(lines):
        body = line.strip()
        if body and body[0] not in '#-' and ':' in body:
            key, rest = body.split(':', 1)
            if rest.split('#')[0].strip():
                out.write_text('\n'.join(lines[:i + 1] + [line] + lines[i + 1:]) + '\n')
                return out, key.strip(), i + 2
    raise AssertionError(f'{path}: no scalar key')


def _latin1(path: Path, out: Path) -> tuple[Path, int]:
    """``out``: ``path`` with a comment holding the Latin-1 byte 0xe9 appended."""
    data = path.read_bytes() + b'# caf\xe9\n'
    out.write_bytes(data)
    return out, data.index(b'\xe9')


def _readers():
    from auv_bringup.scenario import load_scenario
    from auv_dynamics_sim.fossen import load_fossen
    from auv_dynamics_sim.model import load_params
    from auv_lq_controller.table41 import load_table41
    from auv_sweep.conditions import load_conditions
    from auv_sweep.spec import load_spec
    sweeps = find_config('sweeps/loss_latency.yaml', 'auv_sweep')
    return [
        ('scenario', find_config('scenario1.yaml', 'auv_bringup'), load_scenario),
        ('sweep spec', sweeps, load_spec),
        ('conditions', sweeps.parent / 'conditions' / 'formation.yaml', load_conditions),
        ('vehicle params', find_config('remus100.yaml', 'auv_dynamics_sim'), load_params),
        ('fossen params', find_config('remus100_fossen.yaml', 'auv_dynamics_sim'),
         load_fossen),
        ('table 4.1', find_config('table4_1.yaml', 'auv_lq_controller'), load_table41),
    ]


@pytest.mark.parametrize('which', range(6))
def test_duplicate_key_and_latin1_are_one_line_errors(tmp_path, which):
    what, shipped, reader = _readers()[which]
    reader(shipped)                                 # the shipped file itself reads
    dup, key, line = _dup_key(shipped, tmp_path / shipped.name)
    with pytest.raises(ValueError) as ei:
        reader(dup)
    msg = str(ei.value)
    assert '\n' not in msg, (what, msg)
    assert msg.startswith(f'{dup}: duplicate key {key!r} at line {line} (first at line '
                          f'{line - 1})'), (what, msg)
    bad, off = _latin1(shipped, tmp_path / ('latin1_' + shipped.name))
    with pytest.raises(ValueError) as ei:
        reader(bad)
    assert str(ei.value).startswith(f'{bad}: not UTF-8 text: byte 0xe9 at offset {off} '), (
        what, str(ei.value))


def _run(args) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, '-m', *args], capture_output=True, text=True,
                          timeout=120)


def test_command_lines_print_one_line_and_exit_2(tmp_path):
    shipped = find_config('scenario1.yaml', 'auv_bringup')
    dup, key, line = _dup_key(shipped, tmp_path / 'scenario_dup.yaml')
    r = _run(['auv_bringup.runner', str(dup), '--out', str(tmp_path / 'out')])
    assert r.returncode == 2, r.stderr
    err = r.stderr.strip().splitlines()
    assert len(err) == 1 and f'{dup}: duplicate key {key!r} at line {line}' in err[0], err
    # analyze --scenario FILE (a runner folder needs none: give a bag-less path first)
    bad, off = _latin1(shipped, tmp_path / 'scenario_latin1.yaml')
    from auv_analysis.run_info import from_argument
    with pytest.raises(ValueError, match=rf'^{bad}: not UTF-8 text: byte 0xe9 at offset '
                                         rf'{off} '):
        from_argument(str(bad), 3)
    with pytest.raises(ValueError, match=rf'^{dup}: duplicate key {key!r} at line {line} '):
        from_argument(str(dup), 3)
