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
SIGINT at any moment: every node exits 0 without a traceback (auv_common.ros.main).

rclpy's own signal handler shut the context down under a running timer (``RCLError:
publisher's context is invalid``, ~3 % of runs exited 1); ``main_for`` now only sets a flag
on SIGINT / SIGTERM and tears down in order.  Here a running lockstep graph (2 vehicles,
timers and callbacks busy every step) has each of its processes interrupted, one by one in
a random order at random moments (peers vanish mid-step), in several rounds; every process
must exit 0 with no ``Traceback`` on stdout or stderr (GraphRun's post-shutdown checks).
"""

from pathlib import Path
import random
import signal
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from graph_fixtures import GraphRun, write_params  # noqa: E402
import pytest  # noqa: E402

pytestmark = pytest.mark.graph

ROUNDS = 3


@pytest.mark.parametrize('round_', range(ROUNDS))
def test_sigint_while_running_exits_cleanly(tmp_path, round_):
    rng = random.Random(round_)
    params = write_params(tmp_path / 'params', 'scenario1', 2, 600.0)
    with GraphRun(params, tmp_path / 'g', probe=False, linger=0.5) as g:
        time.sleep(rng.uniform(0.0, 1.0))
        order = list(g.procs)
        rng.shuffle(order)
        for p in order:
            assert p.poll() is None, p.describe()       # still running when interrupted
            p.send_signal(signal.SIGINT)
            time.sleep(rng.uniform(0.0, 0.2))
        for p in order:
            p.wait(timeout=20.0)
        print(f'\nround {round_}: SIGINT order {[p.name for p in order]}: codes '
              f'{[p.returncode for p in order]}')
    # GraphRun's post-shutdown checks: every exit code 0, no Traceback in any output


# ---- bounded teardown: a hung DDS teardown cannot keep a process alive ------------------
# The Fast DDS deadlock (main thread in ResourceEvent::unregister_timer, GIL held) cannot
# be produced on demand; what it leaves is a main thread blocked in C code that holds the
# GIL.  ``ctypes.PyDLL`` calls keep the GIL, so libc ``pause()`` through it is that state:
# no Python thread and no Python signal handler can run, only a C-level one.
_HUNG = """
import ctypes, sys, time
from auv_common.ros.main import bounded_teardown
print('tearing down', flush=True)
with bounded_teardown(float(sys.argv[1])):
    if sys.argv[2] == 'hang':
        ctypes.PyDLL(None).pause()          # blocks in C with the GIL held
    else:
        time.sleep(0.2)                     # a teardown that finishes
time.sleep(float(sys.argv[3]))              # after the body: the timer must be gone
print('exit 0', flush=True)
"""


def _teardown_process(seconds, body, after):
    import subprocess
    t0 = time.monotonic()
    p = subprocess.run([sys.executable, '-c', _HUNG, str(seconds), body, str(after)],
                       capture_output=True, text=True, timeout=60)
    return p, time.monotonic() - t0


def test_a_hung_teardown_ends_the_process_by_sigalrm_with_every_stack():
    p, wall = _teardown_process(1.0, 'hang', 0)
    assert p.returncode == -signal.SIGALRM, (p.returncode, p.stdout, p.stderr)
    assert p.stdout == 'tearing down\n'
    # faulthandler's dump of the hung thread: the line of the call that hung
    assert 'most recent call first' in p.stderr and 'line 7' in p.stderr, p.stderr
    assert wall < 30.0                      # ended by the timer, not by the 60 s limit


def test_a_teardown_that_finishes_leaves_no_timer_behind():
    p, _wall = _teardown_process(0.5, 'finish', 1.5)   # sleeps past the 0.5 s bound
    assert p.returncode == 0 and p.stdout.endswith('exit 0\n'), (p.returncode, p.stderr)
    assert p.stderr == ''
