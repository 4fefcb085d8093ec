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

"""DDS isolation between concurrent test runs: domain ids are claimed with lock files."""

import ast
import os
import subprocess
import sys

from auv_common.testing import domains
from auv_common.testing.plugin import _isolated_dds


def _in_child(code: str) -> str:
    out = subprocess.run(
        [sys.executable, '-c', f'from auv_common.testing import domains as c; {code}'],
        capture_output=True, text=True, timeout=60)
    assert out.returncode == 0, out.stderr
    return out.stdout.strip()


def test_other_process_skips_the_ids_this_one_holds():
    mine = domains.unique_domain_id()
    assert mine in domains.held and 101 <= mine <= 231
    assert domains.SESSION_DOMAIN in domains.held and 1 <= domains.SESSION_DOMAIN <= 100
    # another process starting its search at our id gets the next free one, not ours
    other = int(_in_child(f'print(c.claim(101, 131, {mine - 101}))'))
    assert other != mine and other not in domains.held
    base = int(_in_child(f'print(c.claim(1, 100, {domains.SESSION_DOMAIN - 1}))'))
    assert base != domains.SESSION_DOMAIN


def test_ids_are_released_when_the_process_exits():
    # a child claims an id and exits; the id is free again for the next claim
    first = int(_in_child('print(c.claim(101, 131, 0))'))
    again = int(_in_child('print(c.claim(101, 131, 0))'))
    assert first == again


def test_ids_of_one_process_are_all_distinct_until_the_range_is_used_up():
    got = _in_child('print(sorted(set(c.unique_domain_id() for _ in range(20))))')
    assert len(ast.literal_eval(got)) == 20


def test_the_plugin_isolates_this_session(request):
    """The plugin is loaded (entry point or the root conftest) and its fixture ran."""
    assert request.config.pluginmanager.has_plugin('auv_dds_isolation')
    assert os.environ['ROS_DOMAIN_ID'] == str(domains.SESSION_DOMAIN)
    assert os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] == 'LOCALHOST'
    assert callable(_isolated_dds)


def test_the_entry_point_is_declared():
    """``colcon test`` of a single package finds the plugin through the entry point."""
    from importlib.metadata import entry_points
    found = [e.value for e in entry_points(group='pytest11') if e.name == 'auv_dds_isolation']
    assert found == ['auv_common.testing.plugin']
