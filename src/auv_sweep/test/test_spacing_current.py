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
The shipped sweep of the tracking spacing against the ocean current (spacing_current.yaml).

The spec parses and resolves: the fossen plant with its defaults, a current across the
target's track, every case keyed apart by its current; a bad ``current.*`` value is one
line naming the spec key.  A tiny version of it (2 x 2 grid, 16 s, runner backend, serial
in this process) reports the target-frame errors per case and draws them against the
current speed.
"""

import csv
import math
from pathlib import Path

from auv_sweep import spec as sp
from auv_sweep.engine import run_sweep
import pytest
import yaml

METRICS = [
    'target_frame.lead.along_error_steady_m',
    'target_frame.lead.cross_offset_max_steady_m',
    'target_frame.vehicles.1.along_error_max_steady_m',
    'target_frame.vehicles.1.cross_error_max_steady_m',
    'target_frame.vehicles.2.along_error_max_steady_m',
    'target_frame.vehicles.2.cross_error_max_steady_m',
]


def _shipped_raw() -> tuple[Path, dict]:
    path = sp.find_spec_path('spacing_current')
    return path, yaml.safe_load(path.read_text())


def test_shipped_spec_sweeps_the_current_on_the_fossen_plant():
    spec = sp.load_spec('spacing_current')
    assert spec.keys == ['formation.W', 'current.speed']
    assert spec.grid['current.speed'] == [0.0, 0.1, 0.2, 0.3]
    assert spec.set['vehicle.profile'] == 'fossen'
    assert set(METRICS) <= set(spec.metrics)
    cases = sp.resolve(spec)
    assert len(cases) == 5 * 4 and len({c.key for c in cases}) == 20
    for c in cases:
        cur = c.data['current']
        assert (cur['model'], cur['speed'], cur['direction_deg']) == (
            'constant', c.params['current.speed'], 150.0)
        # across the target's track (its heading + 90 deg: toward its port side)
        assert cur['direction_deg'] - c.data['target']['heading_deg'] == 90.0
        assert c.data['vehicle']['params_file'] == 'remus100_fossen.yaml'
        assert c.data['formation']['guidance'] == 'ilos'         # the plant defaults
        assert c.data['formation']['W'] == c.params['formation.W']
    by_w: dict = {}
    for c in cases:
        by_w.setdefault(c.params['formation.W'], set()).add(c.key)
    assert all(len(keys) == 4 for keys in by_w.values())    # the current alone keys apart


@pytest.mark.parametrize('axis, values, words', [
    ('current.speed', [0.0, -0.1], ['grid.current.speed[1]', 'found -0.1']),
    ('current.direction_deg', [90.0, 'across'], ['grid.current.direction_deg[1]',
                                                 'a finite number', "'across'"]),
    ('current.knots', [1.0], ['current.knots']),
])
def test_a_bad_current_value_names_the_spec_key(tmp_path, axis, values, words):
    p = tmp_path / 'bad.yaml'
    p.write_text(yaml.safe_dump({'base': 'scenario1', 'grid': {axis: values}}))
    with pytest.raises(sp.SpecError) as err:
        sp.resolve(sp.load_spec(p))
    msg = str(err.value)
    assert '\n' not in msg and msg.startswith(f'{p}: '), msg
    for w in words:
        assert w in msg, msg


def test_tiny_spacing_current_sweep_reports_the_target_frame_errors(tmp_path):
    path, raw = _shipped_raw()
    raw['set']['time.duration'] = 16.0               # the switch is at 11-12 s
    raw['grid'] = {'formation.W': [8.0, 10.0], 'current.speed': [0.0, 0.3]}
    raw['conditions'] = str(path.parent / raw['conditions'])
    tiny = tmp_path / 'spacing_current_tiny.yaml'
    tiny.write_text(yaml.safe_dump(raw, sort_keys=False))
    spec = sp.load_spec(tiny)
    out = tmp_path / 'out'
    res = run_sweep(spec, out, workers=0, progress=False)
    assert (res.total, res.computed, res.errors, res.lost) == (4, 4, 0, [])
    with open(out / 'results.csv', newline='') as fh:
        rows = list(csv.DictReader(fh))
    assert len(rows) == 4
    assert [(float(r['formation.W']), float(r['current.speed'])) for r in rows] == [
        (8.0, 0.0), (8.0, 0.3), (10.0, 0.0), (10.0, 0.3)]
    assert len({r['case'] for r in rows}) == 4
    for r in rows:
        assert r['error'] == '', r
        for m in METRICS:
            assert math.isfinite(float(r[m])), (m, r)
        if float(r['current.speed']) > 0:
            assert float(r['current.speed_mean_mps']) == pytest.approx(0.3, abs=1e-12)
            assert float(r['current.direction_mean_deg']) == pytest.approx(150.0, abs=1e-9)
        else:
            assert r.get('current.speed_mean_mps', '') == ''     # still water: no entry
    for w in (8.0, 10.0):
        still, moving = (r for r in rows if float(r['formation.W']) == w)
        assert any(still[m] != moving[m] for m in METRICS), 'the current must reach the run'
    names = {p.name for p in res.figures}
    for m in METRICS:
        assert f'heatmap__{m}__formation.W__current.speed.png' in names, names
    assert 'heatmap__pass__formation.W__current.speed.png' in names
