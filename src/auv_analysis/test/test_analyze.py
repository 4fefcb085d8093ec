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

"""``analyze``: runner folders, CDR messages -> histories rebuilding, and the error paths."""

import json
import os
from pathlib import Path
import struct
import subprocess
import sys

from auv_analysis import analyze, histories
from auv_analysis.metrics import compute_metrics
from auv_bringup import runner       # the reference histories (test only: bringup is above)
from auv_bringup.scenario import load_scenario
from auv_common.core.codecs import CmdCodec, encode_clock, OdomCodec
from formation_planner.conversions import PacketCodec
from formation_planner.planner import PeerMessage
import numpy as np
from numpy.testing import assert_allclose
import pytest
from target_sim.conversions import encode_target_odom

DURATION = 40.0


@pytest.fixture(scope='module')
def result():
    return runner.run(load_scenario('scenario1', duration=DURATION))


@pytest.fixture(scope='module')
def run_folder(result, tmp_path_factory):
    out = tmp_path_factory.mktemp('run') / 'scenario1'
    runner.save(result, out)
    return out


def assert_metrics_equal(got, want, path='metrics', rtol=1e-12, atol=1e-12):
    """Recursive numeric comparison of two metrics dicts (NaN == NaN, None == None)."""
    if isinstance(want, dict):
        assert isinstance(got, dict), path
        assert set(want) <= set(got), (path, sorted(set(want) - set(got)))
        for k in want:
            assert_metrics_equal(got[k], want[k], f'{path}.{k}', rtol, atol)
    elif isinstance(want, (list, tuple)):
        assert len(got) == len(want), path
        for k, (g, w) in enumerate(zip(got, want)):
            assert_metrics_equal(g, w, f'{path}[{k}]', rtol, atol)
    elif want is None or isinstance(want, (bool, str)):
        assert got == want, (path, got, want)
    else:
        assert_allclose(got, want, rtol=rtol, atol=atol, err_msg=path)


# -- messages as the graph encodes them (its own codecs: CDR bytes) ------------------------

ODOM = OdomCodec('map', 'auv0/base_link')
TARGET = OdomCodec('map', 'target')
CMD = CmdCodec()


def _ns(t):
    return int(round(t * 1e9))


def _string(text):
    """CDR std_msgs/String (what the planner's /auvN/mode carries)."""
    data = text.encode() + b'\x00'
    return b'\x00\x01\x00\x00' + struct.pack('<I', len(data)) + data


def _odom(t, s):
    return ODOM.encode_state(_ns(t), s)


def _target(t, tg):
    return encode_target_odom(TARGET, _ns(t), tg[0], tg[1], tg[2], tg[3])


def _cmd(t, tau):
    return CMD.encode(_ns(t), tau[0], tau[1])


def messages_of(h, dt, skip=(), packets=False):
    """
    Return the graph's topics for a runner result, in lockstep order (CDR bytes).

    Step k: /clock t_k, /target/odom, every /auvN/odom, the /auvN/mode changes, every
    /auvN/reference, every /auvN/cmd, and with ``packets`` every /acomms/auvN/state.
    ``skip``: (topic, k) pairs left out.
    """
    out = []
    prev = None
    coder = PacketCodec(dt)
    for k in range(len(h.t)):
        t = k * dt
        ns = _ns(t)
        step = [('/clock', ns, encode_clock(ns)), ('/target/odom', ns, _target(t, h.target[k]))]
        step += [(f'/auv{i}/odom', ns, _odom(t, h.x[k, i])) for i in range(h.n_vehicles)]
        for i in range(h.n_vehicles):
            if prev is None or h.mode[k, i] != prev[i]:
                step.append((f'/auv{i}/mode', ns, _string('track' if h.mode[k, i] else 'search')))
        prev = h.mode[k].copy()
        step += [(f'/auv{i}/reference', ns, _odom(t, h.x_ref[k, i]))
                 for i in range(h.n_vehicles)]
        step += [(f'/auv{i}/cmd', ns, _cmd(t, h.tau[k, i])) for i in range(h.n_vehicles)]
        if packets:
            step += [(f'/acomms/auv{i}/state', ns, coder.encode(
                ns, PeerMessage(i, t, h.x[k, i], 'track' if h.mode[k, i] else 'search'),
                0, 0, h.track_slots[i])) for i in range(h.n_vehicles)]
        out += [m for m in step if (m[0], k) not in skip]
    return out


def test_the_graphs_codecs_decode_the_recorded_bytes():
    s = [1.5, -0.1, 0.02, 10.0, -20.0, 1.0]
    streams = histories.collect([('/auv0/odom', 0, _odom(0.3, s)),
                                 ('/target/odom', 0, _target(0.3, [1.0, 2.0, 0.5, 1.5])),
                                 ('/auv0/cmd', 0, _cmd(0.3, [19.845, -0.2618])),
                                 ('/auv0/mode', 0, _string('track')),
                                 ('/auv0/lq/gain', 0, b'ignored: not read')], 'test')
    assert_allclose(streams.odom[0][_ns(0.3)], s, atol=1e-15)
    assert_allclose(streams.target[_ns(0.3)], [1.0, 2.0, 0.5, 1.5], atol=1e-15)
    assert_allclose(streams.cmd[0][_ns(0.3)], [19.845, -0.2618])
    assert streams.mode_events == [(0, _ns(0.3), 1)]
    assert histories.route('/acomms/auv2/state') == ('packet', 2)
    assert histories.route('/acomms/auv2/target') is None


# -- histories from messages ----------------------------------------------------------------

def _kw(h, dt):
    return {'dt': dt, 'L': h.L, 'W': h.W, 'track_slots': h.track_slots}


def test_messages_rebuild_the_runner_histories(result):
    h, dt = result.histories, result.scenario.dt
    got, notes = histories.histories_from_messages(messages_of(h, dt), **_kw(h, dt))
    assert notes == []
    assert_allclose(got.t, h.t, rtol=0, atol=0)
    assert_allclose(got.x[..., :5], h.x[..., :5], rtol=0, atol=0)
    assert_allclose(np.angle(np.exp(1j * (got.x[..., 5] - h.x[..., 5]))), 0.0, atol=1e-12)
    assert_allclose(got.tau, h.tau, rtol=0, atol=0)
    assert_allclose(got.x_ref[..., :5], h.x_ref[..., :5], rtol=0, atol=0)
    assert_allclose(got.target[:, [0, 1, 3]], h.target[:, [0, 1, 3]], rtol=0, atol=0)
    np.testing.assert_array_equal(got.mode, h.mode)
    np.testing.assert_array_equal(got.lead, h.lead)
    assert got.extra['vehicles'] == [0, 1, 2]
    assert_metrics_equal(compute_metrics(got), compute_metrics(h))


def test_dt_inferred_and_defaults_without_configuration(result):
    h, dt = result.histories, result.scenario.dt
    got, _ = histories.histories_from_messages(messages_of(h, dt))
    assert got.extra['dt'] == pytest.approx(dt, abs=1e-12)
    assert (got.L, got.W) == (15.0, 10.0)
    assert_allclose(got.track_slots, [[0, 0], [0, 10], [0, -10]])
    assert_metrics_equal(compute_metrics(got), compute_metrics(h), rtol=1e-9, atol=1e-9)


def test_incomplete_tail_dropped_and_gaps_forward_filled(result):
    h, dt = result.histories, result.scenario.dt
    n = len(h.t)
    msgs = messages_of(h, dt, skip={('/auv1/cmd', n - 1), ('/auv2/reference', n - 1),
                                    ('/auv0/cmd', 100), ('/target/odom', 50)})
    got, notes = histories.histories_from_messages(msgs, **_kw(h, dt))
    assert len(got.t) == n - 1, 'the last, incomplete step is dropped'
    assert any('dropped 1 incomplete trailing step' in s for s in notes)
    assert any('forward-filled 1 missing cmd' in s for s in notes)
    assert any('forward-filled 1 missing target' in s for s in notes)
    assert_allclose(got.tau[100, 0], h.tau[99, 0])
    assert_allclose(got.target[50], got.target[49])
    assert_allclose(got.tau[101:, 0], h.tau[101:n - 1, 0])


def test_lead_is_the_lowest_index_present(result):
    h, dt = result.histories, result.scenario.dt
    skip = {('/auv0/odom', k) for k in range(200, 210)}
    got, notes = histories.histories_from_messages(messages_of(h, dt, skip=skip), **_kw(h, dt))
    assert list(got.lead[198:212]) == [0, 0] + [1] * 10 + [0, 0]
    assert_allclose(got.x[205, 0], h.x[199, 0]), 'a missing odometry holds the last state'
    assert any('forward-filled 10 missing odom' in s for s in notes)


def test_mode_placed_by_the_last_sim_time_before_it(result):
    h, dt = result.histories, result.scenario.dt
    msgs = messages_of(h, dt)
    # a latched 'search' before the first clock, and a late duplicate: no effect
    msgs.insert(0, ('/auv0/mode', 0, _string('search')))
    got, _ = histories.histories_from_messages(msgs, **_kw(h, dt))
    np.testing.assert_array_equal(got.mode, h.mode)
    no_mode = [m for m in msgs if not m[0].endswith('/mode')]
    got, notes = histories.histories_from_messages(no_mode, **_kw(h, dt))
    assert not got.mode.any() and any('no /auvN/mode' in s for s in notes)


def test_mode_from_the_stamped_packets_when_recorded(result):
    h, dt = result.histories, result.scenario.dt
    msgs = [m for m in messages_of(h, dt, packets=True) if not m[0].endswith('/mode')]
    got, notes = histories.histories_from_messages(msgs, **_kw(h, dt))
    np.testing.assert_array_equal(got.mode, h.mode)
    assert not any('no /auvN/mode' in s for s in notes)


@pytest.mark.parametrize('drop, match', [
    (('/auv0/odom', '/auv1/odom', '/auv2/odom'), 'no vehicle odometry; expected /auvN/odom'),
    (('/auv1/cmd',), 'found none on /auv1/cmd'),
    (('/target/odom',), 'found none on /target/odom'),
])
def test_incomplete_recordings_are_errors(result, drop, match):
    h, dt = result.histories, result.scenario.dt
    msgs = [m for m in messages_of(h, dt) if m[0] not in drop]
    with pytest.raises(histories.AnalyzeError, match=match):
        histories.histories_from_messages(msgs, source='bag.mcap')


def test_malformed_message_is_an_error(result):
    h, dt = result.histories, result.scenario.dt
    msgs = messages_of(h, dt)[:40] + [('/auv0/cmd', 0, _cmd(0.0, [1.0, 0.0])[:40])]
    with pytest.raises(histories.AnalyzeError, match='malformed message on /auv0/cmd'):
        histories.histories_from_messages(msgs)
    from auv_common.core import acoustic as A
    bad_mode = A.encode_packet(A.Packet(0, 0, 7, -1, 0, (0.0, 0.0), tuple(h.x[0, 0])))
    with pytest.raises(histories.AnalyzeError, match='malformed message on /acomms/auv0/state'):
        histories.histories_from_messages(messages_of(h, dt)[:40] +
                                          [('/acomms/auv0/state', 0, bad_mode)])


# -- runner folders -------------------------------------------------------------------------

def test_analyze_runner_folder_equals_runner_metrics(result, run_folder, tmp_path, capsys):
    out = tmp_path / 'ana'
    assert analyze.main([str(run_folder), '--out', str(out)]) == 0
    got = json.loads((out / 'metrics.json').read_text())
    assert_metrics_equal(got, compute_metrics(result.histories), rtol=0, atol=0)
    assert got['source'] == str(run_folder) and got['scenario'] == 'scenario1'
    stdout = capsys.readouterr().out
    assert stdout.startswith('vehicles 3, 40.0 s, mode switch at 8.9 s')
    assert f'run: {run_folder}' in stdout and f'metrics: {out / "metrics.json"}' in stdout
    pngs = sorted(out.glob('*.png'))
    assert len(pngs) == 8
    for p in pngs:
        assert f'  {p}' in stdout


def test_default_out_summary_and_no_figures(result, run_folder, capsys):
    assert analyze.main([str(run_folder), '--summary']) == 0
    assert not (run_folder / 'analysis').exists(), '--summary writes nothing'
    lines = capsys.readouterr().out.splitlines()
    assert lines[0].startswith('vehicles 3') and not any(s.startswith('metrics:')
                                                         for s in lines)
    assert analyze.main([str(run_folder), '--no-figures']) == 0
    assert (run_folder / 'analysis' / 'metrics.json').is_file()
    assert not list((run_folder / 'analysis').glob('*.png'))


# -- error paths: one line on stderr, exit 2, no traceback ----------------------------------

def _run_cli(*args):
    env = dict(os.environ, PYTHONWARNINGS='ignore')
    return subprocess.run([sys.executable, '-m', 'auv_analysis.analyze', *args],
                          capture_output=True, text=True, env=env, timeout=120)


def _error_cases(tmp: Path, run_folder: Path) -> dict:
    empty = tmp / 'empty'
    empty.mkdir()
    garbage = tmp / 'garbage'
    garbage.mkdir()
    (garbage / 'garbage_0.mcap').write_bytes(os.urandom(4096))
    other = tmp / 'other'
    other.mkdir()
    (other / 'notes.txt').write_text('x')
    broken_run = tmp / 'broken_run'
    broken_run.mkdir()
    (broken_run / 'histories.npz').write_bytes(b'PK\x03\x04 not a zip')
    text = tmp / 'run.txt'
    text.write_text('hello')
    return {
        'missing': (tmp / 'nope', 'no such file or folder'),
        'empty folder': (empty, 'found an empty folder'),
        'garbage mcap in folder': (garbage, ''),
        'garbage mcap file': (garbage / 'garbage_0.mcap', ''),
        'other folder': (other, 'found a folder holding notes.txt'),
        'text file': (text, 'not a bag; expected a .mcap file or a folder'),
        'broken histories': (broken_run, 'unreadable; expected a numpy .npz archive'),
    }


def test_error_paths_one_line_exit_2(tmp_path, run_folder):
    for case, (path, what) in _error_cases(tmp_path, run_folder).items():
        p = _run_cli(str(path))
        assert p.returncode == 2, (case, p.returncode, p.stderr)
        lines = p.stderr.strip().splitlines()
        assert len(lines) == 1, (case, p.stderr)
        assert lines[0].startswith(f'analyze: {path}'), (case, lines[0])
        assert what in lines[0], (case, lines[0])
        assert 'Traceback' not in p.stderr + p.stdout, case
        assert p.stdout == '', case


def test_installed_executable(run_folder, tmp_path):
    exe = Path(os.environ.get('AUV_WS', Path(__file__).parents[3])) / \
        'install/auv_analysis/lib/auv_analysis/analyze'
    assert exe.exists(), f'{exe} not installed (make build installs it)'
    p = subprocess.run([str(exe), str(tmp_path / 'nope')], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1, p.stderr
    p = subprocess.run([str(exe), str(run_folder), '--summary'], capture_output=True,
                       text=True, timeout=120)
    assert p.returncode == 0, p.stderr
    assert 'mode switch at 8.9 s' in p.stdout


def test_plots_and_analyze_import_no_ros():
    """Both modules are pure (docs/INTERFACES.md: functional core): no rclpy, *_msgs, rosidl."""
    probe = ('import sys, auv_analysis.plots, auv_analysis.analyze\n'
             'top = {m.split(".")[0] for m in sys.modules}\n'
             'print(sorted(t for t in top if t == "rclpy" or t.endswith("_msgs")'
             ' or t.startswith("rosidl")))')
    p = subprocess.run([sys.executable, '-c', probe], capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == '[]'
