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
Sweep figures for each design: heatmaps, line plots, scatter plots.

Heatmaps per pair of axes, line plots for one axis, scatter plots for samples (files
written, cells computed from the rows).
"""

from auv_sweep import figures
from auv_sweep.spec import parse_spec
from matplotlib.image import imread
import numpy as np


def rows_for(points, metric_of, seeds=(1, 2)):
    rows = []
    for p in points:
        for s in seeds:
            m = metric_of(p, s)
            rows.append({'params': p, 'seed': s, 'metrics': {'a': {'b': m}},
                         'pass': m < 5.0})
    return rows


def test_heatmap_cells_are_means_and_spreads_over_seeds(tmp_path):
    spec = parse_spec({'base': 'scenario1', 'grid': {'x.p': [0.0, 1.0], 'x.q': [1, 2, 3]}},
                      tmp_path / 's.yaml')
    rows = rows_for([{'x.p': p, 'x.q': q} for p in (0.0, 1.0) for q in (1, 2, 3)],
                    lambda pt, s: pt['x.p'] * 10 + pt['x.q'] + s)
    mean, std, count, passed = figures._cells(rows, 'a.b', 'x.p', 'x.q', [0.0, 1.0], [1, 2, 3])
    assert mean[1, 2] == 10 + 3 + 1.5 and std[1, 2] == 0.5 and count[1, 2] == 2
    assert passed[0, 0] == 1.0 and passed[1, 0] == 0.0
    paths, notes = figures.write_figures(tmp_path / 'f', spec, rows, ['a.b', 'nope'], ['v'])
    assert sorted(p.name for p in paths) == ['heatmap__a.b__x.p__x.q.png',
                                             'heatmap__pass__x.p__x.q.png']
    assert notes == ['figures: no metric nope in the results; not drawn']
    assert imread(paths[0]).shape[2] in (3, 4)


def test_one_axis_lines_and_samples_scatter(tmp_path):
    spec = parse_spec({'base': 'scenario1', 'grid': {'x.p': [1.0, 2.0, 4.0]}},
                      tmp_path / 's.yaml')
    rows = rows_for([{'x.p': p} for p in (1.0, 2.0, 4.0)], lambda pt, s: pt['x.p'] + s)
    paths, _ = figures.write_figures(tmp_path / 'f', spec, rows, ['a.b'], ['v'])
    assert sorted(p.name for p in paths) == ['line__a.b__x.p.png', 'line__pass__x.p.png']
    spec = parse_spec({'base': 'scenario1', 'samples': {'n': 5, 'ranges': {
        'x.p': [0.0, 1.0], 'x.q': [1, 3]}}}, tmp_path / 's.yaml')
    rng = np.random.default_rng(0)
    rows = rows_for([{'x.p': float(rng.random()), 'x.q': int(rng.integers(1, 4))}
                     for _ in range(5)], lambda pt, s: pt['x.p'] * 10)
    paths, _ = figures.write_figures(tmp_path / 'g', spec, rows, ['a.b'], [])
    assert sorted(p.name for p in paths) == ['scatter__a.b__x.p.png', 'scatter__a.b__x.q.png']
