"""Test-session set-up shared by every test: DDS isolation.

Every pytest process gets its own ROS domain (derived from its pid) and keeps DDS
discovery on localhost, so a stray node of one run never feeds another.  Tests that
start a node graph take a fresh domain each from :func:`unique_domain_id`.
"""

import itertools
import os
import tempfile

import pytest

_BASE = 1 + (os.getpid() * 7) % 100          # 1..100 for this process
_counter = itertools.count()


def unique_domain_id() -> int:
    """A domain id not used earlier in this pytest process (Fast DDS accepts 0..232)."""
    return 101 + (_BASE + next(_counter)) % 131


@pytest.fixture(autouse=True, scope='session')
def _isolated_dds():
    os.environ['ROS_DOMAIN_ID'] = str(_BASE)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='auv-roslog-'))
    os.environ.setdefault('MPLBACKEND', 'Agg')
    yield
