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

"""Process groups of the launcher (auv_bringup.process_groups), with real processes."""

import os
from pathlib import Path
import sys
import textwrap

from auv_bringup.process_groups import become_subreaper, parse_stat, ProcessTable, scan

# a node that takes a second to close its output on SIGTERM and ignores SIGINT
CHILD = textwrap.dedent("""
    import signal, sys, time
    out = sys.argv[1]
    def on_term(*_):
        time.sleep(1.0)
        open(out, 'w').write('closed')
        sys.exit(0)
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, on_term)
    open(out + '.up', 'w').write('up')
    while True:
        time.sleep(0.05)
""")
# a wrapper like `ros2 run`: waits for its child through SIGINT, dies at once on SIGTERM
WRAPPER = textwrap.dedent("""
    import subprocess, sys
    child = subprocess.Popen([sys.executable, '-c', sys.argv[1], sys.argv[2]])
    while child.returncode is None:
        try:
            child.communicate()
        except KeyboardInterrupt:
            pass
    sys.exit(child.returncode)
""")


def test_parse_stat_reads_after_the_last_parenthesis():
    row = parse_stat('4242 (a) b (c)) S 1 4240 4240 0 -1 4194560')
    assert (row.pid, row.ppid, row.pgrp, row.state) == (4242, 1, 4240, 'S')
    assert parse_stat('garbage') is None
    assert scan()[os.getpid()].pid == os.getpid()


def test_a_group_ends_when_its_last_member_does_not_its_wrapper(tmp_path):
    assert become_subreaper()
    out = tmp_path / 'closed.txt'
    table = ProcessTable()
    g = table.start('node', [sys.executable, '-c', WRAPPER, CHILD, str(out)],
                    tmp_path / 'node.log', wrapper=True)
    try:
        for _ in range(600):
            if Path(f'{out}.up').exists():
                break
            table.poll()
            __import__('time').sleep(0.05)
        said = []
        left = table.stop(timeout=3.0, say=said.append)
        assert left == []
        # SIGINT was ignored; on SIGTERM the wrapper died at once and the child, re-parented
        # to this (sub)reaper, took its second to close: the group waited, no SIGKILL
        assert g.signals == ['SIGINT', 'SIGTERM'], (g.signals, said)
        assert out.read_text() == 'closed'
        assert g.leader_code == -15 and g.code == 0, (g.leader_code, g.orphan_codes)
    finally:
        table.kill_leftovers()


def test_the_policy_reaches_a_wrappers_child_and_the_starter_keeps_its_own(tmp_path):
    # as `ros2 run`: the node is a child of the process the table starts
    out = tmp_path / 'policy.txt'
    child = ('import os, sys; open(sys.argv[1], "w").write(str(os.sched_getscheduler(0)))')
    before = os.sched_getscheduler(0)
    table = ProcessTable()
    try:
        g = table.start('node', [sys.executable, '-c', WRAPPER, child, str(out)],
                        tmp_path / 'node.log', wrapper=True, policy='batch')
        g.leader.wait(30)
        assert out.read_text() == str(os.SCHED_BATCH)
        assert os.sched_getscheduler(0) == before
        g = table.start('node2', [sys.executable, '-c', WRAPPER, child, str(out)],
                        tmp_path / 'node2.log', wrapper=True, policy='normal')
        g.leader.wait(30)
        assert out.read_text() == str(os.SCHED_OTHER)
    finally:
        table.kill_leftovers()
