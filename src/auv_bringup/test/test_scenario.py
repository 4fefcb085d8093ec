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

"""Scenario files: validation errors name file, key, expected and found; scaling works."""

import math

from auv_bringup.graph_params import build_configs
from auv_bringup.scenario import load_scenario, ScenarioError
import pytest


@pytest.mark.parametrize('name', ['scenario1', 'scenario2', 'scenario3'])
def test_shipped_scenarios_load(name):
    sc = load_scenario(name)
    assert sc.name == name
    assert sc.dt == 0.05
    assert sc.n_vehicles == 3
    assert sc.n_steps == round(sc.data['time']['duration'] / 0.05)
    assert sc.data['controller']['gain_policy'] == 'printed'


@pytest.mark.parametrize('overrides, key, found', [
    ({'time': {'dt': -0.1}}, 'time.dt', '-0.1'),
    ({'time': {'dt': 'fast'}}, 'time.dt', "'fast'"),
    ({'target': {'speed': 0}}, 'target.speed', '0'),
    ({'controller': {'R_diag': [5.0]}}, 'controller.R_diag', '[5.0]'),
    ({'controller': {'Q_diag': [0, 0, 0, -1, 500, 1500]}}, 'controller.Q_diag', '-1'),
    ({'controller': {'law': 'magic'}}, 'controller.law', "'magic'"),
    ({'formation': {'n_vehicles': 0}}, 'formation.n_vehicles', '0'),
    ({'sonar': {'p_detect': 1.5}}, 'sonar.p_detect', '1.5'),
    ({'formation': {'search': {'type': 'slots', 'slots': [[0, 0], [1, 1]]}}},
     'formation.search.slots', 'found 2'),
    ({'formation': {'bogus': 1}}, 'formation.bogus', 'unknown key'),
])
def test_bad_values_name_file_key_expected_found(overrides, key, found):
    with pytest.raises(ScenarioError) as exc:
        load_scenario('scenario1', overrides=overrides)
    msg = str(exc.value)
    assert 'scenario1.yaml' in msg
    assert key in msg
    assert found in msg
    assert 'expected' in msg
    assert '\n' not in msg


def test_missing_required_key(tmp_path):
    p = tmp_path / 'bad.yaml'
    p.write_text('name: bad\ntime: {duration: 10.0}\n')
    with pytest.raises(ScenarioError, match=r'bad\.yaml: missing required key time\.dt'):
        load_scenario(p)


def test_not_yaml_and_not_a_mapping(tmp_path):
    p = tmp_path / 'x.yaml'
    p.write_text('name: [unclosed\n')
    with pytest.raises(ScenarioError, match='not valid YAML'):
        load_scenario(p)
    p.write_text('- a\n- b\n')
    with pytest.raises(ScenarioError, match='top level'):
        load_scenario(p)


def test_unknown_scenario_lists_the_shipped_ones():
    with pytest.raises(ScenarioError, match='unknown scenario.*scenario1, scenario2, scenario3'):
        load_scenario('scenario42')


@pytest.mark.parametrize('n', [1, 2, 5, 9])
def test_formation_scales_to_n_vehicles(n):
    cfg = build_configs(load_scenario('scenario1', n_vehicles=n))
    assert cfg.initial_states.shape == (n, 6)
    assert len(cfg.controllers) == len(cfg.planners) == n
    # every vehicle starts in its own search slot, on the search heading, at the start speed
    pos = cfg.initial_states[:, 3:5]
    d = [math.dist(pos[i], pos[j]) for i in range(n) for j in range(i)]
    assert not d or min(d) > 1.0
    assert all(abs(s[5] - math.pi / 2) < 1e-12 for s in cfg.initial_states)
    assert all(s[0] == 0.1 for s in cfg.initial_states)


def test_search_triangle_lead_in_front():
    cfg = build_configs(load_scenario('scenario1'))
    X0, Y0 = cfg.initial_states[0, 3:5]
    assert (X0, Y0) == (0.0, 0.0)
    # heading north: the two wings are 10 m behind (south), one on each side
    wings = cfg.initial_states[1:, 3:5]
    assert sorted(round(x, 9) for x in wings[:, 0]) == [-10.0, 10.0]
    assert all(abs(y + 10.0) < 1e-9 for y in wings[:, 1])


def test_write_params_writes_the_run_description_the_recorder_attaches(tmp_path):
    import json

    import yaml

    from auv_bringup.graph_params import write_params
    sc = load_scenario('scenario1', n_vehicles=4, duration=20.0)
    write_params(sc, tmp_path)
    run = json.loads((tmp_path / 'run.json').read_text())
    cfg = build_configs(sc)
    assert run['format'] == 'auv_run/1' and run['scenario'] == 'scenario1'
    assert (run['n_vehicles'], run['dt'], run['n_steps'], run['seed']) == (4, 0.05, 400, 1)
    assert (run['L'], run['W'], run['mode']) == (15.0, 10.0, 'lockstep')
    assert run['track_slots'] == cfg.track_slots.tolist()
    assert run['search_slots'] == cfg.search_slots.tolist()
    assert run['thrust_max'] == cfg.vehicle_params.thrust_max
    assert run['rudder_max'] == cfg.vehicle_params.rudder_max
    params = yaml.safe_load((tmp_path / 'params.yaml').read_text())
    recorder = params['/recorder']['ros__parameters']
    assert recorder['config_files'][-1] == str((tmp_path / 'run.json').resolve())
    assert recorder['compression'] == 'zstd'
    assert 'auv_bag record / recorder' in (tmp_path / 'nodes.txt').read_text().splitlines()
