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
Run metrics, computed the same way from a runner result and from a recorded bag.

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
    """
    Time histories of a run, all aligned on the step times ``t``.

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
    alive : (n, N) bool or None, vehicle up (publishing, controlled) at t_k; None = all.
    slot_offset : (n, N, 2) or None, (along, cross) slot offset (m) each vehicle steers to
        at t_k (the runner records it; in track mode the track slot, possibly re-assigned
        after a loss).  None: ``track_slots`` by index, valid while every vehicle is up.
    current : (n, 2) or None, ocean current (Vx, Vy) m/s in the map frame applied over
        step k (zeros: still water; None: not recorded).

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
    alive: np.ndarray | None = None
    slot_offset: np.ndarray | None = None
    current: np.ndarray | None = None

    @property
    def n_vehicles(self) -> int:
        return int(self.x.shape[1])


def _steady(values: np.ndarray, t: np.ndarray, t_start: float) -> float:
    """Mean of ``values`` over the last STEADY_FRACTION of [t_start, t_end]."""
    if len(t) == 0:
        return float('nan')
    sel = _window(t, t_start)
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


def target_frame(h: Histories) -> tuple[np.ndarray, np.ndarray]:
    """
    Every vehicle's position in the target's frame: ``(along, cross)``, each (n, N), m.

    Origin at the target, x along the target's heading, y to port (the frame of Fig 5.2):
    ``along = (p - p_t) . (cos psi_t, sin psi_t)``, ``cross = (p - p_t) . (-sin psi_t,
    cos psi_t)``.  The thesis's formation is the lead at ``(-L, 0)`` -- on the target's
    track, L behind it -- and each wing at ``(-L + along_k, cross_k)`` of its slot k.
    """
    d = h.x[:, :, 3:5] - h.target[:, None, 0:2]
    c = np.cos(h.target[:, 2])[:, None]
    s = np.sin(h.target[:, 2])[:, None]
    return c * d[..., 0] + s * d[..., 1], -s * d[..., 0] + c * d[..., 1]


def formation_errors(h: Histories) -> tuple[np.ndarray, np.ndarray]:
    """
    Along- and cross-track error of every vehicle from its slot, target frame, (n, N) m.

    ``e = (along, cross) - (-L + slot_along, slot_cross)``, with the slot each vehicle
    steers to (``h.slot_offset`` where recorded, else ``h.track_slots`` by index).  Only
    defined in track mode, for a vehicle that is up (and, without ``slot_offset``, while
    every vehicle is up: the index slots no longer hold after a loss); NaN elsewhere.
    The lead's errors are its along offset + L and its cross-track offset.
    """
    along, cross = target_frame(h)
    n_t, n = along.shape
    nan = np.full((n_t, n), np.nan)
    if h.slot_offset is not None:
        slots = np.asarray(h.slot_offset, float)
        valid = h.mode == 1
    elif h.track_slots is not None:
        slots = np.broadcast_to(np.asarray(h.track_slots, float)[None], (n_t, n, 2))
        valid = (h.mode == 1) & (np.ones((n_t, n), bool) if h.alive is None
                                 else np.all(h.alive, axis=1)[:, None])
    else:
        return nan, nan
    if h.alive is not None:
        valid = valid & np.asarray(h.alive, bool)
    ea = np.where(valid, along - (slots[..., 0] - h.L), np.nan)
    ec = np.where(valid, cross - slots[..., 1], np.nan)
    return ea, ec


def rudder_sign_flips(rudder: np.ndarray, rudder_max: float) -> int:
    """
    Count the saturated rudder sign flips.

    How often the rudder, between samples at a limit, goes from one limit to the other
    (bang-bang chatter counts one per flip; a full turn one way then the other counts one).
    """
    sat = np.abs(rudder) >= rudder_max - 1e-9
    sgn = np.sign(rudder[sat])
    return int(np.count_nonzero(sgn[1:] != sgn[:-1]))


def _window(t: np.ndarray, t_start: float) -> np.ndarray:
    """Boolean mask of the steady window: the last STEADY_FRACTION of [t_start, t_end]."""
    if len(t) == 0:
        return np.zeros(0, bool)
    return t >= t_start + (1.0 - STEADY_FRACTION) * (t[-1] - t_start)


def _nan_stat(fn, values: np.ndarray) -> float:
    v = values[np.isfinite(values)]
    return float(fn(v)) if len(v) else float('nan')


def target_frame_metrics(h: Histories, t: np.ndarray, t_start: float,
                         tol: float = SETTLE_TOL) -> dict:
    """
    Return the formation in the target's frame (:func:`formation_errors`), JSON-ready.

    Per vehicle: its slot, the mean and the largest ``|e|`` of the along and cross errors
    over the steady window (last 20 % after the switch), the final values and the
    settling time of ``hypot(e_along, e_cross)`` into ``tol``.  ``lead``: the lead's
    offsets from the target, along (vs ``-L``) and cross-track (vs 0).
    """
    ea, ec = formation_errors(h)
    win = _window(t, t_start)
    slots = (np.asarray(h.track_slots, float) if h.track_slots is not None
             else np.zeros((h.n_vehicles, 2)))
    vehicles = []
    for i in range(h.n_vehicles):
        a, c = ea[:, i], ec[:, i]
        norm = np.hypot(a, c)
        ok = np.isfinite(norm)
        vehicles.append({
            'index': i,
            'slot_m': [float(v) for v in slots[i]],
            'along_error_steady_m': _nan_stat(np.mean, a[win]),
            'cross_error_steady_m': _nan_stat(np.mean, c[win]),
            'along_error_max_steady_m': _nan_stat(np.max, np.abs(a[win])),
            'cross_error_max_steady_m': _nan_stat(np.max, np.abs(c[win])),
            'along_error_final_m': float(a[-1]) if len(a) else float('nan'),
            'cross_error_final_m': float(c[-1]) if len(c) else float('nan'),
            'settling_time_s': settling_time(norm[ok], t[ok], t_start, tol)
            if np.any(ok) else float('nan'),
        })
    along, cross = target_frame(h)
    li = h.lead.astype(int)
    rows = np.arange(len(t))
    la, lc = along[rows, li], cross[rows, li]
    tracking = np.any(h.mode == 1, axis=1)
    la = np.where(tracking, la, np.nan)
    lc = np.where(tracking, lc, np.nan)
    lead = {
        'along_offset_steady_m': _nan_stat(np.mean, la[win]),
        'cross_offset_steady_m': _nan_stat(np.mean, lc[win]),
        'along_error_steady_m': _nan_stat(np.mean, la[win] + h.L),
        'cross_offset_max_steady_m': _nan_stat(np.max, np.abs(lc[win])),
        'along_offset_final_m': float(la[-1]) if len(la) else float('nan'),
        'cross_offset_final_m': float(lc[-1]) if len(lc) else float('nan'),
        'target_m': [-float(h.L), 0.0],
    }
    return {'frame': 'target: x along its heading, y to port; slot k at (-L + along_k, '
                     'cross_k)',
            'lead': lead, 'vehicles': vehicles, 'settle_tol_m': tol}


def neighbour_pairs(track_slots: np.ndarray) -> list[tuple[int, int]]:
    """
    Pairs of vehicle indices that are neighbours in the line-abreast tracking formation.

    Vehicles are sorted by their cross-track slot offset; consecutive ones are neighbours.
    """
    order = np.argsort(track_slots[:, 1], kind='stable')
    return [(int(order[i]), int(order[i + 1])) for i in range(len(order) - 1)]


def _vehicle_metrics(h: Histories, i: int, t: np.ndarray, t_start: float,
                     range_err: np.ndarray, up: np.ndarray) -> dict:
    """Vehicle ``i``'s own figures over the steps it was up (``up``; all without failures)."""
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    ti = t[up]
    err_i = range_err[up]
    thrust = h.tau[:, i, 0]
    rudder = h.tau[:, i, 1]
    sat = ((thrust <= 1e-9) | (thrust >= h.thrust_max - 1e-9)
           | (np.abs(rudder) >= h.rudder_max - 1e-9))[up]
    sw = np.nonzero(h.mode[:, i] == 1)[0]
    after = ti >= t_start
    return {
        'index': i,
        'range_error_steady_m': _steady(err_i, ti, t_start),
        'range_error_final_m': float(err_i[-1]) if len(err_i) else float('nan'),
        'range_error_max_after_switch_m': float(np.max(err_i[after]))
        if np.any(after) else float('nan'),
        'settling_time_s': settling_time(err_i, ti, t_start),
        'thrust_integral_Ns': float(np.sum(thrust) * dt),
        'rudder_sq_integral_rad2s': float(np.sum(rudder ** 2) * dt),
        'saturated_fraction': float(np.mean(sat)) if len(sat) else float('nan'),
        'mode_switch_time_s': float(t[sw[0]]) if len(sw) else None,
        'final_speed_mps': float(h.x[-1, i, 0]),
        'max_speed_mps': float(np.max(h.x[up, i, 0])) if np.any(up) else float('nan'),
        'rudder_sat_flips': rudder_sign_flips(rudder[up], h.rudder_max),
    }


def _spacing_metrics(h: Histories, pos: np.ndarray, t: np.ndarray, t_start: float) -> dict:
    """Distance between neighbouring tracking slots vs W: ``{'a-b': {steady_m, ...}}``."""
    spacing = {}
    if h.track_slots is not None and h.n_vehicles > 1:
        for a, b in neighbour_pairs(np.asarray(h.track_slots)):
            d = np.linalg.norm(pos[:, a] - pos[:, b], axis=1)
            spacing[f'{a}-{b}'] = {
                'steady_m': _steady(d, t, t_start),
                'steady_error_m': _steady(d - h.W, t, t_start),
                'final_m': float(d[-1]),
            }
    return spacing


def compute_metrics(h: Histories, links: dict | None = None) -> dict:
    """
    Metrics of a run (plain dict, JSON-ready).

    Per vehicle: steady-state range error to its reference (eq 6.11), settling time of that
    error after the mode switch, control effort (integral of thrust, N s, and of rudder^2,
    rad^2 s), fraction of steps at an actuator limit, saturated rudder sign flips
    (:func:`rudder_sign_flips`), top speed. Group: mode switch time, lead range to the
    target vs L, neighbour spacing vs W, and ``target_frame``
    (:func:`target_frame_metrics`): where the formation sits in the target's frame --
    the quantity that shows whether the lead is on the target's track (a range alone
    does not).

    With ``h.alive`` (vehicle losses), a vehicle's own figures cover the steps it was up,
    and ``formation`` (:func:`formation_metrics`) follows the vehicles that are up and how
    they re-form.  ``links`` (acoustic link counters ``{'j->i': {...}}``, e.g.
    the monolithic runner's ``RunResult.links``) adds the key ``links``
    (:func:`link_metrics`).  Every other key is computed as without them.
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

    alive = (np.ones((len(t), n), bool) if h.alive is None
             else np.asarray(h.alive, bool))
    vehicles = [_vehicle_metrics(h, i, t, t_start, range_err[:, i], alive[:, i])
                for i in range(n)]
    lead_idx = h.lead.astype(int)
    lead_pos = pos[np.arange(len(t)), lead_idx]
    lead_range = np.linalg.norm(h.target[:, 0:2] - lead_pos, axis=1)
    lead_dev = lead_range - h.L
    spacing = _spacing_metrics(h, pos, t, t_start)
    out = {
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
        'formation': formation_metrics(h, t, t_start, lead_dev, alive),
        'target_frame': target_frame_metrics(h, t, t_start),
    }
    if links is not None:
        out['links'] = link_metrics(links)
    live = liveness_metrics(h)
    if live is not None:
        out['liveness'] = live
    water = current_metrics(h)
    if water is not None:
        out['current'] = water
    return out


def current_metrics(h: Histories) -> dict | None:
    """
    Return the water of a run: mean, min and max speed (m/s) and the mean's direction.

    The direction (deg, the water moves toward, counter-clockwise from map x) is that of the
    mean of ``h.current``; None for still water or when no current was recorded (then
    ``compute_metrics`` has no such key).
    """
    if h.current is None:
        return None
    c = np.asarray(h.current, float)
    speed = np.hypot(c[:, 0], c[:, 1])
    if not np.any(speed > 0.0):
        return None
    mean = c.mean(axis=0)
    return {'mean_mps': [float(mean[0]), float(mean[1])],
            'speed_mean_mps': float(speed.mean()), 'speed_min_mps': float(speed.min()),
            'speed_max_mps': float(speed.max()),
            'direction_mean_deg': float(np.degrees(np.arctan2(mean[1], mean[0])))}


def liveness_metrics(h: Histories) -> dict | None:
    """
    Return who was down when: each vehicle's outages and every change of the live set.

    From ``h.alive`` (the runner's live set, or the sim clock's ``/sim/alive`` in a bag).
    ``outages``: ``{'auvN': [{'down_s', 'back_s', 'duration_s'}]}`` (``back_s`` None: still
    down at the end; ``duration_s`` = steps down x dt); ``changes``: ``[{'t_s', 'from',
    'to'}]``, the vehicles up before and from that step (a set down at the first step
    counts as a change from every vehicle).  None (no key in :func:`compute_metrics`) when
    ``h.alive`` is None or every vehicle was up throughout.  Vehicle names: ``auv`` + the
    index in ``h.extra['vehicles']`` (a bag's column -> vehicle), else the column.
    """
    if h.alive is None or len(h.t) == 0:
        return None
    alive = np.asarray(h.alive, bool)
    if np.all(alive):
        return None
    t = np.asarray(h.t, float)
    dt = float(t[1] - t[0]) if len(t) > 1 else 0.0
    names = [int(v) for v in h.extra.get('vehicles', range(h.n_vehicles))]
    outages: dict = {}
    for j, i in enumerate(names):
        col = np.concatenate([[True], alive[:, j], [True]])
        downs = np.nonzero(col[:-2] & ~col[1:-1])[0]            # first down step
        backs = np.nonzero(~col[1:-1] & col[2:])[0] + 1          # first step up again
        spans = []
        for a, b in zip(downs, backs):
            back = float(t[b]) if b < len(t) else None
            spans.append({'down_s': float(t[a]), 'back_s': back,
                          'duration_s': float((b - a) * dt)})
        if spans:
            outages[f'auv{i}'] = spans
    changes = []
    prev = [f'auv{i}' for i in names]
    for k in range(len(t)):
        now = [f'auv{i}' for j, i in enumerate(names) if alive[k, j]]
        if now != prev:
            changes.append({'t_s': float(t[k]), 'from': prev, 'to': now})
        prev = now
    return {'outages': outages, 'changes': changes,
            'alive_final': [f'auv{i}' for j, i in enumerate(names) if alive[-1, j]]}


def alive_spacing_error(h: Histories, alive: np.ndarray) -> np.ndarray:
    """
    (n,) m: worst neighbour spacing error among the alive vehicles at each step.

    With m vehicles up the expected formation is the compact set of the first m track
    slots (``track_slots``; what :func:`formation_planner.formation.reform_slots` assigns,
    possibly mirrored).  The alive vehicles are ordered by their cross-track coordinate in
    the target's frame (x along the target heading), the slots by their cross offset;
    for consecutive ones the error is ``| |p_a - p_b| - |o_a - o_b| |`` (W for a line
    abreast), the worse of the set and its mirror image being forgiven (the smaller of
    the two maxima).  Needs only positions, target and ``alive``, so a bag gives the same
    figure as the runner.  0 with fewer than two vehicles up; NaN without slots.
    """
    n_t, n = alive.shape
    if h.track_slots is None:
        return np.full(n_t, np.nan)
    slots = np.asarray(h.track_slots, float)
    pos = h.x[:, :, 3:5]
    psi = h.target[:, 2]
    normal = np.stack([-np.sin(psi), np.cos(psi)], axis=1)            # (n, 2), to port
    expected = {}
    err = np.zeros(n_t)
    for k in range(n_t):
        up = np.nonzero(alive[k])[0]
        m = len(up)
        if m < 2:
            continue
        if m not in expected:
            o = slots[:m][np.argsort(slots[:m, 1], kind='stable')]
            d0 = np.linalg.norm(np.diff(o, axis=0), axis=1)
            expected[m] = (d0, d0[::-1])
        order = up[np.argsort(pos[k, up] @ normal[k], kind='stable')]
        d = np.linalg.norm(np.diff(pos[k, order], axis=0), axis=1)
        err[k] = float(min(np.max(np.abs(d - d0)) for d0 in expected[m]))
    return err


def formation_metrics(h: Histories, t: np.ndarray, t_start: float, lead_dev: np.ndarray,
                      alive: np.ndarray, tol: float = SETTLE_TOL) -> dict:
    """
    Return the formation of the vehicles that are up, and how it re-forms after a change.

    ``changes``: one entry per step at which the alive set changed (a vehicle went down
    or came back), with ``reform_time_s`` = time from the change until both the lead
    range error ``|range(lead) - L|`` (lead = ``h.lead``) and the worst alive neighbour
    spacing error (:func:`alive_spacing_error`) stay within ``tol`` up to the next change
    or the end (NaN: never), measured from the later of the change and the mode switch.
    """
    sp = alive_spacing_error(h, alive)
    worst = np.maximum(np.abs(lead_dev), sp)
    changes = []
    idx = [k for k in range(1, len(t)) if np.any(alive[k] != alive[k - 1])]
    if len(t) and not np.all(alive[0]):
        idx = [0] + idx
    for c, k in enumerate(idx):
        end = idx[c + 1] if c + 1 < len(idx) else len(t)
        win = slice(k, end)
        tc = float(t[k])
        t0 = max(tc, t_start)
        down = [int(i) for i in np.nonzero(~alive[k])[0]
                if k == 0 or alive[k - 1, i]]
        back = [int(i) for i in np.nonzero(alive[k])[0] if k > 0 and not alive[k - 1, i]]
        changes.append({
            't_s': tc, 'down': down, 'back': back,
            'alive': [int(i) for i in np.nonzero(alive[k])[0]],
            'lead_before': int(h.lead[k - 1]) if k else None,
            'lead_after': int(h.lead[end - 1]),
            'reform_time_s': settling_time(worst[win], t[win], t0, tol) + (t0 - tc),
            'lead_range_error_end_m': float(lead_dev[end - 1]),
            'spacing_error_max_end_m': float(sp[end - 1]),
        })
    return {
        'alive_final': [int(i) for i in np.nonzero(alive[-1])[0]] if len(t) else [],
        'reform_tol_m': tol,
        'lead_range_error_final_m': float(lead_dev[-1]) if len(t) else float('nan'),
        'spacing_error_max_final_m': float(sp[-1]) if len(t) else float('nan'),
        'spacing_error_max_steady_m': _steady(sp, t, t_start),
        'spacing_error_max_after_switch_m': float(np.max(sp[t >= t_start]))
        if np.any(t >= t_start) else float('nan'),
        'changes': changes,
    }


def link_metrics(links: dict) -> dict:
    """``{'per_link': {'j->i': counters}, 'total': summed counters}``."""
    from auv_acomms.channel import total_counters
    return {'per_link': {k: dict(v) for k, v in links.items()},
            'total': total_counters(links)}


def summary_lines(m: dict) -> list[str]:
    """Return a short human-readable summary of :func:`compute_metrics` output."""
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
    if m.get('plant'):
        lines.append(f'plant {m["plant"]}')
    w = m.get('current')
    if w is not None:
        lines.append(f'ocean current {w["speed_mean_mps"]:.3f} m/s toward '
                     f'{w["direction_mean_deg"]:.1f} deg (min {w["speed_min_mps"]:.3f}, max '
                     f'{w["speed_max_mps"]:.3f} m/s)')
    tf = m.get('target_frame')
    if tf is not None:
        ld = tf['lead']
        lines.append(f'lead in the target frame: {ld["along_offset_steady_m"]:+.3f} m along '
                     f'(target -{m["L_m"]:g} m), {ld["cross_offset_steady_m"]:+.3f} m '
                     f'cross-track (target 0; max |.| {ld["cross_offset_max_steady_m"]:.3f} m)')
        for v in tf['vehicles']:
            lines.append(f'auv{v["index"]} slot ({v["slot_m"][0]:g}, {v["slot_m"][1]:g}) m: '
                         f'along error {v["along_error_steady_m"]:+.3f} m, cross error '
                         f'{v["cross_error_steady_m"]:+.3f} m (max |.| '
                         f'{v["along_error_max_steady_m"]:.3f} / '
                         f'{v["cross_error_max_steady_m"]:.3f} m)')
    live = m.get('liveness')
    if live is not None:
        spans = [f'{name} down {o["down_s"]:.1f}-'
                 + (f'{o["back_s"]:.1f} s' if o['back_s'] is not None else 'end')
                 + f' ({o["duration_s"]:.1f} s)'
                 for name, outs in live['outages'].items() for o in outs]
        lines.append(f'liveness: {"; ".join(spans)}; {len(live["changes"])} formation '
                     f'change(s), up at the end: {", ".join(live["alive_final"]) or "none"}')
    for v in m['vehicles']:
        st = v['settling_time_s']
        lines.append(
            f'auv{v["index"]}: range error {v["range_error_steady_m"]:.3f} m, settles '
            + (f'{st:.1f} s' if st == st else 'never') + ' after switch, '
            f'saturated {100 * v["saturated_fraction"]:.1f} %, rudder limit-to-limit flips '
            f'{v["rudder_sat_flips"]}, top speed {v["max_speed_mps"]:.2f} m/s, thrust '
            f'integral {v["thrust_integral_Ns"]:.0f} N s')
    return lines


def json_default(o):
    """``json.dumps(default=...)`` for the numpy values in a metrics dict."""
    if isinstance(o, (np.floating, np.integer)):
        return o.item()
    if isinstance(o, np.ndarray):
        return o.tolist()
    raise TypeError(type(o).__name__)
