"""Test-session set-up shared by every test: DDS isolation.

Every pytest process gets its own ROS domain (claimed with a lock file, so that concurrent
test runs on one machine never share one) and keeps DDS discovery on localhost, so a stray node of one run never feeds another.  Tests that
start a node graph take a fresh domain each from :func:`unique_domain_id`.
"""

import fcntl
import itertools
import os
import tempfile

import pytest

# Fast DDS accepts domain ids 0..232.  The session's own domain comes from 1..100, the
# graph runs' from 101..231.  Each id is claimed with an exclusive lock on a file in the
# temp dir, held until this process exits, so that two pytest processes on one machine
# (two `make test`, a test run beside `make bench`) never share a domain.
_LOCK_DIR = os.path.join(tempfile.gettempdir(), 'auv-ros-domains')
_held: dict[int, int] = {}          # domain id -> fd of its lock file
_counter = itertools.count()


def _claim(lo: int, n: int, start: int) -> int:
    """The first id of lo..lo+n-1 from ``start`` on that no other process holds."""
    os.makedirs(_LOCK_DIR, exist_ok=True)
    for off in range(n):
        dom = lo + (start + off) % n
        if dom in _held:
            continue
        fd = os.open(os.path.join(_LOCK_DIR, f'{dom}.lock'), os.O_CREAT | os.O_RDWR, 0o666)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            os.close(fd)
            continue
        _held[dom] = fd
        return dom
    # every free id is already ours: reuse ours in turn (the runs that used them are reaped)
    mine = sorted(d for d in _held if lo <= d < lo + n)
    if not mine:
        raise RuntimeError(f'no free ROS domain id in {lo}..{lo + n - 1}: other test runs '
                           f'hold them all (locks in {_LOCK_DIR})')
    return mine[start % len(mine)]


_BASE = _claim(1, 100, os.getpid() * 7)     # 1..100 for this process


def unique_domain_id() -> int:
    """A domain id not used earlier in this pytest process nor held by another one."""
    return _claim(101, 131, _BASE + next(_counter))


@pytest.fixture(autouse=True, scope='session')
def _isolated_dds():
    os.environ['ROS_DOMAIN_ID'] = str(_BASE)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='auv-roslog-'))
    os.environ.setdefault('MPLBACKEND', 'Agg')
    yield
