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
Scenario plant and current.

The plant defaults, the ``plants`` section, ``current``, the ``--plant`` / ``--current``
helper and its one-line errors (pure, no ROS).
"""

import json
import math

from auv_bringup import runner
from auv_bringup.graph_params import build_configs, node_flat_params
from auv_bringup.scenario import (
    cli_overrides, load_scenario, parse_current, PLANT_DEFAULTS, ScenarioError)
from auv_common.core.util import find_config
from auv_dynamics_sim.current import CurrentConfig
import pytest
import yaml

FOSSEN = PLANT_DEFAULTS['fossen']


def _file(tmp_path, text, name='s.yaml'):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_no_plant_option_changes_nothing():
    for name in ('scenario1', 'scenario2', 'scenario3'):
        base = load_scenario(name).data
        assert load_scenario(name, overrides=cli_overrides()).data == base
        assert load_scenario(name, overrides=cli_overrides(plant='seed')).data == base
        c = base['current']
        assert c['model'] == 'constant' and c['speed'] == 0.0
        assert base['formation']['guidance'] == 'lookahead'


def test_plant_option_brings_the_fossen_controller_and_guidance():
    sc = load_scenario('scenario1', overrides=cli_overrides(plant='fossen'))
    d = sc.data
    assert d['vehicle']['profile'] == 'fossen'
    assert d['vehicle']['params_file'] == 'remus100_fossen.yaml'
    for key, val in FOSSEN['controller'].items():
        assert d['controller'][key] == val, key
    for key, val in FOSSEN['formation'].items():
        assert d['formation'][key] == val, key
    # the rest of the scenario is the file's
    base = load_scenario('scenario1').data
    assert d['target'] == base['target'] and d['time'] == base['time']
    cfg = build_configs(sc)
    assert cfg.vehicle_params.profile == 'fossen' and cfg.initial_states.shape == (3, 8)
    assert cfg.planners[0].u_max == 2.5                    # the fossen file's rated speed
    assert cfg.planners[1].guidance.law == 'ilos'
    assert cfg.controllers[0].law == 'improved' and cfg.controllers[0].effective_mask is False


def test_a_fossen_file_says_what_it_wants_and_the_defaults_fill_the_rest(tmp_path):
    text = find_config('scenario1.yaml', 'auv_bringup').read_text()
    raw = yaml.safe_load(text)
    raw['vehicle'] = {'profile': 'fossen'}
    raw['controller'] = {'ki': 1.0}
    raw['formation'].pop('lookahead')
    p = _file(tmp_path, yaml.safe_dump(raw))
    d = load_scenario(p).data
    assert d['vehicle']['params_file'] == 'remus100_fossen.yaml'
    assert d['controller']['ki'] == 1.0                                   # the file's
    assert d['controller']['law'] == 'improved'                           # the default's
    assert d['formation']['lookahead'] == 15.0
    # its own plants section wins over both; --plant seed takes the file's keys alone
    raw['plants'] = {'fossen': {'controller': {'ki': 3.0}}, 'seed': {'time': {'dt': 0.1}}}
    p = _file(tmp_path, yaml.safe_dump(raw))
    assert load_scenario(p).data['controller']['ki'] == 3.0
    s = load_scenario(p, overrides=cli_overrides(plant='seed')).data
    assert s['time']['dt'] == 0.1 and s['controller']['law'] == 'seed'
    assert s['vehicle']['params_file'] == 'remus100.yaml'


def test_plants_section_of_a_thesis_file_applies_only_to_that_plant(tmp_path):
    raw = yaml.safe_load(find_config('scenario1.yaml', 'auv_bringup').read_text())
    raw['plants'] = {'fossen': {'formation': {'ilos_kappa': 0.5}}}
    p = _file(tmp_path, yaml.safe_dump(raw))
    assert load_scenario(p).data == load_scenario('scenario1').data      # the seed run
    f = load_scenario(p, overrides=cli_overrides(plant='fossen')).data
    assert f['formation']['ilos_kappa'] == 0.5 and f['formation']['guidance'] == 'ilos'


def test_current_option_and_section():
    sc = load_scenario('scenario3', overrides=cli_overrides(current='0.3,90'))
    c = sc.data['current']
    assert (c['model'], c['speed'], c['direction_deg']) == ('constant', 0.3, 90.0)
    flat = node_flat_params(sc)['/auv1/dynamics_sim']
    assert flat['current_speed'] == 0.3 and math.isclose(flat['current_direction'],
                                                         math.pi / 2)
    cfg = build_configs(sc).current
    assert isinstance(cfg, CurrentConfig) and cfg.dt == sc.dt and cfg.seed == sc.seed
    walk = load_scenario('scenario1', overrides={'current': {
        'model': 'random_walk', 'speed': 0.5, 'direction_deg': 30.0, 'speed_sigma': 0.007,
        'direction_sigma_deg': 0.5, 'speed_limits': [0.3, 0.8],
        'direction_limits_deg': [10.0, 50.0], 'speed_tau_s': math.inf, 'seed': 9}})
    w = build_configs(walk).current
    assert w.model == 'random_walk' and w.speed_tau == math.inf and w.seed == 9
    assert math.isclose(w.direction_limits[1], math.radians(50.0))
    assert parse_current((0.2, -45)) == (0.2, -45.0)


@pytest.mark.parametrize('kw, msg', [
    ({'plant': 'remus'}, "--plant: expected one of seed, coupled, fossen, found 'remus'"),
    ({'current': '0.3'}, '--current: expected SPEED,DIRECTION_DEG'),
    ({'current': '-0.3,90'}, "found '-0.3,90'"),
    ({'current': 'fast,north'}, "found 'fast,north'"),
    ({'current': 'nan,0'}, "found 'nan,0'"),
    ({'current': '0.3,90,1'}, "found '0.3,90,1'"),
])
def test_bad_plant_and_current_options_one_line(kw, msg):
    with pytest.raises(ScenarioError) as ei:
        cli_overrides(**kw)
    assert msg in str(ei.value) and '\n' not in str(ei.value)


@pytest.mark.parametrize('over, key, found', [
    ({'vehicle': {'profile': 'remus'}}, 'vehicle.profile', "'remus'"),
    ({'current': {'model': 'tidal'}}, 'current.model', "'tidal'"),
    ({'current': {'speed': -0.1}}, 'current.speed', '-0.1'),
    ({'current': {'direction_deg': 'north'}}, 'current.direction_deg', "'north'"),
    ({'current': {'speed_tau_s': 0.0}}, 'current.speed_tau_s', '0.0'),
    ({'current': {'speed_limits': [0.8, 0.3]}}, 'current.speed_limits', '[0.8, 0.3]'),
    ({'current': {'model': 'random_walk', 'speed': 0.5, 'speed_limits': [0.6, 0.8]}},
     'current.speed_limits', '[0.6, 0.8]'),
    ({'current': {'model': 'random_walk', 'direction_deg': 0.0,
                  'direction_limits_deg': [-200.0, 10.0]}},
     'current.direction_limits_deg', '[-200.0, 10.0]'),
    ({'current': {'sped': 0.3}}, 'current.sped', 'unknown key'),
    ({'formation': {'guidance': 'alos'}}, 'formation.guidance', "'alos'"),
    ({'controller': {'sched_on': 'target'}}, 'controller.sched_on', "'target'"),
])
def test_bad_scenario_values_one_line(over, key, found):
    with pytest.raises(ScenarioError) as ei:
        load_scenario('scenario1', overrides=over)
    msg = str(ei.value)
    assert 'scenario1.yaml' in msg and key in msg and found in msg and '\n' not in msg


@pytest.mark.parametrize('plants, msg', [
    ({'remus': {}}, 'unknown key plants.remus; expected one of: seed, coupled, fossen'),
    ({'fossen': {'water': {}}}, 'unknown key plants.fossen.water'),
    ({'fossen': {'controller': {'law': 'magic'}}},
     "key plants.fossen.controller.law: expected one of 'seed', 'improved', found 'magic'"),
    ({'fossen': {'current': {'speed': -1.0}}},
     'key plants.fossen.current.speed: expected a number >= 0, found -1.0'),
    ({'fossen': {'vehicle': {'profile': 'seed'}}},
     'key plants.fossen.vehicle.profile: expected nothing'),
    ({'fossen': 3}, 'key plants.fossen: expected a mapping'),
    ([1, 2], 'key plants: expected a mapping'),
])
def test_bad_plants_section_one_line(tmp_path, plants, msg):
    raw = yaml.safe_load(find_config('scenario1.yaml', 'auv_bringup').read_text())
    raw['plants'] = plants
    p = _file(tmp_path, yaml.safe_dump(raw))
    with pytest.raises(ScenarioError) as ei:
        load_scenario(p)
    assert msg in str(ei.value) and str(p) in str(ei.value) and '\n' not in str(ei.value)


@pytest.mark.parametrize('args, msg', [
    (['--plant', 'remus'], 'run_scenario: --plant: expected one of seed, coupled, fossen, '
                           "found 'remus'"),
    (['--current', '0.3;90'], 'run_scenario: --current: expected SPEED,DIRECTION_DEG'),
])
def test_runner_cli_rejects_bad_options_with_one_line(capsys, tmp_path, args, msg):
    rc = runner.main(['scenario1', '--duration', '1', '--out', str(tmp_path / 'o'), *args])
    err = capsys.readouterr().err.strip().splitlines()
    assert rc == 2 and err == [err[0]] and err[0].startswith(msg)
    assert not (tmp_path / 'o').exists()


def test_make_params_takes_the_same_options(capsys, tmp_path):
    from auv_bringup.graph_params import main
    assert main(['scenario1', '--out', str(tmp_path / 'p'), '--current', '0.3,150',
                 '--no-record']) == 0
    doc = yaml.safe_load((tmp_path / 'p' / 'params.yaml').read_text())
    dyn = doc['/auv2/dynamics_sim']['ros__parameters']
    assert dyn['current_speed'] == 0.3 and dyn['current_model'] == 'constant'
    assert math.isclose(dyn['current_direction'], math.radians(150.0))
    assert 'current_speed_limits' not in dyn              # no empty arrays in a params file
    clock = doc['/sim_clock']['ros__parameters']          # it publishes /ocean/current
    assert {k: v for k, v in clock.items() if k.startswith('current_')} == {
        k: v for k, v in dyn.items() if k.startswith('current_')}
    capsys.readouterr()
    assert main(['scenario3', '--out', str(tmp_path / 'f'), '--plant', 'fossen',
                 '--current=0.25,-30', '--vehicles', '4']) == 0
    run = json.loads((tmp_path / 'f' / 'run.json').read_text())
    assert run['plant'] == 'fossen' and run['current']['model'] == 'constant'
    assert (run['current']['speed'], run['current']['direction_deg']) == (0.25, -30.0)
    want = load_scenario('scenario3', n_vehicles=4, overrides=cli_overrides(
        plant='fossen', current='0.25,-30')).data
    assert load_scenario(str(tmp_path / 'f' / 'resolved_scenario.yaml')).data == want
    rec = yaml.safe_load((tmp_path / 'f' / 'params.yaml').read_text())['/recorder']
    assert str((tmp_path / 'f' / 'resolved_scenario.yaml').resolve()) in rec[
        'ros__parameters']['config_files']
    assert main(['scenario1', '--out', str(tmp_path / 'q'), '--plant', 'remus']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == ['make_params: --plant: expected one of seed, coupled, fossen, found '
                   "'remus'"]
