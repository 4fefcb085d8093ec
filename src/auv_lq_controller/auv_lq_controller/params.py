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
Parameters of the LQ controller node: specs and builder (pure, no ROS).

``/auvN/lq_controller`` flat dict (:data:`SPECS`) -> :class:`ControllerConfig`
(:func:`build`) and, for the plant limits and the linearisation, the vehicle's
:class:`~auv_dynamics_sim.model.RemusParams` (:func:`build_vehicle`; same keys
``params_file``/``profile``/``fins`` as the dynamics node).

Matrices: ``Q`` is either its 6 diagonal entries or all 36 entries row-major; ``R`` its
2 diagonal entries or all 4 row-major (a generator writes the diagonals for diagonal
weights).  ``mask`` is ``'auto'`` (the core's None: masked iff the gain policy is fixed),
``'true'`` or ``'false'`` -- ROS parameters have no None.
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from auv_common.core.params_spec import INDEX_SPEC, ParamSpec, TIME_SPECS, validate_flat
from auv_dynamics_sim.params import vehicle_params, VEHICLE_SPECS
from auv_lq_controller.lq import PRINTED_K
import numpy as np

SPECS = [
    INDEX_SPEC, *TIME_SPECS, *VEHICLE_SPECS,
    ParamSpec('Q', [0.0, 0.0, 0.0, 500.0, 500.0, 1500.0],
              'state weight (eq 7.26): 6 diagonal entries or 36 row-major', length=(6, 36),
              min=-1e12, max=1e12),
    ParamSpec('R', [5.0, 500.0], 'input weight (eq 7.27): 2 diagonal entries or 4 '
              'row-major', length=(2, 4), min=-1e12, max=1e12),
    ParamSpec('law', 'seed', "control law: 'seed' (auvControl.m) or 'improved'",
              choices=('seed', 'improved')),
    ParamSpec('gain_policy', 'fixed', "'printed' (the K of section 4.8, parameter "
              "K_printed), 'fixed' (linearise once at the first step) or 'scheduled' "
              '(re-linearise past the thresholds)', choices=('printed', 'fixed', 'scheduled')),
    ParamSpec('K_printed', [v for row in PRINTED_K for v in row],
              'gain of the printed policy, 12 entries row-major (section 4.8)', length=(12,),
              min=-1e12, max=1e12),
    ParamSpec('sched_on', 'reference', 'operating point of the scheduled policy: '
              "'reference' (u_ref, psi_ref), 'state' (u, psi) or 'mixed' (u, psi_ref)",
              choices=('reference', 'state', 'mixed')),
    ParamSpec('sched_heading_deg', 10.0, 'heading change that triggers a new gain', 'deg',
              min=0.0),
    ParamSpec('sched_speed', 0.25, 'speed change that triggers a new gain', 'm/s', min=0.0),
    ParamSpec('lin_speed_min', 0.1, 'floor on the linearisation speed', 'm/s', min=0.0),
    ParamSpec('range_gain', 5.0, 'seed law range-error gain (auvControl.m: 5)', 'N/m',
              min=0.0),
    ParamSpec('uss', 0.0, 'seed law thrust feed-forward (auvControl.m: 0)', 'N'),
    ParamSpec('mask', 'auto', "zero K(2,3:5) (eq 7.23): 'auto' = iff gain_policy fixed",
              choices=('auto', 'true', 'false')),
    ParamSpec('along_gain', 5.0, 'improved law signed along-track gain', 'N/m', min=0.0),
    ParamSpec('ki', 0.5, 'improved law integral gain on the along-track error', 'N/(m s)',
              min=0.0),
    ParamSpec('integral_limit', 5.0, 'anti-windup clamp on the integral thrust', 'N',
              min=0.0),
    ParamSpec('position_error_max', 0.0, 'bound on the position error the law sees (0 = '
              'none)', 'm', min=0.0),
]


def _matrix(values, n: int, name: str) -> np.ndarray:
    a = np.asarray(values, dtype=float)
    if a.size == n:
        return np.diag(a)
    if a.size == n * n:
        return a.reshape(n, n)
    raise ValueError(f'parameter {name}: expected {n} or {n * n} values, found {a.size}')


def build(flat: dict, source: str = 'lq_controller'):
    """
    Flat dict -> :class:`~auv_lq_controller.lq.ControllerConfig` (validated).

    Raises
    ------
    ValueError
        One line naming the parameter.

    """
    from auv_lq_controller.lq import ControllerConfig
    v = validate_flat(SPECS, flat, source)
    mask = {'auto': None, 'true': True, 'false': False}[v['mask']]
    try:
        return ControllerConfig(
            Q=_matrix(v['Q'], 6, 'Q'), R=_matrix(v['R'], 2, 'R'), law=v['law'],
            gain_policy=v['gain_policy'], sched_on=v['sched_on'],
            sched_heading_deg=v['sched_heading_deg'], sched_speed=v['sched_speed'],
            lin_speed_min=v['lin_speed_min'], range_gain=v['range_gain'], uss=v['uss'],
            mask=mask, along_gain=v['along_gain'], ki=v['ki'],
            integral_limit=v['integral_limit'],
            position_error_max=(v['position_error_max'] if v['position_error_max'] > 0.0
                                else math.inf),
            K_printed=np.asarray(v['K_printed'], dtype=float).reshape(2, 6))
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None


@dataclass(frozen=True, eq=False)
class ControllerNodeConfig:
    """What a controller node is built from: the tracker's config and its vehicle model."""

    controller: Any
    vehicle: Any


def build_node(flat: dict, source: str = 'lq_controller') -> ControllerNodeConfig:
    """Flat dict -> :class:`ControllerNodeConfig` (validated)."""
    return ControllerNodeConfig(build(flat, source), build_vehicle(flat, source))


def build_vehicle(flat: dict, source: str = 'lq_controller'):
    """Flat dict -> the vehicle's RemusParams (keys params_file, profile, fins)."""
    v = validate_flat(SPECS, flat, source)
    try:
        return vehicle_params(v)
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None
