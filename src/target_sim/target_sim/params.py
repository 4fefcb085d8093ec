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
Parameters of the target node: specs and builder (pure, no ROS).

``/target_sim`` flat dict (:data:`SPECS`) -> ``(TargetConfig, SonarConfig, seed,
n_vehicles)`` (:func:`build`).  Headings in rad, turn rate in rad/s, waypoints as a
flat double array of (x, y) pairs in m.  The target's motion model is ``motion`` (the
core's ``TargetConfig.mode``; ``mode`` here is the time mode, as on every node).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from auv_common.core.params_spec import flat_pairs, TIME_SPECS
from auv_common.core.params_spec import ParamSpec, validate_flat

SPECS = [
    *TIME_SPECS,
    ParamSpec('n_vehicles', None, 'vehicles /auv0 .. /auv{n-1} whose odometry is sensed',
              type='integer', min=1, max=999),
    ParamSpec('seed', 0, 'scenario seed of the sonar noise and detection draws', min=0),
    ParamSpec('x0', 0.0, 'target initial position x (map)', 'm'),
    ParamSpec('y0', 0.0, 'target initial position y (map)', 'm'),
    ParamSpec('heading0', 0.0, 'target initial heading', 'rad'),
    ParamSpec('speed', 1.5, 'target speed over ground', 'm/s', min=0.0),
    ParamSpec('motion', 'constant', 'target motion model', choices=('constant', 'turn',
                                                                    'waypoints')),
    ParamSpec('t_turn', 0.0, "'turn': start of the heading change", 's', min=0.0),
    ParamSpec('heading2', 0.0, "'turn': final heading", 'rad'),
    ParamSpec('max_turn_rate', math.radians(5.0), 'bound on the heading rate', 'rad/s',
              min=1e-9),
    ParamSpec('waypoints', [], "'waypoints': flat (x, y) pairs visited in order", 'm',
              type='double_array'),
    ParamSpec('waypoint_radius', 5.0, 'acceptance radius of a waypoint', 'm', min=1e-9),
    ParamSpec('detection_radius', 100.0, 'sonar: max true range of a detection', 'm',
              min=1e-9),
    ParamSpec('range_noise_std', 0.0, 'sonar: range noise std', 'm', min=0.0),
    ParamSpec('bearing_noise_std', 0.0, 'sonar: relative bearing noise std', 'rad',
              min=0.0),
    ParamSpec('p_detect', 1.0, 'sonar: detection probability per ping', min=1e-9, max=1.0),
    ParamSpec('ping_interval_steps', 1, 'sonar: a ping every this many steps', min=1),
    ParamSpec('publish_tf', True, 'publish map -> target on /tf every step'),
]


@dataclass(frozen=True)
class TargetNodeConfig:
    """What the target node (and the runner's target and sonar) is built from."""

    target: Any          # target_sim.motion.TargetConfig
    sonar: Any           # target_sim.sonar.SonarConfig
    seed: int            # scenario seed (sonar noise and detection draws)
    n_vehicles: int


def build(flat: dict, source: str = 'target_sim') -> TargetNodeConfig:
    """
    Flat dict -> :class:`TargetNodeConfig` (validated).

    Raises
    ------
    ValueError
        One line naming the parameter.

    """
    from target_sim.motion import TargetConfig, validate_target
    from target_sim.sonar import SonarConfig, validate_sonar
    v = validate_flat(SPECS, flat, source)
    try:
        target = TargetConfig(
            x0=v['x0'], y0=v['y0'], heading0=v['heading0'], speed=v['speed'],
            mode=v['motion'], t_turn=v['t_turn'], heading2=v['heading2'],
            max_turn_rate=v['max_turn_rate'],
            waypoints=flat_pairs(v['waypoints'], 'waypoints'),
            waypoint_radius=v['waypoint_radius'])
        validate_target(target)
        sonar = SonarConfig(
            detection_radius=v['detection_radius'], range_noise_std=v['range_noise_std'],
            bearing_noise_std=v['bearing_noise_std'], p_detect=v['p_detect'],
            ping_interval_steps=v['ping_interval_steps'])
        validate_sonar(sonar)
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None
    return TargetNodeConfig(target, sonar, int(v['seed']), int(v['n_vehicles']))
