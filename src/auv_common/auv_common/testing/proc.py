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
Start and stop real node processes in tests (launch_testing-shaped, without launch).

Usage::

    from auv_common.testing.proc import ros_env, start_process, stop_process, wait_for_output

    env = ros_env(domain_id)                   # isolated DDS: own domain, localhost only
    proc = start_process([exe, '--ros-args', '-p', 'x:=1'], env, tmp_path, name='recorder')
    try:
        wait_for_output(proc, 'recording', timeout=10)
        ...
    finally:
        rc = stop_process(proc)                # SIGINT -> wait -> SIGTERM -> wait -> SIGKILL

or the ``process_manager`` fixture (the plugin :mod:`auv_common.testing.plugin` gives it to
every test) which stops every process it started at teardown, even when the test failed.

Every process runs in its own session (process group), so stopping it also reaches children
it spawned, and nothing is ever killed by name.  stdout and stderr go to
``<log_dir>/<name>.out`` and ``.err`` (files, not pipes: a chatty node can never block on a
full pipe).
"""

import array
import contextlib
import dataclasses
import itertools
import os
from pathlib import Path
import re
import signal
import subprocess
import sys
import time
import types

from auv_common.core.scheduling import child_policy
from auv_common.testing import domains
import pytest

_counter = itertools.count()


def unique_domain_id() -> int:
    """Return a fresh ROS domain id claimed by this process (:mod:`.domains`)."""
    return domains.unique_domain_id()


def launcher_domain() -> tuple[int, tuple]:
    """
    Return a fresh domain id for a launcher run and the ``pass_fds`` that hand it the claim.

    The launcher refuses a ``--domain-id`` claimed by another process; this process holds
    the id, so the launcher gets the claim's descriptor with it.
    """
    dom = domains.unique_domain_id()
    return dom, (domains.claim_fd(dom),)


def ros_env(domain_id=None, **extra) -> dict:
    """
    Return ``os.environ`` plus ``ROS_DOMAIN_ID`` and ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``.

    ``domain_id`` None takes a fresh one from :func:`unique_domain_id`.  ``PYTHONUNBUFFERED=1``
    so that output reaches the log files as it is printed.  Keyword arguments are added (str()).
    """
    env = dict(os.environ)
    env['ROS_DOMAIN_ID'] = str(unique_domain_id() if domain_id is None else int(domain_id))
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    env.pop('ROS_STATIC_PEERS', None)
    env['PYTHONUNBUFFERED'] = '1'
    env.setdefault('RCUTILS_COLORIZED_OUTPUT', '0')
    for key, value in extra.items():
        env[key] = str(value)
    return env


def ws_executable(package: str, executable: str) -> str:
    """``<ws>/install/<pkg>/lib/<pkg>/<exe>``, what ``ros2 run <pkg> <exe>`` would run."""
    root = Path(os.environ.get('AUV_WS', Path(__file__).resolve().parents[4]))
    path = root / 'install' / package / 'lib' / package / executable
    if not path.exists():
        pytest.fail(f'{path} not found: build the workspace (make build) first')
    return str(path)


class ManagedProcess(subprocess.Popen):
    """A Popen with its log files; ``stdout_text()`` / ``stderr_text()`` read them."""

    name = ''
    stdout_path: Path
    stderr_path: Path

    def stdout_text(self) -> str:
        return self.stdout_path.read_text(errors='replace') if self.stdout_path.exists() else ''

    def stderr_text(self) -> str:
        return self.stderr_path.read_text(errors='replace') if self.stderr_path.exists() else ''

    def output(self) -> str:
        return self.stdout_text() + self.stderr_text()

    def describe(self) -> str:
        """Return code and the tail of both logs, for assertion messages."""
        return (f'{self.name} (pid {self.pid}, rc {self.returncode})\n--- stdout\n'
                f'{self.stdout_text()[-3000:]}\n--- stderr\n{self.stderr_text()[-3000:]}')


def start_process(cmd, env=None, log_dir=None, name=None, cwd=None,
                  pass_fds=(), policy: str | None = None) -> ManagedProcess:
    """
    Start ``cmd`` (list) in its own session with output captured to files in ``log_dir``.

    ``pass_fds``: descriptors the process inherits (a domain claim, ``domains.claim_fd``);
    ``policy``: its scheduling policy (:mod:`auv_common.core.scheduling`; None: the
    caller's).
    """
    cmd = [str(c) for c in cmd]
    name = name or f'{Path(cmd[0]).name}-{next(_counter)}'
    log_dir = Path(log_dir) if log_dir is not None else Path.cwd()
    log_dir.mkdir(parents=True, exist_ok=True)
    out_path, err_path = log_dir / f'{name}.out', log_dir / f'{name}.err'
    with open(out_path, 'wb') as out, open(err_path, 'wb') as err, child_policy(policy):
        proc = ManagedProcess(cmd, env=env if env is not None else ros_env(), cwd=cwd,
                              stdin=subprocess.DEVNULL, stdout=out, stderr=err,
                              start_new_session=True, pass_fds=tuple(pass_fds))
    proc.name, proc.stdout_path, proc.stderr_path = name, out_path, err_path
    return proc


def _signal_group(proc, sig) -> None:
    try:
        os.killpg(proc.pid, sig)          # the session/group we created: the process + children
    except (ProcessLookupError, PermissionError):
        try:
            proc.send_signal(sig)
        except ProcessLookupError:
            pass


def stop_process(proc, timeout: float = 5.0, first_signal=signal.SIGINT) -> int:
    """
    Stop ``proc``: ``first_signal`` (SIGINT), wait; SIGTERM, wait; SIGKILL; reap.

    Each wait is ``timeout`` seconds.  Returns the return code (negative: killed by a signal).
    Children left in the process group are killed too.  Safe to call twice.
    """
    if proc.poll() is None:
        for sig in (first_signal, signal.SIGTERM):
            _signal_group(proc, sig)
            try:
                proc.wait(timeout)
                break
            except subprocess.TimeoutExpired:
                continue
        else:
            _signal_group(proc, signal.SIGKILL)
            proc.wait()
    # anything the process left behind in its group
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    return proc.returncode


def wait_for_output(proc, pattern, timeout: float = 10.0, stream: str = 'both') -> 're.Match':
    """Wait until ``pattern`` (regex) appears in the process output; fail the test otherwise."""
    regex = re.compile(pattern)
    deadline = time.monotonic() + timeout
    while True:
        text = {'stdout': proc.stdout_text, 'stderr': proc.stderr_text}.get(stream, proc.output)()
        match = regex.search(text)
        if match:
            return match
        if proc.poll() is not None:
            pytest.fail(f'process exited before printing {pattern!r}:\n{proc.describe()}')
        if time.monotonic() > deadline:
            pytest.fail(f'no {pattern!r} within {timeout} s:\n{proc.describe()}')
        time.sleep(0.05)


def wait_until(predicate, timeout: float, period: float = 0.02, what: str = 'condition') -> None:
    """Poll ``predicate()`` until true; fail the test after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not predicate():
        if time.monotonic() > deadline:
            pytest.fail(f'{what} not reached within {timeout} s')
        time.sleep(period)


class ProcessManager:
    """Starts processes and stops every one of them in :meth:`stop_all` (fixture teardown)."""

    def __init__(self, log_dir):
        self.log_dir = Path(log_dir)
        self.procs = []

    def start(self, cmd, env=None, name=None, cwd=None) -> ManagedProcess:
        proc = start_process(cmd, env, self.log_dir, name, cwd)
        self.procs.append(proc)
        return proc

    def stop_all(self, timeout: float = 5.0) -> None:
        for proc in reversed(self.procs):
            stop_process(proc, timeout)


@pytest.fixture
def process_manager(tmp_path):
    """Yield a :class:`ProcessManager` logging to ``tmp_path/logs``; stop all at teardown."""
    manager = ProcessManager(tmp_path / 'logs')
    try:
        yield manager
    finally:
        manager.stop_all()


def python_exe() -> str:
    return sys.executable


@contextlib.contextmanager
def ros_context(domain_id: int):
    """
    Give an rclpy Context of its own on ``domain_id``, for in-test nodes; shut down on exit.

    rclpy's signal handlers are not installed (pytest keeps its own), and the default context
    is untouched, so this coexists with any other rclpy use in the test process.  Create nodes
    with ``rclpy.create_node(name, context=ctx)`` and executors with ``context=ctx``.
    """
    import rclpy
    from rclpy.signals import SignalHandlerOptions
    ctx = rclpy.Context()
    rclpy.init(context=ctx, domain_id=int(domain_id),
               signal_handler_options=SignalHandlerOptions.NO)
    try:
        yield ctx
    finally:
        rclpy.try_shutdown(context=ctx)


def to_plain(obj):
    """
    Convert an rclpy / mcap_ros2 / rosbags message to nested dicts and lists.

    Used by the bag and recorder tests to compare messages field by field.
    """
    if hasattr(type(obj), 'get_fields_and_field_types'):
        return {k: to_plain(getattr(obj, k)) for k in obj.get_fields_and_field_types()}
    if dataclasses.is_dataclass(obj) and not isinstance(obj, type):
        return {f.name: to_plain(getattr(obj, f.name)) for f in dataclasses.fields(obj)
                if not f.name.startswith('__') and not f.name.isupper()}   # rosbags: constants
    if isinstance(obj, types.SimpleNamespace):
        names = getattr(obj, '__slots__', None) or [k for k in vars(obj) if not k.startswith('_')]
        return {k: to_plain(getattr(obj, k)) for k in names}
    if isinstance(obj, (bytes, bytearray)):
        return obj[0] if len(obj) == 1 else list(obj)
    if isinstance(obj, (list, tuple, array.array)) or type(obj).__name__ == 'ndarray':
        return [to_plain(x) for x in obj]
    if hasattr(obj, 'item') and not isinstance(obj, (str, int, float)):
        return obj.item()
    return obj
