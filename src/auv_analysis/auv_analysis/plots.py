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
The figures of thesis chapter 6 (Figs 6.1-6.20) from a run's :class:`Histories`.

One set per run, the same for a monolithic-runner result and a recorded bag:

========================  =====================================================  ==========
file                      content                                                thesis
========================  =====================================================  ==========
``xy.png``                target and vehicle tracks, formation every 20 s (and   6.1, 6.8
                          an arrow for the ocean current, if the run had one)
``xy_transition.png``     zoom on the search-to-track switch                     6.2
``xy_turn.png``           zoom on the target's heading change (only if it turns) 6.15
``states.png``            u, v, r, psi of every vehicle                          6.3, 6.9
``controls.png``          thrust (N) and rudder (deg) with their limits          6.4, 6.10
``range_error.png``       range error from the reference, eq (6.11)              6.5, 6.11
``tracking_range.png``    lead range from the target vs L                        6.6, 6.12
``spacing.png``           range between neighbouring tracking vehicles vs W      6.7, 6.13
``formation_errors.png``  along/cross error of every vehicle from its slot, in   (none)
                          the target's frame (the lead's slot: L behind the
                          target on its track)
========================  =====================================================  ==========

:func:`build_figures` returns the :class:`matplotlib.figure.Figure` objects (tests read
their titles and labels); :func:`write_figures` saves them as PNG. Figures are created
with :class:`~matplotlib.figure.Figure` directly (no pyplot state, no GUI backend), so the
module is safe to call from any process. :func:`table41_figure` draws the controller
weighting comparison of section 4.7 (Figs 4.3-4.8) from several single-vehicle runs.

Pure module: numpy and matplotlib only (no ROS).
"""

from __future__ import annotations

from pathlib import Path
from typing import Callable, Mapping, Sequence

from auv_analysis.metrics import (
    current_metrics, formation_errors, Histories, neighbour_pairs, SETTLE_TOL)
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
import numpy as np

__all__ = ['DPI', 'SNAPSHOT_INTERVAL', 'derived', 'figure_xy', 'figure_transition',
           'figure_turn', 'figure_states', 'figure_controls', 'figure_range_error',
           'figure_tracking_range', 'figure_spacing', 'figure_formation_errors',
           'build_figures', 'write_figures',
           'table41_figure', 'target_turns']

DPI = 120
SNAPSHOT_INTERVAL = 20.0        # s between formation snapshots on the XY plot
ZOOM_BEFORE = 8.0               # s of the zoom window before the switch / turn
ZOOM_AFTER = 32.0               # s of the zoom window after the switch / turn end
ZOOM_INTERVAL = 4.0             # s between formation snapshots in a zoom
MAX_XY_ASPECT = 2.0             # XY plots: the longer side at most twice the shorter
TURN_RATE_MIN = np.radians(0.2)  # rad/s: target heading rate above which it is turning
SWITCH_COLOR = 'tab:red'
TARGET_COLOR = 'black'
TURN_COLOR = '0.85'


def _color(i: int) -> str:
    """Colour of vehicle ``i`` (the tab10 cycle, skipping red, kept for the mode switch)."""
    cycle = ['tab:blue', 'tab:orange', 'tab:green', 'tab:purple', 'tab:brown', 'tab:pink',
             'tab:olive', 'tab:cyan', 'tab:gray']
    return cycle[i % len(cycle)]


# -- derived histories ----------------------------------------------------------------------

def derived(h: Histories) -> dict:
    """
    Arrays the figures show, computed as :func:`auv_analysis.metrics.compute_metrics` does.

    Returns
    -------
    dict
        ``range_error`` (n, N) m, eq (6.11): distance from each vehicle to its reference;
        ``target_range`` (n, N) m: distance from each vehicle to the target;
        ``lead_range`` (n,) m: distance from the lead (``h.lead``) to the target;
        ``spacing`` {(a, b): (n,) m}: distance between neighbouring tracking vehicles
        (:func:`auv_analysis.metrics.neighbour_pairs` of ``h.track_slots``).

    """
    pos = h.x[:, :, 3:5]
    range_error = np.linalg.norm(pos - h.x_ref[:, :, 3:5], axis=2)
    target_range = np.linalg.norm(pos - h.target[:, None, 0:2], axis=2)
    lead = np.asarray(h.lead, int)
    lead_range = target_range[np.arange(len(h.t)), lead]
    spacing = {}
    if h.track_slots is not None and h.n_vehicles > 1:
        for a, b in neighbour_pairs(np.asarray(h.track_slots, float)):
            spacing[(a, b)] = np.linalg.norm(pos[:, a] - pos[:, b], axis=1)
    return {'range_error': range_error, 'target_range': target_range,
            'lead_range': lead_range, 'spacing': spacing}


def _switch_time(h: Histories, metrics: Mapping | None) -> float | None:
    """Group mode-switch time (s): from the metrics if given, else the first track step."""
    if metrics is not None and 'mode_switch_time_s' in metrics:
        return metrics['mode_switch_time_s']
    tracking = np.any(np.asarray(h.mode) == 1, axis=1)
    return float(h.t[np.argmax(tracking)]) if np.any(tracking) else None


def target_turns(h: Histories, rate_min: float = TURN_RATE_MIN) -> list[tuple[float, float]]:
    """
    Intervals ``(t_start, t_end)`` (s) in which the target heading rate exceeds ``rate_min``.

    Parameters
    ----------
    h : Histories
        ``h.target[:, 2]`` is the target heading (rad).
    rate_min : float
        Turn-rate threshold (rad/s).

    """
    t = np.asarray(h.t, float)
    if len(t) < 2:
        return []
    rate = np.abs(np.diff(np.unwrap(h.target[:, 2]))) / np.diff(t)
    turning = np.concatenate([[False], rate > rate_min, [False]])
    edges = np.nonzero(np.diff(turning.astype(int)))[0]
    return [(float(t[s]), float(t[min(e, len(t) - 1)]))
            for s, e in zip(edges[0::2], edges[1::2])]


# -- common decorations ---------------------------------------------------------------------

def _decorate_time_axes(ax: Axes, h: Histories, t_switch: float | None,
                        label_events: bool = False) -> None:
    """Grid, mode-switch line and target-turn shading on a time-history axes."""
    ax.grid(True, alpha=0.4)
    for k, (t0, t1) in enumerate(target_turns(h)):
        ax.axvspan(t0, t1, color=TURN_COLOR, zorder=0,
                   label='target turning' if label_events and k == 0 else None)
    if t_switch is not None:
        ax.axvline(t_switch, color=SWITCH_COLOR, ls='--', lw=1.2,
                   label=f'mode switch ({t_switch:.1f} s)' if label_events else None)
    ax.set_xlim(h.t[0], h.t[-1])


def _vehicle_label(h: Histories, i: int) -> str:
    lead = np.asarray(h.lead, int)
    if len(lead) and np.all(lead == i):
        return f'auv{i} (lead)'
    return f'auv{i}'


def _figure(title: str, subtitle: str, size: tuple[float, float]) -> Figure:
    fig = Figure(figsize=size, dpi=DPI, layout='constrained')
    fig.suptitle(f'{title}: {subtitle}' if title else subtitle, fontsize=13)
    return fig


# -- XY plots -------------------------------------------------------------------------------

def _snapshot_steps(h: Histories, interval: float, t_switch: float | None,
                    window: tuple[float, float] | None = None) -> tuple[list[int], int | None]:
    """Step indices of the formation snapshots, and the index of the switch step (or None)."""
    t = np.asarray(h.t, float)
    lo, hi = (t[0], t[-1]) if window is None else window
    times = np.arange(np.ceil(lo / interval) * interval, hi + 1e-9, interval)
    steps = sorted({int(np.argmin(np.abs(t - s))) for s in times})
    k_switch = None
    if t_switch is not None and lo - 1e-9 <= t_switch <= hi + 1e-9:
        k_switch = int(np.argmin(np.abs(t - t_switch)))
        steps = [k for k in steps if k != k_switch]
    return steps, k_switch


def _formation_order(h: Histories) -> np.ndarray:
    """Vehicle order along the formation line (by track-slot cross offset, else by index)."""
    if h.track_slots is None:
        return np.arange(h.n_vehicles)
    return np.argsort(np.asarray(h.track_slots)[:, 1], kind='stable')


def _draw_snapshot(ax: Axes, h: Histories, k: int, color: str, lw: float, ms: float,
                   annotate: bool) -> None:
    order = _formation_order(h)
    xs, ys = h.x[k, order, 3], h.x[k, order, 4]
    ax.plot(xs, ys, '-', color=color, lw=lw, alpha=0.8, zorder=3)
    for i in range(h.n_vehicles):
        ax.plot(h.x[k, i, 3], h.x[k, i, 4], 'o', color=_color(i), ms=ms, mec=color,
                mew=0.8, zorder=4)
    lead = int(h.lead[k])
    ax.plot([h.x[k, lead, 3], h.target[k, 0]], [h.x[k, lead, 4], h.target[k, 1]], ':',
            color=TARGET_COLOR, lw=0.8, zorder=3)
    ax.plot(h.target[k, 0], h.target[k, 1], 'D', color=TARGET_COLOR, ms=ms * 0.8, zorder=4)
    if annotate:
        i_far = int(np.argmax(np.linalg.norm(h.x[k, :, 3:5] - h.x[k, :, 3:5].mean(0),
                                             axis=1))) if h.n_vehicles > 1 else 0
        ax.annotate(f'{h.t[k]:.0f} s', (h.x[k, i_far, 3], h.x[k, i_far, 4]),
                    xytext=(4, 4), textcoords='offset points', fontsize=7, color='0.3')


def _xy_limits(h: Histories, window: tuple[float, float] | None) -> tuple[tuple, tuple]:
    """Return the x and y limits (m) that hold every track (in ``window``) with a margin."""
    t = np.asarray(h.t, float)
    sel = np.ones(len(t), bool) if window is None else (t >= window[0]) & (t <= window[1])
    pts = np.concatenate([h.x[sel, :, 3:5].reshape(-1, 2), h.target[sel, 0:2]])
    lo, hi = pts.min(0), pts.max(0)
    pad = 0.06 * float(max(hi - lo)) + 3.0
    lo, hi = lo - pad, hi + pad
    # widen the narrow direction so that the aspect ratio stays within [1/2, 2]
    span = hi - lo
    need = np.maximum(span, span[::-1] / MAX_XY_ASPECT)
    lo, hi = lo - (need - span) / 2.0, hi + (need - span) / 2.0
    return (float(lo[0]), float(hi[0])), (float(lo[1]), float(hi[1]))


def _xy_figsize(xlim: tuple, ylim: tuple) -> tuple[float, float]:
    """Figure size (in) for equal-axes data of these limits, legend on the right."""
    aspect = (ylim[1] - ylim[0]) / max(xlim[1] - xlim[0], 1e-9)
    legend_w = 2.9
    if aspect >= 1.0:
        height = 8.5
        width = float(np.clip((height - 1.2) / aspect, 4.0, 11.0)) + legend_w + 0.9
    else:
        width = 12.0
        height = float(np.clip((width - legend_w - 0.9) * aspect, 3.5, 8.5)) + 1.2
    return width, height


def _draw_xy(fig: Figure, h: Histories, t_switch: float | None, interval: float,
             window: tuple[float, float] | None = None, annotate: bool = True) -> Axes:
    """Tracks, formation snapshots, start/end markers and legend; equal axes. Returns the axes."""
    t = np.asarray(h.t, float)
    ax = fig.add_subplot()
    ax.plot(h.target[:, 0], h.target[:, 1], '--', color=TARGET_COLOR, lw=1.5, label='target',
            zorder=2.5)
    for i in range(h.n_vehicles):
        ax.plot(h.x[:, i, 3], h.x[:, i, 4], '-', color=_color(i), lw=1.4,
                label=_vehicle_label(h, i))
    steps, k_switch = _snapshot_steps(h, interval, t_switch, window)
    for k in steps:
        _draw_snapshot(ax, h, k, '0.35', 0.9, 4.5, annotate)
    if k_switch is not None:
        _draw_snapshot(ax, h, k_switch, SWITCH_COLOR, 1.8, 6.0, False)
    # start markers (only when the start is in the window)
    if window is None or window[0] <= t[0]:
        ax.plot(h.x[0, :, 3], h.x[0, :, 4], 's', color='white', mec='black', ms=8, zorder=5)
        ax.plot(h.target[0, 0], h.target[0, 1], 's', color='white', mec='black', ms=8,
                zorder=5)
    # end markers: a triangle pointing along each vehicle's final heading
    if window is None or window[1] >= t[-1]:
        for i in range(h.n_vehicles):
            ax.plot(h.x[-1, i, 3], h.x[-1, i, 4],
                    marker=(3, 0, np.degrees(h.x[-1, i, 5]) - 90), color=_color(i), ms=9,
                    zorder=5)
    xlim, ylim = _xy_limits(h, window)
    ax.set_xlim(*xlim)
    ax.set_ylim(*ylim)
    water = current_metrics(h)
    if water is not None:                # the mean current, as an arrow in the corner
        vx, vy = water['mean_mps']
        n = float(np.hypot(vx, vy))
        ax.annotate('', xy=(0.9 + 0.06 * vx / n, 0.1 + 0.06 * vy / n),
                    xytext=(0.9 - 0.06 * vx / n, 0.1 - 0.06 * vy / n),
                    xycoords='axes fraction', arrowprops={'arrowstyle': '-|>', 'lw': 2.0,
                                                          'color': 'tab:blue'})
        ax.text(0.9, 0.19, f'current {water["speed_mean_mps"]:.2f} m/s', ha='center',
                transform=ax.transAxes, fontsize=8, color='tab:blue')
    ax.set_aspect('equal', adjustable='box')
    ax.set_xlabel('X (m)')
    ax.set_ylabel('Y (m)')
    ax.grid(True, alpha=0.4)
    handles, labels = ax.get_legend_handles_labels()
    handles += [Line2D([], [], color='0.35', marker='o', ms=4.5, lw=0.9),
                Line2D([], [], color=TARGET_COLOR, marker='D', ms=3.6, lw=0.8, ls=':')]
    labels += [f'formation every {interval:g} s', 'target at those instants, lead-target']
    if window is None or window[0] <= t[0]:
        handles.append(Line2D([], [], color='white', marker='s', mec='black', ms=8, lw=0))
        labels.append('start')
    if window is None or window[1] >= t[-1]:
        handles.append(Line2D([], [], color='0.3', marker=(3, 0, 0), ms=8, lw=0))
        labels.append('end (pointing along heading)')
    if k_switch is not None:
        handles.append(Line2D([], [], color=SWITCH_COLOR, marker='o', ms=6, lw=1.8))
        labels.append(f'formation at mode switch ({t[k_switch]:.1f} s)')
    ax.legend(handles, labels, loc='upper left', bbox_to_anchor=(1.02, 1.0), fontsize=8,
              framealpha=0.9, borderaxespad=0.0)
    return ax


def figure_xy(h: Histories, metrics: Mapping | None = None, title: str = '',
              interval: float = SNAPSHOT_INTERVAL) -> Figure:
    """
    XY plot (Figs 6.1, 6.8, 6.14): target and vehicle tracks, formation every ``interval``.

    Markers at the same instant are joined by a line in formation order; the formation at
    the mode-switch instant is drawn in red; a dotted line joins the lead to the target
    (diamond) at each instant. Squares: start; triangles: end, pointing along the final
    heading.
    """
    fig = _figure(title, 'XY plot of the target and the formation',
                  _xy_figsize(*_xy_limits(h, None)))
    ax = _draw_xy(fig, h, _switch_time(h, metrics), interval)
    ax.set_title('tracks in the map frame (equal axes)', fontsize=10)
    return fig


def _zoom_figure(h: Histories, metrics: Mapping | None, title: str, subtitle: str,
                 window: tuple[float, float], interval: float) -> Figure:
    fig = _figure(title, subtitle, _xy_figsize(*_xy_limits(h, window)))
    ax = _draw_xy(fig, h, _switch_time(h, metrics), interval, window=window)
    ax.set_title(f'{window[0]:.0f} s to {min(window[1], float(h.t[-1])):.0f} s, '
                 f'formation every {interval:g} s (equal axes)', fontsize=10)
    return fig


def figure_transition(h: Histories, metrics: Mapping | None = None, title: str = '',
                      before: float = ZOOM_BEFORE, after: float = ZOOM_AFTER,
                      interval: float = ZOOM_INTERVAL) -> Figure:
    """
    Zoom on the search-to-track transition (Fig 6.2).

    Window ``[t_switch - before, t_switch + after]``; the first ``before + after`` seconds
    when the group never switches.
    """
    t_sw = _switch_time(h, metrics)
    t0 = float(h.t[0])
    if t_sw is None:
        return _zoom_figure(h, metrics, title, 'start of the run (no mode switch)',
                            (t0, t0 + before + after), interval)
    return _zoom_figure(h, metrics, title,
                        f'zoom on the search-to-track transition ({t_sw:.1f} s)',
                        (max(t0, t_sw - before), t_sw + after), interval)


def figure_turn(h: Histories, metrics: Mapping | None = None, title: str = '',
                before: float = ZOOM_BEFORE, after: float = ZOOM_AFTER,
                interval: float = ZOOM_INTERVAL) -> Figure | None:
    """Zoom on the target's (first) heading change (Fig 6.15); None if the target never turns."""
    turns = target_turns(h)
    if not turns:
        return None
    t0, t1 = turns[0]
    return _zoom_figure(h, metrics, title,
                        f'zoom on the target heading change ({t0:.0f} s to {t1:.0f} s)',
                        (max(float(h.t[0]), t0 - before), t1 + after), interval)


# -- time histories -------------------------------------------------------------------------

def _legend_below(fig: Figure, axes: Sequence[Axes], ncol: int) -> None:
    """One legend for the whole figure, from the first axes' labelled artists."""
    handles, labels = [], []
    for ax in axes:
        for hd, lb in zip(*ax.get_legend_handles_labels()):
            if lb not in labels:
                handles.append(hd)
                labels.append(lb)
    fig.legend(handles, labels, loc='outside lower center', ncol=min(ncol, len(labels)),
               fontsize=9)


def figure_states(h: Histories, metrics: Mapping | None = None, title: str = '') -> Figure:
    """
    Vehicle states vs time (Figs 6.3, 6.9, 6.16): u, v (m/s), r (deg/s), psi (deg).

    psi is unwrapped (continuous through +-180 deg); the target's speed and heading are
    drawn dashed for reference.
    """
    fig = _figure(title, 'vehicle states', (11.0, 7.5))
    axes = fig.subplots(2, 2, sharex=True).ravel()
    t = h.t
    t_sw = _switch_time(h, metrics)
    spec = [('surge speed u', 'u (m/s)', lambda i: h.x[:, i, 0]),
            ('sway speed v', 'v (m/s)', lambda i: h.x[:, i, 1]),
            ('yaw rate r', 'r (deg/s)', lambda i: np.degrees(h.x[:, i, 2])),
            ('heading psi', 'psi (deg)', lambda i: np.degrees(np.unwrap(h.x[:, i, 5])))]
    for ax, (name, ylabel, fn) in zip(axes, spec):
        for i in range(h.n_vehicles):
            ax.plot(t, fn(i), color=_color(i), lw=1.2, label=_vehicle_label(h, i))
        ax.set_title(name)
        ax.set_ylabel(ylabel)
    axes[0].plot(t, h.target[:, 3], '--', color=TARGET_COLOR, lw=1.0, label='target')
    axes[3].plot(t, np.degrees(np.unwrap(h.target[:, 2])), '--', color=TARGET_COLOR,
                 lw=1.0, label='target')
    for k, ax in enumerate(axes):
        _decorate_time_axes(ax, h, t_sw, label_events=(k == 0))
    for ax in axes[2:]:
        ax.set_xlabel('time (s)')
    _legend_below(fig, axes, h.n_vehicles + 3)
    return fig


def figure_controls(h: Histories, metrics: Mapping | None = None, title: str = '') -> Figure:
    """Control inputs vs time (Figs 6.4, 6.10, 6.17): thrust (N) and rudder (deg), limits."""
    fig = _figure(title, 'control inputs', (11.0, 7.0))
    ax_t, ax_r = fig.subplots(2, 1, sharex=True)
    t = h.t
    t_sw = _switch_time(h, metrics)
    for i in range(h.n_vehicles):
        ax_t.plot(t, h.tau[:, i, 0], color=_color(i), lw=1.1, label=_vehicle_label(h, i))
        ax_r.plot(t, np.degrees(h.tau[:, i, 1]), color=_color(i), lw=1.1)
    tmax = float(h.thrust_max)
    rmax = float(np.degrees(h.rudder_max))
    ax_t.axhline(tmax, color='k', ls=':', lw=1.2, label=f'thrust limit {tmax:g} N')
    ax_t.axhline(0.0, color='k', lw=0.6)
    ax_r.axhline(rmax, color='k', ls=':', lw=1.2, label=f'rudder limit +-{rmax:g} deg')
    ax_r.axhline(-rmax, color='k', ls=':', lw=1.2)
    ax_t.set_ylim(-0.05 * tmax, 1.12 * tmax)
    ax_r.set_ylim(-1.15 * rmax, 1.15 * rmax)
    ax_t.set_title('propeller thrust')
    ax_t.set_ylabel('thrust (N)')
    ax_r.set_title('rudder deflection')
    ax_r.set_ylabel('rudder (deg)')
    ax_r.set_xlabel('time (s)')
    _decorate_time_axes(ax_t, h, t_sw, label_events=True)
    _decorate_time_axes(ax_r, h, t_sw)
    _legend_below(fig, [ax_t, ax_r], h.n_vehicles + 4)
    return fig


def _error_axes_pair(fig: Figure) -> tuple[Axes, Axes]:
    """Two stacked axes: the whole run, and the tracking phase at a readable scale."""
    ax_all, ax_zoom = fig.subplots(2, 1)
    return ax_all, ax_zoom


def _zoom_ylim(ax: Axes, values: Sequence[np.ndarray], t: np.ndarray, t_from: float,
               refs: Sequence[float] = (), floor: float | None = None) -> None:
    """
    y-limits covering ``values`` (and the reference lines) for ``t >= t_from``.

    ``floor``: lowest y-limit allowed (e.g. 0 for a distance).
    """
    sel = t >= t_from
    data = [v[sel] for v in values if np.any(sel)]
    if not data:
        return
    lo = min(float(np.nanmin(d)) for d in data)
    hi = max(float(np.nanmax(d)) for d in data)
    lo, hi = min([lo, *refs]), max([hi, *refs])
    pad = 0.1 * (hi - lo) + 0.05
    bottom = lo - pad if floor is None else max(floor, lo - pad)
    ax.set_ylim(bottom, hi + pad)


def _tracking_window_start(h: Histories, t_switch: float | None) -> float:
    """Start of the lower ("tracking phase") panel: 20 % into the tracking phase."""
    t0 = float(h.t[0]) if t_switch is None else t_switch
    return t0 + 0.2 * (float(h.t[-1]) - t0)


def figure_range_error(h: Histories, metrics: Mapping | None = None,
                       title: str = '') -> Figure:
    """Range error from the reference, eq (6.11), per vehicle (Figs 6.5, 6.11, 6.18)."""
    fig = _figure(title, 'range error from reference, eq (6.11)', (11.0, 7.0))
    t = np.asarray(h.t, float)
    t_sw = _switch_time(h, metrics)
    err = derived(h)['range_error']
    ax_all, ax_zoom = _error_axes_pair(fig)
    t_z = _tracking_window_start(h, t_sw)
    for ax in (ax_all, ax_zoom):
        for i in range(h.n_vehicles):
            ax.plot(t, err[:, i], color=_color(i), lw=1.2, label=_vehicle_label(h, i))
        ax.set_ylabel('range error (m)')
        _decorate_time_axes(ax, h, t_sw, label_events=ax is ax_all)
    ax_all.set_ylim(bottom=0.0)
    ax_zoom.set_xlim(t_z, t[-1])
    _zoom_ylim(ax_zoom, [err[:, i] for i in range(h.n_vehicles)], t, t_z, refs=[0.0],
               floor=0.0)
    ax_all.set_title('distance from each vehicle to its reference position, whole run')
    ax_zoom.set_title(f'tracking phase from {t_z:.0f} s (enlarged)')
    ax_zoom.set_xlabel('time (s)')
    _legend_below(fig, [ax_all], h.n_vehicles + 2)
    return fig


def figure_tracking_range(h: Histories, metrics: Mapping | None = None,
                          title: str = '') -> Figure:
    """Tracking range of the lead from the target vs L (Figs 6.6, 6.12, 6.19)."""
    fig = _figure(title, 'tracking range from target', (11.0, 7.0))
    t = np.asarray(h.t, float)
    t_sw = _switch_time(h, metrics)
    d = derived(h)
    ax_all, ax_zoom = _error_axes_pair(fig)
    t_z = _tracking_window_start(h, t_sw)
    lead = np.asarray(h.lead, int)
    lead_name = f'auv{lead[0]}' if len(lead) and np.all(lead == lead[0]) else 'lead'
    for ax in (ax_all, ax_zoom):
        ax.plot(t, d['lead_range'], color=_color(int(lead[-1])), lw=1.6,
                label=f'{lead_name} (lead) range from target')
        ax.axhline(h.L, color='k', ls=':', lw=1.2, label=f'L = {h.L:g} m')
        ax.set_ylabel('range (m)')
        _decorate_time_axes(ax, h, t_sw, label_events=ax is ax_all)
    ax_all.set_ylim(bottom=0.0)
    ax_zoom.set_xlim(t_z, t[-1])
    _zoom_ylim(ax_zoom, [d['lead_range']], t, t_z, refs=[h.L])
    if metrics is not None and metrics.get('lead_range_steady_m') is not None:
        ax_zoom.text(0.01, 0.95, f'steady range {metrics["lead_range_steady_m"]:.3f} m '
                     f'(error {metrics["lead_range_error_steady_m"]:+.3f} m)',
                     transform=ax_zoom.transAxes, va='top', fontsize=9,
                     bbox={'facecolor': 'white', 'alpha': 0.8, 'edgecolor': '0.7'})
    ax_all.set_title('line-of-sight range from the lead to the target, whole run')
    ax_zoom.set_title(f'tracking phase from {t_z:.0f} s (enlarged)')
    ax_zoom.set_xlabel('time (s)')
    _legend_below(fig, [ax_all], 4)
    return fig


def figure_spacing(h: Histories, metrics: Mapping | None = None, title: str = '') -> Figure:
    """Range between neighbouring tracking vehicles vs W (Figs 6.7, 6.13, 6.20)."""
    fig = _figure(title, 'range between tracking vehicles', (11.0, 7.0))
    t = np.asarray(h.t, float)
    t_sw = _switch_time(h, metrics)
    spacing = derived(h)['spacing']
    ax_all, ax_zoom = _error_axes_pair(fig)
    t_z = _tracking_window_start(h, t_sw)
    for ax in (ax_all, ax_zoom):
        for k, ((a, b), dist) in enumerate(spacing.items()):
            ax.plot(t, dist, color=_color(k), lw=1.3, label=f'auv{a} - auv{b}')
        ax.axhline(h.W, color='k', ls=':', lw=1.2, label=f'W = {h.W:g} m')
        ax.set_ylabel('range (m)')
        _decorate_time_axes(ax, h, t_sw, label_events=ax is ax_all)
    if not spacing:
        ax_all.text(0.5, 0.5, 'one vehicle: no neighbours', transform=ax_all.transAxes,
                    ha='center', va='center')
    ax_all.set_ylim(bottom=0.0)
    ax_zoom.set_xlim(t_z, t[-1])
    _zoom_ylim(ax_zoom, list(spacing.values()), t, t_z, refs=[h.W])
    ax_all.set_title('distance between neighbours in the line-abreast tracking formation')
    ax_zoom.set_title(f'tracking phase from {t_z:.0f} s (enlarged)')
    ax_zoom.set_xlabel('time (s)')
    _legend_below(fig, [ax_all], len(spacing) + 3)
    return fig


def figure_formation_errors(h: Histories, metrics: Mapping | None = None,
                            title: str = '') -> Figure:
    """
    Along- and cross-track error of every vehicle from its slot, target frame.

    :func:`auv_analysis.metrics.formation_errors`: the frame has x along the target's
    heading and y to port; the lead's slot is L behind the target on its track, a wing's
    is its formation offset from there.  This is the figure that shows whether the
    formation sits where the thesis puts it (a range plot does not: a lead abeam of the
    target's track at range L has no range error).
    """
    fig = _figure(title, "formation errors in the target's frame", (11.0, 7.0))
    t = np.asarray(h.t, float)
    t_sw = _switch_time(h, metrics)
    ea, ec = formation_errors(h)
    ax_a, ax_c = fig.subplots(2, 1, sharex=True)
    for ax, err, what in ((ax_a, ea, 'along-track'), (ax_c, ec, 'cross-track')):
        for i in range(h.n_vehicles):
            ax.plot(t, err[:, i], color=_color(i), lw=1.2, label=_vehicle_label(h, i))
        ax.axhline(0.0, color='k', lw=0.8)
        for sign in (-1.0, 1.0):
            ax.axhline(sign * SETTLE_TOL, color='k', ls=':', lw=1.0,
                       label=f'+-{SETTLE_TOL:g} m' if sign > 0 and ax is ax_a else None)
        # linear within +-1 m, logarithmic beyond: the transient and the steady state
        # (centimetres) both readable on one axis
        ax.set_yscale('symlog', linthresh=SETTLE_TOL)
        ax.set_ylabel(f'{what} error (m, symlog)')
        _decorate_time_axes(ax, h, t_sw, label_events=ax is ax_a)
    ax_a.set_title('error from the slot along the target heading (+ = ahead)')
    ax_c.set_title('error from the slot across the target heading (+ = to port)')
    ax_c.set_xlabel('time (s)')
    if metrics is not None and metrics.get('target_frame') is not None:
        ld = metrics['target_frame']['lead']
        ax_c.text(0.01, 0.05, f'lead steady: {ld["along_offset_steady_m"]:+.3f} m along '
                  f'(slot -{h.L:g} m), {ld["cross_offset_steady_m"]:+.3f} m cross-track',
                  transform=ax_c.transAxes, va='bottom', fontsize=9,
                  bbox={'facecolor': 'white', 'alpha': 0.8, 'edgecolor': '0.7'})
    _legend_below(fig, [ax_a], h.n_vehicles + 3)
    return fig


# -- the set --------------------------------------------------------------------------------

FIGURES: list[tuple[str, Callable[..., Figure | None]]] = [
    ('xy', figure_xy),
    ('xy_transition', figure_transition),
    ('xy_turn', figure_turn),
    ('states', figure_states),
    ('controls', figure_controls),
    ('range_error', figure_range_error),
    ('tracking_range', figure_tracking_range),
    ('spacing', figure_spacing),
    ('formation_errors', figure_formation_errors),
]


def build_figures(h: Histories, metrics: Mapping | None = None,
                  title: str = '') -> dict[str, Figure]:
    """
    Every figure of the chapter-6 set, by file stem (``xy_turn`` only if the target turns).

    Parameters
    ----------
    h : Histories
        The run (runner result or rebuilt from a bag).
    metrics : dict, optional
        :func:`auv_analysis.metrics.compute_metrics` output (mode-switch time, steady values).
    title : str
        Prefix of every figure title, e.g. the scenario name.

    """
    if len(h.t) < 2:
        raise ValueError(f'histories: expected at least 2 steps to plot, found {len(h.t)}')
    figs = {}
    for name, fn in FIGURES:
        fig = fn(h, metrics, title)
        if fig is not None:
            figs[name] = fig
    return figs


def write_figures(h: Histories, metrics: Mapping | None, out_dir, title: str = '') -> list[Path]:
    """
    Write the chapter-6 figure set as PNGs (``DPI`` dpi) into ``out_dir``.

    Returns
    -------
    list of Path
        The files written, in the order of :data:`FIGURES`.

    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = []
    for name, fig in build_figures(h, metrics, title).items():
        p = out / f'{name}.png'
        fig.savefig(p, dpi=DPI)
        paths.append(p)
    return paths


# -- Table 4.1 (section 4.7, Figs 4.3-4.8) --------------------------------------------------

def table41_figure(runs: Mapping[str, Histories], title: str = 'Table 4.1',
                   vehicle: int = 0) -> Figure:
    """
    Compare LQ weightings on one vehicle's runs, as Figs 4.3-4.8 do.

    Panels: X and Y error from the reference (m, Figs 4.3-4.4), deviation of the range to
    the target from L (m, Fig 4.5), heading error (deg, Fig 4.6), thrust (N, Fig 4.7) and
    rudder (deg, Fig 4.8), one line per run.

    Parameters
    ----------
    runs : mapping of label -> Histories
        e.g. ``{'trial 1': h1, ..., 'trial 5': h5}``.
    title : str
        The figure's title.
    vehicle : int
        Index of the vehicle to compare.

    """
    if not runs:
        raise ValueError('table41_figure: expected at least one run, found none')
    fig = _figure(title, 'comparison of the weighting matrices Q and R', (12.0, 10.0))
    axes = fig.subplots(3, 2, sharex=True).ravel()
    spec = [
        ('X error from reference (Fig 4.3)', 'x_ref - x (m)',
         lambda h: h.x_ref[:, vehicle, 3] - h.x[:, vehicle, 3]),
        ('Y error from reference (Fig 4.4)', 'y_ref - y (m)',
         lambda h: h.x_ref[:, vehicle, 4] - h.x[:, vehicle, 4]),
        ('deviation from the tracking distance (Fig 4.5)', 'range - L (m)',
         lambda h: np.linalg.norm(h.x[:, vehicle, 3:5] - h.target[:, 0:2], axis=1) - h.L),
        ('heading error (Fig 4.6)', 'psi_ref - psi (deg)',
         lambda h: np.degrees(np.angle(np.exp(1j * (h.x_ref[:, vehicle, 5]
                                                    - h.x[:, vehicle, 5]))))),
        ('thrust input (Fig 4.7)', 'thrust (N)', lambda h: h.tau[:, vehicle, 0]),
        ('rudder input (Fig 4.8)', 'rudder (deg)',
         lambda h: np.degrees(h.tau[:, vehicle, 1])),
    ]
    for ax, (name, ylabel, fn) in zip(axes, spec):
        for k, (label, h) in enumerate(runs.items()):
            ax.plot(h.t, fn(h), color=_color(k), lw=1.2, label=label)
        ax.set_title(name)
        ax.set_ylabel(ylabel)
        ax.grid(True, alpha=0.4)
    h0 = next(iter(runs.values()))
    axes[4].axhline(h0.thrust_max, color='k', ls=':', lw=1.0, label='limit')
    for s in (1, -1):
        axes[5].axhline(s * np.degrees(h0.rudder_max), color='k', ls=':', lw=1.0,
                        label='limit' if s == 1 else None)
    for ax in axes[4:]:
        ax.set_xlabel('time (s)')
    _legend_below(fig, axes, len(runs) + 1)
    return fig
