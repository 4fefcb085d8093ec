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
Monolithic runner: one process, no ROS, the same core functions as the node graph.

It is the reference the node graph must reproduce (docs/INTERFACES.md, "Step
semantics") and the speed ceiling the graph is compared against.  For every step k:
sonar from the current states, planners with what they heard of the others at step k-1,
controllers, then one RK4 step of every vehicle and of the target.

What planner i hears goes through its receiver's
:class:`~auv_acomms.channel.AcousticChannel` (scenario ``acomms``; disabled = perfect
links: exactly the step k-1 packets, as without a channel), as the ``acoustic_channel``
node does it: every vehicle's packet of step k-1 (an
:class:`~auv_common.core.acoustic.Packet`, with ``wire`` the bytes the planner node
publishes, decoded) goes to every receiver's ``deliver`` at step k with the receiver's
position at ``t_k``; what it delivers updates the receiver's newest packet of each sender,
which is what the planner gets as ``peers``.  Scenario
``failures``: from ``t`` a vehicle's planner and controller stop (it publishes nothing,
so nobody hears it; its hull drifts with zero thrust and rudder, or its state freezes,
``motion``), until ``rejoin``, when its planner restarts fresh (new planner and an empty
receiver: no estimate, search mode until it hears a peer in track mode) and its
controller resumes with the gain it had.  (A *fresh* seed tracker would linearise once,
at the first state it sees -- a drifting, spinning hull -- and with that fixed gain the
vehicle does not recover; a restarted controller node needs the straight-line point or
the scheduled policy.)  Per step the
runner records who is alive, the lead as seen by the lowest-index alive vehicle (LEAD,
used by the metrics) and by every vehicle, the slot offset each vehicle steers to, each
planner's target estimate and its 1-sigma uncertainty, and at the end the link counters.

The water: the scenario's ``current`` (:class:`auv_dynamics_sim.current.CurrentField`)
gives the same ``(Vx, Vy)`` to every vehicle's dynamics at step k, held over the step
(also to a drifting, failed vehicle); it is recorded as ``Histories.current`` (n, 2).  The
target is not in the water model: its track is over ground (the thesis's target motion is
a track over ground, and a surface or underwater target navigating by GPS or DVL bottom
lock holds it in a current too).  The plant: a profile with actuator states (fossen,
``params.n_states = 8``) is integrated with its full state; the planners, controllers and
histories see its first six entries ``[u, v, r, X, Y, psi]``, as the node graph's odometry
carries them.

Usage::

    run_scenario [scenario1|path.yaml] [--vehicles N] [--duration S] [--out DIR]
                 [--plant seed|coupled|fossen] [--current SPEED,DIRECTION_DEG]

writes ``DIR/histories.npz`` (time histories), ``DIR/histories.csv`` and
``DIR/metrics.json``, and prints the metrics summary.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import json
from pathlib import Path
import sys
import time

from auv_analysis.metrics import compute_metrics, Histories, summary_lines
from auv_analysis.metrics import json_default as _json_default
from auv_bringup.scenario import cli_overrides, load_scenario, Scenario, ScenarioError
import numpy as np


@dataclass
class RunResult:
    """Histories of a run plus the final states and run statistics."""

    scenario: Scenario
    histories: Histories
    x_final: np.ndarray          # (N, n_states) state at t_n (fossen: 8 states)
    n_relin: np.ndarray          # (N,) number of gain computations per vehicle
    gains: list                  # per vehicle: list of (t, K (2x6), x_lin (6,))
    events: list                 # (t, index, text)
    wall_time_s: float
    leads: np.ndarray | None = None        # (n, N) lead as seen by each planner, -1 = down
    target_est: np.ndarray | None = None   # (n, N, 2) each planner's target estimate (NaN)
    target_std: np.ndarray | None = None   # (n, N) its 1-sigma position std, m (NaN)
    links: dict | None = None              # {'j->i': counters} of the acoustic channel
    slot_offset: np.ndarray | None = None  # (n, N, 2) (along, cross) slot each steers to

    @property
    def real_time_factor(self) -> float:
        sim = self.histories.t[-1] + self.scenario.dt
        return float(sim / self.wall_time_s) if self.wall_time_s > 0 else float('inf')


class _Run:
    """
    The state of one monolithic run.

    The core objects of every vehicle, the target, the acoustic channels, and the
    histories being filled (one row per step).
    """

    def __init__(self, sc: Scenario, wire: bool):
        from auv_bringup.graph_params import build_configs
        from auv_dynamics_sim.current import CurrentField
        from auv_lq_controller.lq import LQTracker
        from auv_acomms.channel import AcousticChannel
        from formation_planner.conversions import PacketCodec
        from formation_planner.planner import FormationPlanner
        from target_sim.motion import TargetModel
        from target_sim.sonar import SonarModel
        self.sc = sc
        self.cfg = cfg = build_configs(sc)
        self.n_veh = nv = sc.n_vehicles
        self.n = n = sc.n_steps
        self.dt = sc.dt
        self.x = [np.array(x0, dtype=float) for x0 in cfg.initial_states]
        self.wide = cfg.vehicle_params.n_states > 6      # actuator states after the six
        self.water = CurrentField(cfg.current)
        self.cur = None                                  # (Vx, Vy) of this step, or None
        self.target = TargetModel(cfg.target)
        self.sonar = SonarModel(cfg.sonar, cfg.seed)
        self.new_planner = lambda i: FormationPlanner(cfg.planners[i], i)
        self.planners = [self.new_planner(i) for i in range(nv)]
        self.trackers = [LQTracker(cfg.controllers[i], cfg.vehicle_params) for i in range(nv)]
        self.channels = [AcousticChannel(cfg.channels[i], i) for i in range(nv)]
        self.known: list[dict] = [{} for _ in range(nv)]   # receiver -> {sender: PeerMessage}
        self.codec = PacketCodec(sc.dt)
        self.dt_ns = self.codec.stamps.dt_ns
        self.T = np.zeros(n)
        self.X = np.zeros((n, nv, 6))
        self.TAU = np.zeros((n, nv, 2))
        self.XREF = np.zeros((n, nv, 6))
        self.TGT = np.zeros((n, 4))
        self.MODE = np.zeros((n, nv), dtype=np.int8)
        self.LEAD = np.zeros(n, dtype=np.int16)
        self.LEADS = np.full((n, nv), -1, dtype=np.int16)
        self.ALIVE = np.ones((n, nv), dtype=bool)
        self.SLOT = np.zeros((n, nv, 2))
        self.TEST = np.full((n, nv, 2), np.nan)
        self.TSTD = np.full((n, nv), np.nan)
        self.CUR = np.zeros((n, 2))
        self.gains = [[] for _ in range(nv)]
        self.events = []
        self.heard: dict = {}
        self.W = None
        if wire:
            from formation_planner.conversions import GraphWire
            self.W = GraphWire(sc.dt)

    def step(self, k: int) -> None:
        """Step k: sonar, planners, controllers for every vehicle, then the integration."""
        t = k * self.dt
        xt, yt, psit, vt = self.target.state
        self.T[k] = t
        self.TGT[k] = (xt, yt, psit, vt)
        self.cur = None if self.water.cfg.still else self.water.current_at(k)
        if self.cur is not None:
            self.CUR[k] = self.cur
        sent = {}
        for i in range(self.n_veh):
            if self._vehicle_up(k, t, i):
                sent[i] = self._vehicle_step(k, t, i, xt, yt)
        up = np.nonzero(self.ALIVE[k])[0]
        self.LEAD[k] = self.LEADS[k, up[0]] if len(up) else (self.LEAD[k - 1] if k else 0)
        self._integrate(k, t)
        # what the channel gets at step k+1: each packet as it leaves the wire, once
        ns, pc = k * self.dt_ns, self.codec
        if self.W:
            from auv_common.core.acoustic import decode_packet
            self.heard = {j: decode_packet(pc.encode(ns, m)) for j, m in sent.items()}
        else:
            self.heard = {j: pc.packet(ns, m) for j, m in sent.items()}

    def _vehicle_up(self, k: int, t: float, i: int) -> bool:
        """
        Tell whether vehicle i is up at step k.

        A down one keeps its last row; a vehicle back from a failure restarts its planner
        and receiver.
        """
        up = _failure_of(self.cfg.failures, i, t) is None
        self.ALIVE[k, i] = up
        if not up:
            if k == 0 or self.ALIVE[k - 1, i]:
                self.events.append((t, i, 'vehicle down: planner and controller stopped'))
            xi = self._six(i)
            self.X[k, i] = xi
            self.XREF[k, i] = self.XREF[k - 1, i] if k else xi
            self.MODE[k, i] = self.MODE[k - 1, i] if k else 0
            self.SLOT[k, i] = self.SLOT[k - 1, i] if k else 0.0
        elif k > 0 and not self.ALIVE[k - 1, i]:
            self.planners[i] = self.new_planner(i)
            self.channels[i].reset()
            self.known[i] = {}
            self.events.append((t, i, 'vehicle back: planner restarted, controller resumed'))
        return up

    def _vehicle_step(self, k: int, t: float, i: int, xt: float, yt: float):
        """Sonar, planner and controller of vehicle i (what its nodes do at step k)."""
        W = self.W
        xi = self._six(i)
        xw = W.state(xi) if W else xi           # /auvN/odom as the nodes decode it
        contacts = self.sonar.measure(k, t, i, xw[3], xw[4], xw[5], xt, yt)
        if W:
            contacts = W.contacts(contacts, t)      # /auvN/sonar/contacts
        known = self.known[i]
        new = self.channels[i].deliver(k, t, (xw[3], xw[4]), self.heard)
        if new:
            known = dict(known)
            for p in new:
                known[p.sender] = self.codec.peer(p)
            self.known[i] = known = {j: known[j] for j in sorted(known)}
        peers = known
        out = self.planners[i].step(t, xw, contacts, peers)
        tr = self.trackers[i]
        tau = tr.step(t, xw, W.reference(out.x_ref) if W else out.x_ref)
        if tr.last_relinearized:
            self.gains[i].append((t, np.array(tr.K), np.array(tr.x_lin)))
        self.events += [(t, i, e) for e in out.events]
        self._record(k, i, xi, tau, out)
        return out.broadcast

    def _six(self, i: int) -> np.ndarray:
        """
        Return ``[u, v, r, X, Y, psi]`` of vehicle i.

        A plant with actuator states: its first six entries, as the graph's odometry
        carries them.
        """
        return self.x[i][:6] if self.wide else self.x[i]

    def _record(self, k: int, i: int, xi, tau, out) -> None:
        self.X[k, i] = xi
        self.TAU[k, i] = tau
        self.XREF[k, i] = out.x_ref
        self.MODE[k, i] = 1 if out.mode == 'track' else 0
        self.LEADS[k, i] = out.lead_index
        self.SLOT[k, i] = out.slot_offset
        if out.target is not None:
            self.TEST[k, i] = (out.target.x, out.target.y)
            std = out.target.position_std
            if std is not None:
                self.TSTD[k, i] = std

    def _integrate(self, k: int, t: float) -> None:
        from auv_dynamics_sim.model import rk4_step
        params, sub = self.cfg.vehicle_params, self.cfg.substeps
        for i in range(self.n_veh):
            if self.ALIVE[k, i]:
                self.x[i] = rk4_step(self.x[i], self.TAU[k, i], self.dt, params, sub,
                                     current=self.cur)
            elif _failure_of(self.cfg.failures, i, t)['motion'] == 'drift':
                self.x[i] = rk4_step(self.x[i], _ZERO_TAU, self.dt, params, sub,
                                     current=self.cur)
        self.target.step(self.dt)

    def result(self, wall: float) -> RunResult:
        cfg = self.cfg
        links = {}
        for ch in self.channels:
            links.update(ch.counters())
        h = Histories(t=self.T, x=self.X, tau=self.TAU, x_ref=self.XREF, target=self.TGT,
                      mode=self.MODE, lead=self.LEAD, L=cfg.L, W=cfg.W,
                      thrust_max=cfg.vehicle_params.thrust_max,
                      rudder_max=cfg.vehicle_params.rudder_max, track_slots=cfg.track_slots,
                      alive=self.ALIVE, slot_offset=self.SLOT, current=self.CUR)
        return RunResult(scenario=self.sc, histories=h, x_final=np.array(self.x),
                         n_relin=np.array([tr.n_relin for tr in self.trackers]),
                         gains=self.gains, events=self.events, wall_time_s=wall,
                         leads=self.LEADS, target_est=self.TEST, target_std=self.TSTD,
                         links=links, slot_offset=self.SLOT)


_ZERO_TAU = np.zeros(2)


def run(sc: Scenario, progress: bool = False, wire: bool = True) -> RunResult:
    """
    Run a scenario with the core modules only. Deterministic for a given scenario.

    Parameters
    ----------
    sc : Scenario
        The scenario to run.
    progress : bool
        Print a progress line (sim time, real-time factor) every 2 s to stderr.
    wire : bool
        Round every value the node graph sends over a topic exactly as its message codecs
        do (:class:`formation_planner.conversions.GraphWire`: headings as quaternions,
        contacts as base_link points, the acoustic packet layout). The closed loop
        amplifies a last-bit difference at the first contact to ~0.4 m over scenario 1,
        so this is what makes the graph match the runner to 1e-6 m. False: feed the core
        the unrounded floats.

    """
    r = _Run(sc, wire)
    wall0 = time.perf_counter()
    last_print = wall0
    for k in range(r.n):
        r.step(k)
        if progress and time.perf_counter() - last_print > 2.0:
            last_print = time.perf_counter()
            t = (k + 1) * r.dt
            print(f'[run_scenario] t = {t:7.1f} / {r.n * r.dt:.1f} s  '
                  f'({100.0 * (k + 1) / r.n:5.1f} %)  real-time factor '
                  f'{t / (last_print - wall0):7.1f}', file=sys.stderr, flush=True)
    return r.result(time.perf_counter() - wall0)


def _failure_of(failures, i: int, t: float):
    """Return the failure of vehicle ``i`` in force at time ``t`` (s), or None."""
    for f in failures:
        if f['vehicle'] == i and f['t'] <= t + 1e-9 and (
                f['rejoin'] is None or t + 1e-9 < f['rejoin']):
            return f
    return None


def save(result: RunResult, out: Path) -> dict:
    """Write histories.npz, histories.csv and metrics.json into ``out``; return metrics."""
    out.mkdir(parents=True, exist_ok=True)
    h = result.histories
    extra = {}
    for name, arr in (('alive', h.alive), ('slot_offset', result.slot_offset),
                      ('leads', result.leads), ('target_est', result.target_est),
                      ('target_std', result.target_std), ('current', h.current)):
        if arr is not None:
            extra[name] = arr
    np.savez_compressed(out / 'histories.npz', t=h.t, x=h.x, tau=h.tau, x_ref=h.x_ref,
                        target=h.target, mode=h.mode, lead=h.lead, x_final=result.x_final,
                        L=h.L, W=h.W, track_slots=h.track_slots, thrust_max=h.thrust_max,
                        rudder_max=h.rudder_max, **extra)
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
    m = compute_metrics(h, links=result.links)
    m['scenario'] = result.scenario.name
    m['plant'] = result.scenario.data['vehicle']['profile']
    m['monolithic_real_time_factor'] = result.real_time_factor
    m['gain_computations'] = [int(c) for c in result.n_relin]
    m['first_gain'] = [g[0][1].tolist() if g else None for g in result.gains]
    (out / 'metrics.json').write_text(json.dumps(m, indent=2, default=_json_default))
    return m


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(prog='run_scenario', description=__doc__.split('\n')[0])
    ap.add_argument('scenario', nargs='?', default='scenario1',
                    help='scenario name (scenario1..3) or YAML path (default: scenario1)')
    ap.add_argument('--vehicles', type=int, default=None, help='number of vehicles')
    ap.add_argument('--duration', type=float, default=None, help='sim duration (s)')
    ap.add_argument('--out', default=None,
                    help='output folder (default: runs/<scenario>-runner-<time>)')
    ap.add_argument('--plant', default=None, metavar='seed|coupled|fossen',
                    help='vehicle dynamics (vehicle.profile); a plant other than the '
                         "scenario's brings its own controller and guidance defaults")
    ap.add_argument('--current', default=None, metavar='SPEED,DIRECTION_DEG',
                    help='constant ocean current: speed m/s, direction deg the water moves '
                         'toward (map frame, counter-clockwise from x)')
    args = ap.parse_args(argv)
    try:
        if args.vehicles is not None and args.vehicles < 1:
            raise ScenarioError(f'--vehicles: expected an integer >= 1, found {args.vehicles}')
        over = cli_overrides(plant=args.plant, current=args.current)
        sc = load_scenario(args.scenario, n_vehicles=args.vehicles, duration=args.duration,
                           overrides=over)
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
