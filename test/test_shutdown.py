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
