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
From a :class:`~auv_bringup.scenario.Scenario` to node parameters and core configs.

:func:`node_flat_params` is the one place where scenario keys become the flat
parameter dicts of the nodes (``/auvN/dynamics_sim``, ``/auvN/lq_controller``,
``/auvN/formation_planner``, ``/target_sim``, ``/acoustic_channel``, ``/sim_clock``).
The node graph gets them through a ROS 2 parameter file (:func:`write_params`); the
monolithic runner passes the very same dicts through the same ``params.build`` functions
the nodes call (:func:`build_configs`), so the graph and the runner are configured
identically by construction. Pure module (no ROS imports).
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
import math
from pathlib import Path
import sys

from auv_acomms import params as acomms_params
from auv_bringup.scenario import cli_overrides, load_scenario, Scenario, ScenarioError
from auv_common.core import topics as T
from auv_common.core.params_spec import coerce_numbers, ParamSpec
from auv_common.core.util import find_config
from auv_dynamics_sim import params as dyn_params
from auv_lq_controller import params as ctrl_params
from formation_planner import params as plan_params
from formation_planner.formation import Formation, line_abreast, search_triangle
import numpy as np
from target_sim import params as tgt_params
import yaml

RECORDER = ('auv_bag', 'record')            # (package, executable) of the recorder
NODES_PER_VEHICLE = (('auv_dynamics_sim', 'dynamics_sim'),
                     ('auv_lq_controller', 'lq_controller'),
                     ('formation_planner', 'formation_planner'))


@dataclass(frozen=True)
class RunConfig:
    """Everything a run needs, built from one scenario through the nodes' builders."""

    vehicle_params: object            # RemusParams or FossenParams
    initial_states: np.ndarray        # (N, n_states): fossen appends its actuator states
    substeps: int
    controllers: tuple                # ControllerConfig per vehicle
    planners: tuple                   # PlannerConfig per vehicle
    target: object                    # TargetConfig
    sonar: object                     # SonarConfig
    seed: int
    L: float
    W: float
    track_slots: np.ndarray           # (N, 2)
    search_slots: np.ndarray          # (N, 2)
    channels: tuple = ()              # auv_acomms ChannelConfig per receiving vehicle
    failures: tuple = ()              # validated scenario failures (dicts)
    current: object = None            # CurrentConfig of the dynamics (the same for all)


def _formation(spec: dict, n: int, W: float, name: str) -> Formation:
    kind = spec['type']
    if kind == 'triangle':
        return search_triangle(n, spec['along'], spec['cross'], name=name)
    if kind == 'line_abreast':
        return line_abreast(n, W, name=name)
    return Formation(name, tuple((float(a), float(c)) for a, c in spec['slots'][:n]))


def formations(sc: Scenario) -> tuple[Formation, Formation]:
    """(search, track) formations of a scenario, sized to its number of vehicles."""
    f = sc.data['formation']
    n = sc.n_vehicles
    return (_formation(f['search'], n, float(f['W']), 'search'),
            _formation(f['track'], n, float(f['W']), 'track'))


def vehicle_params_path(sc: Scenario) -> Path:
    """Return the vehicle parameter file of a scenario (relative names: also in config/)."""
    name = sc.data['vehicle']['params_file']
    p = Path(name)
    if p.is_absolute() or p.is_file():
        return p.resolve()
    rel = sc.path.parent / name
    return rel.resolve() if rel.is_file() else find_config(name, 'auv_dynamics_sim')


def rated_speed(sc: Scenario) -> float:
    """
    Return the rated speed limit of the planners (m/s).

    ``vehicle.u_max`` of the scenario or (null) the vehicle file's ``U_max`` (Table 2.1:
    2.88 m/s).
    """
    given = sc.data['vehicle'].get('u_max')
    if given is not None:
        return float(given)
    from auv_dynamics_sim.model import load_params
    d = sc.data['vehicle']
    return float(load_params(vehicle_params_path(sc), profile=d['profile'],
                             fins=d['fins']).U_max)


def initial_states(sc: Scenario) -> np.ndarray:
    """
    Return the (N, 6) initial states: every vehicle in its search slot.

    The slots are relative to the lead's start position, on the search heading, at
    ``formation.initial_speed``.
    """
    f = sc.data['formation']
    search, _ = formations(sc)
    heading = math.radians(float(f['search_heading_deg']))
    ch, sh = math.cos(heading), math.sin(heading)
    x0 = np.zeros((sc.n_vehicles, 6))
    for i, (along, cross) in enumerate(search.slots[:sc.n_vehicles]):
        x0[i] = [float(f['initial_speed']), 0.0, 0.0,
                 float(f['lead_start'][0]) + along * ch - cross * sh,
                 float(f['lead_start'][1]) + along * sh + cross * ch, heading]
    return x0


def _flat_slots(form: Formation) -> list:
    return [float(v) for slot in form.slots for v in slot]


def current_flat(sc: Scenario) -> dict:
    """
    Return the scenario's ``current`` section as parameters of the dynamics nodes.

    The ``current_*`` parameters (SI, rad; an infinite correlation time as 0, no limits
    left out).
    """
    c = sc.data['current']
    sl, dl = c['speed_limits'], c['direction_limits_deg']
    out = {
        'current_model': c['model'], 'current_speed': float(c['speed']),
        'current_direction': math.radians(c['direction_deg']),
        'current_speed_sigma': float(c['speed_sigma']),
        'current_direction_sigma': math.radians(c['direction_sigma_deg']),
        'current_speed_tau': float(c['speed_tau_s']) if math.isfinite(c['speed_tau_s'])
        else 0.0,
        'current_direction_tau': float(c['direction_tau_s'])
        if math.isfinite(c['direction_tau_s']) else 0.0,
        'current_sample_interval': float(c['sample_interval_s']),
        'current_seed': sc.seed if c['seed'] is None else int(c['seed'])}
    # no limits: the parameter is left out (its default is []; a params file avoids empty
    # arrays, which ROS 2 YAML parameter files cannot type)
    if sl is not None:
        out['current_speed_limits'] = [float(v) for v in sl]
    if dl is not None:
        out['current_direction_limits'] = [math.radians(v) for v in dl]
    return out


def node_flat_params(sc: Scenario, mode: str = 'lockstep', rtf: float = 1.0) -> dict:
    """``{node fqn: flat parameter dict}`` for every node of the scenario's graph."""
    d = sc.data
    n = sc.n_vehicles
    f, c, s, t, e = (d['formation'], d['controller'], d['sonar'], d['target'],
                     d['estimator'])
    a, p = d['acomms'], d['peers']
    links = {
        'peer_timeout': p['lost_timeout'], 'stale_timeout': p['stale_timeout'],
        'startup_grace': p['startup_grace'], 'slot_policy': p['slot_policy']}
    water_links = {
        'enabled': a['enabled'], 'sound_speed': a['sound_speed'],
        'modem_latency': a['modem_latency'],
        'max_range': a['max_range'] if math.isfinite(a['max_range']) else 0.0,
        'loss_prob': a['loss_prob'], 'loss_range_exponent': a['loss_range_exponent'],
        'min_interval': a['min_interval'], 'max_bytes': a['max_bytes'],
        'oversize': a['oversize'], 'bit_rate': a['bit_rate'],
        'half_duplex': a['half_duplex'], 'tx_jitter': a['tx_jitter'],
        'tdma_slot': a['tdma_slot'], 'tdma_guard': a['tdma_guard']}
    search, track = formations(sc)
    x0 = initial_states(sc)
    vehicle = {'params_file': str(vehicle_params_path(sc)), 'profile': d['vehicle']['profile'],
               'fins': d['vehicle']['fins']}
    common = {'dt': sc.dt, 'mode': mode}
    u_max = rated_speed(sc)
    water = current_flat(sc)
    out: dict = {}
    for i in range(n):
        ns = f'/auv{i}'
        out[f'{ns}/dynamics_sim'] = {'index': i, **common, 'substeps': d['time']['substeps'],
                                     **vehicle, 'initial_state': x0[i].tolist(), **water}
        out[f'{ns}/lq_controller'] = {
            'index': i, **common, **vehicle, 'Q': list(c['Q_diag']), 'R': list(c['R_diag']),
            'law': c['law'], 'gain_policy': c['gain_policy'], 'sched_on': c['sched_on'],
            'sched_heading_deg': c['sched_heading_deg'], 'sched_speed': c['sched_speed'],
            'range_gain': c['range_gain'], 'uss': c['uss'], 'mask': c['mask'],
            'along_gain': c['along_gain'], 'ki': c['ki'],
            'integral_limit': c['integral_limit'],
            'position_error_max': c['position_error_max']
            if math.isfinite(c['position_error_max']) else 0.0,
            'K_printed': [float(v) for row in c['K_printed'] for v in row]}
        out[f'{ns}/formation_planner'] = {
            'index': i, **common, 'n_vehicles': n, 'L': f['L'], 'track_spacing': f['W'],
            'search_slots': _flat_slots(search), 'track_slots': _flat_slots(track),
            'search_heading': math.radians(f['search_heading_deg']),
            'search_speed': f['search_speed'], 'search_origin': list(f['lead_start']),
            'default_target_speed': f['search_speed'], 'lookahead': f['lookahead'],
            'u_max': u_max, 'guidance': f['guidance'], 'ilos_kappa': f['ilos_kappa'],
            'ilos_max_correction': math.radians(f['ilos_max_correction_deg']),
            'ilos_band': f['ilos_band'] if math.isfinite(f['ilos_band']) else 0.0,
            'estimator_method': e['method'], 'estimator_q': e['q'],
            'range_noise_std': s['range_noise_std'],
            'bearing_noise_std': math.radians(s['bearing_noise_std_deg']), **links}
    out['/target_sim'] = {
        **common, 'n_vehicles': n, 'seed': sc.seed, 'x0': t['x0'], 'y0': t['y0'],
        'heading0': math.radians(t['heading_deg']), 'speed': t['speed'], 'motion': t['mode'],
        't_turn': t['t_turn'], 'heading2': math.radians(t['heading2_deg']),
        'max_turn_rate': math.radians(t['max_turn_rate_deg']),
        'waypoints': [float(v) for p in t['waypoints'] for v in p],
        'waypoint_radius': t['acceptance_radius'],
        'detection_radius': s['detection_radius'], 'range_noise_std': s['range_noise_std'],
        'bearing_noise_std': math.radians(s['bearing_noise_std_deg']),
        'p_detect': s['p_detect'], 'ping_interval_steps': s['ping_interval']}
    out['/acoustic_channel'] = {**common, 'n_vehicles': n, 'seed': sc.seed, **water_links}
    out['/sim_clock'] = {**common, 'n_steps': sc.n_steps, 'n_vehicles': n, 'rtf': float(rtf),
                         **water}          # it publishes the dynamics' current
    specs = _specs()
    return {k: coerce_numbers(specs[k.rsplit('/', 1)[1]], v)
            for k, v in out.items()}


def _specs() -> dict[str, list[ParamSpec]]:
    return {'dynamics_sim': dyn_params.SPECS, 'lq_controller': ctrl_params.SPECS,
            'formation_planner': plan_params.SPECS, 'target_sim': tgt_params.SPECS,
            'acoustic_channel': acomms_params.SPECS,
            'sim_clock': dyn_params.CLOCK_SPECS}


def build_configs(sc: Scenario) -> RunConfig:
    """Core configurations of a scenario, through the nodes' own ``params.build``."""
    flat = node_flat_params(sc)
    n = sc.n_vehicles
    dyn = [dyn_params.build(flat[f'/auv{i}/dynamics_sim'], f'/auv{i}/dynamics_sim')
           for i in range(n)]
    params, substeps = dyn[0].params, dyn[0].substeps
    x0 = np.array([d.initial_state for d in dyn])
    ctrls = tuple(ctrl_params.build(flat[f'/auv{i}/lq_controller'], f'/auv{i}/lq_controller')
                  for i in range(n))
    plans = tuple(plan_params.build(flat[f'/auv{i}/formation_planner'],
                                    f'/auv{i}/formation_planner') for i in range(n))
    chans = (acomms_params.build(flat['/acoustic_channel'], '/acoustic_channel'),) * n
    tgt = tgt_params.build(flat['/target_sim'], '/target_sim')
    target, sonar, seed = tgt.target, tgt.sonar, tgt.seed
    current = dyn_params.build_current(flat['/auv0/dynamics_sim'], '/auv0/dynamics_sim')
    search, track = formations(sc)
    f = sc.data['formation']
    return RunConfig(
        vehicle_params=params, initial_states=x0, substeps=substeps, controllers=ctrls,
        planners=plans, target=target, sonar=sonar, seed=seed, L=float(f['L']),
        W=float(f['W']), track_slots=np.array(track.slots[:n], float),
        search_slots=np.array(search.slots[:n], float), channels=chans,
        failures=tuple(dict(x) for x in sc.data['failures']), current=current)


@dataclass(frozen=True)
class NodeEntry:
    """
    One node of the graph as the launchers start it.

    ``ros2 run <package> <executable> --ros-args -r __ns:=<namespace> -r __node:=<name>
    --params-file params.yaml``.
    """

    package: str
    executable: str
    namespace: str
    name: str

    def line(self) -> str:
        return f'{self.package} {self.executable} {self.namespace} {self.name}'


def graph_nodes(n_vehicles: int, record: bool = True) -> list[NodeEntry]:
    """
    Return the node list of the graph, in start order.

    The clock is last: it waits for the others.  ``nodes.txt``, the shell launcher and
    ``launch/formation.launch.py`` all start exactly this list.
    """
    out = [NodeEntry(pkg, exe, f'/auv{i}', exe)
           for i in range(n_vehicles) for pkg, exe in NODES_PER_VEHICLE]
    out.append(NodeEntry('target_sim', 'target_sim', '/', 'target_sim'))
    out.append(NodeEntry('auv_acomms', 'acoustic_channel', '/', 'acoustic_channel'))
    if record:
        out.append(NodeEntry(RECORDER[0], RECORDER[1], '/', 'recorder'))
    out.append(NodeEntry('auv_dynamics_sim', 'sim_clock', '/', 'sim_clock'))
    return out


def run_description(sc: Scenario, cfg: RunConfig, mode: str) -> dict:
    """
    Return the run description ``run.json``: what the analysis needs besides the messages.

    Read back by ``auv_analysis.run_info`` from the bag, which holds it as an attachment (the
    recorder attaches its ``config_files``), so the analysis needs no scenario loader.
    ``plant`` and ``current`` are the effective ``vehicle.profile`` and ``current`` section
    (after ``--plant`` / ``--current``; non-finite numbers as the strings ``'inf'``,
    ``'-inf'``); the whole resolved scenario is ``resolved_scenario.yaml`` beside it.
    """
    return {'format': 'auv_run/1', 'scenario': sc.name, 'scenario_file': str(sc.path.resolve()),
            'plant': sc.data['vehicle']['profile'], 'current': _json_safe(sc.data['current']),
            'seed': sc.seed, 'n_vehicles': sc.n_vehicles, 'dt': float(sc.dt),
            'n_steps': sc.n_steps, 'mode': mode, 'L': cfg.L, 'W': cfg.W,
            'track_slots': np.asarray(cfg.track_slots, float).tolist(),
            'search_slots': np.asarray(cfg.search_slots, float).tolist(),
            'thrust_max': float(cfg.vehicle_params.thrust_max),
            'rudder_max': float(cfg.vehicle_params.rudder_max)}


def _json_safe(value):
    """``value`` with every non-finite float as a string (``'inf'``): valid JSON."""
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_safe(v) for v in value]
    if isinstance(value, float) and not math.isfinite(value):
        return str(value)
    return value


RESOLVED_SCENARIO = 'resolved_scenario.yaml'   # the scenario as run: a loadable scenario file


def _recorder_params(sc: Scenario, out: Path, mode: str) -> dict:
    return {'ros__parameters': {
        'output': str((out / 'bag').resolve()), 'use_sim_time': True, 'seed': sc.seed,
        'config_files': [str(sc.path.resolve()), str(vehicle_params_path(sc)),
                         str((out / RESOLVED_SCENARIO).resolve()),
                         str((out / 'run.json').resolve())],
        'ready_topics': T.lockstep_topics(sc.n_vehicles),
        # lockstep: the bag must hold every step of the per-step topics (the launcher
        # waits for the recorder's 'complete' line before it stops the graph)
        'dt': float(sc.dt) if mode == 'lockstep' else 0.0,
        'complete_topics': T.per_step_topics(sc.n_vehicles),
        # zstd at its default level: a scenario 1 bag is 3.1 MB instead of 33 MB, written
        # as fast (less to write); the recorder's own default is off, as rosbag2's
        'compression': 'zstd'}}


def write_params(sc: Scenario, out: Path, mode: str = 'lockstep', rtf: float = 1.0,
                 record: bool = True) -> Path:
    """
    Write ``out/params.yaml`` (ROS 2 params file), ``out/nodes.txt`` and ``out/run.json``.

    ``nodes.txt`` has one node per line: ``<pkg> <exe> <namespace> <name>``; the launcher
    starts them in that order. ``run.json`` is the run description (:func:`run_description`),
    attached to the bag by the recorder, as is ``resolved_scenario.yaml``: the scenario as
    run (every default filled in, ``--plant`` / ``--current`` and the plant defaults
    applied; ``load_scenario`` of it gives the same run). The file is validated through
    every node's builder first, so a bad scenario fails here, before any node starts.
    """
    cfg = build_configs(sc)                # validate everything before writing
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    run = run_description(sc, cfg, mode)            # one key per line, lists inline
    (out / 'run.json').write_text(
        '{\n' + ',\n'.join(f'  {json.dumps(k)}: {json.dumps(v)}' for k, v in run.items())
        + '\n}\n')
    (out / RESOLVED_SCENARIO).write_text(
        f'# {sc.name} as run ({sc.path}); generated by make_params\n'
        + yaml.safe_dump(sc.data, sort_keys=False, default_flow_style=None, width=99))
    flat = node_flat_params(sc, mode=mode, rtf=rtf)
    doc = {k: {'ros__parameters': {**v, 'use_sim_time': True}} for k, v in flat.items()}
    if record:
        # the recorder holds every per-step topic: the clock waits for its ready, and every
        # per-step publisher for its match (observers), so it never misses t_0
        for v in doc.values():
            v['ros__parameters']['observers'] = ['/recorder']
        doc['/recorder'] = _recorder_params(sc, out, mode)
        doc['/sim_clock']['ros__parameters']['extra_ready'] = ['/recorder']
    header = (f'# ROS 2 parameters of {sc.name} ({sc.path}), {sc.n_vehicles} vehicles, '
              f'{mode}; generated by make_params\n')
    p = out / 'params.yaml'
    p.write_text(header + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None,
                                         width=99))
    lines = [e.line() for e in graph_nodes(sc.n_vehicles, record)]
    (out / 'nodes.txt').write_text('\n'.join(lines) + '\n')
    return p


def main(argv=None) -> int:
    """``make_params``: write the ROS 2 parameter file and node list of a scenario."""
    ap = argparse.ArgumentParser(
        prog='make_params',
        description='Validate a scenario and write DIR/params.yaml (ROS 2 params file) '
                    'and DIR/nodes.txt (one node per line: pkg exe namespace name).')
    ap.add_argument('scenario', nargs='?', default='scenario1',
                    help='scenario name (scenario1..3) or YAML path (default: scenario1)')
    ap.add_argument('--vehicles', type=int, default=None, help='number of vehicles')
    ap.add_argument('--duration', type=float, default=None, help='sim duration (s)')
    ap.add_argument('--mode', choices=('lockstep', 'realtime'), default='lockstep')
    ap.add_argument('--rtf', type=float, default=1.0, help='real-time factor (realtime)')
    ap.add_argument('--out', required=True, help='output folder')
    ap.add_argument('--no-record', action='store_true', help='no recorder node')
    ap.add_argument('--plant', default=None, metavar='seed|coupled|fossen',
                    help='vehicle dynamics (cli_overrides)')
    ap.add_argument('--current', default=None, metavar='SPEED,DIRECTION_DEG',
                    help='constant ocean current (cli_overrides)')
    args = ap.parse_args(argv)
    try:
        if args.vehicles is not None and args.vehicles < 1:
            raise ScenarioError(f'--vehicles: expected an integer >= 1, found {args.vehicles}')
        if args.rtf <= 0:
            raise ScenarioError(f'--rtf: expected a positive number, found {args.rtf}')
        over = cli_overrides(plant=args.plant, current=args.current)
        sc = load_scenario(args.scenario, n_vehicles=args.vehicles, duration=args.duration,
                           overrides=over)
        write_params(sc, Path(args.out), mode=args.mode, rtf=args.rtf,
                     record=not args.no_record)
    except (ScenarioError, ValueError, FileNotFoundError) as exc:
        print(f'make_params: {exc}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
