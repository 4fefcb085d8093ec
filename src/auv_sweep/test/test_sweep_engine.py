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
The sweep as users run it (``auv_sweep`` processes).

Results identical serially, on a local Dask cluster and on an external scheduler with two
workers (real ``dask scheduler`` and ``dask worker`` processes on 127.0.0.1); resume after
a real SIGKILL mid-run; the CSV layout; a second run computes nothing; a changed base
recomputes only what it changes.

Every process a test starts runs in its own session.  This module makes the test process
a child subreaper (Linux ``PR_SET_CHILD_SUBREAPER``), so the Dask worker processes of a
SIGKILLed sweep become its children: each test kills what is left of a session and reaps
it, and asserts that nothing of it survives.
"""

import csv
import ctypes
import json
import os
from pathlib import Path
import signal
import subprocess
import sys
import time

from auv_common.testing.proc import start_process
import pytest
import yaml


WS = Path(__file__).resolve().parents[3]
CONDITIONS = WS / 'src' / 'auv_sweep' / 'config' / 'sweeps' / 'conditions' / 'formation.yaml'
SPEC = {
    'base': 'scenario1',
    'set': {'time.duration': 30.0, 'acomms.enabled': True},
    'seeds': [1, 2],
    'grid': {'acomms.loss_prob': [0.0, 0.3], 'acomms.modem_latency': [0.0, 2.0]},
    'conditions': str(CONDITIONS),
}
N_CASES = 8
PR_SET_CHILD_SUBREAPER = 36


# -- processes ---------------------------------------------------------------------------------

def _prctl_subreaper(on: bool) -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(PR_SET_CHILD_SUBREAPER, int(on), 0, 0, 0) != 0:
        raise OSError(ctypes.get_errno(), 'prctl(PR_SET_CHILD_SUBREAPER)')


@pytest.fixture(scope='module', autouse=True)
def subreaper():
    _prctl_subreaper(True)
    yield
    _prctl_subreaper(False)


def session_members(sid: int) -> list[tuple[int, str, int]]:
    """(pid, state, ppid) of every process whose session id is ``sid``."""
    out = []
    for entry in os.listdir('/proc'):
        if not entry.isdigit():
            continue
        try:
            with open(f'/proc/{entry}/stat') as fh:
                fields = fh.read().rsplit(')', 1)[1].split()
        except OSError:
            continue
        if int(fields[3]) == sid:
            out.append((int(entry), fields[0], int(fields[1])))
    return out


def reap_session(sid: int, grace: float = 20.0) -> list:
    """
    Wait for the session to end, SIGKILL what is left, reap; return what is not reaped.

    Wait up to ``grace`` s for the session to end by itself, SIGKILL what is left, reap
    our children in it; return what could not be reaped (must be empty).
    """
    deadline = time.monotonic() + grace
    while time.monotonic() < deadline and any(s != 'Z' for _, s, _ in session_members(sid)):
        time.sleep(0.05)
    try:
        os.killpg(sid, signal.SIGKILL)
    except ProcessLookupError:
        pass
    deadline = time.monotonic() + 10.0
    while True:
        members = session_members(sid)
        for pid, _state, ppid in members:
            if ppid == os.getpid():
                try:
                    os.waitpid(pid, os.WNOHANG)
                except ChildProcessError:
                    pass
        members = session_members(sid)
        if not members or time.monotonic() > deadline:
            return members
        time.sleep(0.05)


def plain_env() -> dict:
    """Return the test's environment without ROS variables (the runner backend needs none)."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(('ROS_', 'RMW_'))}
    env['PYTHONUNBUFFERED'] = '1'
    return env


def sweep_cmd(spec: Path, out: Path, *extra) -> list:
    return [sys.executable, '-m', 'auv_sweep.cli', str(spec), '--out', str(out), *extra]


def run_sweep(spec, out, *extra, timeout=300) -> subprocess.CompletedProcess:
    proc = subprocess.Popen(sweep_cmd(spec, out, *extra), stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env=plain_env(),
                            start_new_session=True)
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        left = reap_session(proc.pid)
    assert left == [], f'processes of the sweep survived: {left}'
    return subprocess.CompletedProcess(proc.args, proc.returncode, stdout, stderr)


def table_without_wall_time(out: Path) -> list[dict]:
    with open(out / 'results.csv', newline='') as fh:
        rows = list(csv.DictReader(fh))
    for r in rows:
        r.pop('wall_time_s')
    return rows


def snapshot(folder: Path) -> dict:
    return {p.name: (p.stat().st_ino, p.stat().st_mtime_ns, p.read_bytes())
            for p in sorted(folder.glob('*.json'))}


# -- fixtures ------------------------------------------------------------------------------------

@pytest.fixture(scope='module')
def spec_file(tmp_path_factory):
    p = tmp_path_factory.mktemp('spec') / 'sweep.yaml'
    p.write_text(yaml.safe_dump(SPEC, sort_keys=False))
    return p


@pytest.fixture(scope='module')
def serial(spec_file, tmp_path_factory):
    out = tmp_path_factory.mktemp('serial') / 'out'
    proc = run_sweep(spec_file, out, '--workers', '0')
    assert proc.returncode == 0, proc.stderr
    return out, proc


# -- tests ---------------------------------------------------------------------------------------

def test_csv_columns_as_specified(serial):
    out, proc = serial
    with open(out / 'results.csv', newline='') as fh:
        reader = csv.reader(fh)
        header = next(reader)
        rows = list(reader)
    assert len(rows) == N_CASES
    assert header[:3] == ['acomms.loss_prob', 'acomms.modem_latency', 'seed']
    names = [c['name'] for c in yaml.safe_load(CONDITIONS.read_text())['conditions']]
    assert header[-(len(names) + 4):] == [f'verdict.{n}' for n in names] + [
        'pass', 'wall_time_s', 'case', 'error']
    metric_cols = header[3:-(len(names) + 4)]
    for col in ('mode_switch_time_s', 'target_frame.lead.cross_offset_steady_m',
                'target_frame.vehicles.2.along_error_steady_m', 'vehicles.1.rudder_sat_flips',
                'vehicles.2.mode_switch_time_s', 'links.total.delivered',
                'links.per_link.0->1.mean_age_s', 'formation.spacing_error_max_after_switch_m',
                'spacing.0-1.steady_m'):
        assert col in metric_cols, col
    from auv_sweep.table import natural_key
    assert metric_cols == sorted(metric_cols, key=natural_key)
    # design order: grid in spec order, seeds innermost; the key columns hold the values
    assert [(r[0], r[1], r[2]) for r in rows[:4]] == [('0.0', '0.0', '1'), ('0.0', '0.0', '2'),
                                                      ('0.0', '2.0', '1'), ('0.0', '2.0', '2')]
    d = [dict(zip(header, r)) for r in rows]
    assert all(r['error'] == '' and r['pass'] in ('True', 'False') for r in d)
    # lossy links deliver less; the latency delays the wings' switch by about itself
    assert int(d[4]['links.total.delivered']) < int(d[0]['links.total.delivered'])
    assert float(d[2]['vehicles.1.mode_switch_time_s']) == pytest.approx(
        float(d[0]['vehicles.1.mode_switch_time_s']) + 2.0, abs=0.11)
    records = sorted((out / 'cases').glob('*.json'))
    assert len(records) == N_CASES and {p.stem for p in records} == {r['case'] for r in d}
    rec = json.loads(records[0].read_text())
    assert rec['status'] == 'ok' and rec['backend'] == 'runner' and len(rec['verdicts']) == \
        len(names)
    figs = sorted(p.name for p in (out / 'figures').glob('*.png'))
    assert figs == ['heatmap__formation.spacing_error_max_after_switch_m__acomms.loss_prob__'
                    'acomms.modem_latency.png',
                    'heatmap__pass__acomms.loss_prob__acomms.modem_latency.png']
    manifest = json.loads((out / 'sweep.json').read_text())
    assert [c['key'] for c in manifest['cases']] == [r['case'] for r in d]
    assert 'cases: 8 (0 reused, 8 computed now)' in proc.stdout
    assert 'sweep: 100%' in proc.stderr and '8/8' in proc.stderr        # the progress bar


def test_a_second_run_computes_nothing_and_rewrites_no_record(serial, spec_file):
    out, _ = serial
    before = snapshot(out / 'cases')
    table = table_without_wall_time(out)
    proc = run_sweep(spec_file, out, '--workers', '0')
    assert proc.returncode == 0, proc.stderr
    assert 'cases: 8 (8 reused, 0 computed now)' in proc.stdout
    assert snapshot(out / 'cases') == before
    assert table_without_wall_time(out) == table


def test_local_cluster_gives_the_serial_results(serial, spec_file, tmp_path):
    proc = run_sweep(spec_file, tmp_path / 'out', '--workers', '2')
    assert proc.returncode == 0, proc.stderr
    assert 'engine: local cluster of 2 workers' in proc.stdout
    assert table_without_wall_time(tmp_path / 'out') == table_without_wall_time(serial[0])


def test_external_scheduler_with_two_workers_gives_the_serial_results(serial, spec_file,
                                                                      tmp_path):
    dask = Path(sys.executable).parent / 'dask'
    sched_file = tmp_path / 'scheduler.json'
    env = plain_env()
    logs = tmp_path / 'logs'
    procs = []
    try:
        procs.append(start_process([dask, 'scheduler', '--host', '127.0.0.1', '--port', '0',
                                    '--no-dashboard', '--scheduler-file', sched_file],
                                   env, logs, name='scheduler'))
        deadline = time.monotonic() + 60
        while not sched_file.exists():
            assert procs[0].poll() is None, procs[0].describe()
            assert time.monotonic() < deadline, 'no scheduler file'
            time.sleep(0.1)
        for i in range(2):
            procs.append(start_process([dask, 'worker', '--scheduler-file', sched_file,
                                        '--host', '127.0.0.1', '--nworkers', '1',
                                        '--nthreads', '1', '--no-dashboard',
                                        '--name', f'w{i}'], env, logs, name=f'worker{i}'))
        address = json.loads(sched_file.read_text())['address']
        assert address.startswith('tcp://127.0.0.1:')
        from distributed import Client
        with Client(address, timeout='30s') as client:
            client.wait_for_workers(2, timeout=60)
        proc = run_sweep(spec_file, tmp_path / 'out', '--scheduler', address)
        assert proc.returncode == 0, proc.stderr
        assert f'engine: scheduler {address} (2 workers)' in proc.stdout
        assert table_without_wall_time(tmp_path / 'out') == table_without_wall_time(serial[0])
        for w in procs[1:]:
            assert w.poll() is None, w.describe()            # the workers lived through it
    finally:
        for p in reversed(procs):
            if p.poll() is None:
                os.killpg(p.pid, signal.SIGTERM)
        for p in procs:
            try:
                p.wait(20)
            except subprocess.TimeoutExpired:
                pass
        left = [m for p in procs for m in reap_session(p.pid, grace=10.0)]
    assert left == []


def test_resume_after_sigkill_mid_run(serial, spec_file, tmp_path):
    out = tmp_path / 'out'
    cases = out / 'cases'
    proc = start_process(sweep_cmd(spec_file, out, '--workers', '2'), plain_env(),
                         tmp_path / 'logs', name='sweep')
    try:
        deadline = time.monotonic() + 120
        while len(list(cases.glob('*.json'))) < 2:
            assert proc.poll() is None, proc.describe()
            assert time.monotonic() < deadline, proc.describe()
            time.sleep(0.01)
        os.kill(proc.pid, signal.SIGKILL)                   # the sweep process itself
        assert proc.wait(10) == -signal.SIGKILL
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
        left = reap_session(proc.pid)
    assert left == [], 'processes of the killed sweep survived'
    done = snapshot(cases)
    assert 2 <= len(done) < N_CASES, f'{len(done)} cases done when killed'
    for name, (_ino, _mtime, data) in done.items():
        rec = json.loads(data)                              # every record whole
        assert rec['key'] == Path(name).stem and rec['status'] == 'ok'
    proc2 = run_sweep(spec_file, out, '--workers', '2')
    assert proc2.returncode == 0, proc2.stderr
    assert (f'cases: {N_CASES} ({len(done)} reused, {N_CASES - len(done)} computed now)'
            in proc2.stdout)
    after = snapshot(cases)
    assert len(after) == N_CASES and not list(cases.glob('.*.tmp'))
    assert {k: after[k] for k in done} == done              # nothing written is rewritten
    assert table_without_wall_time(out) == table_without_wall_time(serial[0])


def test_a_changed_base_recomputes_what_it_changes(tmp_path):
    base = yaml.safe_load((WS / 'src' / 'auv_bringup' / 'config' / 'scenario1.yaml').read_text())
    (tmp_path / 'base.yaml').write_text(yaml.safe_dump(base))
    spec = tmp_path / 'spec.yaml'
    spec.write_text(yaml.safe_dump({'base': 'base.yaml', 'set': {'time.duration': 10.0,
                                                                 'acomms.enabled': True},
                                    'grid': {'acomms.modem_latency': [0.0, 1.0]}}))
    out = tmp_path / 'out'
    assert run_sweep(spec, out, '--workers', '0', '--no-figures').returncode == 0
    base['acomms'] = {'modem_latency': 3.0}            # overridden by every case
    (tmp_path / 'base.yaml').write_text(yaml.safe_dump(base))
    proc = run_sweep(spec, out, '--workers', '0', '--no-figures')
    assert 'cases: 2 (2 reused, 0 computed now)' in proc.stdout
    base['formation']['W'] = 12.0                      # used by every case
    (tmp_path / 'base.yaml').write_text(yaml.safe_dump(base))
    proc = run_sweep(spec, out, '--workers', '0', '--no-figures')
    assert 'cases: 2 (0 reused, 2 computed now)' in proc.stdout
    assert len(list((out / 'cases').glob('*.json'))) == 4      # the old records stay
    rows = table_without_wall_time(out)
    assert len(rows) == 2 and all(r['W_m'] == '12.0' for r in rows)


def test_a_worker_with_other_code_refuses_and_nothing_is_recorded(tmp_path):
    from auv_sweep import backends, engine
    task = {'key': 'k', 'backend': 'runner', 'code': 'not-this-code', 'base': '', 'data': {},
            'params': {}, 'seed': 1, 'conditions': None}
    with pytest.raises(engine.CodeMismatch, match='has code .* the client not-this-code'):
        engine.compute_case(task)
    assert backends.code_version('runner') != 'not-this-code'
    with engine._Executor(0, None) as ex:
        [(t, rec, err)] = list(ex.results([task]))
    assert rec is None and 'start the workers from the same workspace' in err
