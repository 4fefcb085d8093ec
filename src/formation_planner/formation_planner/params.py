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
Parameters of the formation planner node: specs and builder (pure, no ROS).

``/auvN/formation_planner`` flat dict (:data:`SPECS`) -> :class:`PlannerConfig`
(:func:`build`); the vehicle index is the ``index`` parameter (checked against the
namespace by the node).

Formations are flat double arrays of ``(along, cross)`` pairs in m, slot 0 first
(``[0.0, 0.0, -10.0, 10.0, -10.0, -10.0]`` = lead, port wing, starboard wing); an
empty array builds the default shape from the spacings (``search_triangle(n,
search_along, search_cross)``, ``line_abreast(n, track_spacing)``).  Headings in rad.

Lost and late vehicles: ``stale_timeout`` (t1) and ``peer_timeout`` (t2, lost), 0 = never;
``slot_policy``.  What this vehicle hears is decided by the ``acoustic_channel`` node
(``auv_acomms``), not here.  Guidance in a current: ``guidance`` (``lookahead`` |
``ilos``), ``ilos_kappa``, ``ilos_max_correction`` (:mod:`formation_planner.guidance`).
"""

from __future__ import annotations

import math

from auv_common.core.params_spec import flat_pairs, INDEX_SPEC, TIME_SPECS
from auv_common.core.params_spec import ParamSpec, validate_flat

SPECS = [
    INDEX_SPEC, *TIME_SPECS,
    ParamSpec('n_vehicles', None, 'vehicles in the roster (indices 0 .. n-1)',
              type='integer', min=1, max=999),
    ParamSpec('L', 15.0, 'lead-to-target distance (eqs 8.1-8.2)', 'm', min=0.0),
    ParamSpec('search_along', 10.0, 'default search triangle: along spacing', 'm', min=0.0),
    ParamSpec('search_cross', 10.0, 'default search triangle: cross spacing', 'm', min=0.0),
    ParamSpec('track_spacing', 10.0, 'W, default line-abreast spacing (Fig 5.2)', 'm',
              min=0.0),
    ParamSpec('search_slots', [], 'search formation: flat (along, cross) pairs, slot 0 '
              'first; [] = triangle from search_along/search_cross', 'm',
              type='double_array'),
    ParamSpec('track_slots', [], 'tracking formation: flat (along, cross) pairs, slot 0 '
              'first; [] = line abreast at track_spacing', 'm', type='double_array'),
    ParamSpec('search_heading', math.pi / 2.0, 'heading of the search', 'rad',
              min=-10.0 * math.pi, max=10.0 * math.pi),
    ParamSpec('search_speed', 1.5, 'speed of the search', 'm/s', min=0.0),
    ParamSpec('search_origin', [0.0, 0.0], "lead's search-path position at t = 0", 'm',
              length=2),
    ParamSpec('default_target_speed', 1.5, 'u_ref in track mode while the target speed is '
              'unknown', 'm/s', min=0.0),
    ParamSpec('viz_period', 10, 'steps between the formation markers on '
              'formation/markers (0 = none)', min=0),
    ParamSpec('u_max', 0.0, 'rated speed: the speed reference never exceeds it (0 = no '
              'limit)', 'm/s', min=0.0),
    ParamSpec('lookahead', 0.0, 'look-ahead distance of the heading law (eq 6.12 reading; '
              '0 = off)', 'm', min=0.0),
    ParamSpec('guidance', 'lookahead', "heading law in a current: 'lookahead' (LOS to the aim "
              "point) or 'ilos' (integral LOS, formation_planner.guidance)",
              choices=('lookahead', 'ilos')),
    ParamSpec('ilos_kappa', 0.4, 'ILOS integral gain kappa', 'm/s', min=1e-9),
    ParamSpec('ilos_max_correction', math.radians(30.0), 'bound of the ILOS heading '
              'correction atan(kappa y_int / Delta)', 'rad', min=1e-9, max=1.57),
    ParamSpec('ilos_band', 2.0, 'the ILOS integral runs only while the cross-track error is '
              'within this (0 = always)', 'm', min=0.0),
    ParamSpec('peer_timeout', 0.0, 'a peer silent for longer is lost (0 = never)', 's',
              min=0.0),
    ParamSpec('startup_grace', 0.0, 'roster vehicles never heard from are presumed alive '
              'this long after the first step', 's', min=0.0),
    ParamSpec('stale_timeout', 0.0, 'a peer silent for longer is flagged stale and '
              'extrapolated (0 = never; <= peer_timeout)', 's', min=0.0),
    ParamSpec('slot_policy', 'index', 'slot re-assignment when the alive set changes: index '
              '(thesis: slots 1, 2, ... in index order) or nearest (compact set or its '
              'mirror, least displacement)', choices=('index', 'nearest')),
    ParamSpec('estimator_method', 'finite_difference', 'target estimator',
              choices=('finite_difference', 'kalman')),
    ParamSpec('fd_baseline', 1, 'finite difference: contacts between the two positions',
              min=1),
    ParamSpec('estimator_q', 0.01, 'Kalman: white-acceleration spectral density',
              'm^2/s^3', min=0.0),
    ParamSpec('range_noise_std', 0.0, 'Kalman: sonar range noise', 'm', min=0.0),
    ParamSpec('bearing_noise_std', 0.0, 'Kalman: sonar bearing noise', 'rad', min=0.0),
    ParamSpec('min_meas_std', 0.05, 'Kalman: floor on the measurement std', 'm', min=1e-12),
    ParamSpec('init_vel_std', 3.0, 'Kalman: prior velocity std at the first contact',
              'm/s', min=1e-12),
]


def build(flat: dict, source: str = 'formation_planner'):
    """
    Flat dict -> :class:`~formation_planner.planner.PlannerConfig` (validated).

    Raises
    ------
    ValueError
        One line naming the parameter.

    """
    from formation_planner.estimator import EstimatorConfig
    from formation_planner.formation import Formation
    from formation_planner.guidance import GuidanceConfig
    from formation_planner.planner import PlannerConfig, validate_planner
    v = validate_flat(SPECS, flat, source)
    try:
        search = (Formation('search', flat_pairs(v['search_slots'], 'search_slots'))
                  if v['search_slots'] else None)
        track = (Formation('track', flat_pairs(v['track_slots'], 'track_slots'))
                 if v['track_slots'] else None)
        est = EstimatorConfig(
            method=v['estimator_method'], fd_baseline=v['fd_baseline'], q=v['estimator_q'],
            range_noise_std=v['range_noise_std'], bearing_noise_std=v['bearing_noise_std'],
            min_meas_std=v['min_meas_std'], init_vel_std=v['init_vel_std'])
        cfg = PlannerConfig(
            n_vehicles=v['n_vehicles'], L=v['L'], search_along=v['search_along'],
            search_cross=v['search_cross'], track_spacing=v['track_spacing'],
            search_formation=search, track_formation=track,
            search_heading=v['search_heading'], search_speed=v['search_speed'],
            search_origin=tuple(v['search_origin']),
            default_target_speed=v['default_target_speed'], estimator=est,
            lookahead=v['lookahead'],
            peer_timeout=v['peer_timeout'] if v['peer_timeout'] > 0.0 else math.inf,
            startup_grace=v['startup_grace'],
            stale_timeout=v['stale_timeout'] if v['stale_timeout'] > 0.0 else math.inf,
            slot_policy=v['slot_policy'],
            u_max=v['u_max'] if v['u_max'] > 0.0 else math.inf,
            guidance=GuidanceConfig(law=v['guidance'], kappa=v['ilos_kappa'],
                                    max_correction=v['ilos_max_correction'],
                                    band=v['ilos_band'] if v['ilos_band'] > 0.0 else math.inf))
        validate_planner(cfg)
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None
    if v['index'] >= v['n_vehicles']:
        raise ValueError(f'{source}: parameter index: expected an integer in '
                         f'[0, {v["n_vehicles"] - 1}] (n_vehicles), found {v["index"]}')
    return cfg
