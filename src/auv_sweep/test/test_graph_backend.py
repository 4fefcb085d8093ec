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
``--backend graph``: each case is one launcher run of the node graph.

Each case is one launcher run of the node graph (real processes, DDS, recorded bag), two
at a time on domains claimed with lock files; its metrics, read from the bag, equal the
monolithic runner's (target-frame errors to 1e-6), and ``auv_evaluate`` gives a bag the
verdicts the sweep recorded for it.
"""

import csv
import json
import math
import re
import subprocess
import sys

from auv_common.testing.proc import ros_env
import pytest
import yaml


pytestmark = pytest.mark.graph
CONDITIONS = [
    {'name': 'no vehicle down', 'series': 'alive', 'op': '==', 'value': True},
    {'name': 'wings tracking by 9.5 s', 'series': 'mode', 'vehicles': 'wings',
     'reach': 'track', 'by': 9.5},
    {'name': 'lead closing in', 'series': 'lead_range_error_m', 'after': 'switch',
     'op': '<', 'value': 40.0},
]


@pytest.fixture(scope='module')
def sweeps(tmp_path_factory):
    d = tmp_path_factory.mktemp('graph_sweep')
    (d / 'cond.yaml').write_text(yaml.safe_dump({'conditions': CONDITIONS}))
    spec = d / 'spec.yaml'
    spec.write_text(yaml.safe_dump({'base': 'scenario1', 'set': {'time.duration': 10.0},
                                    'grid': {'formation.W': [8.0, 12.0]},
                                    'conditions': 'cond.yaml'}))
    out = {}
    for backend, workers in (('graph', '2'), ('runner', '0')):
        proc = subprocess.run([sys.executable, '-m', 'auv_sweep.cli', str(spec), '--out',
                               str(d / backend), '--backend', backend, '--workers', workers,
                               '--no-figures'], capture_output=True, text=True, timeout=600,
                              env=ros_env())
        assert proc.returncode == 0, proc.stdout + proc.stderr
        with open(d / backend / 'results.csv', newline='') as fh:
            out[backend] = list(csv.DictReader(fh))
    return d, out


def test_graph_metrics_equal_the_runner_metrics(sweeps):
    _, out = sweeps
    graph, runner = out['graph'], out['runner']
    assert [r['formation.W'] for r in graph] == ['8.0', '12.0']
    assert [r['case'] for r in graph] != [r['case'] for r in runner]   # backend in the key
    n = 0
    for g, r in zip(graph, runner):
        assert g['W_m'] == r['W_m']
        for col, value in g.items():
            if col.startswith('target_frame.') and value not in ('', 'nan'):
                assert float(value) == pytest.approx(float(r[col]), abs=1e-6), col
                n += 1
        for col in ('mode_switch_time_s', 'vehicles.1.mode_switch_time_s',
                    'lead_range_final_m', 'spacing.0-1.final_m'):
            assert float(g[col]) == pytest.approx(float(r[col]), abs=1e-6), col
        assert [g[f'verdict.{c["name"]}'] for c in CONDITIONS] == \
            [r[f'verdict.{c["name"]}'] for c in CONDITIONS] == ['True'] * 3
        assert 'links.total.delivered' in r and 'links.total.delivered' not in g
    assert n >= 40
    assert [g['W_m'] for g in graph] == ['8.0', '12.0']           # the nodes got the W


def test_each_case_ran_the_launcher_on_its_own_domain(sweeps):
    d, out = sweeps
    domains = []
    for row in out['graph']:
        case = d / 'graph' / 'graph' / row['case']
        assert (case / 'bag' / 'metadata.yaml').is_file()
        log = case.with_suffix('.log').read_text()
        domains.append(int(re.search(r'ROS_DOMAIN_ID=(\d+)', log).group(1)))
        assert 'run_formation: output in' in log and '(exit 0)' in log
        scen = yaml.safe_load(case.with_suffix('.yaml').read_text())
        assert scen['formation']['W'] == float(row['formation.W'])
    assert len(set(domains)) == 2 and all(101 <= x <= 231 for x in domains)


def test_evaluate_on_a_bag_gives_the_recorded_verdicts(sweeps):
    d, out = sweeps
    row = out['graph'][0]
    proc = subprocess.run([sys.executable, '-m', 'auv_sweep.evaluate',
                           str(d / 'graph' / 'graph' / row['case']), '--conditions',
                           str(d / 'cond.yaml'), '--json'], capture_output=True, text=True,
                          timeout=120, env=ros_env())
    assert proc.returncode == 0, proc.stderr
    got = json.loads(proc.stdout)
    assert got['source'].endswith('/bag') and got['pass'] is True
    rec = json.loads((d / 'graph' / 'cases' / f'{row["case"]}.json').read_text())
    assert json.dumps(got['verdicts'], sort_keys=True) == json.dumps(rec['verdicts'],
                                                                     sort_keys=True)
    assert all(math.isfinite(v['value']) for v in got['verdicts'])
