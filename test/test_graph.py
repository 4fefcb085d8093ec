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
The node graph as real processes over real DDS (launch_testing-shaped, see graph_fixtures).

One lockstep run of scenario 1 (3 vehicles, the full 150 s at 20 Hz) is shared by the
active tests (topics, stamps, search -> track, convergence, runner equivalence, gains,
diagnostics); a second identical run checks determinism, an all-in-one-process run checks
that mode, a realtime run the realtime mode; single-node starts check the bad-parameter
path and the launcher runs check scripts/run_formation.sh.  Each GraphRun ends with the
post-shutdown checks (exit codes 0, no traceback in any output).
"""

import math
from pathlib import Path
import subprocess
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from graph_fixtures import (executable, GraphRun, read_params,  # noqa: E402
                            write_params, write_yaml, WS)
import numpy as np  # noqa: E402
from proc_utils import (launcher_domain, ros_env, start_process,  # noqa: E402
                        stop_process, unique_domain_id)
import pytest  # noqa: E402

pytestmark = pytest.mark.graph

N_VEH = 3
DURATION = 150.0          # s of sim: scenario 1's full run (3000 steps, about 15 s of wall time)


def _states(probe, i):
    """(k, [u, v, r, X, Y, psi]) per step from the recorded /auvN/odom."""
    from auv_common.core.codecs import quat_to_yaw
    return [(k, [f[43], f[44], f[48], f[0], f[1], quat_to_yaw(f[5], f[6])])
            for k, f in probe.odom[i]]


@pytest.fixture(scope='module')
def s1_params(tmp_path_factory):
    return write_params(tmp_path_factory.mktemp('s1') / 'params', 'scenario1', N_VEH,
                        DURATION)


@pytest.fixture(scope='module')
def run1(s1_params, tmp_path_factory):
    """Scenario 1, lockstep, one process per node; yielded after the run completed."""
    with GraphRun(s1_params, tmp_path_factory.mktemp('run1')) as g:
        g.rtf = g.wait_done(timeout=180.0)
        print(f'\nlockstep, {N_VEH} vehicles, one process per node: {g.done_line}')
        yield g


# ---- active tests on run 1 -------------------------------------------------------------------

def test_run_completes_and_reports_progress(run1):
    assert run1.probe.status[-1].startswith('done: 3000 steps')
    assert {'waiting', 'running'} <= set(run1.probe.status)
    expected = {f'/auv{i}/{n}' for i in range(N_VEH)
                for n in ('dynamics_sim', 'lq_controller', 'formation_planner')}
    assert expected | {'/target_sim', '/acoustic_channel', '/sim_clock',
                       '/graph_test_probe'} <= run1.probe.ready
    assert 'all 11 nodes ready' in run1.clock_proc.stdout_text() or \
        'all 12 nodes ready' in run1.clock_proc.stdout_text()


def test_topics_and_types(run1):
    types = run1.probe.topic_types()
    want = {'/clock': 'rosgraph_msgs/msg/Clock', '/target/odom': 'nav_msgs/msg/Odometry',
            '/diagnostics': 'diagnostic_msgs/msg/DiagnosticArray',
            '/sim/ready': 'std_msgs/msg/String', '/sim/status': 'std_msgs/msg/String',
            '/tf': 'tf2_msgs/msg/TFMessage'}
    for i in range(N_VEH):
        want.update({
            f'/auv{i}/odom': 'nav_msgs/msg/Odometry',
            f'/auv{i}/cmd': 'sensor_msgs/msg/JointState',
            f'/auv{i}/reference': 'nav_msgs/msg/Odometry',
            f'/auv{i}/sonar/contacts': 'geometry_msgs/msg/PoseArray',
            f'/auv{i}/mode': 'std_msgs/msg/String',
            f'/auv{i}/lq/gain': 'std_msgs/msg/Float64MultiArray',
            f'/auv{i}/lq/operating_point': 'std_msgs/msg/Float64MultiArray',
            f'/auv{i}/formation/markers': 'visualization_msgs/msg/MarkerArray',
            f'/acomms/auv{i}/state': 'auv_interfaces/msg/AcousticPacket',
            f'/acomms/auv{i}/delivery': 'auv_interfaces/msg/AcousticDelivery'})
    assert not any(t.endswith('/target') and t.startswith('/acomms') for t in types)
    for topic, typ in want.items():
        assert types.get(topic) == [typ], (topic, types.get(topic))


def test_latched_topics_are_transient_local(run1):
    from rclpy.qos import DurabilityPolicy, ReliabilityPolicy
    for topic, node in (('/auv0/mode', 'formation_planner'), ('/auv1/lq/gain', 'lq_controller'),
                        ('/sim/status', 'sim_clock')):
        infos = [p for p in run1.probe.publishers_info(topic) if p.node_name == node]
        assert len(infos) == 1, (topic, infos)
        assert infos[0].qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL
    odom = list(run1.probe.publishers_info('/auv0/odom'))
    assert odom and odom[0].qos_profile.reliability == ReliabilityPolicy.RELIABLE


def test_lockstep_stamps_increase_by_dt(run1):
    p = run1.probe
    n = run1.n_steps
    for i in range(N_VEH):
        for name, series in (('odom', p.odom[i]), ('cmd', p.cmd[i]), ('reference', p.ref[i])):
            ks = [k for k, _ in series]
            assert ks == list(range(n)), f'/auv{i}/{name}: {ks[:5]} ... {ks[-5:]}'
    assert [k for k, _ in p.target] == list(range(n))
    assert p.clock == list(range(n))


def test_group_switches_from_search_to_track(run1):
    for i in range(N_VEH):
        assert run1.probe.modes[i] == ['search', 'track'], (i, run1.probe.modes[i])
    # the switch happens at the first detection (scenario 1: lead at t = 8.9 s), the wings
    # follow one acoustic step later
    log0 = run1.log('auv0_formation_planner')
    assert 'mode search -> track at t=8.900 s (own detection)' in log0
    for i in (1, 2):
        assert 'mode search -> track at t=8.950 s (peer 0 reports track)' in run1.log(
            f'auv{i}_formation_planner')


def test_formation_converges(run1):
    """End of scenario 1: lead range to the target near L, wings W from the lead."""
    prm = read_params(run1.dir / 'params.yaml')['/auv0/formation_planner']['ros__parameters']
    L, W = prm['L'], prm['track_spacing']
    xt, yt = run1.probe.target[-1][1][0], run1.probe.target[-1][1][1]
    last = [_states(run1.probe, i)[-1][1] for i in range(N_VEH)]
    lead_range = math.hypot(xt - last[0][3], yt - last[0][4])
    assert abs(lead_range - L) < 0.5, lead_range
    for i in (1, 2):
        spacing = math.hypot(last[i][3] - last[0][3], last[i][4] - last[0][4])
        assert abs(spacing - W) < 0.5, (i, spacing)


def test_gain_published_once_with_layout(run1):
    from auv_lq_controller.conversions import gain_from_msg
    for i in range(N_VEH):
        gains = run1.probe.gains[i]
        assert len(gains) == 1              # printed policy: the K of section 4.8, once
        g = gains[0]
        assert [(d.label, d.size, d.stride) for d in g.layout.dim] == [('rows', 2, 12),
                                                                       ('cols', 6, 6)]
        K = np.array(gain_from_msg(g))
        assert K.shape == (2, 6) and K[1, 2] == K[1, 3] == K[1, 4] == 0.0
        from auv_lq_controller.lq import PRINTED_K
        assert K.tolist() == [list(r) for r in PRINTED_K]


def test_diagnostics_published(run1):
    names = {s.name for a in run1.probe.diagnostics for s in a.status}
    assert {'/auv0/dynamics_sim', '/auv1/lq_controller', '/auv2/formation_planner',
            '/target_sim', '/acoustic_channel', '/sim_clock'} <= names
    st = [s for a in run1.probe.diagnostics for s in a.status
          if s.name == '/auv0/formation_planner'][-1]
    values = {kv.key: kv.value for kv in st.values}
    assert values['stale_inputs'] == '0' and 'lockstep' in st.message
    assert int(values['acomms_heard']) > 200 and values['acomms_peers'] == '2'
    # per-link acoustic counters of the channel node: what auv0 heard of auv1 and auv2
    st = [s for a in run1.probe.diagnostics for s in a.status
          if s.name == '/acoustic_channel'][-1]
    values = {kv.key: kv.value for kv in st.values}
    for j in (1, 2):
        sent = int(values[f'link {j}->0 sent'])
        assert sent > 100
        assert int(values[f'link {j}->0 delivered']) == sent
        assert values[f'link {j}->0 dropped'] == '0'
        assert float(values[f'link {j}->0 mean_age_s']) == pytest.approx(0.05, abs=1e-9)


def test_graph_matches_runner(run1):
    """
    Lockstep trajectories equal the monolithic runner's (INTERFACES.md step semantics).

    The graph rounds headings (quaternions) and contacts (base_link points) at the last
    bit; this closed loop amplifies a 1e-16 difference to ~0.3 m over scenario 1, so the
    runner applies the same wire (``run(sc, wire=True)``, the default,
    formation_planner.conversions.GraphWire).
    """
    from auv_bringup import runner
    from auv_bringup.scenario import load_scenario
    sc = load_scenario('scenario1', n_vehicles=N_VEH, duration=DURATION)
    H = runner.run(sc, wire=True).histories
    assert np.any(H.mode[:, 0] > 0), 'the run must include the detection and the switch'
    err = 0.0
    for i in range(N_VEH):
        xs = np.array([x for _, x in _states(run1.probe, i)])
        assert len(xs) == len(H.t)
        d = np.abs(xs[:, 3:5] - H.x[:len(xs), i, 3:5]).max(axis=1)
        err = max(err, float(d.max()))
        tau = np.array([t for _, t in run1.probe.cmd[i]])
        np.testing.assert_allclose(tau, H.tau[:, i], rtol=0, atol=1e-9)
    assert err <= 1e-6, f'max position difference graph vs runner {err:.3g} m'


# ---- more runs ----------------------------------------------------------------------------

def test_run_twice_identical_payloads(run1, s1_params, tmp_path):
    """Same scenario again -> identical numeric payloads of /auvN/odom and /auvN/cmd."""
    with GraphRun(s1_params, tmp_path / 'run2') as g:
        g.wait_done(timeout=180.0)
        for i in range(N_VEH):
            assert g.probe.odom[i] == run1.probe.odom[i], f'/auv{i}/odom differs'
            assert g.probe.cmd[i] == run1.probe.cmd[i], f'/auv{i}/cmd differs'
        assert g.probe.target == run1.probe.target


def test_all_in_one_process_identical(run1, tmp_path):
    """Every node in one process (one executor) gives the same numbers."""
    params = write_params(tmp_path / 'params', 'scenario1', N_VEH, 40.0)
    with GraphRun(params, tmp_path / 'container', container=True) as g:
        g.wait_done(timeout=120.0)
        print(f'\nlockstep, {N_VEH} vehicles, all nodes in one process: {g.done_line}')
        n = g.n_steps
        for i in range(N_VEH):
            assert g.probe.odom[i] == run1.probe.odom[i][:n]
            assert g.probe.cmd[i] == run1.probe.cmd[i][:n]


def test_realtime_mode(tmp_path):
    """
    Realtime at rtf 5: paced by the wall clock.

    The dynamics steps on every tick, the controller computes on the ticks after its inputs
    first arrive, stale inputs are flagged.

    How soon the first command comes depends on how loaded the machine is at start-up (the
    clock does not wait for anyone in realtime mode), so the command coverage is counted
    from the first command on.
    """
    rtf_req = 5.0
    params = write_params(tmp_path / 'params', 'scenario1', N_VEH, 10.0, mode='realtime',
                          rtf=rtf_req)
    with GraphRun(params, tmp_path / 'rt') as g:
        t_run = time.monotonic()
        rtf = g.wait_done(timeout=60.0)
        wall = time.monotonic() - t_run
        # never faster than asked; slower only by as much as a loaded machine lags a timer
        assert 0.5 * rtf_req < rtf < 1.05 * rtf_req, g.done_line
        assert wall > 0.95 * g.n_steps * g.dt / rtf_req
        for i in range(N_VEH):
            ks = [k for k, _ in g.probe.odom[i]]
            assert ks == list(range(len(ks))) and len(ks) >= g.n_steps - 1, ks[-3:]
            kc = [k for k, _ in g.probe.cmd[i]]
            assert kc, f'/auv{i}/cmd: no command in realtime mode'
            assert kc == sorted(kc) and kc[-1] < g.n_steps, kc
            kc = sorted(set(kc))
            assert kc[0] < g.n_steps // 2, f'/auv{i}/cmd: first command only at step {kc[0]}'
            span = g.n_steps - kc[0]
            assert len(kc) > 0.8 * span, (f'/auv{i}/cmd: {len(kc)} commands on the '
                                          f'{span} ticks from step {kc[0]}')
        diag = [s for a in g.probe.diagnostics for s in a.status]
        assert diag and all('realtime' in s.message for s in diag)
        assert any(kv.key == 'stale_inputs' for s in diag for kv in s.values)
        print(f'\nrealtime at rtf {rtf_req:g}: {g.done_line}; first commands at steps '
              f'{[g.probe.cmd[i][0][0] for i in range(N_VEH)]}')


# ---- a node that never starts, a node that dies ------------------------------------------

def test_start_timeout_names_the_missing_node(s1_params, tmp_path):
    with GraphRun(s1_params, tmp_path / 'g', probe=False, start_timeout=4.0,
                  skip=('auv1_lq_controller',), expect_codes={'sim_clock': 1},
                  wait_running=False) as g:
        assert g.clock_proc.wait(timeout=30.0) == 1, g.clock_proc.describe()
        out = g.clock_proc.output()
        assert 'start timeout after 4 s: never ready: ' in out, out
        assert '/auv1/lq_controller (not running)' in out, out
        assert '/auv1/dynamics_sim (running, endpoints not matched)' in out, out


def test_barrier_timeout_names_the_missing_input(s1_params, tmp_path):
    import signal
    with GraphRun(s1_params, tmp_path / 'g', probe=False,
                  extra_params={'/sim_clock': {'barrier_timeout': 2.0}},
                  expect_codes={'sim_clock': 1, 'auv1_lq_controller': -signal.SIGKILL}) as g:
        victim = [p for p in g.procs if p.name == 'auv1_lq_controller'][0]
        victim.send_signal(signal.SIGKILL)
        assert g.clock_proc.wait(timeout=60.0) == 1, g.clock_proc.describe()
        out = g.clock_proc.output()
        # the missing list names auv1 (under load another vehicle may still be computing
        # the same step when the timeout strikes: it is named too)
        import re
        assert re.search(r'barrier timeout: step \d+ \(t = [\d.]+ s\) waited [\d.]+ s for '
                         r'(/auv\d/cmd, )*/auv1/cmd(, /auv\d/cmd)* stamped [\d.]+ s', out), out


# ---- start-up errors ----------------------------------------------------------------------

BAD = [
    ('formation_planner', '/auv0', {'L': 'far'}, ['parameter L', 'expected a double',
                                                  "found string 'far'"]),
    ('formation_planner', '/auv0', {'index': None}, ['parameter index', 'required']),
    ('lq_controller', '/auv1', {'sched_speed': -1.0}, ['parameter sched_speed',
                                                       'expected >= 0.0 m/s']),
    ('dynamics_sim', '/auv2', {'substeps': 2.0}, ['parameter substeps', 'expected an integer']),
    ('dynamics_sim', '/auv0', {'index': 1}, ['parameter index', 'expected 0 (namespace /auv0)']),
    ('target_sim', '/', {'detection_radius': 0.0}, ['parameter detection_radius',
                                                    'expected >= 1e-09 m']),
    ('sim_clock', '/', {'mode': 'fast'}, ['parameter mode', "'lockstep', 'realtime'"]),
]

PKG = {'formation_planner': 'formation_planner', 'lq_controller': 'auv_lq_controller',
       'dynamics_sim': 'auv_dynamics_sim', 'sim_clock': 'auv_dynamics_sim',
       'target_sim': 'target_sim'}


@pytest.mark.parametrize('exe, ns, change, words', BAD,
                         ids=[f'{b[0]}-{next(iter(b[2]))}' for b in BAD])
def test_bad_parameter_stops_node_with_one_line(exe, ns, change, words, s1_params, tmp_path):
    doc = read_params(s1_params / 'params.yaml')
    fqn = f'{ns.rstrip("/")}/{exe}'
    prm = doc[fqn]['ros__parameters']
    for k, v in change.items():
        if v is None:
            del prm[k]
        else:
            prm[k] = v
    bad = write_yaml(tmp_path / 'bad.yaml', doc)
    cmd = [executable(PKG[exe], exe), '--ros-args', '--params-file', str(bad)]
    if ns != '/':
        cmd += ['-r', f'__ns:={ns}']
    proc = start_process(cmd, ros_env(unique_domain_id()), tmp_path, name=exe)
    try:
        rc = proc.wait(timeout=30.0)
    finally:
        stop_process(proc)
    err = [ln for ln in proc.stderr_text().splitlines()
           if ln.strip() and 'RTPS_TRANSPORT_SHM' not in ln]
    assert rc == 2, proc.describe()
    assert len(err) == 1 and err[0].startswith(f'FATAL {fqn}: '), proc.describe()
    for w in words:
        assert w in err[0], err[0]
    assert 'Traceback' not in proc.output()


# ---- the launcher --------------------------------------------------------------------------

def _launcher(args, timeout=120.0, cwd=None):
    dom, fds = launcher_domain()
    cmd = ['bash', str(WS / 'scripts' / 'run_formation.sh'), *args,
           '--domain-id', str(dom), '--no-record', '--no-analysis']
    return subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                          timeout=timeout, env=ros_env(), cwd=cwd, pass_fds=fds)


def test_launcher_runs_and_stops_every_node(tmp_path):
    out = tmp_path / 'run'
    r = _launcher(['scenario1', '--vehicles', '2', '--duration', '10', '--out', str(out)])
    assert r.returncode == 0, r.stdout + r.stderr
    assert '[sim_clock] DONE done: 200 steps' in r.stdout
    assert '(install executables)' in r.stdout or '(ros2 run)' in r.stdout
    logs = sorted(p.name for p in (out / 'logs').glob('*.log'))
    assert logs == sorted(['auv0_dynamics_sim.log', 'auv0_lq_controller.log',
                           'auv0_formation_planner.log', 'auv1_dynamics_sim.log',
                           'auv1_lq_controller.log', 'auv1_formation_planner.log',
                           'target_sim.log', 'acoustic_channel.log', 'sim_clock.log'])
    for p in (out / 'logs').glob('*.log'):
        assert 'Traceback' not in p.read_text(), p
    assert (out / 'params.yaml').is_file() and (out / 'nodes.txt').is_file()


def test_launcher_names_the_failing_node(tmp_path):
    """
    A node that fails at start-up stops the run; the launcher names it and its error.

    (An override file can only change values, not types: rcl keeps the first file's type.)
    """
    bad = write_yaml(tmp_path / 'bad.yaml',
                     {'/auv1/formation_planner': {'ros__parameters': {'L': -20.0}}})
    r = _launcher(['scenario1', '--vehicles', '2', '--duration', '10', '--out',
                   str(tmp_path / 'run'), '--extra-params', str(bad), '--stop-timeout', '3'])
    assert r.returncode == 1, r.stdout + r.stderr
    assert ('FAILED: node auv1_formation_planner exited early with code 2: '
            'FATAL /auv1/formation_planner:') in r.stderr, r.stderr
    assert 'parameter L: expected >= 0.0 m, found -20.0' in r.stderr


def test_launcher_stops_every_node_on_sigint(tmp_path):
    import signal
    out = tmp_path / 'run'
    dom, fds = launcher_domain()
    cmd = ['bash', str(WS / 'scripts' / 'run_formation.sh'), 'scenario1', '--vehicles', '2',
           '--duration', '3000', '--out', str(out), '--domain-id', str(dom),
           '--no-record', '--no-analysis']
    proc = start_process(cmd, ros_env(), tmp_path, name='launcher', pass_fds=fds)
    try:
        deadline = time.monotonic() + 60.0
        while 'running' not in proc.stdout_text():
            assert proc.poll() is None and time.monotonic() < deadline, proc.describe()
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        rc = proc.wait(timeout=30.0)
    finally:
        stop_process(proc)
    assert rc == 130, proc.describe()
    assert 'interrupted; stopping every node' in proc.stderr_text()
    left = subprocess.run(['ps', '-eo', 'pid,args'], stdout=subprocess.PIPE, text=True).stdout
    assert str(out) not in left, left        # no node of this run is left


def test_launcher_rejects_bad_options(tmp_path):
    r = _launcher(['scenario1', '--mode', 'fast'], cwd=tmp_path)
    assert r.returncode == 2 and 'expected lockstep or realtime' in r.stderr
    r = _launcher(['no_such_scenario'], cwd=tmp_path)
    assert r.returncode == 2 and 'unknown scenario' in r.stderr, r.stderr
    # a run that never started leaves no empty output directory behind (default runs/...)
    assert not (tmp_path / 'runs').exists() or not any((tmp_path / 'runs').iterdir())
