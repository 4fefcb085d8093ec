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
The functional core of every package imports no ROS (docs/INTERFACES.md: functional core).

Each core module is imported in a fresh interpreter; after each import the test lists the
modules that import pulled in and fails if any is ROS: ``rclpy`` (or a submodule), a
message package (top-level name ending in ``_msgs``) or ``rosidl*``.
"""

import json
import os
import subprocess
import sys

import pytest

CORE_MODULES = (
    'auv_common.core.util',
    'auv_common.core.params_spec',
    'auv_common.core.codecs',
    'auv_common.core.frames',
    'auv_common.core.lockstep',
    'auv_common.core.barrier',
    'auv_common.core.topics',
    'auv_dynamics_sim.model',
    'auv_dynamics_sim.fossen',
    'auv_dynamics_sim.current',
    'auv_lq_controller.lq',
    'auv_lq_controller.table41',
    'formation_planner.geometry',
    'formation_planner.guidance',
    'formation_planner.estimator',
    'formation_planner.formation',
    'formation_planner.modes',
    'formation_planner.planner',
    'target_sim.motion',
    'target_sim.sonar',
    'auv_bringup.scenario',
    'auv_bringup.runner',
    'auv_bringup.graph_params',
    'auv_bringup.bench',
    'auv_bringup.bench_floor',
    'auv_bag._compat',
    'auv_bag.base',
    'auv_bag.schema',
    'auv_bag.serialize',
    'auv_bag.qos',
    'auv_bag.metadata',
    'auv_bag.mcapfile',
    'auv_bag.reader',
    'auv_bag.writer',
    'auv_bag.rewrite',
    'auv_bag.info',
    'auv_bag.params',
    'auv_bag.schedule',
    'auv_bag.step_ledger',
    'auv_analysis._codecs',
    'auv_analysis.metrics',
    'auv_analysis.plots',
    'auv_analysis.histories',
    'auv_analysis.run_info',
    'auv_analysis.inputs',
    'auv_analysis.analyze',
    'auv_dynamics_sim.params',
    'auv_lq_controller.params',
    'formation_planner.params',
    'target_sim.params',
    'auv_acomms.channel',
    'auv_common.core.cdr',
    'auv_common.core.acoustic',
    'auv_common.core.domains',
    'auv_sweep.hashing',
    'auv_sweep.table',
    'auv_sweep.conditions',
    'auv_sweep.spec',
    'auv_sweep.backends',
    'auv_sweep.figures',
    'auv_sweep.engine',
    'auv_sweep.bench',
    'auv_sweep.cli',
    'auv_sweep.evaluate',
)

_PROBE = r"""
import importlib, json, sys, traceback

def is_ros(name):
    top = name.split('.')[0]
    return top == 'rclpy' or top.endswith('_msgs') or top.startswith('rosidl')

out = {}
for mod in sys.argv[1:]:
    before = set(sys.modules)
    try:
        importlib.import_module(mod)
        error = None
    except Exception:
        error = traceback.format_exc(limit=3)
    new = sorted(set(sys.modules) - before)
    out[mod] = {'error': error, 'ros': [n for n in new if is_ros(n)]}
out['__all__'] = sorted(n for n in sys.modules if is_ros(n))
print(json.dumps(out))
"""


@pytest.fixture(scope='module')
def probe():
    proc = subprocess.run([sys.executable, '-c', _PROBE, *CORE_MODULES], capture_output=True,
                          text=True, timeout=120, env=dict(os.environ))
    assert proc.returncode == 0, proc.stderr
    return json.loads(proc.stdout.strip().splitlines()[-1])


def test_probe_detects_ros():
    """The detector itself: importing rclpy in the probe must be reported."""
    proc = subprocess.run([sys.executable, '-c', _PROBE, 'rclpy'], capture_output=True,
                          text=True, timeout=120, env=dict(os.environ))
    result = json.loads(proc.stdout.strip().splitlines()[-1])
    assert result['rclpy']['error'] is None, 'rclpy must import (requirements.txt)'
    assert 'rclpy' in result['rclpy']['ros']


@pytest.mark.parametrize('module', CORE_MODULES)
def test_core_module_imports_without_ros(probe, module):
    entry = probe[module]
    assert entry['error'] is None, f'{module} failed to import:\n{entry["error"]}'
    assert entry['ros'] == [], f'{module} pulled in ROS modules: {entry["ros"]}'


def test_no_ros_module_loaded_at_all(probe):
    assert probe['__all__'] == []
