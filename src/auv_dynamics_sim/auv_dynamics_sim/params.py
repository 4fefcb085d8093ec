"""Parameters of the dynamics and sim-clock nodes: specs and builders (pure, no ROS).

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
    extra_ready,
    progress_period, linger
"""

from __future__ import annotations

import math
from typing import Sequence

import numpy as np

from auv_dynamics_sim.current import MODELS as CURRENT_MODELS
from auv_dynamics_sim.params_spec import ParamSpec, validate_flat

MODES = ('lockstep', 'realtime')

# ---------------------------------------------------------------------------------------
# pieces shared by the nodes of every package

INDEX_SPEC = ParamSpec('index', None, 'vehicle index N (the node runs in namespace /auvN)',
                       type='integer', min=0, max=999)
TIME_SPECS = [
    ParamSpec('dt', 0.1, 'fixed step t_k = k dt (scenario time.dt)', 's', min=1e-6,
              max=10.0),
    ParamSpec('mode', 'lockstep', 'time mode: lockstep (input-complete barrier) or '
              'realtime (clock paced by the wall clock, inputs held)', choices=MODES),
    ParamSpec('wait_for_consumers', True, 'start-up: wait until the graph nodes that read '
              'this node\'s lockstep outputs are matched, by name; false: any matched reader '
              'will do (a node run on its own, fed by the player)'),
]
VEHICLE_SPECS = [
    ParamSpec('params_file', '', "vehicle parameter YAML (RemusParams keys; FossenParams keys "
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
              min=0.0, max=60.0),
]


def vehicle_params(flat: dict):
    """RemusParams (FossenParams for the fossen profile) from the ``params_file``,
    ``profile`` and ``fins`` keys of a flat dict."""
    from auv_dynamics_sim.model import load_params
    path = flat.get('params_file') or None
    try:
        return load_params(path, profile=flat.get('profile', 'seed'),
                           fins=flat.get('fins', 'code'))
    except FileNotFoundError as exc:
        raise ValueError(f'parameter params_file: expected an existing file, found '
                         f'{path!r} ({exc.strerror or exc})') from None


def build(flat: dict, source: str = 'dynamics_sim'):
    """Flat dict -> ``(params, initial_state (n_states,), dt, substeps)``.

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
    return params, x0, float(v['dt']), int(v['substeps'])


def build_current(flat: dict, source: str = 'dynamics_sim'):
    """Flat dict -> the :class:`~auv_dynamics_sim.current.CurrentConfig` the node applies.

    Zero correlation times mean none (``math.inf``), empty limits none.  ``dt`` is the
    node's step.

    Raises
    ------
    ValueError
        One line naming the parameter.
    """
    from auv_dynamics_sim.current import CurrentConfig, validate_current
    v = validate_flat(SPECS, flat, source)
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


def build_clock(flat: dict, source: str = 'sim_clock') -> dict:
    """Flat dict -> validated clock settings (a dict with every :data:`CLOCK_SPECS` key)."""
    return validate_flat(CLOCK_SPECS, flat, source)


def flat_pairs(values: Sequence[float], name: str) -> tuple:
    """Flat ``[a0, b0, a1, b1, ...]`` -> ``((a0, b0), (a1, b1), ...)``.

    Raises ValueError naming ``name`` when the length is odd.
    """
    vals = [float(v) for v in values]
    if len(vals) % 2:
        raise ValueError(f'parameter {name}: expected an even number of values (pairs), '
                         f'found {len(vals)}')
    return tuple((vals[i], vals[i + 1]) for i in range(0, len(vals), 2))


def coerce_numbers(specs: Sequence[ParamSpec], flat: dict) -> dict:
    """For generators of params files: ints -> floats where the spec is a double (array).

    YAML ``2`` for a double parameter would be rejected by rclpy (and by
    :func:`validate_flat`); a generator calls this before writing.  Other values are
    left alone (a string stays a string and fails validation later).
    """
    by_name = {s.name: s for s in specs}
    out = dict(flat)
    for k, val in flat.items():
        s = by_name.get(k)
        if s is None:
            continue
        if s.type == 'double' and isinstance(val, int) and not isinstance(val, bool):
            out[k] = float(val)
        elif s.type == 'double_array' and isinstance(val, (list, tuple)) and all(
                isinstance(e, (int, float)) and not isinstance(e, bool) for e in val):
            out[k] = [float(e) for e in val]
        elif hasattr(val, 'tolist'):
            out[k] = val.tolist()
    return out
