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

"""launch/formation.launch.py: its arguments and node list, checked without ``launch``."""

import importlib.util
from pathlib import Path

import pytest

LAUNCH = Path(__file__).resolve().parents[1] / 'launch' / 'formation.launch.py'


@pytest.fixture(scope='module')
def launch_module():
    spec = importlib.util.spec_from_file_location('formation_launch', LAUNCH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)            # imports no launch / launch_ros at module level
    return mod


def test_arguments(launch_module):
    names = [a[0] for a in launch_module.ARGUMENTS]
    assert names == ['scenario', 'vehicles', 'duration', 'mode', 'rtf', 'record', 'out']
    defaults = {a[0]: a[1] for a in launch_module.ARGUMENTS}
    assert defaults['scenario'] == 'scenario1' and defaults['mode'] == 'lockstep'
    assert all(a[2] for a in launch_module.ARGUMENTS)          # every one described


def test_node_list_is_the_launchers(launch_module, tmp_path):
    """The launch file starts what make_params writes into nodes.txt, same params file."""
    out = tmp_path / 'run'
    nodes = launch_module.node_entries({'scenario': 'scenario3', 'vehicles': '5',
                                        'duration': '30', 'out': str(out)})
    lines = (out / 'nodes.txt').read_text().split('\n')[:-1]
    assert [f"{n['package']} {n['executable']} {n['namespace'] or '/'} {n['name']}"
            for n in nodes] == lines
    assert len(nodes) == 5 * 3 + 4 and nodes[-1]['executable'] == 'sim_clock'
    assert 'auv_acomms acoustic_channel / acoustic_channel' in lines
    assert {tuple(n['parameters']) for n in nodes} == {(str(out / 'params.yaml'),)}
    text = (out / 'params.yaml').read_text()
    assert 'n_steps: 600' in text and '/auv4/formation_planner' in text


def test_node_list_without_recorder_and_bad_scenario(launch_module, tmp_path):
    nodes = launch_module.node_entries({'scenario': 'scenario1', 'record': 'false',
                                        'out': str(tmp_path / 'r')})
    assert 'recorder' not in [n['name'] for n in nodes]
    with pytest.raises(ValueError, match='unknown scenario'):
        launch_module.node_entries({'scenario': 'scenario9', 'out': str(tmp_path / 'x')})
