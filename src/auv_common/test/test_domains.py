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

"""ROS domain ids claimed with lock files (auv_common.core.domains), as conftest.py claims them."""

import os
import subprocess
import sys

from auv_common.core import domains

PROBE = ('import sys; from auv_common.core import domains; '
         'c = domains.try_claim(int(sys.argv[1])); print("free" if c else "held")')


def probe(dom: int) -> str:
    return subprocess.run([sys.executable, '-c', PROBE, str(dom)], capture_output=True,
                          text=True, timeout=60, check=True).stdout.strip()


def released(dom: int) -> bool:
    """
    Return whether ``dom`` is free or held by a process other than this one.

    Other test runs on this machine claim from the same range, so a released id may be
    taken again at once; what matters is that this process no longer holds it.
    """
    return probe(dom) == 'free' or os.getpid() not in domains.holder_pids(dom)


def test_claims_are_distinct_and_exclusive_across_processes():
    a = domains.claim_domain()
    b = domains.claim_domain(start=a.id - domains.GRAPH_RANGE[0])   # starts at a's id
    try:
        assert a.id != b.id
        assert all(101 <= d.id <= 231 for d in (a, b))
        assert domains.try_claim(a.id) is None                   # this process, another fd
        assert probe(a.id) == 'held'
    finally:
        a.release()
        b.release()
    assert released(a.id)


def test_a_claim_passed_to_a_child_outlives_the_parents_fd():
    claim = domains.claim_domain()
    child = subprocess.Popen([sys.executable, '-c', 'import time; time.sleep(60)'],
                             pass_fds=(claim.fd,))
    try:
        claim.release()
        assert probe(claim.id) == 'held'             # the child holds the lock now
    finally:
        child.kill()
        child.wait()
    assert released(claim.id)


def test_the_lock_files_are_the_tests():
    from auv_common.testing import domains as test_domains
    mine = test_domains.unique_domain_id()           # held by this pytest process
    assert domains.lock_dir() == __import__('pathlib').Path(test_domains.LOCK_DIR)
    assert domains.try_claim(mine) is None


INHERITED = ('import os, sys; from auv_common.core import domains; '
             'c = domains.inherited_claim(int(sys.argv[1])); '
             'print("inherited" if c else "none", os.getpid())')


def test_a_child_finds_the_claim_it_was_handed_and_the_holder_is_named():
    claim = domains.claim_domain()
    try:
        def child(fds):
            return subprocess.run([sys.executable, '-c', INHERITED, str(claim.id)],
                                  capture_output=True, text=True, timeout=60, check=True,
                                  pass_fds=fds).stdout.split()[0]
        assert child((claim.fd,)) == 'inherited'
        assert child(()) == 'none'                       # no descriptor: not its claim
        assert domains.holder_pids(claim.id) == [__import__('os').getpid()]
    finally:
        claim.release()
    assert domains.holder_pids(claim.id) == []
