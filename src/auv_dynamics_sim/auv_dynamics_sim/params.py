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
    params_file      string  ''      vehicle parameter YAML ('' = shipped remus100.yaml)
    profile          string  seed | coupled
    fins             string  code | table
    initial_state    double[6]      [u m/s, v m/s, r rad/s, X m, Y m, psi rad] at t = 0

``/sim_clock`` (:data:`CLOCK_SPECS`)::

    dt, n_steps, n_vehicles, mode, rtf, start_timeout, barrier_timeout, vehicle_timeout,
    extra_ready,
    progress_period, linger
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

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
    ParamSpec('params_file', '', "vehicle parameter YAML (RemusParams keys); '' = the "
              'shipped config/remus100.yaml'),
    ParamSpec('profile', 'seed', "dynamics profile: 'seed' (auvProc.m arithmetic) or "
              "'coupled' (full mass matrix, eqs 5.18-5.20)", choices=('seed', 'coupled')),
    ParamSpec('fins', 'code', "fin coefficients: 'code' (rho c_Lalpha S_fin) or 'table' "
              '(Table 2.4)', choices=('code', 'table')),
]

SPECS = [INDEX_SPEC, *TIME_SPECS,
         ParamSpec('substeps', 1, 'RK4 sub-steps per step (auvProc.m ii)', min=1, max=1000),
         *VEHICLE_SPECS,
         ParamSpec('initial_state', [0.0] * 6,
                   'state at t = 0: [u m/s, v m/s, r rad/s, X m, Y m, psi rad]', length=6)]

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
    """RemusParams from the ``params_file``, ``profile`` and ``fins`` keys of a flat dict."""
    from auv_dynamics_sim.model import load_params
    path = flat.get('params_file') or None
    try:
        return load_params(path, profile=flat.get('profile', 'seed'),
                           fins=flat.get('fins', 'code'))
    except FileNotFoundError as exc:
        raise ValueError(f'parameter params_file: expected an existing file, found '
                         f'{path!r} ({exc.strerror or exc})') from None


def build(flat: dict, source: str = 'dynamics_sim'):
    """Flat dict -> ``(RemusParams, initial_state (6,), dt, substeps)``.

    ``flat`` is validated against :data:`SPECS` first (defaults filled in).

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
    x0 = np.array(v['initial_state'], dtype=float)
    x0.setflags(write=False)
    return params, x0, float(v['dt']), int(v['substeps'])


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
