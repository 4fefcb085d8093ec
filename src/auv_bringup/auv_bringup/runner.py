"""Monolithic runner: one process, no ROS, the same core functions as the node graph.

It is the reference the node graph must reproduce (docs/INTERFACES.md, "Step
semantics") and the speed ceiling the graph is compared against.  For every step k:
sonar from the current states, planners with what they heard of the others at step k-1,
controllers, then one RK4 step of every vehicle and of the target.

Usage::

    run_scenario [scenario1|path.yaml] [--vehicles N] [--duration S] [--out DIR]

writes ``DIR/histories.npz`` (time histories), ``DIR/histories.csv`` and
``DIR/metrics.json``, and prints the metrics summary.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from auv_bringup.metrics import Histories, compute_metrics, summary_lines
from auv_bringup.scenario import ScenarioError, Scenario, load_scenario


@dataclass
class RunResult:
    """Histories of a run plus the final states and run statistics."""

    scenario: Scenario
    histories: Histories
    x_final: np.ndarray          # (N, 6) state at t_n
    n_relin: np.ndarray          # (N,) number of gain computations per vehicle
    gains: list                  # per vehicle: list of (t, K (2x6), x_lin (6,))
    events: list                 # (t, index, text)
    wall_time_s: float

    @property
    def real_time_factor(self) -> float:
        sim = self.histories.t[-1] + self.scenario.dt
        return float(sim / self.wall_time_s) if self.wall_time_s > 0 else float('inf')


def run(sc: Scenario, progress: bool = False) -> RunResult:
    """Run a scenario with the core modules only. Deterministic for a given scenario."""
    from auv_bringup.graph_params import build_configs
    from auv_dynamics_sim.model import rk4_step
    from auv_lq_controller.lq import LQTracker
    from formation_planner.planner import FormationPlanner
    from target_sim.motion import TargetModel
    from target_sim.sonar import SonarModel

    cfg = build_configs(sc)
    n_veh = sc.n_vehicles
    n = sc.n_steps
    dt = sc.dt
    params = cfg.vehicle_params
    x = [np.array(x0, dtype=float) for x0 in cfg.initial_states]
    target = TargetModel(cfg.target)
    sonar = SonarModel(cfg.sonar, cfg.seed)
    planners = [FormationPlanner(cfg.planners[i], i) for i in range(n_veh)]
    trackers = [LQTracker(cfg.controllers[i], params) for i in range(n_veh)]

    T = np.zeros(n)
    X = np.zeros((n, n_veh, 6))
    TAU = np.zeros((n, n_veh, 2))
    XREF = np.zeros((n, n_veh, 6))
    TGT = np.zeros((n, 4))
    MODE = np.zeros((n, n_veh), dtype=np.int8)
    LEAD = np.zeros(n, dtype=np.int16)
    gains = [[] for _ in range(n_veh)]
    events = []
    heard: dict = {}
    wall0 = time.perf_counter()
    last_print = wall0
    for k in range(n):
        t = k * dt
        xt, yt, psit, vt = target.state
        T[k] = t
        TGT[k] = (xt, yt, psit, vt)
        sent = {}
        for i in range(n_veh):
            xi = x[i]
            contacts = sonar.measure(k, t, i, xi[3], xi[4], xi[5], xt, yt)
            peers = {j: m for j, m in heard.items() if j != i}
            out = planners[i].step(t, xi, contacts, peers)
            sent[i] = out.broadcast
            tau = trackers[i].step(t, xi, out.x_ref)
            if trackers[i].last_relinearized:
                gains[i].append((t, np.array(trackers[i].K), np.array(trackers[i].x_lin)))
            for e in out.events:
                events.append((t, i, e))
            X[k, i] = xi
            TAU[k, i] = tau
            XREF[k, i] = out.x_ref
            MODE[k, i] = 1 if out.mode == 'track' else 0
            if i == 0:
                LEAD[k] = out.lead_index
        for i in range(n_veh):
            x[i] = rk4_step(x[i], TAU[k, i], dt, params, cfg.substeps)
        target.step(dt)
        heard = sent
        if progress and time.perf_counter() - last_print > 2.0:
            last_print = time.perf_counter()
            rtf = (t + dt) / (last_print - wall0)
            print(f'[run_scenario] t = {t + dt:7.1f} / {n * dt:.1f} s  '
                  f'({100.0 * (k + 1) / n:5.1f} %)  real-time factor {rtf:7.1f}',
                  file=sys.stderr, flush=True)
    wall = time.perf_counter() - wall0
    h = Histories(t=T, x=X, tau=TAU, x_ref=XREF, target=TGT, mode=MODE, lead=LEAD,
                  L=cfg.L, W=cfg.W, thrust_max=params.thrust_max,
                  rudder_max=params.rudder_max, track_slots=cfg.track_slots)
    return RunResult(scenario=sc, histories=h, x_final=np.array(x),
                     n_relin=np.array([tr.n_relin for tr in trackers]), gains=gains,
                     events=events, wall_time_s=wall)


def save(result: RunResult, out: Path) -> dict:
    """Write histories.npz, histories.csv and metrics.json into ``out``; return metrics."""
    out.mkdir(parents=True, exist_ok=True)
    h = result.histories
    np.savez_compressed(out / 'histories.npz', t=h.t, x=h.x, tau=h.tau, x_ref=h.x_ref,
                        target=h.target, mode=h.mode, lead=h.lead, x_final=result.x_final,
                        L=h.L, W=h.W, track_slots=h.track_slots)
    n_veh = h.n_vehicles
    cols = ['t', 'target_X', 'target_Y', 'target_psi', 'target_speed']
    for i in range(n_veh):
        cols += [f'auv{i}_{c}' for c in ('u', 'v', 'r', 'X', 'Y', 'psi', 'thrust', 'rudder',
                                         'X_ref', 'Y_ref', 'psi_ref', 'u_ref', 'mode')]
    rows = [h.t[:, None], h.target]
    for i in range(n_veh):
        rows += [h.x[:, i], h.tau[:, i], h.x_ref[:, i, [3, 4, 5, 0]], h.mode[:, i, None]]
    np.savetxt(out / 'histories.csv', np.hstack(rows), delimiter=',', header=','.join(cols),
               comments='', fmt='%.10g')
    m = compute_metrics(h)
    m['scenario'] = result.scenario.name
    m['monolithic_real_time_factor'] = result.real_time_factor
    m['gain_computations'] = [int(c) for c in result.n_relin]
    m['first_gain'] = [g[0][1].tolist() if g else None for g in result.gains]
    (out / 'metrics.json').write_text(json.dumps(m, indent=2, default=_json_default))
    return m


def _json_default(o):
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='run_scenario', description=__doc__.split('\n')[0])
    ap.add_argument('scenario', nargs='?', default='scenario1',
                    help='scenario name (scenario1..3) or YAML path (default: scenario1)')
    ap.add_argument('--vehicles', type=int, default=None, help='number of vehicles')
    ap.add_argument('--duration', type=float, default=None, help='sim duration (s)')
    ap.add_argument('--out', default=None,
                    help='output folder (default: runs/<scenario>-runner-<time>)')
    args = ap.parse_args(argv)
    try:
        if args.vehicles is not None and args.vehicles < 1:
            raise ScenarioError(f'--vehicles: expected an integer >= 1, found {args.vehicles}')
        sc = load_scenario(args.scenario, n_vehicles=args.vehicles, duration=args.duration)
        out = Path(args.out) if args.out else Path('runs') / (
            f'{sc.name}-runner-{time.strftime("%Y%m%d-%H%M%S")}')
        print(f'[run_scenario] {sc.name}: {sc.n_vehicles} vehicles, {sc.n_steps} steps of '
              f'{sc.dt:g} s', file=sys.stderr)
        result = run(sc, progress=True)
        m = save(result, out)
    except ValueError as exc:
        print(f'run_scenario: {exc}', file=sys.stderr)
        return 2
    for line in summary_lines(m):
        print(line)
    print(f'real-time factor {result.real_time_factor:.0f} (monolithic, one process)')
    print(f'wrote {out}/histories.npz, histories.csv, metrics.json')
    return 0


if __name__ == '__main__':
    sys.exit(main())
