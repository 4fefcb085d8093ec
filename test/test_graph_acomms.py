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
The acoustic channel node as a real process, and 30 vehicles in lockstep.

A lossy, delayed, range-limited channel: the acoustic_channel node publishes exactly one
delivery per receiver per step, the packets it delivers are the runner's (link counters)
and the trajectories equal the monolithic runner's.  Then 30 vehicles in one container
process start, switch to track (scenario 1 detects at step 178) and finish in lockstep.
"""

from pathlib import Path
import sys

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers

from graph_fixtures import GraphRun  # noqa: E402, I100

pytestmark = pytest.mark.graph

LOSSY = {'acomms': {'enabled': True, 'loss_prob': 0.3, 'modem_latency': 0.5,
                    'max_range': 200.0, 'loss_range_exponent': 1.0}}


def _params(out, n, duration, overrides=None):
    from auv_bringup.graph_params import write_params
    from auv_bringup.scenario import load_scenario
    sc = load_scenario('scenario1', n_vehicles=n, duration=duration, overrides=overrides)
    write_params(sc, Path(out), record=False)
    return sc, Path(out)


def _states(probe, i):
    from auv_common.core.codecs import quat_to_yaw
    return np.array([[f[0], f[1], quat_to_yaw(f[5], f[6])] for _, f in probe.odom[i]])


def test_channel_node_one_delivery_per_receiver_per_step_and_the_runners_packets(tmp_path):
    from auv_bringup import runner
    from auv_common.core.acoustic import decode_delivery
    sc, params = _params(tmp_path / 'params', 3, 20.0, LOSSY)
    H = runner.run(sc)
    with GraphRun(params, tmp_path / 'run') as g:
        g.wait_done(timeout=120.0)
        n = g.n_steps
        heard = {}
        for i in range(3):
            steps = [k for k, _ in g.probe.deliveries[i]]
            assert steps == list(range(n)), f'/acomms/auv{i}/delivery steps'
            for k, buf in g.probe.deliveries[i]:
                d = decode_delivery(buf)
                assert d.receiver == i and d.stamp_ns == k * round(g.dt * 1e9)
                for p in d.packets:
                    assert p.sender != i and p.stamp_ns < d.stamp_ns
                    heard[(p.sender, i)] = heard.get((p.sender, i), 0) + 1
        for i in range(3):
            x = _states(g.probe, i)
            err = np.abs(x[:, :2] - H.histories.x[:n, i, 3:5]).max()
            assert err <= 1e-6, f'auv{i}: graph vs runner {err:.3g} m'
    # the runner's channel delivered as many packets on every link (none overtaken here:
    # the delay changes by < 1 ms per step)
    links = H.links
    assert sum(heard.values()) > 0
    for name, c in links.items():
        j, i = map(int, name.split('->'))
        assert heard.get((j, i), 0) == c['delivered'], name
    lossy = sum(v['dropped']['loss'] for v in links.values())
    assert lossy > 0, 'the run must lose packets'


def test_thirty_vehicles_start_switch_to_track_and_finish_in_lockstep(tmp_path):
    n = 30
    _, params = _params(tmp_path / 'params', n, 9.5)
    with GraphRun(params, tmp_path / 'run', container=True, start_timeout=120.0,
                  stop_timeout=60.0) as g:
        g.wait_done(timeout=300.0)
        print(f'\nlockstep, {n} vehicles, one container: {g.done_line}')
        assert g.probe.status[-1].startswith(f'done: {g.n_steps} steps')
        for i in range(n):
            assert [k for k, _ in g.probe.cmd[i]] == list(range(g.n_steps))
            assert len(g.probe.deliveries[i]) == g.n_steps
            assert g.probe.modes[i][-1] == 'track', f'/auv{i}/mode {g.probe.modes[i]}'
