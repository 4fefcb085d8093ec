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
The Linux scheduling policy of a run's processes: ``batch`` (lockstep default) or ``normal``.

A lockstep graph is a chain of small messages between a dozen or more processes that share
two cores: the clock wakes every vehicle, each vehicle's odometry wakes the target, the
target wakes every planner, every command wakes the clock.  Under the default policy
(``SCHED_OTHER``) each wake-up may preempt the process that sent the message, in the
middle of its step, so the sender finishes later and both lose their caches.
``SCHED_BATCH`` (``sched(7)``: "the scheduler will always assume that the thread is
CPU-intensive ... apply a small scheduling penalty with respect to wakeup behavior") keeps
the CPU with the running process until it blocks or its slice ends.  Nothing else changes:
same priority and nice value, same fairness between processes, no privilege needed.

Measured here (2 cores, runs alternated, the clock's lockstep time): 9 vehicles in the
vehicle layout, 3 000 steps, 40.9-42.0 s with ``normal`` and 34.9-37.9 s with ``batch``
(4 pairs, 14 % less time); the process layout 11 % less (2 pairs); 30 vehicles 10 % (one
pair); the benchmark's no-math floor 17 % (2 pairs).  In realtime mode the clock paces
the run and the lower wake-up latency of ``normal`` is worth more: it stays the default
there.

``batch`` widened a start-up race, now closed.  A reader outside the graph (the recorder,
the tests' probe) declared itself ready when it saw the writers, and a writer might not
have matched it yet: then it published step 0 to nobody there.  In 1 of 5 full test runs
with ``batch`` the probe missed the first 47 steps of ``/auv0/cmd`` and a recorder step 0
of both ``/auvN/cmd``.  Every per-step publisher now waits for those readers itself (the
parameter ``observers``, :meth:`auv_common.ros.graph_node.GraphNode.expect`).

The policy is set on the calling thread only while a child is started
(:func:`child_policy`): a forked child inherits it, and every thread it creates inherits
it in turn, so the whole process tree of a node runs under it while the parent (the
launcher, a pytest worker) keeps its own.  Pure (standard library only).
"""

from __future__ import annotations

from contextlib import contextmanager
import os

__all__ = ['POLICIES', 'default_policy', 'child_policy', 'policy_of']

POLICIES = ('batch', 'normal')
_CODE = {'batch': getattr(os, 'SCHED_BATCH', None), 'normal': getattr(os, 'SCHED_OTHER', None)}
_NAME = {v: k for k, v in _CODE.items() if v is not None}


def default_policy(mode: str) -> str:
    """Return the default policy of a run in ``mode`` (lockstep: batch; realtime: normal)."""
    return 'normal' if mode == 'realtime' else 'batch'


@contextmanager
def child_policy(policy: str | None):
    """
    Run the block with the calling thread's policy set to ``policy`` (None: unchanged).

    A process started (forked) inside the block inherits ``policy``; the thread's own
    policy is restored afterwards.  On a system without ``sched_setscheduler`` the block
    runs unchanged.
    """
    if policy is not None and policy not in POLICIES:
        raise ValueError(f'scheduling policy: expected {" or ".join(POLICIES)}, found {policy}')
    code = _CODE.get(policy) if policy else None
    if code is None or not hasattr(os, 'sched_setscheduler'):
        yield
        return
    old = os.sched_getscheduler(0)
    param = os.sched_param(0)
    changed = old != code
    if changed:
        os.sched_setscheduler(0, code, param)
    try:
        yield
    finally:
        if changed:
            os.sched_setscheduler(0, old, param)


def policy_of(pid: int) -> str:
    """Return the policy of process ``pid``'s main thread: batch, normal or another name."""
    code = os.sched_getscheduler(pid)
    return _NAME.get(code, f'policy {code}')
