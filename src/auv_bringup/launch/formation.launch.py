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
The formation node graph for users with a full ROS 2 install (``ros2 launch``).

    ros2 launch auv_bringup formation.launch.py scenario:=scenario3 vehicles:=5

Starts exactly the node list of ``scripts/run_formation.sh`` and ``nodes.txt``
(:func:`auv_bringup.graph_params.graph_nodes`), each with the params file that
``make_params`` writes for the scenario into ``out`` (default ``runs/<scenario>-launch``),
and shuts the launch down when the sim clock exits (the run is over).  What the shell
launcher adds on top (the drain barrier that waits for the recorder to hold every step,
the analysis, the metrics summary) is not part of this file: run ``auv analyze OUT/bag``
afterwards.

The module needs ``launch`` / ``launch_ros`` only inside :func:`generate_launch_description`;
:data:`ARGUMENTS` and :func:`node_entries` are plain Python, so the tests check them
without a ROS 2 install.
"""

from __future__ import annotations

from pathlib import Path

# (name, default, description): the launch arguments
ARGUMENTS = (
    ('scenario', 'scenario1', 'scenario name (scenario1..3, lossy_links) or YAML path'),
    ('vehicles', '', "number of vehicles (default: the scenario's)"),
    ('duration', '', "sim duration in s (default: the scenario's)"),
    ('mode', 'lockstep', 'lockstep | realtime'),
    ('rtf', '1.0', 'real-time factor of the realtime mode'),
    ('record', 'true', 'record every topic to OUT/bag'),
    ('out', '', 'run folder (default runs/<scenario>-launch)'),
)


def node_entries(values: dict) -> list[dict]:
    """
    Write the run's params file and return the nodes to start (plain dicts).

    ``values``: argument name -> string, as the launch context gives them.
    """
    from auv_bringup.graph_params import graph_nodes, write_params
    from auv_bringup.scenario import load_scenario
    vehicles = int(values['vehicles']) if values.get('vehicles') else None
    duration = float(values['duration']) if values.get('duration') else None
    sc = load_scenario(values.get('scenario') or 'scenario1', n_vehicles=vehicles,
                       duration=duration)
    record = str(values.get('record', 'true')).lower() in ('1', 'true', 'yes')
    out = Path(values.get('out') or f'runs/{sc.name}-launch').resolve()
    params = write_params(sc, out, mode=values.get('mode') or 'lockstep',
                          rtf=float(values.get('rtf') or 1.0), record=record)
    return [{'package': e.package, 'executable': e.executable,
             'namespace': '' if e.namespace == '/' else e.namespace, 'name': e.name,
             'parameters': [str(params)]}
            for e in graph_nodes(sc.n_vehicles, record)]


def generate_launch_description():
    from launch import LaunchDescription
    from launch.actions import (DeclareLaunchArgument, EmitEvent, OpaqueFunction,
                                RegisterEventHandler)
    from launch.event_handlers import OnProcessExit
    from launch.events import Shutdown
    from launch.substitutions import LaunchConfiguration
    from launch_ros.actions import Node

    def start(context):
        values = {name: LaunchConfiguration(name).perform(context) for name, _, _ in ARGUMENTS}
        nodes = [Node(package=e['package'], executable=e['executable'],
                      namespace=e['namespace'], name=e['name'], parameters=e['parameters'],
                      output='screen') for e in node_entries(values)]
        clock = nodes[-1]
        return nodes + [RegisterEventHandler(OnProcessExit(
            target_action=clock, on_exit=[EmitEvent(event=Shutdown(reason='run over'))]))]

    return LaunchDescription(
        [DeclareLaunchArgument(name, default_value=default, description=desc)
         for name, default, desc in ARGUMENTS] + [OpaqueFunction(function=start)])
