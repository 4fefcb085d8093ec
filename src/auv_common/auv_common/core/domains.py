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
ROS domain ids claimed with lock files, so that concurrent graph runs never share one.

The same mechanism as the test session's (``conftest.py``): a domain id ``D`` is held by
whoever holds an exclusive ``flock`` on ``<tmp>/auv-ros-domains/D.lock``.  The lock lives
as long as an open file description of it does, so a process that passes the claim's
``fd`` to its children (``subprocess.Popen(..., pass_fds=(claim.fd,))``) keeps the id
reserved until the last of them exits, and a process that dies releases it without any
clean-up.  Pure standard library.

Usage::

    with claim_domain() as dom:                # 101..231, the range of graph runs
        subprocess.run([... '--domain-id', str(dom.id)], pass_fds=(dom.fd,))

A child that was handed a claim finds it with :func:`inherited_claim` (the launcher does:
``--domain-id D`` is refused when D is claimed, unless the claim is its own by
inheritance); :func:`holder_pids` names who holds an id (from ``/proc/locks``).
"""

from __future__ import annotations

import fcntl
import os
from pathlib import Path
import tempfile

# Fast DDS accepts 0..232; conftest.py gives pytest sessions 1..100 and graph runs 101..231
GRAPH_RANGE = (101, 131)


def lock_dir() -> Path:
    """Return the folder of the lock files (shared with conftest.py's claims)."""
    return Path(tempfile.gettempdir()) / 'auv-ros-domains'


class DomainClaim:
    """A held domain id: ``.id``, ``.fd`` (the locked file); :meth:`release` or ``with``."""

    def __init__(self, domain_id: int, fd: int):
        self.id = domain_id
        self.fd = fd

    def release(self) -> None:
        if self.fd >= 0:
            os.close(self.fd)          # closing the last description drops the flock
            self.fd = -1

    def __enter__(self) -> 'DomainClaim':
        return self

    def __exit__(self, *exc) -> None:
        self.release()

    def __repr__(self) -> str:
        return f'DomainClaim({self.id}, {"held" if self.fd >= 0 else "released"})'


def try_claim(domain_id: int) -> DomainClaim | None:
    """Claim one id; None when another open lock (any process, this one too) holds it."""
    lock_dir().mkdir(parents=True, exist_ok=True)
    fd = os.open(_lock_file(domain_id), os.O_CREAT | os.O_RDWR, 0o666)
    try:
        fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        os.close(fd)
        return None
    return DomainClaim(int(domain_id), fd)


def _lock_file(domain_id: int) -> Path:
    return lock_dir() / f'{int(domain_id)}.lock'


def inherited_claim(domain_id: int) -> DomainClaim | None:
    """
    Return the claim on ``domain_id`` that this process inherited, or None.

    An open descriptor of this process that refers to the id's lock file and holds (or
    can take) its lock: a parent claimed the id and passed the descriptor on
    (``pass_fds``).  Linux (``/proc/self/fd``); None elsewhere.
    """
    try:
        st = os.stat(_lock_file(domain_id))
        fds = [int(name) for name in os.listdir('/proc/self/fd')]
    except OSError:
        return None
    for fd in fds:
        try:
            fst = os.fstat(fd)
        except OSError:
            continue
        if (fst.st_dev, fst.st_ino) != (st.st_dev, st.st_ino):
            continue
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)   # ours already: a no-op
        except OSError:
            continue
        return DomainClaim(int(domain_id), fd)
    return None


def holder_pids(domain_id: int) -> list[int]:
    """
    Pids that took the flock of ``domain_id`` (``/proc/locks``; [] when unknown).

    The pid is the process that called ``flock``; a claim handed to children stays
    listed under that pid even after it exited.
    """
    try:
        st = os.stat(_lock_file(domain_id))
        text = Path('/proc/locks').read_text()
    except OSError:
        return []
    want = f'{os.major(st.st_dev):02x}:{os.minor(st.st_dev):02x}:{st.st_ino}'
    pids = []
    for line in text.splitlines():
        parts = line.split()
        # '1: FLOCK  ADVISORY  WRITE 4242 00:2e:123456 0 EOF' (blocked waiters: '->')
        if len(parts) >= 6 and parts[1] == 'FLOCK' and parts[5] == want:
            try:
                pids.append(int(parts[4]))
            except ValueError:
                continue
    return sorted(set(pids))


def claim_domain(lo: int = GRAPH_RANGE[0], n: int = GRAPH_RANGE[1],
                 start: int | None = None) -> DomainClaim:
    """
    Claim the first free id of ``lo .. lo+n-1``, searching from ``lo + start % n``.

    ``start`` None: from a per-process offset (the pid), so that concurrent claimers
    rarely probe the same files first.

    Raises
    ------
    RuntimeError
        Every id of the range is held (naming the range and the lock folder).

    """
    if start is None:
        start = os.getpid() * 7
    for off in range(n):
        claim = try_claim(lo + (start + off) % n)
        if claim is not None:
            return claim
    raise RuntimeError(f'no free ROS domain id in {lo}..{lo + n - 1}: all are held '
                       f'(locks in {lock_dir()})')
