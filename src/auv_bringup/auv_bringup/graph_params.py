"""From a :class:`~auv_bringup.scenario.Scenario` to the core configuration objects.

:func:`build_configs` is the one place where scenario keys become model, controller,
planner, target and sonar configurations. The monolithic runner calls it directly; the
node graph gets the same values through a ROS 2 parameter file (:func:`write_params`),
so the two run on identical numbers. Pure module (no ROS imports).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auv_bringup.scenario import Scenario
from auv_dynamics_sim.model import RemusParams, load_params
from auv_dynamics_sim.util import find_config
from auv_lq_controller.lq import ControllerConfig
from formation_planner.estimator import EstimatorConfig
from formation_planner.formation import Formation, line_abreast, search_triangle
from formation_planner.planner import PlannerConfig
from target_sim.motion import TargetConfig
from target_sim.sonar import SonarConfig


@dataclass(frozen=True)
class RunConfig:
    """Everything a run needs, built from one scenario."""

    vehicle_params: RemusParams
    params_file: Path
    initial_states: np.ndarray        # (N, 6)
    substeps: int
    controllers: tuple                # ControllerConfig per vehicle
    planners: tuple                   # PlannerConfig per vehicle
    target: TargetConfig
    sonar: SonarConfig
    seed: int
    L: float
    W: float
    track_slots: np.ndarray           # (N, 2)
    search_slots: np.ndarray          # (N, 2)


def _formation(spec: dict, n: int, W: float, name: str) -> Formation:
    kind = spec['type']
    if kind == 'triangle':
        return search_triangle(n, spec['along'], spec['cross'], name=name)
    if kind == 'line_abreast':
        return line_abreast(n, W, name=name)
    return Formation(name, tuple((float(a), float(c)) for a, c in spec['slots'][:n]))


def vehicle_params_path(sc: Scenario) -> Path:
    """The vehicle parameter file of a scenario (relative names are looked up in config/)."""
    name = sc.data['vehicle']['params_file']
    p = Path(name)
    if p.is_absolute() or p.is_file():
        return p
    rel = sc.path.parent / name
    return rel if rel.is_file() else find_config(name)


def build_configs(sc: Scenario) -> RunConfig:
    """Core configurations of every node of a scenario (raises ValueError on bad values)."""
    d = sc.data
    n = sc.n_vehicles
    f = d['formation']
    ppath = vehicle_params_path(sc)
    params = load_params(ppath, profile=d['vehicle']['profile'], fins=d['vehicle']['fins'])
    c = d['controller']
    ctrl = ControllerConfig.from_diag(
        [float(v) for v in c['Q_diag']], [float(v) for v in c['R_diag']],
        law=c['law'], gain_policy=c['gain_policy'],
        sched_heading_deg=float(c['sched_heading_deg']), sched_speed=float(c['sched_speed']),
        range_gain=float(c['range_gain']))
    search = _formation(f['search'], n, float(f['W']), 'search')
    track = _formation(f['track'], n, float(f['W']), 'track')
    s = d['sonar']
    t = d['target']
    heading = math.radians(float(f['search_heading_deg']))
    est = EstimatorConfig(range_noise_std=float(s['range_noise_std']),
                          bearing_noise_std=math.radians(float(s['bearing_noise_std_deg'])))
    planner = PlannerConfig(
        n_vehicles=n, L=float(f['L']), track_spacing=float(f['W']),
        search_formation=search, track_formation=track, search_heading=heading,
        search_speed=float(f['search_speed']),
        search_origin=(float(f['lead_start'][0]), float(f['lead_start'][1])),
        default_target_speed=float(f['search_speed']), estimator=est,
        lookahead=float(f['lookahead']))
    target = TargetConfig(
        x0=float(t['x0']), y0=float(t['y0']), heading0=math.radians(float(t['heading_deg'])),
        speed=float(t['speed']), mode=t['mode'], t_turn=float(t['t_turn']),
        heading2=math.radians(float(t['heading2_deg'])),
        max_turn_rate=math.radians(float(t['max_turn_rate_deg'])),
        waypoints=tuple((float(a), float(b)) for a, b in t['waypoints']),
        waypoint_radius=float(t['acceptance_radius']))
    sonar = SonarConfig(
        detection_radius=float(s['detection_radius']),
        range_noise_std=float(s['range_noise_std']),
        bearing_noise_std=math.radians(float(s['bearing_noise_std_deg'])),
        p_detect=float(s['p_detect']), ping_interval_steps=int(s['ping_interval']))
    # initial states: every vehicle in its search slot relative to the lead's start,
    # on the search heading, at the initial speed
    x0 = np.zeros((n, 6))
    ch, sh = math.cos(heading), math.sin(heading)
    for i, (along, cross) in enumerate(search.slots[:n]):
        x0[i] = [float(f['initial_speed']), 0.0, 0.0,
                 f['lead_start'][0] + along * ch - cross * sh,
                 f['lead_start'][1] + along * sh + cross * ch, heading]
    return RunConfig(
        vehicle_params=params, params_file=ppath, initial_states=x0,
        substeps=int(d['time']['substeps']), controllers=tuple([ctrl] * n),
        planners=tuple([planner] * n), target=target, sonar=sonar, seed=sc.seed,
        L=float(f['L']), W=float(f['W']), track_slots=np.array(track.slots[:n], float),
        search_slots=np.array(search.slots[:n], float))
