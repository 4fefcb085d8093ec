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
Scenarios 1-3 through the node graph: the formation where the thesis puts it (issue 8).

Each scenario runs its full default duration through the launcher (real processes, real
DDS, recorded and analysed from the bag), the graph nodes in one process (``--container``:
the same payloads as one process per node, ``test_graph.py``; three times faster here).
The target-frame errors that the launcher prints and writes to metrics.json equal the
monolithic runner's (lockstep), and they bound the formation: the lead on the target's
track L behind it, the wings abreast at +-W, no rudder chatter.
"""

import json
import math
from pathlib import Path
import subprocess
import sys

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from proc_utils import launcher_domain, ros_env  # noqa: E402
import pytest  # noqa: E402

pytestmark = pytest.mark.graph
WS = Path(__file__).resolve().parents[1]
L, W = 15.0, 10.0


@pytest.fixture(scope='module', params=['scenario1', 'scenario2', 'scenario3'])
def launched(request, tmp_path_factory):
    name = request.param
    out = tmp_path_factory.mktemp(name) / 'run'
    dom, fds = launcher_domain()
    cmd = ['bash', str(WS / 'scripts' / 'run_formation.sh'), name, '--out', str(out),
           '--domain-id', str(dom), '--container']
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=420, env=ros_env(), pass_fds=fds)
    assert proc.returncode == 0, proc.stdout[-4000:]
    return name, json.loads((out / 'analysis' / 'metrics.json').read_text()), proc.stdout, out


@pytest.fixture(scope='module')
def runner_metrics():
    from auv_analysis.metrics import compute_metrics
    from auv_bringup.runner import run
    from auv_bringup.scenario import load_scenario
    cache = {}

    def get(name):
        if name not in cache:
            cache[name] = compute_metrics(run(load_scenario(name)).histories)
        return cache[name]
    return get


def test_graph_target_frame_errors_equal_the_runner(launched, runner_metrics):
    name, m, _, _ = launched
    ref = runner_metrics(name)['target_frame']
    got = m['target_frame']
    for key, value in ref['lead'].items():
        if isinstance(value, float):
            assert got['lead'][key] == pytest.approx(value, abs=1e-6), key
    for vg, vr in zip(got['vehicles'], ref['vehicles']):
        for key, value in vr.items():
            if isinstance(value, float) and math.isfinite(value):
                assert vg[key] == pytest.approx(value, abs=1e-6), (name, vr['index'], key)


def test_graph_formation_sits_where_the_thesis_puts_it(launched):
    name, m, _, _ = launched
    lead = m['target_frame']['lead']
    assert abs(lead['cross_offset_steady_m']) < 0.01, (name, lead)
    assert -0.35 < lead['along_error_steady_m'] < -0.2, (name, lead)     # seed-law lag
    for v in m['target_frame']['vehicles'][1:]:
        assert abs(v['cross_error_steady_m']) < 0.01, (name, v)
        assert abs(v['along_error_steady_m']) < 0.7, (name, v)
    assert max(v['rudder_sat_flips'] for v in m['vehicles']) <= 3, name


def test_launcher_summary_shows_the_target_frame(launched):
    name, _, stdout, out = launched
    assert 'lead in the target frame:' in stdout and 'cross-track (target 0' in stdout
    assert 'auv1 slot (0, 10) m: along error' in stdout
    assert 'rudder limit-to-limit flips' in stdout
    assert (out / 'analysis' / 'formation_errors.png').stat().st_size > 0
