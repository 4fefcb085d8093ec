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
Sweep specs: structure checks, grid and sample expansion, validation, case keys.

Structure checks, grid and sample expansion, validation through the scenario loader (one
line naming the spec, the key, expected and found), and case keys.
"""

import os
from pathlib import Path
import shutil
import subprocess
import sys

from auv_sweep import spec as sp
from auv_sweep.hashing import canonical, case_key
import pytest
import yaml

WS = Path(__file__).resolve().parents[3]
SCENARIO1 = WS / 'src' / 'auv_bringup' / 'config' / 'scenario1.yaml'


def write_spec(tmp_path, body: dict, name='spec.yaml') -> Path:
    p = tmp_path / name
    p.write_text(yaml.safe_dump(body, sort_keys=False))
    return p


def resolved(tmp_path, body, **kw):
    return sp.resolve(sp.load_spec(write_spec(tmp_path, body)), **kw)


def test_nest_maps_dotted_keys_into_sections():
    assert sp.nest({'acomms.loss_prob': 0.1, 'acomms.enabled': True, 'formation.search.along':
                    12.0, 'seed': 3}) == {
        'acomms': {'loss_prob': 0.1, 'enabled': True},
        'formation': {'search': {'along': 12.0}}, 'seed': 3}


def test_grid_is_the_full_factorial_seeds_innermost(tmp_path):
    cases = resolved(tmp_path, {
        'base': 'scenario1', 'set': {'time.duration': 20.0, 'acomms.enabled': True},
        'seeds': [4, 5],
        'grid': {'acomms.loss_prob': [0.0, 0.2, 0.4], 'formation.search.along': [8.0, 12.0]}})
    assert len(cases) == 3 * 2 * 2
    assert [c.index for c in cases] == list(range(12))
    assert [(c.params['acomms.loss_prob'], c.params['formation.search.along'], c.seed)
            for c in cases[:5]] == [(0.0, 8.0, 4), (0.0, 8.0, 5), (0.0, 12.0, 4),
                                    (0.0, 12.0, 5), (0.2, 8.0, 4)]
    c = cases[7]                                  # loss 0.2, along 12, seed 5
    assert c.data['acomms']['loss_prob'] == 0.2 and c.data['acomms']['enabled'] is True
    assert c.data['formation']['search']['along'] == 12.0
    assert c.data['formation']['search']['cross'] == 10.0        # the base's, kept
    assert c.data['time']['duration'] == 20.0 and c.data['seed'] == 5
    assert c.data['peers']['startup_grace'] == 6.0              # defaults resolved
    assert len({c.key for c in cases}) == 12


def test_without_seeds_the_base_seed_is_the_column(tmp_path):
    cases = resolved(tmp_path, {'base': 'scenario1', 'grid': {'formation.W': [8.0, 9.0]}})
    assert [c.seed for c in cases] == [1, 1]                      # scenario1's seed


def test_seeds_only_design(tmp_path):
    cases = resolved(tmp_path, {'base': 'scenario1', 'seeds': [1, 2, 3]})
    assert [c.seed for c in cases] == [1, 2, 3] and all(c.params == {} for c in cases)


def test_samples_are_seeded_stratified_and_in_range(tmp_path):
    body = {'base': 'scenario1', 'seeds': [1, 2],
            'samples': {'n': 20, 'seed': 7, 'ranges': {'formation.W': [6.0, 16.0],
                                                       'sonar.ping_interval': [1, 4]}}}
    a = resolved(tmp_path, body)
    b = resolved(tmp_path, body)
    assert len(a) == 40
    assert [c.params for c in a] == [c.params for c in b]             # seeded
    ws = [c.params['formation.W'] for c in a[::2]]
    assert all(6.0 <= w <= 16.0 for w in ws)
    # Latin hypercube: one sample in each of the 20 strata of the range
    assert sorted(int((w - 6.0) / 10.0 * 20) for w in ws) == list(range(20))
    pings = [c.params['sonar.ping_interval'] for c in a[::2]]
    assert all(isinstance(p, int) and 1 <= p <= 4 for p in pings)
    assert sorted(set(pings)) == [1, 2, 3, 4]
    assert a[0].data['sonar']['ping_interval'] == pings[0]
    other = resolved(tmp_path, dict(body, samples=dict(body['samples'], seed=8)))
    assert [c.params for c in other] != [c.params for c in a]
    rnd = resolved(tmp_path, dict(body, samples=dict(body['samples'], method='random')))
    assert [c.params for c in rnd] != [c.params for c in a]


@pytest.mark.parametrize('body, where, expected, found', [
    ({'base': 'scenario1', 'grid': {'acomms.loss_prob': [0.0, 1.5]}},
     'grid.acomms.loss_prob[1]', 'a probability in [0, 1]', '1.5'),
    ({'base': 'scenario1', 'grid': {'acomms.los_prob': [0.0]}},
     'grid.acomms.los_prob[0]', 'expected one of: bit_rate, enabled', 'unknown key'),
    ({'base': 'scenario1', 'set': {'time.duration': -1.0}},
     'set.time.duration', 'a positive number', '-1.0'),
    ({'base': 'scenario1', 'set': {'acomms.enabled': True},
      'grid': {'acomms.modem_latency': [0.0, 6.0]}},
     'grid.acomms.modem_latency[1] = 6.0', 'key peers.lost_timeout: expected > 6.1 s', '6.0'),
    # only the combination is invalid: named as the case with its values
    ({'base': 'scenario1', 'set': {'acomms.enabled': True},
      'grid': {'acomms.modem_latency': [0.0, 5.0], 'peers.lost_timeout': [6.0, 4.0]}},
     'case 3 (acomms.modem_latency = 5.0, peers.lost_timeout = 4.0): key peers.lost_timeout',
     'expected > 5.1 s', '4.0'),
    ({'base': 'scenariox'}, 'base', 'a shipped scenario name or a scenario file',
     "'scenariox'"),
    ({'base': 'scenario1', 'grids': {}}, 'unknown key grids', 'expected one of: base',
     'grids'),
    ({'base': 'scenario1', 'seeds': [1, -2]}, 'seeds', 'integers >= 0', '[1, -2]'),
    ({'base': 'scenario1', 'grid': {'seed': [1, 2]}}, "grid key 'seed'",
     'other than seed', "'seed'"),
    ({'base': 'scenario1', 'grid': {'formation.W': []}}, 'grid.formation.W',
     'a non-empty list', '[]'),
    ({'base': 'scenario1', 'grid': {'formation.W': [8.0, 8.0]}}, 'grid.formation.W',
     'distinct values', '8.0 twice'),
    ({'base': 'scenario1', 'set': {'formation.W': 8.0}, 'grid': {'formation.W': [9.0]}},
     'grid.formation.W', 'not also in set', 'both'),
    ({'base': 'scenario1', 'set': {'formation': {'W': 8.0}}, 'grid': {'formation.L': [9.0]}},
     "key 'formation.L'", 'do not overlap', "inside 'formation'"),
    ({'base': 'scenario1', 'samples': {'n': 3, 'ranges': {'formation.W': [20, 5]}}},
     'samples.ranges.formation.W', 'low <= high', '[20, 5]'),
    ({'base': 'scenario1', 'grid': {'formation.W': [8.0]}, 'samples': {'n': 1}},
     'grid and samples', 'one design', 'both'),
    ({'base': 'scenario1', 'conditions': 'nope.yaml'}, 'conditions', 'a conditions file',
     'no file'),
])
def test_bad_specs_are_one_line_naming_spec_key_expected_found(tmp_path, body, where,
                                                               expected, found):
    p = write_spec(tmp_path, body)
    with pytest.raises(sp.SpecError) as err:
        sp.resolve(sp.load_spec(p))
    msg = str(err.value)
    assert '\n' not in msg
    assert msg.startswith(f'{p}: {where}'), msg
    assert expected in msg and found in msg, msg


def test_bad_yaml_and_missing_spec(tmp_path):
    p = tmp_path / 'broken.yaml'
    p.write_text('base: [scenario1\n')
    with pytest.raises(sp.SpecError, match=r'broken.yaml: not valid YAML \(line 2\)'):
        sp.load_spec(p)
    with pytest.raises(sp.SpecError, match='no such sweep spec'):
        sp.load_spec(tmp_path / 'nothing.yaml')


def test_shipped_specs_resolve():
    for name, n in (('loss_latency', 48), ('spacing_latency', 60), ('spacing_current', 20)):
        cases = sp.resolve(sp.load_spec(name))
        assert n is None or len(cases) == n
        assert len({c.key for c in cases}) == len(cases)


def test_cli_bad_spec_exits_2_with_one_line_and_starts_nothing(tmp_path):
    p = write_spec(tmp_path, {'base': 'scenario1', 'grid': {'acomms.loss_prob': [0.0, 2.0]}})
    out = tmp_path / 'out'
    proc = subprocess.run([sys.executable, '-m', 'auv_sweep.cli', str(p), '--out', str(out)],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 2, proc.stderr
    lines = proc.stderr.strip().splitlines()
    assert len(lines) == 1, proc.stderr
    assert lines[0].startswith(f'auv_sweep: {p}: grid.acomms.loss_prob[1]: expected a '
                               f'probability in [0, 1], found 2.0')
    assert not out.exists() and proc.stdout == ''


# -- case keys ---------------------------------------------------------------------------------

def test_canonical_json_normalises_numbers():
    assert canonical({'b': (1, 2.5), 'a': float('inf'), 'c': True, 'd': None}) == {
        'b': [1.0, 2.5], 'a': 'inf', 'c': True, 'd': None}
    data = {'name': 'x', 'description': 'y', 'time': {'duration': 120}}
    same = {'name': 'other', 'description': '', 'time': {'duration': 120.0}}
    assert case_key(data, 'p', 'c', 'runner', None) == case_key(same, 'p', 'c', 'runner', None)
    for args in (('q', 'c', 'runner', None), ('p', 'd', 'runner', None),
                 ('p', 'c', 'graph', None), ('p', 'c', 'runner', [{'name': 'n'}])):
        assert case_key(data, *args) != case_key(data, 'p', 'c', 'runner', None)


def test_a_changed_base_invalidates_only_what_it_changes(tmp_path):
    shutil.copy(SCENARIO1, tmp_path / 'base.yaml')
    shutil.copy(WS / 'src' / 'auv_dynamics_sim' / 'config' / 'remus100.yaml',
                tmp_path / 'remus100.yaml')
    body = {'base': 'base.yaml', 'set': {'acomms.enabled': True},
            'grid': {'acomms.modem_latency': [0.0, 1.0]}}
    keys = [c.key for c in resolved(tmp_path, body)]
    base = yaml.safe_load((tmp_path / 'base.yaml').read_text())
    # a value every case overrides: no case changes
    base['acomms'] = {'modem_latency': 3.0}
    (tmp_path / 'base.yaml').write_text(yaml.safe_dump(base))
    assert [c.key for c in resolved(tmp_path, body)] == keys
    # a comment or the description: no case changes
    (tmp_path / 'base.yaml').write_text('# edited\n' + yaml.safe_dump(dict(
        base, description='edited')))
    assert [c.key for c in resolved(tmp_path, body)] == keys
    # a value the cases use: every case changes
    base['formation']['W'] = 11.0
    (tmp_path / 'base.yaml').write_text(yaml.safe_dump(base))
    changed = [c.key for c in resolved(tmp_path, body)]
    assert not set(changed) & set(keys)
    # the vehicle parameter file's content is part of the key (params_file: beside the base)
    params = tmp_path / 'remus100.yaml'
    params.write_text(params.read_text() + '\n# edited\n')
    assert not {c.key for c in resolved(tmp_path, body)} & set(changed)


def test_a_grid_value_changes_only_its_cases(tmp_path):
    a = resolved(tmp_path, {'base': 'scenario1', 'grid': {'formation.W': [8.0, 9.0]}})
    b = resolved(tmp_path, {'base': 'scenario1', 'grid': {'formation.W': [8.0, 10.5]}})
    assert a[0].key == b[0].key and a[1].key != b[1].key
    # W = 10.0 set through the sweep is scenario1 as shipped: the same case
    c = resolved(tmp_path, {'base': 'scenario1', 'grid': {'formation.W': [10.0]}})
    d = resolved(tmp_path, {'base': 'scenario1'})
    assert c[0].key == d[0].key


def test_spec_relative_paths(tmp_path):
    os.makedirs(tmp_path / 'sub' / 'cond')
    shutil.copy(SCENARIO1, tmp_path / 'sub' / 'mybase.yaml')
    (tmp_path / 'sub' / 'cond' / 'c.yaml').write_text(
        '- {name: up, series: alive, op: "==", value: true}\n')
    s = sp.load_spec(write_spec(tmp_path / 'sub', {'base': 'mybase.yaml',
                                                   'conditions': 'cond/c.yaml'}))
    assert s.base_path == (tmp_path / 'sub' / 'mybase.yaml').resolve()
    assert s.conditions == tmp_path / 'sub' / 'cond' / 'c.yaml'
