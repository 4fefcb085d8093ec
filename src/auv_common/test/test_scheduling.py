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

"""The scheduling policy of a run's processes (auv_common.core.scheduling), real children."""

import json
import os
import subprocess
import sys
import threading

from auv_common.core.scheduling import child_policy, default_policy, POLICIES, policy_of
import pytest

# a child that reports its main thread's policy and that of a thread it starts
CHILD = """
import json, os, threading
seen = {}
t = threading.Thread(target=lambda: seen.update(thread=os.sched_getscheduler(0)))
t.start(); t.join()
print(json.dumps({'main': os.sched_getscheduler(0), **seen}))
"""


def _child_policies(policy):
    with child_policy(policy):
        out = subprocess.run([sys.executable, '-c', CHILD], capture_output=True, text=True,
                             check=True).stdout
    return json.loads(out)


def test_defaults_per_mode():
    assert POLICIES == ('batch', 'normal')
    assert default_policy('lockstep') == 'batch'
    assert default_policy('realtime') == 'normal'


def test_a_child_and_its_threads_inherit_the_policy_the_parent_keeps_its_own():
    before = os.sched_getscheduler(0)
    got = _child_policies('batch')
    assert got == {'main': os.SCHED_BATCH, 'thread': os.SCHED_BATCH}
    assert os.sched_getscheduler(0) == before
    assert _child_policies('normal') == {'main': os.SCHED_OTHER, 'thread': os.SCHED_OTHER}
    assert _child_policies(None) == {'main': before, 'thread': before}


def test_other_threads_of_the_parent_are_left_alone():
    seen = {}
    inside = threading.Event()
    leave = threading.Event()

    def hold():
        with child_policy('batch'):
            seen['holder'] = os.sched_getscheduler(0)
            inside.set()
            leave.wait(10)

    before = os.sched_getscheduler(0)
    t = threading.Thread(target=hold)
    t.start()
    assert inside.wait(10)
    try:
        assert seen['holder'] == os.SCHED_BATCH
        assert os.sched_getscheduler(0) == before
    finally:
        leave.set()
        t.join()


def test_restored_when_the_block_raises():
    before = os.sched_getscheduler(0)
    with pytest.raises(RuntimeError):
        with child_policy('batch'):
            raise RuntimeError('boom')
    assert os.sched_getscheduler(0) == before


def test_policy_of_a_running_process():
    with child_policy('batch'):
        p = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])
    try:
        assert policy_of(p.pid) == 'batch'
        with child_policy('normal'):
            q = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(30)'])
        assert policy_of(q.pid) == 'normal'
        q.kill()
        q.wait()
    finally:
        p.kill()
        p.wait()


def test_an_unknown_policy_is_refused_by_name():
    with pytest.raises(ValueError, match='scheduling policy: expected batch or normal, '
                                         'found fifo'):
        with child_policy('fifo'):
            pass
