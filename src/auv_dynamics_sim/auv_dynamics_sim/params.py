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

from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_common.core.params_spec import (INDEX_SPEC, MODES, TIME_SPECS, ParamSpec,
                                         validate_flat)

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
                   'state at t = 0: [u m/s, v m/s, r rad/s, X m, Y m, psi rad]', length=6),
         ParamSpec('publish_tf', True, 'publish map -> auvN/base_link on /tf every step')]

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


@dataclass(frozen=True, eq=False)
class DynamicsConfig:
    """What a dynamics node (and the runner, per vehicle) is built from.

    Attributes
    ----------
    params : RemusParams
        The vehicle model.
    initial_state : numpy.ndarray (6,)
        ``[u, v, r, X, Y, psi]`` at t = 0 (read-only).
    dt : float
        s, step.
    substeps : int
        RK4 sub-steps per step.
    """

    params: Any
    initial_state: np.ndarray
    dt: float
    substeps: int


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


def build(flat: dict, source: str = 'dynamics_sim') -> DynamicsConfig:
    """Flat dict -> :class:`DynamicsConfig`.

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
    return DynamicsConfig(params, x0, float(v['dt']), int(v['substeps']))


def build_clock(flat: dict, source: str = 'sim_clock') -> ClockConfig:
    """Flat dict -> validated :class:`ClockConfig`."""
    v = validate_flat(CLOCK_SPECS, flat, source)
    return ClockConfig(**{k: (tuple(val) if isinstance(val, (list, tuple)) else val)
                          for k, val in v.items()})
