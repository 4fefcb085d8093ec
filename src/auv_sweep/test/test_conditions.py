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
Mission evaluation: verdicts on crafted runs, conditions file checks, ``auv_evaluate``.

Verdicts on crafted runs whose answers are known, the conditions file checks, and
``auv_evaluate`` on runner folders (exit 0 / 1 / 2).
"""

import json
import subprocess
import sys

from auv_analysis.metrics import compute_metrics, Histories
from auv_sweep import backends
from auv_sweep.conditions import ConditionsError, evaluate, parse_conditions
import numpy as np
import pytest
import yaml

DT = 0.5
T = np.arange(0.0, 100.0 + DT / 2, DT)          # 201 samples


def crafted(down=None) -> Histories:
    """
    Build a crafted run whose verdicts are known.

    Target along +x at 1 m/s; lead 15 m behind it, 2.0 m off its track until t = 30 s
    and 0.5 m after; auv1 3.0 m off its slot (0, +10) until t = 50 s, 0.2 m after; auv2 on
    its slot (0, -10).  Modes: track from 5 s (auv0), 6 s (auv1), 20 s (auv2).  ``down``:
    (vehicle, t0, t1) not alive in [t0, t1).
    """
    n = len(T)
    x = np.zeros((n, 3, 6))
    x[:, :, 0] = 1.0
    x[:, :, 3] = (T - 15.0)[:, None]
    x[:, 0, 4] = np.where(T < 30.0, 2.0, 0.5)
    x[:, 1, 4] = 10.0 + np.where(T < 50.0, 3.0, 0.2)
    x[:, 2, 4] = -10.0
    target = np.stack([T, np.zeros(n), np.zeros(n), np.ones(n)], axis=1)
    mode = np.zeros((n, 3), np.int8)
    for i, ts in enumerate((5.0, 6.0, 20.0)):
        mode[T >= ts, i] = 1
    alive = np.ones((n, 3), bool)
    if down:
        v, t0, t1 = down
        alive[(T >= t0) & (T < t1), v] = False
    return Histories(t=T, x=x, tau=np.zeros((n, 3, 2)), x_ref=x.copy(), target=target,
                     mode=mode, lead=np.zeros(n, np.int16), L=15.0, W=10.0,
                     track_slots=np.array([[0.0, 0.0], [0.0, 10.0], [0.0, -10.0]]),
                     alive=alive)


CONDITIONS = [
    {'name': 'lead on track', 'metric': 'target_frame.lead.cross_offset_max_steady_m',
     'op': '<', 'value': 1.0},
    {'name': 'every vehicle cross < 0.1', 'op': '<', 'value': 0.1,
     'metric': 'target_frame.vehicles.*.cross_error_max_steady_m'},
    {'name': 'lead cross after switch+30', 'series': 'lead_cross_offset_m',
     'after': 'switch+30', 'op': 'abs<', 'value': 1.0, 'fraction': 0.95},
    {'name': 'lead cross after switch+20', 'series': 'lead_cross_offset_m',
     'after': 'switch+20', 'op': 'abs<', 'value': 1.0, 'fraction': 0.95},
    {'name': 'no vehicle down', 'series': 'alive', 'op': '==', 'value': True},
    {'name': 'wings tracking by 12 s', 'series': 'mode', 'vehicles': 'wings',
     'reach': 'track', 'by': 12.0},
    {'name': 'wings tracking by 25 s', 'series': 'mode', 'vehicles': 'wings',
     'reach': 'track', 'by': 25},
    {'name': 'wings in slots after switch+50', 'series': 'slot_error_m', 'vehicles': 'wings',
     'after': 'switch+50', 'op': '<', 'value': 1.0},
    {'name': 'auv1 settles and stays', 'series': 'cross_error_m', 'vehicles': [1],
     'op': 'abs<', 'value': 1.0, 'by': 60.0, 'stay': True},
    {'name': 'auv1 cross before 40 s', 'series': 'cross_error_m', 'vehicles': [1],
     'after': 6.0, 'before': 40.0, 'op': '>', 'value': 2.5},
    {'name': 'switched', 'metric': 'mode_switch_time_s', 'op': '!=', 'value': None},
    {'name': 'no switch', 'metric': 'mode_switch_time_s', 'op': '==', 'value': None},
    {'name': 'typo', 'metric': 'target_frame.lead.crosss', 'op': '<', 'value': 1.0},
    {'name': 'separation', 'series': 'min_separation_m', 'op': '>=', 'value': 9.0},
]


def verdicts(h):
    conds = parse_conditions(CONDITIONS, 'test')
    return {v['name']: v for v in evaluate(conds, backends.json_ready(compute_metrics(h)),
                                           backends.series_from_histories(h))}


def test_verdicts_of_a_crafted_run():
    v = verdicts(crafted())
    expect = {'lead on track': True, 'every vehicle cross < 0.1': False,
              'lead cross after switch+30': True, 'lead cross after switch+20': False,
              'no vehicle down': True, 'wings tracking by 12 s': False,
              'wings tracking by 25 s': True, 'wings in slots after switch+50': True,
              'auv1 settles and stays': True, 'auv1 cross before 40 s': True,
              'switched': True, 'no switch': False, 'typo': False, 'separation': True}
    assert {k: x['passed'] for k, x in v.items()} == expect
    assert v['lead on track']['value'] == pytest.approx(0.5)
    # the first failing match is named: the lead is 0.5 m off its slot, auv1 0.2 m
    assert v['every vehicle cross < 0.1']['detail'] == (
        'target_frame.vehicles.0.cross_error_max_steady_m = 0.5 < 0.1 (1 of 3 matches hold)')
    assert v['lead cross after switch+30']['value'] == 1.0
    # window t >= 25 s: 151 samples, 10 of them (25 <= t < 30) 2 m off the track
    assert v['lead cross after switch+20']['value'] == pytest.approx(141 / 151)
    assert 'of 151 samples' in v['lead cross after switch+20']['detail']
    assert v['wings tracking by 25 s']['value'] == 20.0                 # the later wing
    assert 'auv2 never by 12 s' in v['wings tracking by 12 s']['detail']
    assert v['auv1 settles and stays']['value'] == 50.0
    assert v['switched']['value'] == 5.0
    assert v['typo']['value'] is None and 'no metric' in v['typo']['detail']
    assert v['separation']['value'] == 1.0            # auv0-auv1 >= 10.2 m, auv0-auv2 10.5


def test_verdicts_with_a_vehicle_down():
    v = verdicts(crafted(down=(2, 60.0, 70.0)))
    assert not v['no vehicle down']['passed']
    assert v['no vehicle down']['value'] == pytest.approx(1 - 20 / len(T))
    # while a vehicle is down the index slots do not hold: the slot errors are undefined
    # (NaN), and a NaN sample never satisfies a comparison
    assert not v['wings in slots after switch+50']['passed']
    assert v['lead on track']['passed']


def test_time_expressions_without_a_switch():
    h = crafted()
    h.mode[:] = 0
    conds = parse_conditions([
        {'name': 'a', 'series': 'lead_range_error_m', 'after': 'switch+5', 'op': '<',
         'value': 1e9},
        {'name': 'b', 'series': 'lead_range_error_m', 'after': 'end-10', 'op': '<',
         'value': 1e9},
        {'name': 'c', 'series': 'speed_mps', 'after': 'start', 'before': 'start+1', 'op': '==',
         'value': 1.0}], 'test')
    out = evaluate(conds, backends.json_ready(compute_metrics(h)),
                   backends.series_from_histories(h))
    assert [x['passed'] for x in out] == [False, True, True]
    assert 'no mode switch' in out[0]['detail']
    assert 'of 21 samples' in out[1]['detail']       # 90 .. 100 s


@pytest.mark.parametrize('raw, message', [
    ([], 'key conditions: expected a non-empty list'),
    ({'conds': []}, 'unknown key conds; expected conditions'),
    ([{'metric': 'x', 'op': '<', 'value': 1}], 'conditions[0].name: expected a non-empty'),
    ([{'name': 'a', 'metric': 'x', 'op': '<', 'value': 1},
      {'name': 'a', 'metric': 'y', 'op': '<', 'value': 1}],
     "conditions[1].name: expected a name used once, found 'a'"),
    ([{'name': 'a', 'op': '<', 'value': 1}], 'conditions[0] (a): expected exactly one of'),
    ([{'name': 'a', 'metric': 'x', 'op': '=<', 'value': 1}],
     'conditions[0] (a).op: expected one of <, <=, >, >=, ==, !=, abs<'),
    ([{'name': 'a', 'metric': 'x', 'op': '<', 'value': 'big'}],
     "conditions[0] (a).value: expected a finite number for <, found 'big'"),
    ([{'name': 'a', 'series': 'lead_crosstrack', 'op': '<', 'value': 1}],
     'conditions[0] (a).series: expected one of lead_along_offset_m'),
    ([{'name': 'a', 'series': 'mode', 'reach': 'tracking', 'by': 4}],
     "conditions[0] (a).reach: expected one of search, track, found 'tracking'"),
    ([{'name': 'a', 'series': 'mode', 'reach': 'track'}], 'conditions[0] (a).by: expected'),
    ([{'name': 'a', 'series': 'alive', 'op': '==', 'value': 1}],
     'conditions[0] (a).value: expected true or false, found 1'),
    ([{'name': 'a', 'series': 'slot_error_m', 'after': 'switch*2', 'op': '<', 'value': 1}],
     'conditions[0] (a).after: expected a time in s or start | switch | end'),
    ([{'name': 'a', 'series': 'slot_error_m', 'op': '<', 'value': 1, 'fraction': 1.5}],
     'conditions[0] (a).fraction: expected a number in (0, 1], found 1.5'),
    ([{'name': 'a', 'series': 'lead_cross_offset_m', 'vehicles': 'wings', 'op': '<',
       'value': 1}], 'conditions[0] (a).vehicles: expected nothing'),
    ([{'name': 'a', 'series': 'slot_error_m', 'vehicles': 'left', 'op': '<', 'value': 1}],
     'conditions[0] (a).vehicles: expected all, wings, lead or a list'),
    ([{'name': 'a', 'metric': 'x', 'op': '<', 'value': 1, 'after': 3}],
     'conditions[0] (a): unknown key after for a metric condition'),
    ([{'name': 'a', 'metric': 'x', 'op': '<', 'value': 1, 'when': 3}],
     'conditions[0]: unknown key when; expected one of: name'),
])
def test_bad_conditions_name_file_condition_key(raw, message):
    with pytest.raises(ConditionsError) as err:
        parse_conditions(raw, 'c.yaml')
    assert str(err.value).startswith('c.yaml: ') and '\n' not in str(err.value)
    assert message in str(err.value), str(err.value)


def save_run_folder(h: Histories, folder):
    folder.mkdir(parents=True)
    np.savez_compressed(folder / 'histories.npz', t=h.t, x=h.x, tau=h.tau, x_ref=h.x_ref,
                        target=h.target, mode=h.mode, lead=h.lead, L=h.L, W=h.W,
                        track_slots=h.track_slots, alive=h.alive)


def evaluate_cli(*args):
    return subprocess.run([sys.executable, '-m', 'auv_sweep.evaluate', *map(str, args)],
                          capture_output=True, text=True, timeout=120)


def test_auv_evaluate_on_a_crafted_run_folder(tmp_path):
    run = tmp_path / 'run'
    save_run_folder(crafted(down=(2, 60.0, 70.0)), run)
    cond = tmp_path / 'c.yaml'
    cond.write_text(yaml.safe_dump({'conditions': CONDITIONS[:6]}))
    proc = evaluate_cli(run, '--conditions', cond)
    assert proc.returncode == 1, proc.stderr
    lines = proc.stdout.splitlines()
    assert lines[0].startswith('PASS  lead on track') and '= 0.5 < 1' in lines[0]
    assert lines[4].startswith('FAIL  no vehicle down')
    assert '90.0 % of 201 samples (worst auv2)' in lines[4]
    assert lines[-1].startswith('2 of 6 conditions pass')
    only_pass = tmp_path / 'p.yaml'
    only_pass.write_text(yaml.safe_dump([CONDITIONS[0], CONDITIONS[2]]))
    proc = evaluate_cli(run, '--conditions', only_pass, '--json')
    assert proc.returncode == 0, proc.stderr
    out = json.loads(proc.stdout)
    assert out['pass'] is True and [v['passed'] for v in out['verdicts']] == [True, True]


def test_auv_evaluate_bad_input_exits_2_with_one_line(tmp_path):
    run = tmp_path / 'run'
    save_run_folder(crafted(), run)
    bad = tmp_path / 'bad.yaml'
    bad.write_text('- {name: a, series: alive, op: "<", value: true}\n')
    proc = evaluate_cli(run, '--conditions', bad)
    assert proc.returncode == 2 and proc.stdout == ''
    assert proc.stderr.strip() == (f'auv_evaluate: {bad}: conditions[0] (a).op: expected '
                                   f"'==' or '!=' for alive, found '<'")
    good = tmp_path / 'good.yaml'
    good.write_text(yaml.safe_dump([CONDITIONS[0]]))
    proc = evaluate_cli(tmp_path / 'nothing', '--conditions', good)
    assert proc.returncode == 2 and len(proc.stderr.strip().splitlines()) == 1
    assert 'no such file or folder' in proc.stderr
    (tmp_path / 'empty').mkdir()
    proc = evaluate_cli(tmp_path / 'empty', '--conditions', good)
    assert proc.returncode == 2 and 'not a bag' in proc.stderr


def test_evaluate_on_runner_output_equals_the_sweeps_verdicts(tmp_path):
    """run_scenario's folder, evaluated, gives what the sweep records for the same case."""
    from auv_bringup import runner
    from auv_bringup.scenario import load_scenario
    from auv_sweep.conditions import load_conditions
    sc = load_scenario('scenario1', overrides={'time': {'duration': 30.0},
                                               'acomms': {'enabled': True, 'loss_prob': 0.3}})
    runner.save(runner.run(sc), tmp_path / 'run')
    cond = backends.shipped_conditions()
    proc = evaluate_cli(tmp_path / 'run', '--conditions', cond, '--json')
    assert proc.returncode in (0, 1), proc.stderr
    got = json.loads(proc.stdout)['verdicts']
    metrics, series = backends.run_runner(sc.data, sc.path)
    assert metrics['links']['total']['dropped_total'] > 0
    want = backends.json_ready(evaluate(load_conditions(cond), metrics, series))
    assert json.dumps(got, sort_keys=True) == json.dumps(want, sort_keys=True)
