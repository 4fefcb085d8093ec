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
Table 4.1 of the thesis: five Q/R weightings of the LQ tracker, one vehicle (no ROS).

Section 4.7: one vehicle tracks a target "maintaining course at a heading of zero degrees"
at the distance L = 15 m; "the initial vehicle heading error and position error was kept to
a minimum", the vehicle starts "much" slower than the target, and only the last three
weightings start at full thrust.  ``config/table4_1.yaml`` holds the set-up: the vehicle
starts on its first reference point (zero position and heading error) at 0.1 m/s, the
target at 1.5 m/s; dt = 0.1 s; the seed law with the gain computed at the first step
(``ii == 1``); reference every step by eqs (8.1)-(8.3) from the vehicle's own position.

The thesis prints four result columns; they are computed here by the thesis's definitions,
as means over the last 20 % of the run (steady state):

``X``, ``Y``
    position error of the vehicle from its reference point, ``x - x_ref``, ``y - y_ref``
    (m; negative X: behind).  With the target on heading 0 X is the along-track error.
``Range``
    "the position of the tracking AUV in relation to the target in terms of the LOS
    distance", minus the set distance L: ``|p_target - p| - L`` (m), both at the same step.
``Heading``
    ``psi - psi_ref`` (rad).

and one diagnostic column, ``range_ahead``: the same LOS range measured to the target
*one step later* than the vehicle (``|p_target(k+1) - p(k)| - L``).

What the arithmetic says
------------------------
* At steady state of the printed law the thrust holds the speed: ``-X_uu Vt^2 =
  (K[0,3] + range_gain) |X|`` (eq 5.18 with ``u = u_ref``; only the position feedback
  and the unsigned range term are left), so ``|X| = 1.62 * 1.5^2 / (K[0,3] + 5)``:
  0.6075, 0.6075, 0.3645, 0.3020, 0.2430 m, with ``K[0,3] = sqrt(q_x / r_1)`` = 1, 1,
  5, 7.071, 10.  The simulation lands on these to 1e-4 m, and on the track Range = |X|.
* The thesis's Range exceeds its |X| by 0.1498, 0.1498, 0.1500, 0.1500, 0.1500 m in the
  five trials, i.e. by one step of target motion (1.5 m/s * 0.1 s): ``range_ahead``
  reproduces exactly that offset, so the thesis measured Range against the target one
  step later than X.
* The thesis's X column itself is not a steady state of the printed law with the printed
  drag: ``(K[0,3] + 5) |X|`` gives 2.98, 2.97, 2.96, 2.83, 2.58 N for its five values,
  where 3.645 N (= 1.62 * 1.5^2) is needed to hold 1.5 m/s.  Our X is larger by 0.110,
  0.112, 0.068, 0.067, 0.071 m; that residual is not explained by anything in the printed
  equations or code.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass
import math
import sys

from auv_common.core.util import find_config, load_yaml_strict
from auv_dynamics_sim.model import load_params, RemusParams, rk4_step
from auv_lq_controller.lq import ControllerConfig, LQTracker
import numpy as np

__all__ = ['TrialResult', 'load_table41', 'run_trial', 'run_table', 'table_lines', 'main']


@dataclass(frozen=True)
class TrialResult:
    """
    Steady-state values (means over the last ``steady_fraction``) of one trial.

    Attributes
    ----------
    trial : int
    X, Y : float
        m, ``x - x_ref``, ``y - y_ref``.
    range : float
        m, LOS distance to the target minus L (same step).
    heading : float
        rad, ``psi - psi_ref``.
    range_ahead : float
        m, LOS distance to the target one step later, minus L.
    first_thrust : float
        N, the first command.
    saturated_steps : int
        Steps with the thrust at its upper limit.
    K : numpy.ndarray (2, 6)
        The gain used.
    final_state : numpy.ndarray (6,)
    thesis : dict
        The thesis's values of the trial (``X``, ``Y``, ``range``, ``heading``).

    """

    trial: int
    X: float
    Y: float
    # the thesis's Table 4.1 column "Range", a public field of the result (tests, table_lines)
    range: float  # noqa: A003
    heading: float
    range_ahead: float
    first_thrust: float
    saturated_steps: int
    K: np.ndarray
    final_state: np.ndarray
    thesis: dict


def load_table41(path=None) -> dict:
    """Load the Table 4.1 set-up (``config/table4_1.yaml`` unless ``path`` is given)."""
    p = find_config('table4_1.yaml', 'auv_lq_controller') if path is None else path
    return load_yaml_strict(p)


def run_trial(setup: dict, trial: int, params: RemusParams | None = None,
              law: str = 'seed', gain_policy: str = 'fixed',
              plant: RemusParams | None = None, **cfg_kwargs) -> TrialResult:
    """
    Run one trial of ``setup['trials']`` (1-based ``trial``) and return its steady state.

    ``params``: the controller's vehicle model (default: the seed profile, code fins);
    ``plant``: the simulated vehicle (default: the same); other keyword arguments go to
    :class:`~auv_lq_controller.lq.ControllerConfig`.
    """
    params = load_params(profile='seed', fins='code') if params is None else params
    plant = params if plant is None else plant
    entry = next(e for e in setup['trials'] if e['trial'] == trial)
    cfg = ControllerConfig.from_diag(entry['Q_diag'], entry['R_diag'], law=law,
                                     gain_policy=gain_policy, **cfg_kwargs)
    dt = float(setup['time']['dt'])
    n = int(round(float(setup['time']['duration']) / dt))
    L = float(setup['L'])
    tgt = setup['target']
    xt, yt = float(tgt['x0']), float(tgt['y0'])
    h = math.radians(float(tgt['heading_deg']))
    speed = float(tgt['speed'])
    vx, vy = speed * math.cos(h), speed * math.sin(h)
    x = np.array(setup['vehicle']['x0'], dtype=float)
    tracker = LQTracker(cfg, params)
    cols = np.empty((n, 5))
    first = None
    sat = 0
    for k in range(n):
        los = math.atan2(yt - x[4], xt - x[3])
        x_ref = np.array([speed, 0.0, 0.0, xt - L * math.cos(los), yt - L * math.sin(los),
                          los])
        tau = tracker.step(k * dt, x, x_ref)
        first = float(tau[0]) if first is None else first
        sat += int(tau[0] >= params.thrust_max - 1e-9)
        e_psi = math.remainder(float(x[5] - x_ref[5]), 2.0 * math.pi)
        cols[k, :4] = (x[3] - x_ref[3], x[4] - x_ref[4],
                       math.hypot(xt - x[3], yt - x[4]) - L, e_psi)
        cols[k, 4] = math.hypot(xt + vx * dt - x[3], yt + vy * dt - x[4]) - L
        x = rk4_step(x, tau, dt, plant, int(setup['time']['substeps']))
        xt += vx * dt
        yt += vy * dt
    tail = max(1, int(round(float(setup['steady_fraction']) * n)))
    X, Y, R, H, RA = (float(v) for v in cols[-tail:].mean(axis=0))
    return TrialResult(trial, X, Y, R, H, RA, first, sat, np.array(tracker.K), x,
                       dict(entry.get('thesis', {})))


def run_table(setup: dict | None = None, **kwargs) -> list[TrialResult]:
    """Every trial of the set-up (keyword arguments as :func:`run_trial`)."""
    setup = load_table41() if setup is None else setup
    return [run_trial(setup, e['trial'], **kwargs) for e in setup['trials']]


def table_lines(results: list[TrialResult]) -> list[str]:
    """Markdown rows: X and Range beside the thesis's, the differences, range_ahead."""
    lines = ['| trial | X thesis (m) | X here (m) | X diff (m) | Range thesis (m) | '
             'Range here (m) | Range diff (m) | Range, target one step ahead (m) | '
             'first thrust (N) |',
             '|---|---|---|---|---|---|---|---|---|']
    for r in results:
        tx, tr = r.thesis.get('X', math.nan), r.thesis.get('range', math.nan)
        lines.append(f'| {r.trial} | {tx:.4f} | {r.X:.4f} | {r.X - tx:+.4f} | {tr:.4f} | '
                     f'{r.range:.4f} | {r.range - tr:+.4f} | {r.range_ahead:.4f} | '
                     f'{r.first_thrust:.2f} |')
    return lines


def main(argv=None) -> int:
    """``python -m auv_lq_controller.table41``: print Table 4.1 beside the thesis's."""
    ap = argparse.ArgumentParser(prog='table4_1', description=main.__doc__)
    ap.add_argument('--setup', default=None, help='Table 4.1 YAML (default: shipped)')
    ap.add_argument('--law', choices=('seed', 'improved'), default='seed')
    args = ap.parse_args(argv)
    try:
        setup = load_table41(args.setup)
        policy = 'fixed' if args.law == 'seed' else 'scheduled'
        results = run_table(setup, law=args.law, gain_policy=policy)
    except (OSError, KeyError, ValueError) as exc:
        print(f'table4_1: {args.setup or "table4_1.yaml"}: {exc}', file=sys.stderr)
        return 2
    print('\n'.join(table_lines(results)))
    return 0


if __name__ == '__main__':
    sys.exit(main())
