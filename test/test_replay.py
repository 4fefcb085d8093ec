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
A recorded run of the launcher: analysed, and replayed into a fresh controller (issue 4).

* ``scripts/run_formation.sh`` records scenario 1 to ``OUT/bag`` and analyses it; the
  metrics of the bag equal the monolithic runner's metrics for the same scenario.
* The inputs of ``/auv1/lq_controller`` (``/auv1/odom``, ``/auv1/reference``) are played
  from the bag into a freshly started controller process (real DDS), paced at 5x the
  recorded timing (a burst would overflow the lockstep readers' 100-deep queues); the
  commands it produces are the recorded ``/auv1/cmd`` messages, bit for bit.
"""

import json
from pathlib import Path
import subprocess
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
import numpy as np  # noqa: E402
from proc_utils import (launcher_domain, ros_context, ros_env, start_process,  # noqa: E402
                        stop_process, unique_domain_id, ws_executable)
import pytest  # noqa: E402

pytestmark = pytest.mark.graph
WS = Path(__file__).resolve().parents[1]
DURATION = 40.0


@pytest.fixture(scope='module')
def recorded(tmp_path_factory):
    out = tmp_path_factory.mktemp('recorded')
    dom, fds = launcher_domain()
    cmd = ['bash', str(WS / 'scripts' / 'run_formation.sh'), 'scenario1', '--duration',
           f'{DURATION:g}', '--out', str(out), '--domain-id', str(dom)]
    proc = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                          timeout=240, env=ros_env(), pass_fds=fds)
    assert proc.returncode == 0, proc.stdout[-4000:]
    return out, proc.stdout


def test_launcher_prints_metrics_and_paths(recorded):
    out, stdout = recorded
    assert 'lead range to target' in stdout
    assert f'bag: {out}/bag' in stdout
    assert f'{out}/analysis/xy.png' in stdout
    for name in ('metrics.json', 'xy.png', 'controls.png', 'spacing.png'):
        assert (out / 'analysis' / name).stat().st_size > 0


def test_bag_metrics_equal_runner_metrics(recorded):
    from auv_analysis.metrics import compute_metrics
    from auv_bringup.runner import run
    from auv_bringup.scenario import load_scenario
    out, _ = recorded
    bag_m = json.loads((out / 'analysis' / 'metrics.json').read_text())
    ref = compute_metrics(run(load_scenario('scenario1', duration=DURATION)).histories)
    assert bag_m['mode_switch_time_s'] == pytest.approx(ref['mode_switch_time_s'], abs=1e-9)
    for key in ('lead_range_steady_m', 'lead_range_final_m', 'lead_range_error_steady_m'):
        assert bag_m[key] == pytest.approx(ref[key], abs=1e-6), key
    for pair, s in ref['spacing'].items():
        assert bag_m['spacing'][pair]['steady_m'] == pytest.approx(s['steady_m'], abs=1e-6)
    for vb, vr in zip(bag_m['vehicles'], ref['vehicles']):
        for key in ('range_error_steady_m', 'thrust_integral_Ns', 'saturated_fraction',
                    'mode_switch_time_s'):
            assert vb[key] == pytest.approx(vr[key], abs=1e-6), (vb['index'], key)


def _cmds_by_stamp(messages):
    return {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec:
            (float(m.effort[0]), float(m.position[1])) for m in messages}


def test_controller_replayed_from_the_bag_reproduces_its_commands(recorded, tmp_path):
    from auv_bag.reader import BagReader
    from sensor_msgs.msg import JointState
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    out, _ = recorded
    recorded_cmd = _cmds_by_stamp(
        m for _, _, _, m in BagReader(out / 'bag').messages(topics=['/auv1/cmd']))
    assert len(recorded_cmd) == round(DURATION / 0.05)

    domain = unique_domain_id()
    env = ros_env(domain)
    got = []
    procs = []
    with ros_context(domain) as ctx:
        node = rclpy.create_node('replay_probe', context=ctx)
        qos = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                         history=HistoryPolicy.KEEP_LAST)
        # the controller runs alone: it must not wait for its dynamics_sim and sim_clock
        subs = [node.create_subscription(JointState, '/auv1/cmd', got.append, qos)]
        executor = rclpy.executors.SingleThreadedExecutor(context=ctx)
        executor.add_node(node)
        try:
            procs.append(start_process(
                [ws_executable('auv_lq_controller', 'lq_controller'), '--ros-args', '-r',
                 '__ns:=/auv1', '--params-file', out / 'params.yaml',
                 '-p', 'wait_for_consumers:=false', '-p', "trusted_publishers:=['/player']"],
                env, tmp_path,
                name='lq_controller'))
            procs.append(start_process(
                [ws_executable('auv_bag', 'play'), out / 'bag', '--topics', '/auv1/odom',
                 '/auv1/reference', '--rate', '5', '--wait-for-subscribers', '1'], env,
                tmp_path,
                name='player'))
            deadline = time.monotonic() + 60.0

            def spin_until(pred):
                while not pred() and time.monotonic() < deadline:
                    executor.spin_once(timeout_sec=0.05)
                    for p in procs:
                        assert p.poll() in (None, 0), p.describe()
                return pred()
            assert spin_until(lambda: len(got) >= len(recorded_cmd)), (
                f'{len(got)} of {len(recorded_cmd)} commands\n' + procs[0].describe()
                + procs[1].describe())
        finally:
            codes = [stop_process(p) for p in reversed(procs)]
            for s in subs:
                node.destroy_subscription(s)
            executor.shutdown()
            node.destroy_node()
    replayed = _cmds_by_stamp(got)
    assert replayed.keys() == recorded_cmd.keys()
    a = np.array([replayed[k] for k in sorted(replayed)])
    b = np.array([recorded_cmd[k] for k in sorted(recorded_cmd)])
    np.testing.assert_array_equal(a, b)
    for p in procs:
        assert 'Traceback' not in p.output(), p.describe()
    assert all(c in (0, -2, 130) for c in codes), codes
