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
Mission-evaluation conditions (pMissionEval / alogcheck style): parse, check, evaluate.

A conditions file is YAML: a list of conditions, or a mapping whose ``conditions`` key
holds that list.  Three kinds:

``metric`` -- a number of the run's metrics (``metrics.json``, dotted, lists by index;
``*`` matches one component and every match must hold)::

    - name: lead on track
      metric: target_frame.lead.cross_offset_max_steady_m
      op: '<'
      value: 1.0

``series`` with a ``fraction`` (default 1: every sample) -- over a window of a time
series (:data:`SERIES`); per-vehicle series select ``vehicles`` (``all``, ``wings``,
``lead`` or a list of indices; each selected vehicle must hold)::

    - name: lead cross-track after the switch
      series: lead_cross_offset_m
      after: switch+30           # a time (s) or start | switch | end, +- seconds
      op: abs<
      value: 1.0
      fraction: 0.95
    - name: no vehicle down
      series: alive
      op: '=='
      value: true

``series`` with ``by`` -- "reach": each selected vehicle satisfies ``op value`` at some
sample at or before ``by`` (``reach: X`` is short for ``op: '==', value: X``); ``stay:
true`` also requires it to hold from then on to the end of the window::

    - name: wings tracking by 40 s
      series: mode
      vehicles: wings
      reach: track
      by: 40.0

Ops: ``<  <=  >  >=  ==  !=`` and ``abs<  abs<=  abs>  abs>=`` (on the magnitude).  A
NaN sample (a series undefined there, e.g. a slot error before the switch) or a missing
or null metric never satisfies a comparison.  Series ``mode`` takes ``search`` /
``track``, ``alive`` ``true`` / ``false``.  ``lead`` and ``wings`` are fixed at t = 0:
the vehicle leading then (auv0) and the others.

:func:`load_conditions` raises :class:`ConditionsError` (one line naming the file, the
condition and key, expected and found); :func:`evaluate` returns one verdict per
condition.  Pure (numpy only).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
import operator
from pathlib import Path
import re

import numpy as np

# name -> (per vehicle, meaning)
SERIES: dict[str, tuple[bool, str]] = {
    'lead_along_offset_m': (False, "lead's along-track offset from the target in the "
                                   "target's frame (m; -L on station; NaN before the "
                                   'switch)'),
    'lead_along_error_m': (False, 'lead_along_offset_m + L (m; 0 on station)'),
    'lead_cross_offset_m': (False, "lead's cross-track offset from the target's track (m; "
                                   'NaN before the switch)'),
    'lead_range_error_m': (False, 'range from the lead to the target minus L (m)'),
    'spacing_error_m': (False, 'worst neighbour spacing error of the vehicles that are up '
                               '(m)'),
    'min_separation_m': (False, 'smallest distance between two vehicles that are up (m; '
                                'NaN with fewer than two up)'),
    'lead_index': (False, 'index of the vehicle leading at each step'),
    'along_error_m': (True, "along-track error from its slot in the target's frame (m; "
                            'NaN while searching or down)'),
    'cross_error_m': (True, "cross-track error from its slot in the target's frame (m)"),
    'slot_error_m': (True, 'distance from its slot, hypot(along, cross) (m)'),
    'range_error_m': (True, 'distance from its own reference point (m)'),
    'speed_mps': (True, 'surge speed u (m/s)'),
    'alive': (True, 'up (true) or declared down (false)'),
    'mode': (True, 'search or track'),
}
SYMBOLS = {'mode': {'search': 0.0, 'track': 1.0}}
_CMP = {'<': operator.lt, '<=': operator.le, '>': operator.gt, '>=': operator.ge,
        '==': operator.eq, '!=': operator.ne}
OPS = tuple(_CMP) + tuple('abs' + o for o in ('<', '<=', '>', '>='))
KEYS = ('name', 'description', 'metric', 'series', 'vehicles', 'after', 'before', 'op',
        'value', 'fraction', 'reach', 'by', 'stay')
_TIME = re.compile(r'^\s*(start|switch|end)\s*(?:([+-])\s*([0-9]+(?:\.[0-9]*)?|\.[0-9]+))?\s*$')
_METRIC = re.compile(r'^[A-Za-z0-9_*>-]+(\.[A-Za-z0-9_*>-]+)*$')


class ConditionsError(ValueError):
    """A conditions file is missing, malformed or holds an invalid condition (one line)."""


@dataclass
class Series:
    """
    Time series of one run.

    ``group[name]`` (n,), ``vehicle[name]`` (n, N) whose column c is vehicle
    ``vehicles[c]``; ``lead0`` leads at t = 0; ``switch_time`` (s) is the first step any
    vehicle tracks, or None.
    """

    t: np.ndarray
    group: dict = field(default_factory=dict)
    vehicle: dict = field(default_factory=dict)
    vehicles: list = field(default_factory=list)
    lead0: int = 0
    switch_time: float | None = None


# -- parsing -----------------------------------------------------------------------------------

def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _fmt(v) -> str:
    return repr(v) if isinstance(v, str) else str(v).lower() if isinstance(v, bool) or v is None \
        else f'{v!r}'


def _time_ok(v) -> bool:
    return _num(v) or (isinstance(v, str) and _TIME.match(v) is not None)


def parse_conditions(raw, src: str) -> list[dict]:
    """Check parsed YAML and return the conditions with every default filled in."""
    if isinstance(raw, dict):
        unknown = sorted(set(raw) - {'conditions'})
        if unknown:
            raise ConditionsError(f'{src}: unknown key {unknown[0]}; expected conditions')
        raw = raw.get('conditions')
    if not isinstance(raw, list) or not raw:
        raise ConditionsError(f'{src}: key conditions: expected a non-empty list of '
                              f'conditions, found {raw!r}')
    out, names = [], set()
    for i, item in enumerate(raw):
        where = f'{src}: conditions[{i}]'

        def bad(key, expected, found):
            raise ConditionsError(f'{where}.{key}: expected {expected}, found {_fmt(found)}')

        if not isinstance(item, dict):
            raise ConditionsError(f'{where}: expected a mapping, found {item!r}')
        for key in item:
            if key not in KEYS:
                raise ConditionsError(f'{where}: unknown key {key}; expected one of: '
                                      f'{", ".join(KEYS)}')
        name = item.get('name')
        if not isinstance(name, str) or not name.strip():
            bad('name', 'a non-empty string', name)
        if name in names:
            bad('name', 'a name used once', name)
        names.add(name)
        where = f'{src}: conditions[{i}] ({name})'
        if ('metric' in item) == ('series' in item):
            raise ConditionsError(f'{where}: expected exactly one of metric, series, found '
                                  f'{"both" if "metric" in item else "neither"}')
        c = {'name': name}
        op = item.get('op')
        if 'reach' in item:
            if op not in (None, '=='):
                bad('op', "'==' (or none) with reach", op)
            if 'value' in item:
                bad('value', 'no value with reach (reach is the value)', item['value'])
            op, value = '==', item['reach']
        else:
            value = item.get('value', None)
            if 'value' not in item:
                bad('value', 'a value to compare with', None)
        if op not in OPS:
            bad('op', 'one of ' + ', '.join(OPS), op)
        if 'metric' in item:
            m = item['metric']
            if not isinstance(m, str) or not _METRIC.match(m):
                bad('metric', 'a dotted metric name (metrics.json keys, lists by index, * '
                              'for one component)', m)
            for key in ('vehicles', 'after', 'before', 'fraction', 'by', 'stay', 'reach'):
                if key in item:
                    raise ConditionsError(f'{where}: unknown key {key} for a metric '
                                          f'condition; expected name, metric, op, value')
            if op.startswith('abs') or op in ('<', '<=', '>', '>='):
                if not _num(value):
                    bad('value', f'a finite number for {op}', value)
            elif not (_num(value) or isinstance(value, bool) or value is None):
                bad('value', 'a number, true, false or null', value)
            c.update(kind='metric', metric=m, op=op, value=value)
            out.append(c)
            continue
        s = item['series']
        if s not in SERIES:
            bad('series', 'one of ' + ', '.join(SERIES), s)
        per_vehicle = SERIES[s][0]
        if s in SYMBOLS:
            if value not in SYMBOLS[s]:
                bad('value' if 'reach' not in item else 'reach',
                    'one of ' + ', '.join(SYMBOLS[s]), value)
            if op not in ('==', '!='):
                bad('op', "'==' or '!=' for " + s, op)
            value = SYMBOLS[s][value]
        elif s == 'alive':
            if not isinstance(value, bool):
                bad('value' if 'reach' not in item else 'reach', 'true or false', value)
            if op not in ('==', '!='):
                bad('op', "'==' or '!=' for alive", op)
            value = 1.0 if value else 0.0
        elif not _num(value):
            bad('value' if 'reach' not in item else 'reach', 'a finite number', value)
        vehicles = item.get('vehicles', 'all' if per_vehicle else None)
        if not per_vehicle:
            if 'vehicles' in item:
                bad('vehicles', f'nothing: {s} is one series for the group', item['vehicles'])
        elif not (vehicles in ('all', 'wings', 'lead') or (
                isinstance(vehicles, list) and vehicles and all(
                    isinstance(v, int) and not isinstance(v, bool) and v >= 0
                    for v in vehicles))):
            bad('vehicles', 'all, wings, lead or a list of vehicle indices', vehicles)
        for key in ('after', 'before', 'by'):
            if key in item and not _time_ok(item[key]):
                bad(key, 'a time in s or start | switch | end with an optional +- s, '
                         'e.g. switch+30', item[key])
        c.update(kind='series', series=s, vehicles=vehicles, after=item.get('after'),
                 before=item.get('before'), op=op, value=float(value))
        if 'by' in item or 'reach' in item:
            if 'by' not in item:
                bad('by', "a time (s or 'switch+30') with reach", None)
            if 'fraction' in item:
                bad('fraction', 'no fraction with by (reach: one sample suffices)',
                    item['fraction'])
            stay = item.get('stay', False)
            if not isinstance(stay, bool):
                bad('stay', 'true or false', stay)
            c.update(kind='reach', by=item['by'], stay=stay)
        else:
            if 'stay' in item:
                bad('stay', 'no stay without by', item['stay'])
            frac = item.get('fraction', 1.0)
            if not (_num(frac) and 0.0 < frac <= 1.0):
                bad('fraction', 'a number in (0, 1]', frac)
            c['fraction'] = float(frac)
        out.append(c)
    return out


def load_conditions(path) -> list[dict]:
    """Read and check a conditions file (:func:`parse_conditions`)."""
    from auv_common.core.util import YamlFileError, load_yaml_strict
    p = Path(path)
    try:
        raw = load_yaml_strict(p)
    except OSError as exc:
        raise ConditionsError(f'{p}: cannot read: {exc.strerror or exc}') from None
    except YamlFileError as exc:
        raise ConditionsError(str(exc)) from None
    return parse_conditions(raw, str(p))


# -- evaluation --------------------------------------------------------------------------------

def _base_op(op: str) -> str:
    return op[3:] if op.startswith('abs') else op


def _compare(op: str, x, value) -> bool:
    if x is None or value is None:
        if op in ('==', '!=') and (x is None or value is None):
            return (x is value) if op == '==' else (x is not value)
        return False
    if isinstance(x, float) and math.isnan(x):
        return False
    if op.startswith('abs'):
        return bool(_CMP[op[3:]](abs(x), value))
    return bool(_CMP[op](x, value))


def _compare_array(op: str, x: np.ndarray, value: float) -> np.ndarray:
    with np.errstate(invalid='ignore'):
        if op.startswith('abs'):
            ok = _CMP[op[3:]](np.abs(x), value)
        else:
            ok = _CMP[op](x, value)
    return np.asarray(ok, bool) & np.isfinite(x)


def resolve_time(expr, series: Series) -> float | None:
    """Resolve a time expression to seconds; None when it needs a switch that never happened."""
    if expr is None:
        return None
    if not isinstance(expr, str):
        return float(expr)
    m = _TIME.match(expr)
    anchor, sign, amount = m.group(1), m.group(2), m.group(3)
    if anchor == 'switch':
        base = series.switch_time
        if base is None:
            return None
    elif anchor == 'start':
        base = float(series.t[0]) if len(series.t) else 0.0
    else:
        base = float(series.t[-1]) if len(series.t) else 0.0
    off = float(amount) if amount else 0.0
    return base + (off if sign != '-' else -off)


def _metric_matches(pattern: str, flat: dict) -> list[str]:
    if '*' not in pattern:
        return [pattern] if pattern in flat else []
    rx = re.compile('^' + '[^.]+'.join(re.escape(p) for p in pattern.split('*')) + '$')
    return [k for k in flat if rx.match(k)]


def _worst(op: str, items: list) -> tuple:
    """Return the (key, value) closest to failing ``op`` (the first failing one if any)."""
    vals = [(k, v) for k, v in items if isinstance(v, (int, float)) and not isinstance(v, bool)
            and math.isfinite(v)]
    if not vals or op in ('==', '!='):
        return items[0]
    mag = (lambda kv: abs(kv[1])) if op.startswith('abs') else (lambda kv: kv[1])
    return max(vals, key=mag) if _base_op(op)[0] == '<' else min(vals, key=mag)


def _fmt_value(v) -> str:
    if isinstance(v, float):
        return f'{v:.6g}'
    return _fmt(v)


def _evaluate_metric(c: dict, flat: dict) -> dict:
    keys = _metric_matches(c['metric'], flat)
    if not keys:
        return {'passed': False, 'value': None,
                'detail': f'no metric {c["metric"]} in this run'}
    items = [(k, flat[k]) for k in keys]
    failing = [(k, v) for k, v in items if not _compare(c['op'], v, c['value'])]
    key, value = failing[0] if failing else _worst(c['op'], items)
    text = f'{key} = {_fmt_value(value)} {c["op"]} {_fmt_value(c["value"])}'
    if len(items) > 1:
        text += f' ({len(items) - len(failing)} of {len(items)} matches hold)'
    return {'passed': not failing, 'value': value, 'detail': text}


def _columns(c: dict, s: Series):
    """[(label, values (n,))] of the series the condition names."""
    name = c['series']
    if not SERIES[name][0]:
        return [(name, np.asarray(s.group[name], float))], None
    data = np.asarray(s.vehicle[name], float)
    sel = c['vehicles']
    if sel == 'all':
        idx = list(s.vehicles)
    elif sel == 'lead':
        idx = [s.lead0]
    elif sel == 'wings':
        idx = [v for v in s.vehicles if v != s.lead0]
    else:
        idx = list(sel)
    missing = [v for v in idx if v not in s.vehicles]
    if missing:
        return None, f'no vehicle auv{missing[0]} in this run (vehicles ' \
                     f'{", ".join(f"auv{v}" for v in s.vehicles)})'
    if not idx:
        return None, f'no vehicle selected by {sel!r}'
    return [(f'auv{v}', data[:, s.vehicles.index(v)]) for v in idx], None


def _window(c: dict, s: Series, end_key: str):
    t = np.asarray(s.t, float)
    mask = np.ones(len(t), bool)
    for key, cmp in (('after', np.greater_equal), (end_key, np.less_equal)):
        if c.get(key) is None:
            continue
        tv = resolve_time(c[key], s)
        if tv is None:
            return None, f'{key} {c[key]}: no mode switch in this run'
        mask &= cmp(t, tv - 1e-9 if cmp is np.greater_equal else tv + 1e-9)
    return mask, None


def _label_value(c: dict, v: float) -> str:
    if c['series'] == 'mode':
        return 'track' if v == 1.0 else 'search'
    if c['series'] == 'alive':
        return 'true' if v == 1.0 else 'false'
    return f'{v:g}'


def _evaluate_series(c: dict, s: Series) -> dict:
    cols, err = _columns(c, s)
    if err:
        return {'passed': False, 'value': None, 'detail': err}
    t = np.asarray(s.t, float)
    cond = f'{c["series"]} {c["op"]} {_label_value(c, c["value"])}'
    if c['kind'] == 'reach':
        mask, err = _window(c, s, 'by')
        if err:
            return {'passed': False, 'value': None, 'detail': err}
        end_mask, err = _window(dict(c, by=c.get('before')), s, 'by')
        by = resolve_time(c['by'], s)
        firsts, fails = [], []
        for label, x in cols:
            ok = _compare_array(c['op'], x, c['value'])
            hit = np.nonzero(ok & mask)[0]
            if not len(hit):
                fails.append(f'{label} never by {by:g} s')
                firsts.append(None)
                continue
            k = hit[0]
            firsts.append(float(t[k]))
            if c['stay']:
                after = np.nonzero(end_mask & (np.arange(len(t)) >= k) & ~ok)[0]
                if len(after):
                    fails.append(f'{label} reached at {t[k]:g} s, left at {t[after[0]]:g} s')
        got = [f for f in firsts if f is not None]
        value = None if len(got) < len(firsts) else max(got)
        detail = (f'{cond} by {by:g} s: ' + ('; '.join(fails) if fails else
                  ', '.join(f'{lab} at {f:g} s' for (lab, _), f in zip(cols, firsts))))
        return {'passed': not fails, 'value': value, 'detail': detail}
    mask, err = _window(c, s, 'before')
    if err:
        return {'passed': False, 'value': None, 'detail': err}
    n = int(np.count_nonzero(mask))
    if n == 0:
        return {'passed': False, 'value': None, 'detail': f'{cond}: no samples in the window'}
    fracs = []
    for label, x in cols:
        ok = _compare_array(c['op'], x[mask], c['value'])
        fracs.append((float(np.mean(ok)), label, x[mask], t[mask]))
    frac, label, xw, tw = min(fracs, key=lambda f: f[0])
    passed = all(f[0] >= c['fraction'] - 1e-12 for f in fracs)
    detail = f'{cond} in {100 * frac:.1f} % of {n} samples'
    if len(cols) > 1:
        detail += f' (worst {label})'
    detail += f', needed {100 * c["fraction"]:g} %'
    finite = np.isfinite(xw)
    if _base_op(c['op'])[0] in '<>' and np.any(finite):
        mag = np.where(finite, np.abs(xw) if c['op'].startswith('abs') else xw, np.nan)
        k = int(np.nanargmax(mag) if _base_op(c['op'])[0] == '<' else np.nanargmin(mag))
        detail += f'; extreme {xw[k]:.4g} at t = {tw[k]:g} s'
    return {'passed': passed, 'value': frac, 'detail': detail}


def evaluate(conditions: list[dict], metrics: dict, series: Series) -> list[dict]:
    """Verdicts ``[{name, passed, value, detail}]``, one per condition, in order."""
    from auv_sweep.table import flatten
    flat = flatten(metrics)
    out = []
    for c in conditions:
        v = _evaluate_metric(c, flat) if c['kind'] == 'metric' else _evaluate_series(c, series)
        out.append({'name': c['name'], **v})
    return out
