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
The fossen plant in an ocean current through the node graph (real processes, real DDS).

One launcher run (``scripts/run_formation.sh SCENARIO --plant fossen --current 0.3,150``,
recorded and analysed from the bag) serves every test: scenario 1 with 3 vehicles for
100 s at 10 Hz (the scenario's 20 Hz would double the run's wall time; the graph == runner
check is exact at either rate), in 0.3 m/s across the target's track (toward its port
side, as the README's fossen table).

* the bag-derived histories equal the monolithic runner's for the same scenario and
  options (1e-6 m; the 8-state plant and the held-per-step current in both);
* ``/ocean/current`` holds one message per step, stamped t_k, frame ``map``, with the
  field's ``(Vx, Vy, 0)``; ``auv analyze`` of the bag, with no flags, reports that current
  and the plant (from the bag's ``run.json``); ``resolved_scenario.yaml`` in the bag is the
  scenario as run;
* the formation holds in the current after the switch (target-frame errors);
* bad ``--plant`` / ``--current`` values: one line, exit 2, nothing started.
"""

import json
import math
from pathlib import Path
import subprocess
import sys

import numpy as np
import pytest
import yaml

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from proc_utils import (launcher_domain, ros_env, start_process,  # noqa: E402, I100
                        stop_process)

pytestmark = pytest.mark.graph
WS = Path(__file__).resolve().parents[1]
LAUNCHER = WS / 'scripts' / 'run_formation.sh'
PLANT, CURRENT = 'fossen', '0.3,150'
DT, DURATION, N_VEH = 0.1, 100.0, 3


def _scenario_file(folder: Path) -> Path:
    """Scenario 1 (3 vehicles, 100 s) at 10 Hz, as a scenario file for the launcher."""
    from auv_bringup.scenario import load_scenario
    sc = load_scenario('scenario1', n_vehicles=N_VEH, duration=DURATION,
                       overrides={'time': {'dt': DT}})
    path = folder / 'scenario1_10hz.yaml'
    path.write_text(yaml.safe_dump(sc.data, sort_keys=False))
    return path


@pytest.fixture(scope='module')
def launched(tmp_path_factory):
    """Run the launcher; return the scenario file, the output folder and stdout."""
    base = tmp_path_factory.mktemp('current_graph')
    scenario = _scenario_file(base)
    out = base / 'run'
    dom, fds = launcher_domain()
    cmd = ['bash', str(LAUNCHER), str(scenario), '--plant', PLANT, '--current', CURRENT,
           '--out', str(out), '--domain-id', str(dom)]
    proc = start_process(cmd, ros_env(), base, name='launcher', pass_fds=fds)
    try:
        rc = proc.wait(timeout=400)
    finally:
        stop_process(proc)               # SIGINT: the launcher stops every node it started
    assert rc == 0, proc.describe()
    return scenario, out, proc.stdout_text()


@pytest.fixture(scope='module')
def reference(launched):
    """Run the monolithic runner on the same scenario and options."""
    from auv_bringup.runner import run
    from auv_bringup.scenario import cli_overrides, load_scenario
    scenario, _, _ = launched
    sc = load_scenario(str(scenario), overrides=cli_overrides(plant=PLANT, current=CURRENT))
    return sc, run(sc)


def test_graph_equals_the_runner_for_fossen_in_a_current(launched, reference):
    from auv_analysis.inputs import load_bag
    _, out, _ = launched
    sc, res = reference
    assert res.x_final.shape == (N_VEH, 8)                # the fossen plant's 8 states
    loaded = load_bag(out / 'bag')
    h, H = loaded.histories, res.histories
    assert loaded.notes == [] and h.x.shape == H.x.shape == (sc.n_steps, N_VEH, 6)
    assert np.any(H.mode[:, 0] > 0), 'the run must include the detection and the switch'
    pos = float(np.abs(h.x[..., 3:5] - H.x[..., 3:5]).max())
    print(f'\nfossen in {CURRENT}: graph vs runner, max position difference {pos:.3g} m')
    assert pos <= 1e-6, f'max position difference graph vs runner {pos:.3g} m'
    np.testing.assert_allclose(h.x[..., :3], H.x[..., :3], rtol=0, atol=1e-9)
    np.testing.assert_allclose(h.tau, H.tau, rtol=0, atol=1e-9)
    np.testing.assert_array_equal(h.current, H.current)


def test_ocean_current_once_per_step_with_the_field(launched, reference):
    from auv_bag.reader import BagReader
    from auv_common.core.codecs import dt_to_ns, raw_stamp_ns, raw_twist_linear_xy
    from auv_dynamics_sim.current import CurrentField
    from auv_bringup.graph_params import build_configs
    from geometry_msgs.msg import TwistStamped
    from rclpy.serialization import deserialize_message
    _, out, _ = launched
    sc, _ = reference
    reader = BagReader(out / 'bag')
    info = reader.topics()['/ocean/current']
    assert info.type == 'geometry_msgs/msg/TwistStamped' and info.count == sc.n_steps
    msgs = [m.data for m in reader.raw_messages(['/ocean/current'], order='file')]
    stamps = sorted(raw_stamp_ns(b) for b in msgs)
    assert stamps == [k * dt_to_ns(sc.dt) for k in range(sc.n_steps)]
    field = CurrentField(build_configs(sc).current)
    speed, direction = 0.3, math.radians(150.0)
    for buf in msgs:
        k = raw_stamp_ns(buf) // dt_to_ns(sc.dt)
        assert raw_twist_linear_xy(buf) == field.current_at(k)
    first = deserialize_message(msgs[0], TwistStamped)
    assert first.header.frame_id == 'map'
    assert (first.twist.linear.x, first.twist.linear.y) == pytest.approx(
        (speed * math.cos(direction), speed * math.sin(direction)), abs=1e-15)
    assert (first.twist.linear.z, first.twist.angular.x, first.twist.angular.y,
            first.twist.angular.z) == (0.0, 0.0, 0.0, 0.0)


def test_bag_says_what_the_run_was(launched, reference):
    from auv_bag.reader import BagReader
    from auv_bringup.scenario import load_scenario
    _, out, stdout = launched
    sc, _ = reference
    m = json.loads((out / 'analysis' / 'metrics.json').read_text())   # analyze, no flags
    assert m['plant'] == 'fossen'
    assert m['current']['speed_mean_mps'] == pytest.approx(0.3, abs=1e-12)
    assert m['current']['direction_mean_deg'] == pytest.approx(150.0, abs=1e-9)
    assert 'plant fossen' in stdout and 'ocean current 0.300 m/s toward 150.0 deg' in stdout
    files = {a.name: a.data.decode() for a in BagReader(out / 'bag').attachments()}
    run = json.loads(files['run.json'])
    assert run['plant'] == 'fossen' and run['current']['speed'] == 0.3
    assert run['current']['direction_deg'] == 150.0 and run['current']['model'] == 'constant'
    resolved = out / 'from_bag.yaml'
    resolved.write_text(files['resolved_scenario.yaml'])
    assert load_scenario(str(resolved)).data == sc.data


def test_formation_holds_in_the_current(launched):
    """
    Check the formation in the target's frame after the switch.

    The lead sits on the target's track L behind it and the wings in their slots, within
    centimetres to decimetres at 100 s (the runner's 150 s runs at 20 Hz: within a few
    centimetres, README).
    """
    _, out, _ = launched
    m = json.loads((out / 'analysis' / 'metrics.json').read_text())
    assert m['mode_switch_time_s'] == pytest.approx(10.9, abs=0.2)
    lead = m['target_frame']['lead']
    print(f'\nfossen in {CURRENT}, graph: lead along {lead["along_offset_steady_m"]:+.3f} m, '
          f'cross {lead["cross_offset_steady_m"]:+.3f} m; vehicles ' + ', '.join(
              f'auv{v["index"]} {v["along_error_steady_m"]:+.3f} / '
              f'{v["cross_error_steady_m"]:+.3f} m' for v in m['target_frame']['vehicles']))
    assert abs(lead['along_offset_steady_m'] + 15.0) < 0.1, lead
    assert abs(lead['cross_offset_steady_m']) < 0.1, lead
    for v in m['target_frame']['vehicles']:
        assert abs(v['along_error_steady_m']) < 0.2, v
        assert abs(v['cross_error_steady_m']) < 0.25, v
        assert v['cross_error_max_steady_m'] < 0.4, v
    assert max(v['rudder_sat_flips'] for v in m['vehicles']) <= 6


@pytest.mark.parametrize('option, value, words', [
    ('--plant', 'remus', ["--plant: expected one of seed, coupled, fossen, found 'remus'"]),
    ('--current', '0.3', ['--current', 'SPEED,DIRECTION_DEG', "'0.3'"]),
    ('--current', 'fast,90', ['--current', 'fast,90']),
    ('--current', '-0.2,90', ['--current', '-0.2']),
])
def test_launcher_rejects_a_bad_plant_or_current(option, value, words, tmp_path):
    out = tmp_path / 'run'
    dom, fds = launcher_domain()
    cmd = ['bash', str(LAUNCHER), 'scenario1', option, value, '--out', str(out),
           '--domain-id', str(dom), '--no-analysis']
    r = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                       timeout=120, env=ros_env(), cwd=tmp_path, pass_fds=fds)
    err = [ln for ln in r.stderr.splitlines() if ln.strip()]
    assert r.returncode == 2, r.stdout + r.stderr
    assert len(err) == 1, r.stderr
    for w in words:
        assert w in err[0], err[0]
    assert not out.exists(), 'nothing may be started or left behind'
    assert 'sim_clock' not in r.stdout
