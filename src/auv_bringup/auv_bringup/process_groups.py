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
Process groups of a launcher: start, watch and stop them (Linux; no ROS).

Every process starts in a session (process group) of its own, so a signal reaches it and
whatever it started (a ``ros2 run`` wrapper and its node).  A group has ended when none
of its members is alive, not when its first process (the wrapper) is gone: on SIGTERM
``ros2 run`` exits at once while its node is still shutting down (the recorder closing
its bag).
It starts under the scheduling policy the caller names (the launcher's ``--sched``,
:mod:`auv_common.core.scheduling`), which its children and threads inherit.

Watching costs one read of the process table per round (:func:`scan`, ``/proc/*/stat``),
whatever the number of groups; the members that are zombies of this process are reaped
by pid.  With :func:`become_subreaper` the nodes orphaned by a wrapper are re-parented to
this process, so their exit status is known too (``Group.code``: the node's, not the
wrapper's).

Stopping (:meth:`ProcessTable.stop`): SIGINT to every group, wait ``timeout``; SIGTERM to
the groups still alive, wait ``timeout``; SIGKILL.  SIGINT and SIGTERM are followed by
SIGCONT, so that a stopped (SIGSTOP) process handles them.
"""

from __future__ import annotations

import ctypes
from dataclasses import dataclass, field
import os
from pathlib import Path
import signal
import subprocess
import time

from auv_common.core.scheduling import child_policy

PR_SET_CHILD_SUBREAPER = 36


def become_subreaper() -> bool:
    """Make this process the reaper of its orphaned descendants (Linux >= 3.4)."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        return libc.prctl(PR_SET_CHILD_SUBREAPER, 1, 0, 0, 0) == 0
    except (OSError, AttributeError):
        return False


@dataclass(frozen=True)
class ProcRow:
    """One row of the process table."""

    pid: int
    ppid: int
    pgrp: int
    state: str


def parse_stat(text: str) -> ProcRow | None:
    """
    Parse a ``/proc/<pid>/stat`` line into a :class:`ProcRow`.

    The command may hold spaces and parentheses: the fields after the last ``)`` are read.
    """
    head, sep, tail = text.rpartition(')')
    if not sep:
        return None
    fields = tail.split()
    try:
        return ProcRow(int(head.split('(', 1)[0]), int(fields[1]), int(fields[2]), fields[0])
    except (ValueError, IndexError):
        return None


def scan(proc: str = '/proc') -> dict[int, ProcRow]:
    """Read the process table: pid -> :class:`ProcRow` (one pass over ``/proc``)."""
    rows = {}
    for name in os.listdir(proc):
        if not name.isdigit():
            continue
        try:
            with open(f'{proc}/{name}/stat', 'rb') as fh:
                row = parse_stat(fh.read().decode('utf-8', 'replace'))
        except OSError:             # gone meanwhile
            continue
        if row is not None:
            rows[row.pid] = row
    return rows


def _code(status: int) -> int:
    return os.waitstatus_to_exitcode(status)


@dataclass
class Group:
    """A started process and its group (``pgid`` = the leader's pid)."""

    label: str
    cmd: list
    log_path: Path | None
    leader: subprocess.Popen
    wrapper: bool = False           # the leader runs the real process as its child
    started: float = 0.0
    leader_code: int | None = None
    orphan_codes: list = field(default_factory=list)   # members reaped after the leader
    members: int = 1                # alive (not zombie) members at the last scan
    ended_at: float | None = None
    signals: list = field(default_factory=list)        # names sent by stop()

    @property
    def pgid(self) -> int:
        return self.leader.pid

    @property
    def pid(self) -> int:
        return self.leader.pid

    @property
    def alive(self) -> bool:
        return self.ended_at is None

    @property
    def code(self) -> int | None:
        """
        Return the exit code of the group's process (None while alive).

        The leader's, or for a wrapper whose node outlived it, the node's.
        """
        if self.alive:
            return None
        if self.wrapper and self.orphan_codes and (self.leader_code or 0) != 0:
            return self.orphan_codes[-1]
        return self.leader_code

    def send(self, sig: int) -> None:
        """``sig`` to the whole group (then SIGCONT for SIGINT / SIGTERM)."""
        for s in (sig, signal.SIGCONT) if sig in (signal.SIGINT, signal.SIGTERM) else (sig,):
            try:
                os.killpg(self.pgid, s)
            except (ProcessLookupError, PermissionError):
                pass


class ProcessTable:
    """The groups this process started, watched with one process-table read per round."""

    def __init__(self):
        self.groups: list[Group] = []
        self.me = os.getpid()
        self.last_scan: dict[int, ProcRow] = {}

    def start(self, label: str, cmd: list, log_path: Path | None = None, env=None,
              pass_fds=(), wrapper: bool = False, cwd=None, policy: str | None = None
              ) -> Group:
        """
        Start ``cmd`` in a new session, stdout and stderr to ``log_path`` (appended).

        ``policy``: the scheduling policy the process starts with
        (:mod:`auv_common.core.scheduling`; None: this process's).
        """
        log = open(log_path, 'ab') if log_path is not None else subprocess.DEVNULL
        try:
            with child_policy(policy):
                p = subprocess.Popen([str(c) for c in cmd], stdin=subprocess.DEVNULL,
                                     stdout=log, stderr=subprocess.STDOUT, env=env, cwd=cwd,
                                     start_new_session=True, pass_fds=tuple(pass_fds))
        finally:
            if log_path is not None:
                log.close()
        g = Group(label, list(cmd), log_path, p, wrapper=wrapper, started=time.monotonic())
        self.groups.append(g)
        return g

    def alive(self) -> list[Group]:
        return [g for g in self.groups if g.alive]

    def poll(self) -> list[Group]:
        """
        Read the process table once, reap our zombies, return the groups that ended.

        The groups returned are those that ended since the last round.
        """
        table = scan()
        self.last_scan = table
        ours = {g.pgid: g for g in self.groups if g.alive}
        count = dict.fromkeys(ours, 0)
        for row in table.values():
            g = ours.get(row.pgrp)
            if g is None:
                continue
            if row.state == 'Z':
                if row.ppid == self.me:
                    self._reap(g, row.pid)
            else:
                count[row.pgrp] += 1
        # the leader may have been reaped between two scans of a group: Popen knows
        for g in ours.values():
            if g.leader_code is None and g.leader.pid not in table:
                self._reap(g, g.leader.pid)
        ended = []
        now = time.monotonic()
        for pgid, g in ours.items():
            g.members = count[pgid]
            if count[pgid] == 0 and g.leader_code is not None:
                g.ended_at = now
                ended.append(g)
        return ended

    def _reap(self, g: Group, pid: int) -> None:
        try:
            got, status = os.waitpid(pid, os.WNOHANG)
        except ChildProcessError:       # not ours (any more)
            if pid == g.leader.pid and g.leader_code is None:
                g.leader_code = g.leader.returncode if g.leader.returncode is not None else 0
            return
        if got == 0:
            return
        code = _code(status)
        if pid == g.leader.pid:
            g.leader_code = code
            g.leader.returncode = code          # Popen must not wait for it again
        else:
            g.orphan_codes.append(code)

    def signal_all(self, sig: int, groups=None) -> None:
        for g in (self.alive() if groups is None else groups):
            g.send(sig)
            g.signals.append(signal.Signals(sig).name)

    def stop(self, groups=None, timeout: float = 10.0, tick: float = 0.1,
             on_round=None, say=None, kill_wait: float = 10.0) -> list[Group]:
        """
        SIGINT -> wait ``timeout`` -> SIGTERM -> wait ``timeout`` -> SIGKILL, per group.

        ``on_round()`` is called every round; when it returns True the wait ends early
        (the next signal goes out now: a second Ctrl-C).  ``say(line)`` reports each
        escalation.  Returns the groups that did not end (could not be killed).
        """
        pending = [g for g in (self.groups if groups is None else groups) if g.alive]
        for sig in (signal.SIGINT, signal.SIGTERM, signal.SIGKILL):
            if not pending:
                break
            self.signal_all(sig, pending)
            wait = kill_wait if sig == signal.SIGKILL else timeout
            deadline = time.monotonic() + wait
            while True:
                self.poll()
                pending = [g for g in pending if g.alive]
                if not pending or time.monotonic() >= deadline:
                    break
                if on_round is not None and on_round():
                    break
                time.sleep(tick)
            if pending and say is not None and sig != signal.SIGKILL:
                say(f'still running {wait:g} s after {signal.Signals(sig).name}: '
                    f'{", ".join(g.label for g in pending)}; sending the next signal')
        return pending

    def kill_leftovers(self) -> None:
        """SIGKILL whatever is left in the groups (members of ended groups included)."""
        for g in self.groups:
            try:
                os.killpg(g.pgid, signal.SIGKILL)
            except (ProcessLookupError, PermissionError):
                pass
