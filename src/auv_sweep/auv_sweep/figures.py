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
Figures of a sweep (matplotlib ``Figure`` objects, Agg; no pyplot state, no ROS).

* grid with two or more axes: a heatmap per pair of axes and chosen metric -- the mean of
  the metric over the seeds (and over the other axes), each cell annotated with the mean
  and the standard deviation (the spread); with conditions also the fraction of cases
  that pass;
* grid with one axis: the mean against the axis with +-1 standard deviation bars and
  every seed as a dot (and the pass fraction);
* samples: the metric against each sampled key, one dot per case (passing cases filled).
"""

from __future__ import annotations

import itertools
from pathlib import Path
import re

from auv_sweep.table import flatten
import numpy as np


def _value(v) -> float:
    if v is None or isinstance(v, str):
        return float('nan')
    return float(v)


def _safe(name: str) -> str:
    return re.sub(r'[^A-Za-z0-9_.-]+', '_', name)


def _numeric(values) -> bool:
    return all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values)


def _label(v) -> str:
    return f'{v:g}' if isinstance(v, float) else str(v)


def _cells(rows, metric, a, b, va, vb):
    """(mean, std, n, pass fraction) arrays of shape (len(va), len(vb))."""
    shape = (len(va), len(vb))
    mean, std = np.full(shape, np.nan), np.full(shape, np.nan)
    count, passed = np.zeros(shape, int), np.full(shape, np.nan)
    groups: dict = {}
    for r in rows:
        key = (va.index(r['params'][a]), vb.index(r['params'][b]))
        groups.setdefault(key, []).append(r)
    for (i, j), rs in groups.items():
        x = np.array([_value(flatten(r.get('metrics') or {}).get(metric)) for r in rs])
        fin = x[np.isfinite(x)]
        count[i, j] = len(fin)
        if len(fin):
            mean[i, j] = float(np.mean(fin))
            std[i, j] = float(np.std(fin))
        p = [r.get('pass') for r in rs if r.get('pass') is not None]
        if p:
            passed[i, j] = float(np.mean(p))
    return mean, std, count, passed


def heatmap(rows, metric, a, b, va, vb, what='metric'):
    from matplotlib.figure import Figure
    mean, std, count, passed = _cells(rows, metric, a, b, va, vb)
    fig = Figure(figsize=(1.3 * len(vb) + 3.2, 0.9 * len(va) + 2.4), layout='constrained')
    ax = fig.add_subplot()
    data = passed if what == 'pass' else mean
    cmap = 'RdYlGn' if what == 'pass' else 'viridis'
    kw = {'vmin': 0.0, 'vmax': 1.0} if what == 'pass' else {}
    im = ax.imshow(np.ma.masked_invalid(data), origin='lower', aspect='auto', cmap=cmap, **kw)
    finite = data[np.isfinite(data)]
    mid = (float(np.min(finite)) + float(np.max(finite))) / 2 if len(finite) else 0.0
    for i, j in itertools.product(range(len(va)), range(len(vb))):
        if what == 'pass':
            n = sum(1 for r in rows if r['params'][a] == va[i] and r['params'][b] == vb[j]
                    and r.get('pass') is not None)
            text = 'n/a' if not np.isfinite(passed[i, j]) else \
                f'{int(round(passed[i, j] * n))}/{n}'
        else:
            text = 'n/a' if not np.isfinite(mean[i, j]) else \
                f'{mean[i, j]:.3g}\n±{std[i, j]:.2g}'
        dark = np.isfinite(data[i, j]) and (data[i, j] < mid if what != 'pass'
                                            else data[i, j] < 0.3)
        ax.text(j, i, text, ha='center', va='center', fontsize=8,
                color='white' if dark else 'black')
    ax.set_xticks(range(len(vb)), [_label(v) for v in vb])
    ax.set_yticks(range(len(va)), [_label(v) for v in va])
    ax.set_xlabel(b)
    ax.set_ylabel(a)
    n_seeds = len({r['seed'] for r in rows})
    if what == 'pass':
        ax.set_title(f'fraction of cases passing every condition\n({n_seeds} seeds per cell)',
                     fontsize=10)
        fig.colorbar(im, ax=ax, label='pass fraction')
    else:
        ax.set_title(f'{metric}\nmean over {n_seeds} seeds (± std)', fontsize=10)
        fig.colorbar(im, ax=ax, label=metric.rsplit('.', 1)[-1])
    return fig


def line_plot(rows, metric, a, va, what='metric'):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.4, 4.0), layout='constrained')
    ax = fig.add_subplot()
    xs = list(va) if _numeric(va) else list(range(len(va)))
    means, stds = [], []
    for x, v in zip(xs, va):
        rs = [r for r in rows if r['params'][a] == v]
        if what == 'pass':
            p = [float(r['pass']) for r in rs if r.get('pass') is not None]
            means.append(np.mean(p) if p else np.nan)
            stds.append(0.0)
            continue
        y = np.array([_value(flatten(r.get('metrics') or {}).get(metric)) for r in rs])
        ax.plot([x] * len(y), y, '.', color='0.6', ms=5)
        fin = y[np.isfinite(y)]
        means.append(np.mean(fin) if len(fin) else np.nan)
        stds.append(np.std(fin) if len(fin) else np.nan)
    ax.errorbar(xs, means, yerr=None if what == 'pass' else stds, marker='o', capsize=3,
                color='C0')
    if not _numeric(va):
        ax.set_xticks(xs, [_label(v) for v in va])
    ax.set_xlabel(a)
    ax.set_ylabel('pass fraction' if what == 'pass' else metric.rsplit('.', 1)[-1])
    ax.set_title('fraction of cases passing every condition' if what == 'pass' else
                 f'{metric}\nmean ± std over seeds (dots: each seed)', fontsize=10)
    ax.grid(True, alpha=0.3)
    return fig


def scatter(rows, metric, a):
    from matplotlib.figure import Figure
    fig = Figure(figsize=(6.4, 4.0), layout='constrained')
    ax = fig.add_subplot()
    x = np.array([_value(r['params'][a]) for r in rows])
    y = np.array([_value(flatten(r.get('metrics') or {}).get(metric)) for r in rows])
    p = [r.get('pass') for r in rows]
    if any(v is not None for v in p):
        ok = np.array([bool(v) for v in p])
        ax.plot(x[ok], y[ok], 'o', color='C2', label='pass')
        ax.plot(x[~ok], y[~ok], 'o', mfc='none', color='C3', label='fail')
        ax.legend()
    else:
        ax.plot(x, y, 'o', color='C0')
    ax.set_xlabel(a)
    ax.set_ylabel(metric.rsplit('.', 1)[-1])
    ax.set_title(f'{metric}\none dot per case', fontsize=10)
    ax.grid(True, alpha=0.3)
    return fig


def write_figures(folder: Path, spec, rows: list, metrics: list, verdict_names: list
                  ) -> tuple[list, list]:
    """Write the sweep's figures into ``folder``; (paths, notes)."""
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths, notes = [], []
    have = set()
    for r in rows:
        have.update(flatten(r.get('metrics') or {}))
    chosen = []
    for m in metrics:
        if m in have:
            chosen.append(m)
        else:
            notes.append(f'figures: no metric {m} in the results; not drawn')
    has_pass = bool(verdict_names)

    def save(fig, name):
        p = folder / name
        fig.savefig(p, dpi=110)
        paths.append(p)

    if spec.design == 'grid':
        axes = list(spec.grid)
        if len(axes) == 1:
            a = axes[0]
            for m in chosen:
                save(line_plot(rows, m, a, spec.grid[a]), f'line__{_safe(m)}__{_safe(a)}.png')
            if has_pass:
                save(line_plot(rows, None, a, spec.grid[a], what='pass'),
                     f'line__pass__{_safe(a)}.png')
        for a, b in itertools.combinations(axes, 2):
            for m in chosen:
                save(heatmap(rows, m, a, b, spec.grid[a], spec.grid[b]),
                     f'heatmap__{_safe(m)}__{_safe(a)}__{_safe(b)}.png')
            if has_pass:
                save(heatmap(rows, None, a, b, spec.grid[a], spec.grid[b], what='pass'),
                     f'heatmap__pass__{_safe(a)}__{_safe(b)}.png')
    elif spec.design == 'samples':
        for a in spec.samples['ranges']:
            for m in chosen:
                save(scatter(rows, m, a), f'scatter__{_safe(m)}__{_safe(a)}.png')
    return paths, notes
