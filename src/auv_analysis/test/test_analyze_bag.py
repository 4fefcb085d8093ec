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
``analyze`` on a real MCAP bag: the metrics of the bag equal the runner's metrics.

The bag is written by the team's writer (``auv_bag.writer.BagWriter``) from a runner
run: every topic the node graph publishes for the analysis, as real ROS 2 messages
(``nav_msgs/msg/Odometry`` ...) serialized to CDR by rclpy (not by the graph's codecs the
analysis decodes with), stamped with the sim time of their step, in lockstep order, with the
run description (``run.json``, as make_params writes it) stored in the bag; an older bag holds
the scenario file instead.  Then ``analyze`` reads it back with ``auv_bag.reader.BagReader``
and must reproduce the runner's metrics.

The writer calls are gathered in :func:`_write_bag` (the one place to adapt if the
writer's API changes).
"""

import json
import math
import os
import subprocess
import sys

from auv_analysis import analyze, inputs
from auv_analysis.metrics import compute_metrics
from auv_bag.writer import BagWriter
from auv_bringup import runner       # the reference histories (test only: bringup is above)
from auv_bringup.graph_params import build_configs, run_description
from auv_bringup.scenario import load_scenario
import numpy as np
from numpy.testing import assert_allclose
import pytest

pytest.importorskip('nav_msgs.msg')

from builtin_interfaces.msg import Time  # noqa: E402,I100
from nav_msgs.msg import Odometry  # noqa: E402
from rosgraph_msgs.msg import Clock  # noqa: E402
from sensor_msgs.msg import JointState  # noqa: E402
from std_msgs.msg import String  # noqa: E402

DURATION = 40.0


def _time(t: float) -> Time:
    ns = int(round(t * 1e9))
    return Time(sec=ns // 1_000_000_000, nanosec=ns % 1_000_000_000)


def _odom(t: float, s, frame='map', child='base_link') -> Odometry:
    """Odometry of s = [u, v, r, X, Y, psi]: pose in map, twist in the body frame."""
    m = Odometry()
    m.header.stamp = _time(t)
    m.header.frame_id = frame
    m.child_frame_id = child
    m.pose.pose.position.x = float(s[3])
    m.pose.pose.position.y = float(s[4])
    m.pose.pose.orientation.z = math.sin(float(s[5]) / 2.0)
    m.pose.pose.orientation.w = math.cos(float(s[5]) / 2.0)
    m.twist.twist.linear.x = float(s[0])
    m.twist.twist.linear.y = float(s[1])
    m.twist.twist.angular.z = float(s[2])
    return m


def _cmd(t: float, tau) -> JointState:
    m = JointState()
    m.header.stamp = _time(t)
    m.name = ['propeller', 'rudder']
    m.position = [0.0, float(tau[1])]
    m.velocity = []
    m.effort = [float(tau[0]), 0.0]
    return m


def graph_messages(h, dt):
    """
    (topic, log_time_ns, msg) of a run as the lockstep graph publishes them.

    Step k: /clock t_k, /target/odom, /auvN/odom, the /auvN/mode changes (latched, on
    change), /auvN/reference, /auvN/cmd; log time = sim time of the step.
    """
    prev = None
    for k in range(len(h.t)):
        t = k * dt
        ns = int(round(t * 1e9))
        yield '/clock', ns, Clock(clock=_time(t))
        tg = h.target[k]
        yield '/target/odom', ns, _odom(t, [tg[3], 0.0, 0.0, tg[0], tg[1], tg[2]],
                                        child='target/base_link')
        for i in range(h.n_vehicles):
            yield f'/auv{i}/odom', ns, _odom(t, h.x[k, i], child=f'auv{i}/base_link')
        for i in range(h.n_vehicles):
            if prev is None or h.mode[k, i] != prev[i]:
                yield f'/auv{i}/mode', ns, String(data='track' if h.mode[k, i] else 'search')
        prev = h.mode[k].copy()
        for i in range(h.n_vehicles):
            yield f'/auv{i}/reference', ns, _odom(t, h.x_ref[k, i])
        for i in range(h.n_vehicles):
            yield f'/auv{i}/cmd', ns, _cmd(t, h.tau[k, i])


def _write_bag(path, messages, attachments=()):
    """
    Write ``messages`` into a rosbag2 folder with the team's BagWriter; return its path.

    API used (auv_bag.writer): ``BagWriter(path)`` as a context manager that finishes
    the file on exit; ``.write(topic, msg, log_time_ns)`` (the type is the message's
    class, registered on first use); ``.add_attachment(name, data: bytes)``.
    """
    with BagWriter(path) as w:
        for name, data in attachments:
            w.add_attachment(name, data)
        for topic, log_time, msg in messages:
            w.write(topic, msg, log_time)
    return path


@pytest.fixture(scope='module')
def run():
    sc = load_scenario('scenario1', duration=DURATION)
    return sc, runner.run(sc)


@pytest.fixture(scope='module')
def bag_dir(run, tmp_path_factory):
    """Return a bag as the launcher records it: the run description attached as run.json."""
    sc, r = run
    path = tmp_path_factory.mktemp('bags') / 'scenario1_bag'
    described = json.dumps(run_description(sc, build_configs(sc), 'lockstep'))
    return _write_bag(path, graph_messages(r.histories, sc.dt),
                      attachments=[('scenario1.yaml', sc.path.read_bytes()),
                                   ('run.json', described.encode())])


@pytest.fixture(scope='module')
def old_bag_dir(run, tmp_path_factory):
    """Return a bag recorded before run.json: only the scenario file is attached."""
    sc, r = run
    path = tmp_path_factory.mktemp('bags') / 'old_bag'
    return _write_bag(path, graph_messages(r.histories, sc.dt),
                      attachments=[('scenario.yaml', sc.path.read_bytes())])


def _assert_metrics_equal(got, want, path='metrics'):
    if isinstance(want, dict):
        for k in want:
            _assert_metrics_equal(got[k], want[k], f'{path}.{k}')
    elif isinstance(want, list):
        assert len(got) == len(want), path
        for k, (g, w) in enumerate(zip(got, want)):
            _assert_metrics_equal(g, w, f'{path}[{k}]')
    elif want is None or isinstance(want, (bool, str)):
        assert got == want, (path, got, want)
    else:
        assert_allclose(got, want, rtol=1e-12, atol=1e-12, err_msg=path)


def test_bag_metrics_equal_runner_metrics(run, bag_dir, tmp_path, capsys):
    sc, r = run
    out = tmp_path / 'ana'
    assert analyze.main([str(bag_dir), '--out', str(out)]) == 0
    got = json.loads((out / 'metrics.json').read_text())
    _assert_metrics_equal(got, compute_metrics(r.histories))
    assert got['source_kind'] == 'bag' and got['scenario'] == 'scenario1'
    assert got['config_source'].endswith('#attachment:run.json')
    assert got['vehicle_topics'] == ['/auv0', '/auv1', '/auv2']
    stdout = capsys.readouterr().out
    assert f'bag: {bag_dir}' in stdout
    assert len(list(out.glob('*.png'))) == 8


def test_bag_histories_equal_runner_histories(run, bag_dir):
    sc, r = run
    loaded = inputs.load_bag(bag_dir)
    h, want = loaded.histories, r.histories
    assert loaded.notes == []
    assert (h.thrust_max, h.rudder_max) == (want.thrust_max, want.rudder_max)
    assert_allclose(h.t, want.t, rtol=0, atol=0)
    assert_allclose(h.x[..., :5], want.x[..., :5], rtol=0, atol=0)
    assert_allclose(h.tau, want.tau, rtol=0, atol=0)
    np.testing.assert_array_equal(h.mode, want.mode)
    assert_allclose(h.track_slots, want.track_slots)


def test_mcap_file_and_default_configuration(run, bag_dir, tmp_path):
    """The .mcap file alone; a bag without a stored run falls back to --scenario/defaults."""
    sc, r = run
    (mcap_file,) = sorted(bag_dir.glob('*.mcap'))
    assert inputs.load_bag(mcap_file).scenario == 'scenario1'
    assert inputs.load_bag(str(mcap_file)).scenario == 'scenario1'     # a str path too
    plain = _write_bag(tmp_path / 'plain', graph_messages(r.histories, sc.dt))
    loaded = inputs.load_bag(plain)
    assert loaded.config.startswith('defaults') and loaded.notes[0] == loaded.config
    _assert_metrics_equal(compute_metrics(loaded.histories), compute_metrics(r.histories))
    for arg in ('scenario1', str(sc.path), str(tmp_path / 'run.json')):
        (tmp_path / 'run.json').write_text(json.dumps(run_description(sc, build_configs(sc),
                                                                      'lockstep')))
        loaded = inputs.load_bag(plain, scenario=arg)
        assert loaded.config == f'--scenario {arg}' and loaded.scenario == 'scenario1'
        assert loaded.histories.extra['dt'] == sc.dt
    with pytest.raises(ValueError, match='--scenario nope: expected a run.json'):
        inputs.load_bag(plain, scenario='nope')


def test_old_bag_reads_the_scenario_attachment_as_plain_yaml(run, old_bag_dir, tmp_path):
    """Before run.json: L, W, slots and dt from the attached scenario file (no bringup)."""
    sc, r = run
    out = tmp_path / 'ana'
    assert analyze.main([str(old_bag_dir), '--out', str(out), '--no-figures']) == 0
    got = json.loads((out / 'metrics.json').read_text())
    _assert_metrics_equal(got, compute_metrics(r.histories))
    assert 'attachment:scenario.yaml' in got['config_source']
    assert 'plain YAML' in got['config_source'] and got['scenario'] == 'scenario1'
    loaded = inputs.load_bag(old_bag_dir)
    assert_allclose(loaded.histories.track_slots, r.histories.track_slots)
    assert loaded.histories.extra['dt'] == sc.dt


def _current(t: float, vx: float, vy: float):
    from geometry_msgs.msg import TwistStamped
    m = TwistStamped()
    m.header.stamp = _time(t)
    m.header.frame_id = 'map'
    m.twist.linear.x, m.twist.linear.y = float(vx), float(vy)
    return m


def test_fossen_bag_in_a_current_is_self_describing(tmp_path):
    """
    Analyse a fossen bag in a current with no flags: the runner's metrics.

    /ocean/current (one TwistStamped per step, as the sim clock publishes it) becomes
    Histories.current; run.json gives the plant.
    """
    from auv_bringup.scenario import cli_overrides
    sc = load_scenario('scenario1', duration=20.0,
                       overrides=cli_overrides(plant='fossen', current='0.3,150'))
    r = runner.run(sc)
    h = r.histories

    def messages():
        for topic, ns, msg in graph_messages(h, sc.dt):
            if topic == '/clock':
                k = int(round(ns / (sc.dt * 1e9)))
                yield '/ocean/current', ns, _current(k * sc.dt, *h.current[k])
            yield topic, ns, msg
    described = json.dumps(run_description(sc, build_configs(sc), 'lockstep'))
    bag = _write_bag(tmp_path / 'fossen_bag', messages(),
                     attachments=[('run.json', described.encode())])
    loaded = inputs.load_bag(bag)
    assert loaded.plant == 'fossen' and loaded.notes == []
    np.testing.assert_array_equal(loaded.histories.current, h.current)
    out = tmp_path / 'ana'
    assert analyze.main([str(bag), '--out', str(out), '--no-figures']) == 0
    got = json.loads((out / 'metrics.json').read_text())
    want = compute_metrics(h)
    assert want['current']['speed_mean_mps'] == pytest.approx(0.3, abs=1e-12)
    _assert_metrics_equal(got['current'], want['current'])
    assert got['plant'] == 'fossen'
    assert 'current' not in compute_metrics(inputs.load_bag(_write_bag(
        tmp_path / 'no_current', graph_messages(h, sc.dt))).histories)


def _cli(*args):
    return subprocess.run([sys.executable, '-m', 'auv_analysis.analyze', *args],
                          capture_output=True, text=True, timeout=120,
                          env=dict(os.environ, PYTHONWARNINGS='ignore'))


def test_bag_without_vehicle_topics(tmp_path):
    msgs = [('/clock', k * 100_000_000, Clock(clock=_time(k * 0.1))) for k in range(20)]
    path = _write_bag(tmp_path / 'clock_only', msgs)
    p = _cli(str(path))
    assert p.returncode == 2, p.stderr
    (line,) = p.stderr.strip().splitlines()
    assert line.startswith(f'analyze: {path}: no vehicle topics; expected /auvN/odom')
    assert 'found /clock' in line and 'Traceback' not in p.stderr


def test_truncated_bag(bag_dir, tmp_path):
    (mcap_file,) = sorted(bag_dir.glob('*.mcap'))
    data = mcap_file.read_bytes()
    cut = tmp_path / 'cut'
    cut.mkdir()
    (cut / mcap_file.name).write_bytes(data[:len(data) // 3])
    p = _cli(str(cut / mcap_file.name))
    if p.returncode == 0:
        # a reader that recovers the complete prefix is fine: fewer steps, no traceback
        assert 'Traceback' not in p.stderr
        assert 'vehicles 3' in p.stdout
    else:
        assert p.returncode == 2, p.stderr
        (line,) = p.stderr.strip().splitlines()
        assert line.startswith(f'analyze: {cut / mcap_file.name}')
        assert 'Traceback' not in p.stderr


# ---- a killed recorder, an unwritable output folder -------------------------------------------

def _killed_copy(bag_dir, dest):
    """``dest``: the bag as a killed recorder leaves it (no metadata.yaml, no summary/footer)."""
    import shutil
    shutil.copytree(bag_dir, dest)
    (dest / 'metadata.yaml').unlink()
    (mcap,) = dest.glob('*.mcap')
    data = mcap.read_bytes()
    mcap.write_bytes(data[:int(len(data) * 0.6)])     # cut inside the data: no summary
    return dest


def test_recover_reads_a_bag_without_summary(run, bag_dir, tmp_path, capsys):
    sc, r = run
    bag = _killed_copy(bag_dir, tmp_path / 'killed_bag')
    assert analyze.main([str(bag), '--out', str(tmp_path / 'a'), '--no-figures']) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and 'no metadata.yaml' in err[0] and '--recover' in err[0], err
    out = tmp_path / 'b'
    assert analyze.main([str(bag), '--out', str(out), '--no-figures', '--recover']) == 0
    cap = capsys.readouterr()
    assert 'analyze: note: recovered: ' in cap.err, cap.err
    got = json.loads((out / 'metrics.json').read_text())
    assert any(n.startswith('recovered: ') for n in got['analysis_notes'])
    assert any(n.startswith('dropped') for n in got['analysis_notes'])   # the lost end
    assert 0 < got['duration_s'] < DURATION - 1.0, got['duration_s']


def test_unwritable_output_is_one_line(bag_dir, tmp_path, capsys):
    blocker = tmp_path / 'a_file'
    blocker.write_text('not a folder')
    targets = [blocker / 'analysis']                 # ENOTDIR, for root too
    if os.geteuid() != 0:                            # root ignores the mode bits
        ro = tmp_path / 'read_only'
        ro.mkdir()
        ro.chmod(0o500)
        targets.append(ro / 'analysis')
    for out in targets:
        assert analyze.main([str(bag_dir), '--out', str(out), '--no-figures']) == 2
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1, err
        assert err[0].startswith(f'analyze: {bag_dir}: cannot write the analysis to {out}: ')
        assert 'expected a writable folder' in err[0] and 'Traceback' not in err[0]
