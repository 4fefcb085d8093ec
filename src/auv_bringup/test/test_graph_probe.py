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

"""The launcher's domain probe (auv_bringup.graph_probe_node) as a real process."""

import json
import signal
import subprocess
import sys

from auv_common.ros.transport import transport_env
from auv_common.testing.proc import ros_env, unique_domain_id
import pytest

pytestmark = pytest.mark.graph


def _probe(env: dict, folder) -> subprocess.CompletedProcess:
    # on the launcher's UDP profile, as the launcher runs it: a probe that dies in its
    # teardown leaves nothing in /dev/shm
    env = transport_env(env, 'udp', folder, 4)
    dom = env['ROS_DOMAIN_ID']
    return subprocess.run([sys.executable, '-m', 'auv_bringup.graph_probe_node', dom, '0.5'],
                          env=env, capture_output=True, text=True, timeout=60)


def test_an_empty_domain_answers_an_empty_list(tmp_path):
    out = _probe(ros_env(unique_domain_id()), tmp_path)
    assert out.returncode == 0, out.stderr
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []


def test_the_probe_has_answered_when_its_teardown_is_cut_short(tmp_path):
    # a 1 ms bound: faulthandler's SIGALRM ends the process inside the DDS teardown, as
    # when that teardown hangs or crashes; the launcher still gets the list
    out = _probe(ros_env(unique_domain_id(), AUV_TEARDOWN_TIMEOUT_S=0.001), tmp_path)
    assert out.returncode == -signal.SIGALRM, (out.returncode, out.stderr[-2000:])
    assert 'destroy_node' in out.stderr or 'try_shutdown' in out.stderr, out.stderr[-2000:]
    assert json.loads(out.stdout.strip().splitlines()[-1]) == []
