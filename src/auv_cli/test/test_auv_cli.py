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

"""``auv``: the one workspace command on PATH, dispatching to the packages' mains."""

import importlib
import os
from pathlib import Path
import subprocess

from auv_cli import main as cli
import pytest

WS = Path(os.environ.get('AUV_WS', Path(__file__).resolve().parents[3]))


def _auv(*args, **kw):
    exe = WS / 'install' / 'auv_cli' / 'bin' / 'auv'
    assert exe.exists(), f'{exe} not installed (make build)'
    return subprocess.run([str(exe), *map(str, args)], capture_output=True, text=True,
                          timeout=120, env=dict(os.environ, PYTHONWARNINGS='ignore'), **kw)


def test_every_command_has_a_main():
    for words, (module, _) in cli.COMMANDS.items():
        assert callable(importlib.import_module(module).main), words


def test_help_lists_the_commands_and_unknown_ones_exit_2(capsys):
    assert cli.main(['--help']) == 0
    out = capsys.readouterr().out
    for name in ('bag info', 'bag play', 'bag record', 'analyze', 'run-scenario',
                 'make-params', 'bench'):
        assert f'auv {name} ' in out
    assert cli.main(['bag']) == 0 and 'auv bag play' in capsys.readouterr().out
    assert cli.main(['player']) == 2
    assert "unknown command 'player'" in capsys.readouterr().err
    assert cli.main(['bag', 'nope']) == 2


def test_env_sh_puts_auv_on_path_and_no_package_executable():
    probe = ('source scripts/env.sh >/dev/null && command -v auv && for e in play record info '
             'analyze bench make_params run_scenario player recorder lq_controller; do '
             'command -v "$e" | grep -q "/install/" && echo "ON PATH: $e"; done; true')
    clean = {'PATH': '/usr/local/bin:/usr/bin:/bin', 'HOME': os.environ.get('HOME', '/tmp')}
    p = subprocess.run(['bash', '-c', probe], cwd=WS, capture_output=True, text=True,
                       timeout=60, env=clean)
    assert p.returncode == 0, p.stderr
    lines = p.stdout.strip().splitlines()
    assert lines == [str(WS / 'install' / 'auv_cli' / 'bin' / 'auv')], p.stdout


def test_subcommands_run_the_packages_programs(tmp_path):
    p = _auv('make-params', 'scenario1', '--vehicles', '2', '--out', tmp_path / 'run')
    assert p.returncode == 0, p.stderr
    assert sorted(x.name for x in (tmp_path / 'run').iterdir()) == [
        'nodes.txt', 'params.yaml', 'resolved_scenario.yaml', 'run.json']
    p = _auv('analyze', tmp_path / 'nope')
    assert p.returncode == 2 and p.stderr.startswith(f'analyze: {tmp_path / "nope"}')
    p = _auv('bag', 'info', tmp_path / 'nope')
    assert p.returncode == 2 and p.stderr.startswith('info: error: ')
    p = _auv('bag', 'play', '--help')
    assert p.returncode == 0 and '--remap-prefix' in p.stdout
    p = _auv('run-scenario', 'scenario1', '--duration', '2', '--out', tmp_path / 'runner')
    assert p.returncode == 0 and (tmp_path / 'runner' / 'histories.npz').is_file(), p.stderr


@pytest.mark.parametrize('args', [['bag', 'info', '--help'], ['analyze', '--help'],
                                  ['bench', '--help'], ['make-params', '--help'],
                                  ['sweep', '--help'], ['evaluate', '--help']])
def test_help_of_each_command(args):
    p = _auv(*args)
    assert p.returncode == 0 and p.stdout.startswith('usage: '), p.stderr
