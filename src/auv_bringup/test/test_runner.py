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

"""The monolithic runner: scenarios 1-3 end in the tracking formation (issue 2)."""

import json

from auv_analysis.metrics import compute_metrics
from auv_bringup import runner
from auv_bringup.scenario import load_scenario
import numpy as np
import pytest

TOL = 0.5   # m: spacing within 0.5 m of W, lead range within 0.5 m of L


@pytest.fixture(scope='module')
def results():
    return {name: runner.run(load_scenario(name)) for name in
            ('scenario1', 'scenario2', 'scenario3')}


@pytest.mark.parametrize('name', ['scenario1', 'scenario2', 'scenario3'])
def test_scenario_ends_in_tracking_formation(results, name):
    r = results[name]
    m = compute_metrics(r.histories)
    assert m['mode_switch_time_s'] is not None and m['mode_switch_time_s'] > 0.0, \
        'the group starts in search and switches after a detection'
    assert m['all_tracking_at_end']
    assert abs(m['lead_range_steady_m'] - 15.0) < TOL, m['lead_range_steady_m']
    assert len(m['spacing']) == 2
    for pair, s in m['spacing'].items():
        assert abs(s['steady_m'] - 10.0) < TOL, (pair, s)
    for v in m['vehicles']:
        assert v['range_error_steady_m'] < TOL
        assert v['settling_time_s'] == v['settling_time_s'], 'range error settles'


def test_group_starts_in_search_and_every_vehicle_switches(results):
    h = results['scenario1'].histories
    assert np.all(h.mode[0] == 0)
    switch = [np.argmax(h.mode[:, i] == 1) for i in range(3)]
    # the detecting vehicle switches first, the others one step later (acoustic relay)
    assert max(switch) - min(switch) <= 1


def test_seed_law_keeps_its_structural_range_error(results):
    """1.62 Vt^2 = (K(1,4:5) + 5) e: 1.62 * 1.5^2 / 15 = 0.243 m behind the reference."""
    m = compute_metrics(results['scenario1'].histories)
    assert m['vehicles'][0]['range_error_steady_m'] == pytest.approx(0.243, abs=0.01)


def test_fixed_gain_loses_the_inside_wing_in_the_turn():
    """The seed's fixed gain, linearised at the search heading, fails scenario 3."""
    sc = load_scenario('scenario3', overrides={'controller': {'gain_policy': 'fixed'}})
    m = compute_metrics(runner.run(sc).histories)
    worst = max(v['range_error_steady_m'] for v in m['vehicles'])
    assert worst > 2.0


def test_improved_law_removes_the_steady_range_error():
    sc = load_scenario('scenario1', overrides={'controller': {'law': 'improved',
                                                              'gain_policy': 'scheduled'}})
    m = compute_metrics(runner.run(sc).histories)
    assert max(v['range_error_steady_m'] for v in m['vehicles']) < 0.05
    assert abs(m['lead_range_steady_m'] - 15.0) < 0.05


def test_deterministic():
    a = runner.run(load_scenario('scenario2', duration=40.0))
    b = runner.run(load_scenario('scenario2', duration=40.0))
    assert np.array_equal(a.histories.x, b.histories.x)
    assert np.array_equal(a.histories.tau, b.histories.tau)


@pytest.mark.parametrize('n', [1, 5])
def test_other_group_sizes_track(n):
    r = runner.run(load_scenario('scenario1', n_vehicles=n))
    m = compute_metrics(r.histories)
    assert m['all_tracking_at_end']
    assert abs(m['lead_range_steady_m'] - 15.0) < TOL
    assert len(m['spacing']) == n - 1
    for s in m['spacing'].values():
        assert abs(s['steady_m'] - 10.0) < TOL


def test_cli_writes_histories_and_metrics(tmp_path, capsys):
    assert runner.main(['scenario1', '--duration', '30', '--out', str(tmp_path)]) == 0
    m = json.loads((tmp_path / 'metrics.json').read_text())
    assert m['scenario'] == 'scenario1' and m['n_vehicles'] == 3
    with np.load(tmp_path / 'histories.npz') as z:
        assert z['x'].shape == (600, 3, 6)
    header = (tmp_path / 'histories.csv').read_text().splitlines()[0]
    assert header.startswith('t,target_X') and 'auv2_rudder' in header
    assert 'lead range to target' in capsys.readouterr().out


@pytest.mark.parametrize('args, text', [
    (['scenario9'], 'unknown scenario'),
    (['scenario1', '--vehicles', '0'], '--vehicles'),
])
def test_cli_errors_exit_2_with_one_line(args, text, capsys):
    assert runner.main(args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and text in err[0]
