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
The ROS domain ids of a test process, claimed with lock files.

Fast DDS accepts domain ids 0..232.  The session's own domain comes from 1..100, the graph
runs' from :data:`auv_common.core.domains.GRAPH_RANGE` (101..231).  Each id is claimed
with an exclusive lock on a file in the temp dir (:mod:`auv_common.core.domains`: one
mechanism for the tests, the launcher and the sweeps), held until this process exits, so
that two pytest processes on one machine (two ``make test``, a test run beside ``make
bench``, a launcher) never share a domain.  A test that hands a domain to the launcher
(``--domain-id D``) passes the claim on with ``pass_fds=(claim_fd(D),)``; without it the
launcher refuses the id as claimed.
"""

import itertools
import os

from auv_common.core import domains

LOCK_DIR = str(domains.lock_dir())
held: dict[int, domains.DomainClaim] = {}      # domain id -> its claim (lock held)
_counter = itertools.count()


def claim(lo: int, n: int, start: int) -> int:
    """Claim the first id of lo..lo+n-1 from ``start`` on that no other process holds."""
    for off in range(n):
        dom = lo + (start + off) % n
        if dom in held:
            continue
        got = domains.try_claim(dom)
        if got is not None:
            held[dom] = got
            return dom
    # every free id is already ours: reuse ours in turn (the runs that used them are reaped)
    mine = sorted(d for d in held if lo <= d < lo + n)
    if not mine:
        raise RuntimeError(f'no free ROS domain id in {lo}..{lo + n - 1}: other test runs '
                           f'hold them all (locks in {LOCK_DIR})')
    return mine[start % len(mine)]


SESSION_DOMAIN = claim(1, 100, os.getpid() * 7)     # 1..100 for this process


def unique_domain_id() -> int:
    """Return a domain id not used earlier in this process nor held by another one."""
    lo, n = domains.GRAPH_RANGE
    return claim(lo, n, SESSION_DOMAIN + next(_counter))


def claim_fd(domain_id: int) -> int:
    """Return the descriptor of this process's claim on ``domain_id`` (for a launcher)."""
    return held[int(domain_id)].fd
