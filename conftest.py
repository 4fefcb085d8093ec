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
Test-session set-up shared by every test of the workspace: DDS isolation.

The isolation itself is the pytest plugin ``auv_dds_isolation``
(:mod:`auv_common.testing.plugin`), which pytest loads from auv_common's entry point in a
sourced workspace, so ``colcon test`` of one package gets it as ``make test`` does.  Every
pytest process claims its own ROS domain (a lock file, so that concurrent test runs on one
machine never share one) and keeps DDS discovery on localhost, so a stray node of one run
never feeds another.  Tests that start a node graph take a fresh domain each from
``auv_common.testing.domains.unique_domain_id``.

This file only registers the plugin when the entry point is not there (the workspace not
sourced: auv_common's sources are put on ``sys.path``; a pure module and rclpy-free).
"""

import os
import sys

try:
    import auv_common.testing  # noqa: F401
except ImportError:
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), 'src',
                                    'auv_common'))


def pytest_configure(config):
    """Register the DDS isolation plugin unless its entry point already did."""
    if not config.pluginmanager.has_plugin('auv_dds_isolation'):
        from auv_common.testing import plugin
        config.pluginmanager.register(plugin, 'auv_dds_isolation')
