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

"""Case records (atomic, never rewritten) and the results table's layout."""

import json
import math

from auv_sweep import table


def test_flatten_dicts_by_key_lists_by_index_text_left_out():
    m = {'a': 1.5, 'frame': 'target', 'v': [{'x': 1, 'slot': [0.0, 10.0]}, {'x': None}],
         'ok': True, 'links': {'0->1': {'sent': 3}}}
    assert table.flatten(m) == {'a': 1.5, 'v.0.x': 1, 'v.0.slot.0': 0.0, 'v.0.slot.1': 10.0,
                                'v.1.x': None, 'ok': True, 'links.0->1.sent': 3}


def test_columns_keys_seed_metrics_verdicts_pass_wall_case_error():
    recs = [{'key': 'k1', 'params': {'b.y': 2, 'a.x': 1}, 'seed': 1, 'wall_time_s': 0.5,
             'metrics': {'vehicles': [{'v': 1}] * 11, 'L_m': 15.0, 'all': True},
             'verdicts': [{'name': 'one', 'passed': True}, {'name': 'two', 'passed': False}],
             'pass': False, 'error': None},
            {'key': 'k2', 'params': {'b.y': 3, 'a.x': 1}, 'seed': 2, 'wall_time_s': 0.25,
             'metrics': {'extra': float('nan')}, 'verdicts': [], 'pass': None,
             'error': 'boom'}]
    cols = table.columns(['b.y', 'a.x'], recs, ['one', 'two'])
    assert cols[:3] == ['b.y', 'a.x', 'seed']
    metric_cols = cols[3:-6]
    assert metric_cols[:3] == ['all', 'extra', 'L_m']             # case-insensitive
    assert metric_cols[3:6] == ['vehicles.0.v', 'vehicles.1.v', 'vehicles.2.v']
    assert metric_cols[-1] == 'vehicles.10.v'                    # numbers as numbers
    assert cols[-6:] == ['verdict.one', 'verdict.two', 'pass', 'wall_time_s', 'case', 'error']
    text = table.csv_text(['b.y', 'a.x'], recs, ['one', 'two'])
    lines = text.splitlines()
    assert lines[0] == ','.join(cols)
    row1 = dict(zip(cols, lines[1].split(',')))
    assert row1['verdict.one'] == 'True' and row1['pass'] == 'False'
    assert row1['extra'] == '' and row1['case'] == 'k1' and row1['wall_time_s'] == '0.5'
    row2 = dict(zip(cols, lines[2].split(',')))
    assert row2['extra'] == 'nan' and row2['error'] == 'boom' and row2['L_m'] == ''
    assert table.columns([], recs[1:], []) == ['seed', 'extra', 'wall_time_s', 'case',
                                               'error']


def test_floats_round_trip_exactly(tmp_path):
    x = 0.1 + 0.2
    recs = [{'key': 'k', 'params': {}, 'seed': 0, 'metrics': {'x': x}}]
    (tmp_path / 'r.csv').write_text(table.csv_text([], recs, []))
    _, rows = table.read_csv(tmp_path / 'r.csv')
    assert float(rows[0]['x']) == x
    assert math.isnan(table.to_number('nan')) and table.to_number('True') == 1.0


def test_records_are_atomic_and_never_rewritten(tmp_path):
    d = tmp_path / 'cases'
    p = table.write_record(d, {'key': 'abc', 'v': 1})
    before = p.stat()
    table.write_record(d, {'key': 'abc', 'v': 2})
    assert json.loads(p.read_text())['v'] == 1 and p.stat().st_ino == before.st_ino
    # leftovers of a killed writer and foreign files are not records
    (d / '.abc.json.x1.tmp').write_text('{"key": "abc", "v": 3')
    (d / 'other.json').write_text('{"key": "not-other"}')
    (d / 'torn.json').write_text('{"key": "torn", ')
    assert set(table.load_records(d)) == {'abc'}
    assert table.remove_stale_temps(d) == 1
    assert sorted(x.name for x in d.iterdir()) == ['abc.json', 'other.json', 'torn.json']
