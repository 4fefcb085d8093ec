"""Test-session set-up shared by every test: DDS isolation.

Every pytest process gets its own ROS domain (claimed with a lock file, so that concurrent
test runs on one machine never share one) and keeps DDS discovery on localhost, so a stray
node of one run never feeds another.  Tests that start a node graph take a fresh domain
each from :func:`unique_domain_id`.

The claims are :mod:`auv_common.core.domains`' (the launcher's and the sweeps' too): one
lock-file mechanism for every user of a domain id on this machine.  A test that hands a
domain to the launcher (``--domain-id D``) passes the claim on with
``pass_fds=(claim_fd(D),)``; without it the launcher refuses the id as claimed.
"""

import itertools
import os
import sys
import tempfile

import pytest

try:
    from auv_common.core import domains
except ImportError:             # the workspace not sourced: the module is pure, take it from src
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), 'src',
                                    'auv_common'))
    from auv_common.core import domains

# Fast DDS accepts domain ids 0..232.  The session's own domain comes from 1..100, the
# graph runs' from 101..231 (domains.GRAPH_RANGE).  Each id is claimed with an exclusive
# lock on a file in the temp dir, held until this process exits, so that two pytest
# processes on one machine (two `make test`, a test run beside `make bench`, a launcher)
# never share a domain.
_LOCK_DIR = str(domains.lock_dir())
_held: dict[int, domains.DomainClaim] = {}      # domain id -> its claim (lock held)
_counter = itertools.count()


def _claim(lo: int, n: int, start: int) -> int:
    """The first id of lo..lo+n-1 from ``start`` on that no other process holds."""
    for off in range(n):
        dom = lo + (start + off) % n
        if dom in _held:
            continue
        claim = domains.try_claim(dom)
        if claim is not None:
            _held[dom] = claim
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
    lo, n = domains.GRAPH_RANGE
    return _claim(lo, n, _BASE + next(_counter))


def claim_fd(domain_id: int) -> int:
    """The descriptor of this process's claim on ``domain_id`` (pass it to a launcher)."""
    return _held[int(domain_id)].fd


@pytest.fixture(autouse=True, scope='session')
def _isolated_dds():
    os.environ['ROS_DOMAIN_ID'] = str(_BASE)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='auv-roslog-'))
    os.environ.setdefault('MPLBACKEND', 'Agg')
    yield
