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
The launcher (auv_bringup.launcher via scripts/run_formation.sh): runs that cannot lie.

Every fault is reproduced for real (real processes, real DDS, real signals):

* bad options and a refused domain or ``--out``: one line, exit 2, no process started
  (a stand-in ``ros2`` on PATH logs every start), no folder left behind;
* a second launcher on a domain in use: refused by the domain claim, and (a claim handed
  down, so the lock lets it pass) by the probe that finds the first run's nodes;
* the layouts process / vehicle / single give the same bag payloads of every per-step
  topic, through ``ros2 run`` (the stand-in) in the vehicle layout;
* ``ros2 run`` dies at once on SIGTERM: the launcher waits for the recorder behind it
  (closing its bag) instead of SIGKILLing it;
* a recorder SIGSTOPped past the end of the run: the drain barrier keeps the publishers
  up until it holds every step (SIGCONT), or the run fails in one line naming what the
  bag lacks (never SIGCONT, a short ``--drain-timeout``);
* a vehicle's process killed in the vehicle layout takes its three nodes with it; with
  ``--keep-going`` the rest re-form and the run still fails naming the vehicle.
"""

import json
import math
import os
from pathlib import Path
import re
import signal
import sys
import time

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from proc_utils import (  # noqa: E402, I100
    ros_env, start_process, stop_process, unique_domain_id)

pytestmark = pytest.mark.graph
WS = Path(__file__).resolve().parents[1]
SCRIPT = WS / 'scripts' / 'run_formation.sh'
STANDIN = WS / 'test' / 'ros2_standin'


def _env(tmp_path, standin=False):
    env = ros_env()
    env['ROS2_STANDIN_LOG'] = str(tmp_path / 'ros2_standin.log')
    env['ROS2_STANDIN_WS'] = str(WS)
    if standin:
        env['PATH'] = f'{STANDIN}{os.pathsep}{env["PATH"]}'
    return env


def _standin_log(tmp_path):
    p = tmp_path / 'ros2_standin.log'
    return [json.loads(ln) for ln in p.read_text().splitlines()] if p.exists() else []


def _err_lines(text):
    return [ln for ln in text.splitlines() if ln.strip() and 'RTPS_TRANSPORT_SHM' not in ln]


def _start(args, tmp_path, name, standin=False, pass_fds=()):
    return start_process(['bash', str(SCRIPT), *args], _env(tmp_path, standin), tmp_path,
                         name=name, cwd=tmp_path, pass_fds=pass_fds)


def _wait_text(proc, pattern, timeout=120.0, stream='stdout'):
    deadline = time.monotonic() + timeout
    read = proc.stdout_text if stream == 'stdout' else proc.stderr_text
    while not re.search(pattern, read()):
        assert proc.poll() is None, proc.describe()
        assert time.monotonic() < deadline, f'no {pattern!r}:\n{proc.describe()}'
        time.sleep(0.05)


def _finish(proc, timeout=180.0):
    try:
        return proc.wait(timeout)
    finally:
        stop_process(proc)


def _pids(out):
    return {e['label']: e['pid'] for e in json.loads((out / 'processes.json').read_text())}


def _payloads(bag, n):
    from auv_bag.reader import BagReader
    from auv_common.core.topics import per_step_topics
    topics = per_step_topics(n)
    with BagReader(bag) as r:
        got = {t: [] for t in topics}
        for m in r.raw_messages(topics, order='file'):
            got[m.topic].append(m.data)
    return got


SHORT = ['scenario1', '--vehicles', '2', '--duration', '5', '--no-analysis']


def test_bad_options_start_nothing_and_leave_no_folder(tmp_path):
    busy = tmp_path / 'busy'
    busy.mkdir()
    (busy / 'notes.txt').write_text('keep me')
    claimed = unique_domain_id()                 # held by this pytest process
    cases = [
        (['--domain-id', '300'], '--domain-id: expected an integer in 0..232, found 300'),
        (['--domain-id', 'abc'], "--domain-id: expected an integer in 0..232, found 'abc'"),
        (['--domain-id', '-3'], '--domain-id: expected an integer in 0..232, found -3'),
        (['--stop-timeout', 'soon'], '--stop-timeout: expected a number in 0..600, found '
                                     "'soon'"),
        (['--out', str(busy)], f'--out: {busy} is not empty (notes.txt); choose a new '
                               f'folder or give --overwrite'),
        (['--domain-id', str(claimed)], f'--domain-id {claimed}: claimed by another run '
                                        f'(pid {os.getpid()}'),
        (['--vehicles', '250'], 'but only'),
    ]
    procs = [_start(args, tmp_path, f'bad{i}', standin=True)
             for i, (args, _) in enumerate(cases)]
    for proc, (args, words) in zip(procs, cases):
        rc = _finish(proc, 120.0)
        err = _err_lines(proc.stderr_text())
        assert rc == 2, (args, proc.describe())
        assert len(err) == 1 and err[0].startswith('run_formation: ') and words in err[0], (
            args, err)
        assert 'Traceback' not in proc.output()
    assert _standin_log(tmp_path) == []           # no node was started
    assert not (tmp_path / 'runs').exists()       # the default --out was never made
    assert sorted(p.name for p in busy.iterdir()) == ['notes.txt']
    assert (busy / 'notes.txt').read_text() == 'keep me'


def test_second_launcher_on_a_domain_in_use_is_refused(tmp_path):
    from auv_common.testing.domains import claim_fd
    dom = unique_domain_id()
    first = _start(['scenario1', '--vehicles', '1', '--duration', '3000', '--container',
                    '--no-record', '--no-analysis', '--domain-id', str(dom), '--out',
                    str(tmp_path / 'first')], tmp_path, 'first', pass_fds=(claim_fd(dom),))
    try:
        _wait_text(first, 'running')
        # the lock: the id is claimed (by this pytest process, handed to the first launcher)
        second = _start(['scenario1', '--container', '--domain-id', str(dom), '--out',
                         str(tmp_path / 'second')], tmp_path, 'second', standin=True)
        # the probe: a claim handed down too (a careless caller): the nodes answer (the
        # probe ends as soon as /sim_clock does; 10 s for a loaded machine)
        third = _start(['scenario1', '--container', '--domain-id', str(dom), '--out',
                        str(tmp_path / 'third'), '--probe-time', '10'], tmp_path, 'third',
                       standin=True, pass_fds=(claim_fd(dom),))
        assert _finish(second) == 2, second.describe()
        assert _finish(third) == 2, third.describe()
        e2, e3 = _err_lines(second.stderr_text()), _err_lines(third.stderr_text())
        assert len(e2) == 1 and f'--domain-id {dom}: claimed by another run' in e2[0], e2
        assert len(e3) == 1 and (f'--domain-id {dom}: a node graph already answers on it '
                                 f'(' in e3[0]) and '/sim_clock' in e3[0], e3
        assert _standin_log(tmp_path) == []
        assert not (tmp_path / 'second').exists() and not (tmp_path / 'third').exists()
        assert first.poll() is None               # the first run was not disturbed
        first.send_signal(signal.SIGINT)
        assert first.wait(60) == 130, first.describe()
    finally:
        stop_process(first)


def test_layouts_record_the_same_payloads(tmp_path):
    bags, counts = {}, {}
    for layout in ('process', 'vehicle', 'single'):
        out = tmp_path / layout
        proc = _start([*SHORT, '--layout', layout, '--out', str(out)], tmp_path, layout,
                      standin=layout == 'vehicle')
        rc = _finish(proc)
        assert rc == 0, proc.describe()
        assert f'{layout} layout' in proc.stdout_text()
        counts[layout] = len(_pids(out))
        bags[layout] = _payloads(out / 'bag', 2)
    assert counts == {'process': 10, 'vehicle': 6, 'single': 2}
    ref = bags['process']
    assert all(len(v) == 100 for v in ref.values()), {k: len(v) for k, v in ref.items()}
    for layout in ('vehicle', 'single'):
        for topic, msgs in ref.items():
            assert bags[layout][topic] == msgs, (layout, topic)
    # the vehicle layout ran through `ros2 run`: every process, with its node list
    starts = [e['argv'] for e in _standin_log(tmp_path) if 'argv' in e]
    assert sorted(a[1:3] for a in starts) == sorted(
        [['auv_common', 'graph_container']] * 2 + [['target_sim', 'target_sim'],
                                                   ['auv_acomms', 'acoustic_channel'],
                                                   ['auv_bag', 'record'],
                                                   ['auv_dynamics_sim', 'sim_clock']])
    cont = [a for a in starts if a[2] == 'graph_container']
    assert sorted(Path(a[3]).name for a in cont) == ['auv0.txt', 'auv1.txt']
    assert (tmp_path / 'vehicle' / 'groups' / 'auv1.txt').read_text().split('\n')[:3] == [
        'auv_dynamics_sim dynamics_sim /auv1 dynamics_sim',
        'auv_lq_controller lq_controller /auv1 lq_controller',
        'formation_planner formation_planner /auv1 formation_planner']
    assert all('--ros-args' in a and '--params-file' in a for a in starts)


def _resume(pid):
    try:
        os.kill(pid, signal.SIGCONT)
    except ProcessLookupError:                    # it has ended already
        pass


def test_sigterm_to_ros2_run_does_not_kill_the_recorder_closing_its_bag(tmp_path):
    out = tmp_path / 'run'
    proc = _start(['scenario1', '--vehicles', '2', '--duration', '3000', '--container',
                   '--no-analysis', '--stop-timeout', '20', '--out', str(out)], tmp_path,
                  'launcher', standin=True)
    recorder = None
    try:
        _wait_text(proc, 'running')
        time.sleep(1.0)                           # the recorder has something to close
        # the recorder (the child of its wrapper) held still until the wrapper has had its
        # SIGTERM: a recorder that closed its bag before the second Ctrl-C (it takes well
        # under 0.1 s here) made this test a race it sometimes lost.  Once the wrapper is
        # gone, the kernel sends a stopped member of the orphaned group SIGHUP and SIGCONT:
        # the recorder ends on SIGHUP as on SIGINT, perhaps before the SIGCONT below
        wrapper = next(e['pid'] for e in _standin_log(tmp_path)
                       if 'record' in e.get('argv', [])[2:3])
        recorder = int(Path(f'/proc/{wrapper}/task/{wrapper}/children').read_text().split()[0])
        os.kill(recorder, signal.SIGSTOP)
        proc.send_signal(signal.SIGINT)
        _wait_text(proc, 'interrupted; stopping every node', stream='stderr')
        proc.send_signal(signal.SIGINT)           # a second Ctrl-C: SIGTERM now
        deadline = time.monotonic() + 60.0
        while not any(e.get('exe') == 'record' for e in _standin_log(tmp_path)):
            assert time.monotonic() < deadline, ('no SIGTERM to the recorder\'s wrapper',
                                                 _standin_log(tmp_path), proc.describe())
            time.sleep(0.05)
        _resume(recorder)                         # it now has its SIGINT and SIGTERM
        rc = proc.wait(90)
    finally:
        if recorder is not None:
            _resume(recorder)
        stop_process(proc)
    assert rc == 130, proc.describe()
    terms = {e['exe']: e for e in _standin_log(tmp_path) if e.get('sigterm')}
    # the wrapper of the recorder died on SIGTERM while the recorder was still alive ...
    assert terms.get('record', {}).get('child_alive'), (terms, proc.describe())
    rec = (out / 'logs' / 'recorder.log').read_text()
    # ... and the recorder then closed its bag, unharmed (no SIGKILL: the run took < 20 s)
    assert re.search(r'recorder: wrote \d+ messages on \d+ topics to ', rec), rec
    assert 'SIGKILL' not in proc.stderr_text(), proc.describe()
    from auv_bag.reader import BagReader
    with BagReader(out / 'bag') as r:
        assert r.message_count > 0 and '/clock' in r.topics()


def test_stopped_recorder_is_waited_for(tmp_path):
    out = tmp_path / 'run'
    proc = _start([*SHORT, '--duration', '20', '--container', '--out', str(out)], tmp_path,
                  'launcher')
    try:
        _wait_text(proc, 'running')
        rec = _pids(out)['recorder']
        os.kill(rec, signal.SIGSTOP)
        _wait_text(proc, r'\[sim_clock\] DONE')
        time.sleep(1.0)                           # the launcher is in its drain barrier
        assert proc.poll() is None
        os.kill(rec, signal.SIGCONT)
        rc = _finish(proc)
    finally:
        stop_process(proc)
    err = [ln for ln in _err_lines(proc.stderr_text()) if 'FAILED' in ln]
    if rc == 0:                                   # the recorder caught up: every step
        bag = _payloads(out / 'bag', 2)
        assert all(len(v) == 400 for v in bag.values()), {k: len(v) for k, v in bag.items()}
        assert 'recorder: complete:' in (out / 'logs' / 'recorder.log').read_text()
    else:                                         # or the run says what the bag lacks
        assert rc == 1 and len(err) == 1 and 'incomplete bag' in err[0], proc.describe()
    print(f'\nrecorder SIGSTOPped during the run, SIGCONT after DONE: exit {rc}')


def test_recorder_that_never_catches_up_fails_the_run_in_one_line(tmp_path):
    out = tmp_path / 'run'
    proc = _start([*SHORT, '--container', '--drain-timeout', '1', '--out', str(out)],
                  tmp_path, 'launcher')
    try:
        _wait_text(proc, 'running')
        os.kill(_pids(out)['recorder'], signal.SIGSTOP)   # the stop loop sends SIGCONT
        rc = _finish(proc)
    finally:
        stop_process(proc)
    err = [ln for ln in _err_lines(proc.stderr_text()) if 'FAILED' in ln]
    rec = (out / 'logs' / 'recorder.log').read_text()
    if rc == 0:     # the stop's SIGCONT let it take every step before the publishers left
        assert 'recorder: complete:' in rec and 'but every step once the stop resumed it' \
            in proc.stderr_text(), proc.describe()
        assert all(len(v) == 100 for v in _payloads(out / 'bag', 2).values())
    else:
        assert rc == 1, proc.describe()
        assert len(err) == 1 and err[0].startswith(
            'run_formation: FAILED: incomplete bag: the recorder did not hold every step 1 s '
            'after the clock was done: recorder: incomplete: '), proc.describe()
    print(f'\nrecorder SIGSTOPped until the stop (drain timeout 1 s): exit {rc}')


def test_killed_vehicle_process_takes_its_nodes_and_the_rest_reform(tmp_path):
    import yaml

    from auv_analysis.inputs import load_bag
    extra = tmp_path / 'extra.yaml'
    extra.write_text(yaml.safe_dump({'/sim_clock': {'ros__parameters': {
        'vehicle_timeout': 2.0, 'barrier_timeout': 20.0, 'progress_period': 0.2}}}))
    out = tmp_path / 'run'
    proc = _start(['scenario1', '--vehicles', '3', '--duration', '80', '--layout', 'vehicle',
                   '--keep-going', '--no-analysis', '--extra-params', str(extra), '--out',
                   str(out)], tmp_path, 'launcher')
    try:
        _wait_text(proc, r'\[sim_clock\] t = (3\d|[4-7]\d)\.\d+ s')
        victim = _pids(out)['auv2']
        os.kill(victim, signal.SIGKILL)
        rc = _finish(proc)
    finally:
        stop_process(proc)
    clock = (out / 'logs' / 'sim_clock.log').read_text()
    assert 'auv2 is DOWN from step' in clock, clock
    assert '[sim_clock] DONE done: 1600 steps' in proc.stdout_text(), proc.describe()
    err = [ln for ln in _err_lines(proc.stderr_text()) if 'FAILED' in ln]
    assert rc == 1 and len(err) == 1, proc.describe()
    assert ('FAILED: process auv2 (/auv2/dynamics_sim, /auv2/lq_controller, '
            '/auv2/formation_planner) ended during the run (killed by SIGKILL') in err[0]
    h = load_bag(out / 'bag').histories
    lead, wing, tgt = h.x[-1, 0], h.x[-1, 1], h.target[-1]
    e_range = abs(math.hypot(tgt[0] - lead[3], tgt[1] - lead[4]) - h.L)
    e_spacing = abs(math.hypot(wing[3] - lead[3], wing[4] - lead[4]) - h.W)
    print(f'\nauv2 killed; end: |range - L| = {e_range:.3f} m, |spacing - W| = '
          f'{e_spacing:.3f} m')
    assert e_range < 1.0 and e_spacing < 1.0, (e_range, e_spacing)


def _shm_maps(pids):
    """Return the pids (of ``pids``) that map a Fast DDS shared-memory file."""
    users = set()
    for pid in pids:
        try:
            maps = Path(f'/proc/{pid}/maps').read_text()
        except OSError:
            continue
        if '/dev/shm/fastrtps_' in maps:
            users.add(pid)
    return users


def _thread_policies(pids):
    """Return the scheduling policies (names) of every thread of the processes ``pids``."""
    from auv_common.core.scheduling import policy_of
    seen = set()
    for pid in pids:
        try:
            tids = os.listdir(f'/proc/{pid}/task')
        except OSError:
            continue
        for tid in tids:
            try:
                seen.add(policy_of(int(tid)))
            except OSError:
                pass
    return seen


@pytest.mark.parametrize('transport', ['udp', 'shm'])
def test_dds_transport_and_scheduling_of_the_node_processes(tmp_path, transport):
    # udp (default): every process on UDP over 127.0.0.1 (<out>/fastdds.xml), none maps a
    # /dev/shm/fastrtps_* port or segment; shm: Fast DDS's defaults, every process does.
    # Scheduling: every thread of every node process under the lockstep default (batch),
    # or under --sched normal (given with shm); the launcher itself keeps the caller's
    from auv_common.core.scheduling import policy_of
    out = tmp_path / transport
    args = [*SHORT, '--duration', '30', '--no-record', '--layout', 'vehicle', '--out', str(out)]
    if transport == 'shm':
        args += ['--dds-transport', 'shm', '--sched', 'normal']
    proc = _start(args, tmp_path, transport)
    _wait_text(proc, r'nodes ready after')
    pids = set(_pids(out).values())
    users = _shm_maps(pids)
    policies = _thread_policies(pids)
    launcher_policy = _thread_policies([proc.pid])
    assert _finish(proc) == 0, proc.describe()
    assert len(pids) == 5
    assert policies == {'batch' if transport == 'udp' else 'normal'}, policies
    assert launcher_policy == {policy_of(os.getpid())}, launcher_policy
    assert f'scheduling {"batch" if transport == "udp" else "normal"}' in proc.stdout_text()
    if transport == 'udp':
        assert users == set(), 'processes that map Fast DDS shared memory'
        xml = (out / 'fastdds.xml').read_text()
        assert '<maxInitialPeersRange>21</maxInitialPeersRange>' in xml    # 5 + 16
        assert '<useBuiltinTransports>false</useBuiltinTransports>' in xml
    else:
        assert users == pids and not (out / 'fastdds.xml').exists()
