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

"""The launcher's pure parts (auv_bringup.launch_plan): options, layouts, capacity, verdict."""

import signal

from auv_bringup.graph_params import graph_nodes
from auv_bringup.launch_plan import (
    Capacity, check_out_dir, clock_linger, command, default_out, estimate_capacity,
    estimate_mb, FAILED, INTERRUPTED, last_line, LaunchError, mem_available_kb, OK, Options,
    parse_options, plan_processes, ProcOutcome, resolve_stop_timeout, RunState,
    teardown_timeout, verdict)
import pytest

COMPONENTS = {'dynamics_sim', 'lq_controller', 'formation_planner', 'target_sim',
              'acoustic_channel', 'sim_clock'}


def _err(argv) -> str:
    with pytest.raises(LaunchError) as e:
        parse_options(argv)
    msg = str(e.value)
    assert '\n' not in msg
    return msg


def test_defaults():
    o = parse_options([])
    assert o == Options()
    assert o.layout == 'process' and o.domain_id is None and o.record


@pytest.mark.parametrize('value, words', [
    ('300', 'expected an integer in 0..232, found 300'),
    ('abc', "expected an integer in 0..232, found 'abc'"),
    ('-3', 'expected an integer in 0..232, found -3'),
    ('1.5', "found '1.5'"),
])
def test_domain_id_must_be_an_integer_in_the_dds_range(value, words):
    msg = _err(['--domain-id', value])
    assert msg.startswith('--domain-id: ') and words in msg, msg


@pytest.mark.parametrize('argv, words', [
    (['--vehicles', '0'], '--vehicles: expected an integer in 1..1000, found 0'),
    (['--vehicles', 'three'], "--vehicles: expected an integer in 1..1000, found 'three'"),
    (['--stop-timeout', 'x'], "--stop-timeout: expected a number in 0..600, found 'x'"),
    (['--stop-timeout', '-1'], '--stop-timeout: expected a number in 0..600, found -1'),
    (['--duration', '0'], '--duration: expected a positive number, found 0'),
    (['--duration', 'nan'], '--duration: expected a positive number, found nan'),
    (['--rtf', 'inf'], '--rtf: expected a positive number, found inf'),
    (['--drain-timeout', '1e9'], '--drain-timeout: expected a number in 0..3600'),
    (['--mode', 'fast'], '--mode: expected lockstep or realtime, found fast'),
    (['--layout', 'pod'], '--layout: expected process, vehicle or single, found pod'),
    (['--plant', 'x'], "--plant: expected one of seed, coupled, fossen, found 'x'"),
    (['--current', '-0.2,90'], '--current: expected SPEED,DIRECTION_DEG'),
    (['--executor', 'multi'], '--executor: expected events or single, found multi'),
    (['--sched', 'fifo'], '--sched: expected batch or normal, found fifo'),
    (['--current', '0.3'], '--current: expected SPEED,DIRECTION_DEG'),
    (['--container', '--layout', 'vehicle'], '--container is --layout single'),
    (['--vehicles'], '--vehicles needs a value'),
    (['--bogus'], 'unknown option --bogus'),
    (['scenario1', 'scenario2'], 'more than one scenario given (scenario1, scenario2)'),
    (['--extra-params', '/no/such/file.yaml'], '--extra-params: no file /no/such/file.yaml'),
    (['--out', ' '], "--out: expected a folder, found ''"),
])
def test_bad_options_one_line(argv, words):
    msg = _err(argv)
    assert words in msg, msg


def test_good_options():
    o = parse_options(['scenario2', '--vehicles', '5', '--domain-id', '0', '--container',
                       '--stop-timeout', '2.5', '--plant', 'fossen', '--current', '0.3,90',
                       '--no-record', '--overwrite', '--keep-going'])
    assert (o.scenario, o.vehicles, o.domain_id, o.layout) == ('scenario2', 5, 0, 'single')
    assert (o.stop_timeout, o.plant, o.current) == (2.5, 'fossen', '0.3,90')
    assert not o.record and o.overwrite and o.keep_going
    assert parse_options(['--domain-id', '232']).domain_id == 232
    assert clock_linger(o) > o.drain_timeout + 2 * o.stop_timeout


def test_scheduling_policy_defaults_to_the_mode_and_can_be_chosen():
    assert parse_options([]).sched == 'batch'
    assert parse_options(['--mode', 'realtime']).sched == 'normal'
    assert parse_options(['--sched', 'normal']).sched == 'normal'
    assert parse_options(['--mode', 'realtime', '--sched', 'batch']).sched == 'batch'


def test_out_dir_refused_when_not_empty(tmp_path):
    check_out_dir(tmp_path / 'new', overwrite=False)
    check_out_dir(tmp_path, overwrite=False)                 # empty: fine
    (tmp_path / 'params.yaml').write_text('x')
    with pytest.raises(LaunchError, match=r'--out: .* is not empty \(params.yaml\); '
                                          r'choose a new folder or give --overwrite'):
        check_out_dir(tmp_path, overwrite=False)
    check_out_dir(tmp_path, overwrite=True)
    with pytest.raises(LaunchError, match='exists and is not a folder'):
        check_out_dir(tmp_path / 'params.yaml', overwrite=True)
    assert default_out('scenarios/foo.yaml', 'T') == 'runs/foo-T'


def test_the_components_are_the_containers():
    """The set above is what ``graph_container`` can hold (its entry points)."""
    from auv_bringup.launcher import components
    assert components() == COMPONENTS


def test_layouts():
    nodes = graph_nodes(3, record=True)
    proc = plan_processes(nodes, 'process', COMPONENTS)
    assert len(proc) == len(nodes) == 13
    assert proc[-1].has_clock and proc[-1].label == 'sim_clock'
    veh = plan_processes(nodes, 'vehicle', COMPONENTS)
    assert [s.label for s in veh] == ['auv0', 'auv1', 'auv2', 'target_sim',
                                      'acoustic_channel', 'recorder', 'sim_clock']
    assert veh[1].fqns == ('/auv1/dynamics_sim', '/auv1/lq_controller',
                           '/auv1/formation_planner')
    assert veh[1].container and veh[1].vehicle == 1 and veh[3].vehicle is None
    assert veh[5].is_recorder and not veh[5].container
    single = plan_processes(nodes, 'single', COMPONENTS)
    assert [s.label for s in single] == ['recorder', 'container']
    assert single[-1].has_clock and len(single[-1].nodes) == 12
    # every node is in exactly one process of every layout
    for specs in (proc, veh, single):
        assert sorted(f for s in specs for f in s.fqns) == sorted(
            f'{n.namespace.rstrip("/")}/{n.name}' for n in nodes)


def test_commands():
    nodes = graph_nodes(1, record=False)
    veh = plan_processes(nodes, 'vehicle', COMPONENTS)

    def exe(pkg, name):
        return ['ros2', 'run', pkg, name]
    assert command(veh[0], exe, ['p.yaml', 'l.yaml'], 'groups/auv0.txt') == [
        'ros2', 'run', 'auv_common', 'graph_container', 'groups/auv0.txt', '--ros-args',
        '--params-file', 'p.yaml', '--params-file', 'l.yaml']
    proc = plan_processes(nodes, 'process', COMPONENTS)
    assert command(proc[1], exe, ['p.yaml']) == [
        'ros2', 'run', 'auv_lq_controller', 'lq_controller', '--ros-args', '-r',
        '__node:=lq_controller', '-r', '__ns:=/auv0', '--params-file', 'p.yaml']
    with pytest.raises(ValueError, match='needs its nodes file'):
        command(veh[0], exe, ['p.yaml'])


def test_capacity_refuses_more_than_memavailable():
    specs30 = plan_processes(graph_nodes(30), 'process', COMPONENTS)
    assert len(specs30) == 94
    est = estimate_mb(specs30)
    cap = estimate_capacity(specs30, int(est * 1024 * 0.9), 2, 'process',
                            {'process': 94, 'vehicle': 34, 'single': 2})
    assert cap.verdict == 'refuse', cap
    assert 'only' in cap.text and '--layout vehicle: 34 processes' in cap.text
    assert '94 processes (process layout, 94 nodes)' in cap.text
    warn = estimate_capacity(specs30, int(est * 1024 * 1.5), 2)
    assert warn.verdict == 'warn' and 'slow' in warn.text
    small = plan_processes(graph_nodes(3), 'single', COMPONENTS)
    assert estimate_capacity(small, 8 << 20, 2).verdict == 'ok'
    assert isinstance(estimate_capacity(small, None, 2), Capacity)
    assert estimate_mb(small) < estimate_mb(plan_processes(graph_nodes(3), 'process',
                                                           COMPONENTS))
    assert mem_available_kb('MemTotal: 10 kB\nMemAvailable:    1234 kB\n') == 1234
    assert mem_available_kb('MemTotal: 10 kB\n') is None


def test_verdict():
    specs = plan_processes(graph_nodes(1, record=True), 'vehicle', COMPONENTS)
    ok = RunState(done=True, procs=[ProcOutcome(s, 0) for s in specs])
    assert verdict(ok) == (OK, [])
    bad = RunState(done=True, procs=[ProcOutcome(s, 0) for s in specs])
    bad.procs[0] = ProcOutcome(specs[0], 1, last='FATAL /auv0/lq_controller: boom')
    code, lines = verdict(bad)
    assert code == FAILED and lines == [
        'process auv0 (/auv0/dynamics_sim, /auv0/lq_controller, /auv0/formation_planner) '
        'exited with code 1: FATAL /auv0/lq_controller: boom']
    inc = RunState(done=True, incomplete='the recorder did not hold every step 5 s after '
                   'the clock was done: recorder: incomplete: /clock lacks 135 of 3000 steps')
    code, lines = verdict(inc)
    assert code == FAILED and len(lines) == 1 and '/clock lacks 135 of 3000' in lines[0]
    early = RunState(first_failure=ProcOutcome(specs[0], -9, early=True, last='x'))
    assert verdict(early)[1][0].startswith('FAILED: process auv0 (') and \
        'was killed by SIGKILL before the run was done: x' in verdict(early)[1][0]
    code, lines = verdict(RunState(done=True, analysis='bag lacks step 17 of /auv0/odom'))
    assert code == FAILED and lines == ['FAILED: analysis: bag lacks step 17 of /auv0/odom']
    assert verdict(RunState(interrupted=True))[0] == INTERRUPTED
    assert verdict(RunState()) == (FAILED, ['FAILED: the clock never reported the run done'])
    assert last_line('a\nb\n[RTPS_TRANSPORT_SHM Error] x\n\n') == 'b'


def test_verdict_of_a_teardown_that_hung_after_the_run():
    specs = plan_processes(graph_nodes(2), 'vehicle', COMPONENTS)
    alarm = -signal.SIGALRM
    st = RunState(done=True, procs=[ProcOutcome(s, alarm if s.label == 'auv1' else 0)
                                    for s in specs])
    code, lines = verdict(st)
    assert code == OK and len(lines) == 1, lines
    assert lines[0].startswith('warning: the DDS teardown of process auv1 (') and \
        'killed by SIGALRM' in lines[0] and 'its work was complete' in lines[0]
    assert 'did not finish after the run was done' in lines[0]
    # the same end before the run was done, or killed by another signal: a failure
    assert verdict(RunState(procs=st.procs))[0] == FAILED
    st.procs[1] = ProcOutcome(specs[1], -signal.SIGKILL)
    assert verdict(st)[0] == FAILED
    early = RunState(done=True, first_failure=ProcOutcome(specs[1], alarm, early=True))
    assert verdict(early)[0] == FAILED


def test_stop_timeout_grows_with_the_processes():
    o = parse_options([])
    assert o.stop_timeout is None and clock_linger(o) == o.drain_timeout + 2 * 10.0 + 30.0
    assert resolve_stop_timeout(o, 12).stop_timeout == 10.0
    assert resolve_stop_timeout(o, 93).stop_timeout == 23.25
    mine = parse_options(['--stop-timeout', '4'])
    assert resolve_stop_timeout(mine, 93).stop_timeout == 4.0
    assert teardown_timeout(resolve_stop_timeout(o, 93)) == 21.25
    assert teardown_timeout(mine) == 2.0 and teardown_timeout(parse_options(
        ['--stop-timeout', '0.5'])) == 1.0


def test_verdict_of_a_large_failed_run_stays_short():
    specs = plan_processes(graph_nodes(30), 'process', COMPONENTS)
    st = RunState(clock_failed='[sim_clock] FAILED start timeout after 60 s: never ready: '
                  + ', '.join(f'/auv{i}/dynamics_sim (not running)' for i in range(30)),
                  procs=[ProcOutcome(s, -9, last='x' * 5000) for s in specs])
    code, lines = verdict(st)
    assert code == FAILED and len(lines) == 2, lines
    assert lines[0].startswith('FAILED: [sim_clock] FAILED start timeout') and \
        len(lines[0]) <= 600 and lines[0].endswith('...')
    assert lines[1].startswith('94 processes did not exit cleanly: auv0_dynamics_sim '
                               '(killed by SIGKILL), ') and lines[1].endswith('(94 in all)')
