"""The planner core imports no ROS (DESIGN.md section 2)."""

import subprocess
import sys

import pytest

MODULES = ['formation_planner.geometry', 'formation_planner.estimator',
           'formation_planner.formation', 'formation_planner.modes',
           'formation_planner.planner', 'formation_planner.acomms',
           'formation_planner.params']


@pytest.mark.parametrize('module', MODULES)
def test_core_module_imports_no_ros(module):
    code = (f'import sys, {module}\n'
            "bad = sorted(m for m in sys.modules if m.split('.')[0] == 'rclpy'\n"
            "             or m.split('.')[0].endswith('_msgs'))\n"
            'print(bad)\n'
            'sys.exit(1 if bad else 0)\n')
    r = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                       timeout=60)
    assert r.returncode == 0, f'{module} pulls in ROS modules: {r.stdout} {r.stderr}'
