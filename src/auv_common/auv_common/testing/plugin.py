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
The pytest plugin ``auv_dds_isolation``: every test process on a ROS domain of its own.

Registered as a ``pytest11`` entry point of auv_common (``setup.py``), so any pytest run in
a sourced workspace loads it: ``make test`` from the root and ``colcon test`` per package
alike.  ``-p no:auv_dds_isolation`` turns it off.  Tests that start a node graph take a
fresh domain each from :func:`auv_common.testing.domains.unique_domain_id`.

Under pytest-xdist with ``--dist loadfile`` (``make test`` runs ``-n 2 --dist loadfile``)
the plugin schedules the node-graph test files as one unit on one worker
(:mod:`auv_common.testing.lanes`).
"""

import os
import tempfile

from auv_common.testing import domains
from auv_common.testing.proc import process_manager  # noqa: F401 (a fixture for every test)
import pytest


@pytest.fixture(autouse=True, scope='session')
def _isolated_dds():
    """Set this process's domain, localhost-only discovery, a temp ROS log dir, Agg."""
    os.environ['ROS_DOMAIN_ID'] = str(domains.SESSION_DOMAIN)
    os.environ['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'LOCALHOST'
    os.environ.pop('ROS_STATIC_PEERS', None)
    os.environ.setdefault('ROS_LOG_DIR', tempfile.mkdtemp(prefix='auv-roslog-'))
    os.environ.setdefault('MPLBACKEND', 'Agg')
    yield


@pytest.hookimpl(tryfirst=True, optionalhook=True)      # a hook of pytest-xdist, if there
def pytest_xdist_make_scheduler(config, log):
    """Under ``--dist loadfile``: the node-graph test files in one lane (``lanes``)."""
    if config.getvalue('dist') != 'loadfile':
        return None
    from auv_common.testing.lanes import GraphLaneScheduling
    return GraphLaneScheduling(config, log)
