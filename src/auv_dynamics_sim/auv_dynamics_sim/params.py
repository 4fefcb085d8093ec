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
Parameters of the dynamics and sim-clock nodes: specs and builders (pure, no ROS).

Flat parameter dicts (one node's ``ros__parameters``) -> core objects.  The node reads
its ROS parameters into such a dict and calls :func:`build`; the monolithic runner and
the params-file generator (``auv_bringup.scenario``) use the same specs and builders,
so the graph and the runner are configured identically by construction.

Conventions of every flat dict: SI units and radians (no ``_deg`` keys unless the core
itself takes degrees), arrays as flat double arrays, ``index`` = vehicle number N of
the namespace ``/auvN``.

``/auvN/dynamics_sim`` (:data:`SPECS`)::

    index            int, required   vehicle number (namespace /auvN)
    dt               double  0.1 s   step (scenario time.dt)
    mode             string  lockstep | realtime
    wait_for_consumers bool  true    start-up: readers matched by name (every graph node)
    observers        string[] []     start-up: readers outside the graph matched on every
                                     per-step topic too (the recorder)
    substeps         int     1       RK4 sub-steps per step
    params_file      string  ''      vehicle parameter YAML ('' = shipped remus100.yaml, or
                                     remus100_fossen.yaml for the fossen profile)
    profile          string  seed | coupled | fossen
    fins             string  code | table
    initial_state    double[6]      [u m/s, v m/s, r rad/s, X m, Y m, psi rad] at t = 0
                                     (fossen: actuator states of a steady run appended)
    current_*        the ocean current (:data:`CURRENT_SPECS`, :func:`build_current`)

``/sim_clock`` (:data:`CLOCK_SPECS`)::

    dt, n_steps, n_vehicles, mode, rtf, start_timeout, barrier_timeout, vehicle_timeout,
    extra_ready, observers,
    progress_period, linger
    current_*        the ocean current it publishes on /ocean/current (the dynamics' own)
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any

from auv_common.core.params_spec import (
    INDEX_SPEC, MODES, OBSERVERS_SPEC, ParamSpec, TIME_SPECS, TRUST_SPEC, validate_flat)
from auv_dynamics_sim.current import MODELS as CURRENT_MODELS
import numpy as np

VEHICLE_SPECS = [
    ParamSpec('params_file', '', 'vehicle parameter YAML (RemusParams keys; FossenParams keys '
              "for the fossen profile); '' = the shipped config/remus100.yaml "
              '(config/remus100_fossen.yaml)'),
    ParamSpec('profile', 'seed', "dynamics profile: 'seed' (auvProc.m arithmetic), "
              "'coupled' (full mass matrix, eqs 5.18-5.20) or 'fossen' (Fossen's REMUS 100, "
              'horizontal plane, 8 states)', choices=('seed', 'coupled', 'fossen')),
    ParamSpec('fins', 'code', "fin coefficients: 'code' (rho c_Lalpha S_fin) or 'table' "
              '(Table 2.4)', choices=('code', 'table')),
]

# the ocean current the dynamics apply (auv_dynamics_sim.current; map frame, held per step)
CURRENT_SPECS = [
    ParamSpec('current_model', 'constant', "ocean current: 'constant' or 'random_walk' "
              '(bounded Gauss-Markov speed and direction, MSS oceanCurrents)',
              choices=CURRENT_MODELS),
    ParamSpec('current_speed', 0.0, 'current speed (random walk: mean and initial value)',
              'm/s', min=0.0, max=100.0),
    ParamSpec('current_direction', 0.0, 'direction the water moves toward, counter-clockwise '
              'from map x (random walk: mean and initial value)', 'rad',
              min=-10.0 * math.pi, max=10.0 * math.pi),
    ParamSpec('current_speed_sigma', 0.0, 'random walk: diffusion coefficient of the speed',
              '(m/s)/sqrt(s)', min=0.0),
    ParamSpec('current_direction_sigma', 0.0, 'random walk: diffusion coefficient of the '
              'direction', 'rad/sqrt(s)', min=0.0),
    ParamSpec('current_speed_tau', 100.0, 'random walk: correlation time of the speed '
              '(0 = none: an undamped walk)', 's', min=0.0),
    ParamSpec('current_direction_tau', 200.0, 'random walk: correlation time of the '
              'direction (0 = none)', 's', min=0.0),
    ParamSpec('current_speed_limits', [], 'random walk: [min, max] of the speed ([] = '
              '[0, unlimited])', 'm/s', type='double_array', length=(0, 2)),
    ParamSpec('current_direction_limits', [], 'random walk: [min, max] of the direction '
              '([] = unbounded)', 'rad', type='double_array', length=(0, 2)),
    ParamSpec('current_sample_interval', 1.0, 'random walk: sample interval (linear in '
              'between)', 's', min=1e-6),
    ParamSpec('current_seed', 0, 'random walk: seed of its counter-based generator', min=0),
]

SPECS = [INDEX_SPEC, *TIME_SPECS,
         ParamSpec('substeps', 1, 'RK4 sub-steps per step (auvProc.m ii)', min=1, max=1000),
         *VEHICLE_SPECS,
         ParamSpec('initial_state', [0.0] * 6,
                   'state at t = 0: [u m/s, v m/s, r rad/s, X m, Y m, psi rad]', length=6),
         ParamSpec('publish_tf', True, 'publish map -> auvN/base_link on /tf every step'),
         *CURRENT_SPECS]

CLOCK_SPECS = [
    ParamSpec('dt', 0.1, 'fixed step of /clock, t_k = k dt', 's', min=1e-6, max=10.0),
    ParamSpec('n_steps', 600, 'number of steps k = 0 .. n_steps-1 (duration / dt)', min=1),
    ParamSpec('n_vehicles', 3, 'vehicles /auv0 .. /auv{n-1} (3 nodes each + target_sim '
              'must report ready)', min=1, max=999),
    ParamSpec('mode', 'lockstep', 'lockstep: t_{k+1} after every /auvN/cmd stamped t_k; '
              'realtime: t advances by dt every dt/rtf wall seconds', choices=MODES),
    ParamSpec('rtf', 1.0, 'real-time factor of the realtime mode (sim s per wall s)',
              min=1e-3, max=1e4),
    ParamSpec('start_timeout', 60.0, 'wall time to wait for every node on /sim/ready',
              's', min=0.1),
    ParamSpec('barrier_timeout', 10.0, 'wall time a lockstep step may wait for a /auvN/cmd '
              'before the run is stopped with an error', 's', min=0.1),
    ParamSpec('vehicle_timeout', 3.0, 'lockstep: wall time the barrier waits for one '
              'vehicle before declaring it down (it leaves the live set on /sim/alive; '
              'its messages rejoin it); 0 = never (a missing vehicle stops the run after '
              'barrier_timeout)', 's', min=0.0),
    ParamSpec('extra_ready', [], 'further node names (fqn) that must report on /sim/ready '
              "before t_0 (e.g. '/recorder')", type='string_array'),
    ParamSpec('progress_period', 2.0, 'wall time between progress lines on stdout', 's',
              min=0.05),
    ParamSpec('linger', 0.5, 'wall time the clock stays up after publishing done', 's',
              min=0.0, max=86400.0),
    *CURRENT_SPECS,
    TRUST_SPEC,
    OBSERVERS_SPEC,
]
_CURRENT_NAMES = frozenset(s.name for s in CURRENT_SPECS)


def vehicle_params(flat: dict):
    """
    Load the RemusParams (FossenParams for the fossen profile) of a flat dict.

    From its ``params_file``, ``profile`` and ``fins`` keys.
    """
    from auv_dynamics_sim.model import load_params
    path = flat.get('params_file') or None
    try:
        return load_params(path, profile=flat.get('profile', 'seed'),
                           fins=flat.get('fins', 'code'))
    except FileNotFoundError as exc:
        raise ValueError(f'parameter params_file: expected an existing file, found '
                         f'{path!r} ({exc.strerror or exc})') from None


@dataclass(frozen=True, eq=False)
class DynamicsConfig:
    """
    What a dynamics node (and the runner, per vehicle) is built from.

    Attributes
    ----------
    params : RemusParams
        The vehicle model.
    initial_state : numpy.ndarray (params.n_states,)
        ``[u, v, r, X, Y, psi]`` at t = 0 (read-only), the fossen profile's actuator
        states appended.
    dt : float
        s, step.
    substeps : int
        RK4 sub-steps per step.
    current : CurrentConfig or None
        The ocean current the node applies (:func:`build_current`; None: not built).

    """

    params: Any
    initial_state: np.ndarray
    dt: float
    substeps: int
    current: Any = None


@dataclass(frozen=True)
class ClockConfig:
    """The sim clock's settings (every :data:`CLOCK_SPECS` key, validated)."""

    dt: float
    n_steps: int
    n_vehicles: int
    mode: str
    rtf: float
    start_timeout: float
    barrier_timeout: float
    vehicle_timeout: float
    extra_ready: tuple
    progress_period: float
    linger: float
    wait_for_consumers: bool = True
    current: Any = None               # CurrentConfig published on /ocean/current
    trusted_publishers: tuple = ()
    observers: tuple = ()


def build(flat: dict, source: str = 'dynamics_sim') -> DynamicsConfig:
    """
    Flat dict -> :class:`DynamicsConfig`.

    ``flat`` is validated against :data:`SPECS` first (defaults filled in).  The initial
    state is ``initial_state`` extended to ``params.n_states`` by
    :func:`auv_dynamics_sim.model.full_state` (fossen: rudder 0, the shaft at the rpm of a
    steady run; the thesis profiles: unchanged, 6 states).

    Raises
    ------
    ValueError
        One line naming the parameter (see :func:`validate_flat`), or the vehicle file.

    """
    v = validate_flat(SPECS, flat, source)
    try:
        params = vehicle_params(v)
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None
    from auv_dynamics_sim.model import full_state
    x0 = full_state(np.array(v['initial_state'], dtype=float), params)
    x0.setflags(write=False)
    return DynamicsConfig(params, x0, float(v['dt']), int(v['substeps']),
                          current=build_current(v, source))


def build_current(flat: dict, source: str = 'dynamics_sim'):
    """
    Flat dict -> the :class:`~auv_dynamics_sim.current.CurrentConfig` the node applies.

    Zero correlation times mean none (``math.inf``), empty limits none.  ``dt`` is the
    node's step.  Only ``dt`` and the ``current_*`` keys are read, so the sim clock's
    parameters (:data:`CLOCK_SPECS`) build the same field as a dynamics node's.

    Raises
    ------
    ValueError
        One line naming the parameter.

    """
    from auv_dynamics_sim.current import CurrentConfig, validate_current
    keys = _CURRENT_NAMES | {'dt'}
    v = validate_flat([s for s in SPECS if s.name in keys],
                      {k: val for k, val in flat.items() if k in keys}, source)
    try:
        return validate_current(CurrentConfig(
            model=v['current_model'], speed=v['current_speed'],
            direction=v['current_direction'], speed_sigma=v['current_speed_sigma'],
            direction_sigma=v['current_direction_sigma'],
            speed_tau=v['current_speed_tau'] or math.inf,
            direction_tau=v['current_direction_tau'] or math.inf,
            speed_limits=tuple(v['current_speed_limits']) or None,
            direction_limits=tuple(v['current_direction_limits']) or None,
            sample_interval=v['current_sample_interval'], seed=v['current_seed'],
            dt=v['dt']))
    except ValueError as exc:
        raise ValueError(f'{source}: {exc}') from None


def build_clock(flat: dict, source: str = 'sim_clock') -> ClockConfig:
    """Flat dict -> validated :class:`ClockConfig`."""
    v = validate_flat(CLOCK_SPECS, flat, source)
    return ClockConfig(**{k: (tuple(val) if isinstance(val, (list, tuple)) else val)
                          for k, val in v.items() if k not in _CURRENT_NAMES},
                       current=build_current(v, source))
