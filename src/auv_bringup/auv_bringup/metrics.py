"""Run metrics, computed the same way from a runner result and from a recorded bag.

Input is a :class:`Histories` record of time-aligned arrays (one row per step). The
monolithic runner fills it directly; the bag analyser fills it from ``/auvN/odom``,
``/auvN/cmd``, ``/auvN/reference``, ``/auvN/mode`` and ``/target/odom`` matched by stamp.
Pure module (numpy only).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

SETTLE_TOL = 1.0          # m, range error band for the settling time
STEADY_FRACTION = 0.2     # last 20 % of the run is "steady state"


@dataclass
class Histories:
    """Time histories of a run, all aligned on the step times ``t``.

    Attributes
    ----------
    t : (n,) s, step times t_k.
    x : (n, N, 6) vehicle states [u, v, r, X, Y, psi] at t_k.
    tau : (n, N, 2) commands [thrust N, rudder rad] computed at t_k.
    x_ref : (n, N, 6) references at t_k.
    target : (n, 4) target [X, Y, psi, speed] at t_k.
    mode : (n, N) int, 0 = search, 1 = track.
    lead : (n,) int, index of the lead at t_k.
    L, W : desired lead range (m) and tracking spacing (m).
    thrust_max, rudder_max : actuator limits (N, rad).
    track_slots : (N, 2) (along, cross) track slot per vehicle index (for neighbours).
    """

    t: np.ndarray
    x: np.ndarray
    tau: np.ndarray
    x_ref: np.ndarray
    target: np.ndarray
    mode: np.ndarray
    lead: np.ndarray
    L: float
    W: float
    thrust_max: float = 19.845
    rudder_max: float = float(np.radians(15.0))
    track_slots: np.ndarray | None = None
    extra: dict = field(default_factory=dict)

    @property
    def n_vehicles(self) -> int:
        return int(self.x.shape[1])


def _steady(values: np.ndarray, t: np.ndarray, t_start: float) -> float:
    """Mean of ``values`` over the last STEADY_FRACTION of [t_start, t_end]."""
    if len(t) == 0:
        return float('nan')
    t0 = t_start + (1.0 - STEADY_FRACTION) * (t[-1] - t_start)
    sel = t >= t0
    if not np.any(sel):
        sel = slice(-1, None)
    return float(np.nanmean(values[sel]))


def settling_time(err: np.ndarray, t: np.ndarray, t_start: float,
                  tol: float = SETTLE_TOL) -> float:
    """Time after ``t_start`` from which ``|err| <= tol`` holds to the end (s); NaN if never."""
    after = t >= t_start
    if not np.any(after):
        return float('nan')
    e = np.abs(err[after])
    ta = t[after]
    outside = np.nonzero(e > tol)[0]
    if len(outside) == 0:
        return 0.0
    last = outside[-1]
    if last == len(e) - 1:
        return float('nan')
    return float(ta[last + 1] - t_start)


def neighbour_pairs(track_slots: np.ndarray) -> list[tuple[int, int]]:
    """Pairs of vehicle indices that are neighbours in the line-abreast tracking formation.

    Vehicles are sorted by their cross-track slot offset; consecutive ones are neighbours.
    """
    order = np.argsort(track_slots[:, 1], kind='stable')
    return [(int(order[i]), int(order[i + 1])) for i in range(len(order) - 1)]


def compute_metrics(h: Histories) -> dict:
    """Metrics of a run (plain dict, JSON-ready).

    Per vehicle: steady-state range error to its reference (eq 6.11), settling time of that
    error after the mode switch, control effort (integral of thrust, N s, and of rudder^2,
    rad^2 s), fraction of steps at an actuator limit. Group: mode switch time, lead range to
    the target vs L, neighbour spacing vs W.
    """
    t = np.asarray(h.t, float)
    n = h.n_vehicles
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    pos = h.x[:, :, 3:5]
    ref = h.x_ref[:, :, 3:5]
    range_err = np.linalg.norm(pos - ref, axis=2)                     # (n, N)
    tracking = np.any(h.mode == 1, axis=1)
    switch_time = float(t[np.argmax(tracking)]) if np.any(tracking) else None
    t_start = switch_time if switch_time is not None else float(t[0])

    vehicles = []
    for i in range(n):
        thrust = h.tau[:, i, 0]
        rudder = h.tau[:, i, 1]
        sat = ((thrust <= 1e-9) | (thrust >= h.thrust_max - 1e-9)
               | (np.abs(rudder) >= h.rudder_max - 1e-9))
        mode_i = h.mode[:, i]
        sw = np.nonzero(mode_i == 1)[0]
        vehicles.append({
            'index': i,
            'range_error_steady_m': _steady(range_err[:, i], t, t_start),
            'range_error_final_m': float(range_err[-1, i]),
            'range_error_max_after_switch_m': float(np.max(range_err[t >= t_start, i])),
            'settling_time_s': settling_time(range_err[:, i], t, t_start),
            'thrust_integral_Ns': float(np.sum(thrust) * dt),
            'rudder_sq_integral_rad2s': float(np.sum(rudder ** 2) * dt),
            'saturated_fraction': float(np.mean(sat)),
            'mode_switch_time_s': float(t[sw[0]]) if len(sw) else None,
            'final_speed_mps': float(h.x[-1, i, 0]),
        })

    lead_idx = h.lead.astype(int)
    lead_pos = pos[np.arange(len(t)), lead_idx]
    lead_range = np.linalg.norm(h.target[:, 0:2] - lead_pos, axis=1)
    lead_dev = lead_range - h.L

    spacing = {}
    if h.track_slots is not None and n > 1:
        for a, b in neighbour_pairs(np.asarray(h.track_slots)):
            d = np.linalg.norm(pos[:, a] - pos[:, b], axis=1)
            spacing[f'{a}-{b}'] = {
                'steady_m': _steady(d, t, t_start),
                'steady_error_m': _steady(d - h.W, t, t_start),
                'final_m': float(d[-1]),
            }
    return {
        'n_vehicles': n,
        'duration_s': float(t[-1] - t[0]) if len(t) else 0.0,
        'dt_s': dt,
        'L_m': h.L,
        'W_m': h.W,
        'mode_switch_time_s': switch_time,
        'all_tracking_at_end': bool(np.all(h.mode[-1] == 1)),
        'lead_index_final': int(lead_idx[-1]),
        'lead_range_steady_m': _steady(lead_range, t, t_start),
        'lead_range_error_steady_m': _steady(lead_dev, t, t_start),
        'lead_range_final_m': float(lead_range[-1]),
        'lead_range_settling_time_s': settling_time(lead_dev, t, t_start),
        'spacing': spacing,
        'vehicles': vehicles,
    }


def summary_lines(m: dict) -> list[str]:
    """A short human-readable summary of :func:`compute_metrics` output."""
    sw = m['mode_switch_time_s']
    lines = [
        f'vehicles {m["n_vehicles"]}, {m["duration_s"]:.1f} s, mode switch at '
        + (f'{sw:.1f} s' if sw is not None else 'never (no detection)'),
        f'lead range to target {m["lead_range_steady_m"]:.3f} m (L = {m["L_m"]:g} m, '
        f'steady error {m["lead_range_error_steady_m"]:+.3f} m)',
    ]
    for k, s in m['spacing'].items():
        lines.append(f'spacing {k}: {s["steady_m"]:.3f} m (W = {m["W_m"]:g} m, '
                     f'error {s["steady_error_m"]:+.3f} m)')
    for v in m['vehicles']:
        st = v['settling_time_s']
        lines.append(
            f'auv{v["index"]}: range error {v["range_error_steady_m"]:.3f} m, settles '
            + (f'{st:.1f} s' if st == st else 'never') + ' after switch, '
            f'saturated {100 * v["saturated_fraction"]:.1f} %, thrust integral '
            f'{v["thrust_integral_Ns"]:.0f} N s')
    return lines
