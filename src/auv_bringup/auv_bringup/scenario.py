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
Scenario files: load, validate and scale to N vehicles (pure, no ROS).

A scenario is a YAML file; the shipped ones are installed to ``share/auv_bringup/config``
(``scenario1.yaml`` ... ``scenario3.yaml``, ``lossy_links.yaml``; source in
``src/auv_bringup/config``).  Every key is checked against :data:`SCHEMA`; an error names
the file, the key, what was expected and what was found, in one line (``ScenarioError``,
a ``ValueError``).

The same :class:`Scenario` feeds the monolithic runner (``auv_bringup.runner``) and, via
:mod:`auv_bringup.graph_params`, the ROS 2 parameter file of the node graph, so both run
on the same numbers.

The plant and its defaults
--------------------------
``vehicle.profile`` is the plant: ``seed`` (default), ``coupled`` or ``fossen``.  A file's
top-level sections describe the run on *its own* plant.  :data:`PLANT_DEFAULTS` holds what
a plant needs that the thesis settings do not give it (for ``fossen``: its parameter
file, an LQ design on its own linearisation, integral LOS guidance).  When the scenario is
loaded the layers are merged, later ones winning:

1. for the file's own plant: :data:`PLANT_DEFAULTS` of that plant, then the file's keys
   (the file wins: what it says for its own plant is explicit);
   for another plant (``--plant``, ``overrides={'vehicle': {'profile': ...}}``): the
   file's keys, then :data:`PLANT_DEFAULTS` of the new plant (the file's controller and
   guidance were written for the other plant);
2. the file's own ``plants.<plant>`` section, if any: what the file says explicitly for
   that plant (e.g. ``plants: {fossen: {controller: {ki: 1.0}}}``);
3. ``overrides`` (tests; :func:`cli_overrides` of the ``--plant`` / ``--current`` options).

So ``--plant fossen`` alone runs the fossen plant with its own controller and guidance,
and a scenario can still say otherwise for it.  The seed and coupled plants have no
defaults: their runs are exactly as before.

"""

from __future__ import annotations

import copy
from dataclasses import dataclass, field
import math
from pathlib import Path
from typing import Any

from auv_common.core.util import find_config, load_yaml_strict, YamlFileError
from auv_lq_controller.lq import PRINTED_K

REQUIRED = object()


class ScenarioError(ValueError):
    """A scenario file is missing, malformed or holds an invalid value."""


def _num(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _pos(v):
    return _num(v) and v > 0


def _nonneg(v):
    return _num(v) and v >= 0


def _prob(v):
    return _num(v) and 0.0 <= v <= 1.0


def _int_pos(v):
    return isinstance(v, int) and not isinstance(v, bool) and v >= 1


def _int_nonneg(v):
    return isinstance(v, int) and not isinstance(v, bool) and v >= 0


def _str(v):
    return isinstance(v, str) and v != ''


def _choice(*options):
    def check(v):
        return v in options
    check.expected = 'one of ' + ', '.join(repr(o) for o in options)
    return check


def _vec(n, elem=_num):
    def check(v):
        return isinstance(v, (list, tuple)) and len(v) == n and all(elem(x) for x in v)
    check.expected = f'a list of {n} finite numbers'
    return check


def _mat(rows, cols):
    def check(v):
        return (isinstance(v, list) and len(v) == rows
                and all(_vec(cols)(r) for r in v))
    check.expected = f'a list of {rows} rows of {cols} finite numbers'
    return check


def _bool(v):
    return isinstance(v, bool)


def _pos_or_inf(v):
    return isinstance(v, (int, float)) and not isinstance(v, bool) and not math.isnan(v) \
        and v > 0


def _grace(v):
    return v is None or _nonneg(v)


def _failures(v):
    return isinstance(v, list) and all(isinstance(f, dict) for f in v)


def _waypoints(v):
    return isinstance(v, list) and len(v) >= 1 and all(_vec(2)(p) for p in v)


def _limits(v):
    return v is None or (_vec(2)(v) and v[0] <= v[1])


def _pos_or_inf_s(v):
    return _pos_or_inf(v)


def _seed_or_null(v):
    return v is None or _int_nonneg(v)


_pos.expected = 'a positive number'
_nonneg.expected = 'a number >= 0'
_num.expected = 'a finite number'
_prob.expected = 'a probability in [0, 1]'
_int_pos.expected = 'an integer >= 1'
_int_nonneg.expected = 'an integer >= 0'
_str.expected = 'a non-empty string'
_waypoints.expected = 'a list of [x, y] pairs (m)'
_bool.expected = 'true or false'
_pos_or_inf.expected = 'a positive number (m) or .inf (unlimited)'
_grace.expected = 'a number >= 0 (s), or null (= peers.lost_timeout)'
_failures.expected = 'a list of mappings {vehicle, t, rejoin, motion}'
_limits.expected = 'null or a list [min, max] of two finite numbers, min <= max'
_pos_or_inf_s.expected = 'a positive time (s) or .inf (no mean reversion)'
_seed_or_null.expected = 'an integer >= 0, or null (the scenario seed)'

PLANTS = ('seed', 'coupled', 'fossen')

# What a plant needs that the thesis settings do not give it (module docstring, "The
# plant and its defaults").  fossen (README "A REMUS 100 in a current"): an unmasked LQ gain
# on its own linearisation at the straight-line point of (vehicle speed, reference heading),
# re-linearised every 0.25 m/s / 10 deg, Bryson weights (0.1 m/s, 0.32 m, 5.7 deg; 10 N,
# 15 deg); the improved law on its drag curve with a faster integral (ki 2 N/(m s), 15 N:
# a 0.5 m/s head current costs 10.7 N of drag at 1.5 m/s), the law's position error bounded
# to 3 m; ILOS guidance with a look-ahead of 15 m (its turning radius is 21 m at full
# rudder: 10 m made a wing weave at full rudder after scenario 3's turn in a current).
PLANT_DEFAULTS: dict[str, dict] = {
    'seed': {},
    'coupled': {},
    'fossen': {
        'vehicle': {'params_file': 'remus100_fossen.yaml'},
        'controller': {
            'law': 'improved', 'gain_policy': 'scheduled', 'sched_on': 'mixed',
            'mask': 'auto', 'Q_diag': [100.0, 0.0, 0.0, 10.0, 10.0, 100.0],
            'R_diag': [0.01, 14.6], 'along_gain': 5.0, 'ki': 2.0, 'integral_limit': 15.0,
            'position_error_max': 3.0,
        },
        'formation': {'lookahead': 15.0, 'guidance': 'ilos', 'ilos_kappa': 1.0,
                      'ilos_band': 0.5},
    },
}

# keys of one item of the top-level ``failures`` list: (check, default)
FAILURE_KEYS: dict[str, tuple] = {
    'vehicle': (_int_nonneg, REQUIRED),
    't': (_nonneg, REQUIRED),
    'rejoin': (lambda v: v is None or _nonneg(v), None),
    'motion': (_choice('drift', 'freeze'), 'drift'),
}
FAILURE_KEYS['rejoin'][0].expected = 'a time (s) after t, or null (never)'

# key: (check, default). REQUIRED marks keys that must be present.
SCHEMA: dict[str, dict[str, tuple]] = {
    '': {
        'name': (_str, REQUIRED),
        'description': (lambda v: isinstance(v, str), ''),
        'seed': (_int_nonneg, 0),
        # vehicle losses, [{vehicle: 0, t: 60.0, rejoin: null, motion: drift}]: from t the
        # vehicle's planner and controller stop (nothing published, nothing heard); its
        # hull drifts with zero thrust and rudder (or its state freezes), until rejoin (s):
        # planner restarted, controller resumed (auv_bringup.runner)
        'failures': (_failures, []),
    },
    'time': {
        'dt': (_pos, REQUIRED),
        'duration': (_pos, REQUIRED),
        'substeps': (_int_pos, 1),
    },
    'vehicle': {
        'params_file': (_str, 'remus100.yaml'),  # fossen: remus100_fossen.yaml (PLANT_DEFAULTS)
        'profile': (_choice(*PLANTS), 'seed'),
        'fins': (_choice('code', 'table'), 'code'),
        # rated speed (m/s) of the planners' speed reference; null = U_max of params_file
        'u_max': (lambda v: v is None or _pos(v), None),
    },
    'controller': {
        'law': (_choice('seed', 'improved'), 'seed'),
        'gain_policy': (_choice('printed', 'fixed', 'scheduled'), 'fixed'),
        # the gain of gain_policy: printed (section 4.8), 2 rows of 6
        'K_printed': (_mat(2, 6), [list(r) for r in PRINTED_K]),
        'Q_diag': (_vec(6, _nonneg), [0.0, 0.0, 0.0, 500.0, 500.0, 1500.0]),
        'R_diag': (_vec(2, _pos), [5.0, 500.0]),
        'range_gain': (_nonneg, 5.0),
        'sched_heading_deg': (_pos, 10.0),
        'sched_speed': (_pos, 0.25),
        'sched_on': (_choice('reference', 'state', 'mixed'), 'reference'),
        'mask': (_choice('auto', 'true', 'false'), 'auto'),
        'uss': (_nonneg, 0.0),
        'along_gain': (_nonneg, 5.0),
        'ki': (_nonneg, 0.5),
        'integral_limit': (_nonneg, 5.0),
        'position_error_max': (_pos_or_inf, math.inf),  # m, bound on the law's position error
    },
    'estimator': {
        'method': (_choice('finite_difference', 'kalman'), 'finite_difference'),
        'q': (_nonneg, 0.01),
    },
    'formation': {
        'n_vehicles': (_int_pos, 3),
        'L': (_pos, 15.0),
        'W': (_pos, 10.0),
        'search_heading_deg': (_num, REQUIRED),
        'search_speed': (_pos, REQUIRED),
        'lead_start': (_vec(2), [0.0, 0.0]),
        'initial_speed': (_pos, 0.1),
        'lookahead': (_nonneg, 10.0),
        # heading law in a current (formation_planner.guidance): lookahead | ilos
        'guidance': (_choice('lookahead', 'ilos'), 'lookahead'),
        'ilos_kappa': (_pos, 0.4),             # m/s, ILOS integral gain
        'ilos_max_correction_deg': (_pos, 30.0),  # deg, bound of the integral's correction
        'ilos_band': (_pos_or_inf, 2.0),       # m, integrate only within it (.inf: always)
    },
    'formation.search': {
        'type': (_choice('triangle', 'line_abreast', 'slots'), 'triangle'),
        'along': (_pos, 10.0),
        'cross': (_pos, 10.0),
        'slots': (lambda v: isinstance(v, list) and all(_vec(2)(s) for s in v), []),
    },
    'formation.track': {
        'type': (_choice('line_abreast', 'triangle', 'slots'), 'line_abreast'),
        'along': (_pos, 10.0),
        'cross': (_pos, 10.0),
        'slots': (lambda v: isinstance(v, list) and all(_vec(2)(s) for s in v), []),
    },
    'target': {
        'x0': (_num, REQUIRED),
        'y0': (_num, REQUIRED),
        'heading_deg': (_num, REQUIRED),
        'speed': (_pos, REQUIRED),
        'mode': (_choice('constant', 'turn', 'waypoints'), 'constant'),
        't_turn': (_nonneg, 0.0),
        'heading2_deg': (_num, 0.0),
        'max_turn_rate_deg': (_pos, 3.0),
        'waypoints': (_waypoints, [[0.0, 0.0]]),
        'acceptance_radius': (_pos, 5.0),
    },
    'sonar': {
        'detection_radius': (_pos, 45.0),
        'range_noise_std': (_nonneg, 0.0),
        'bearing_noise_std_deg': (_nonneg, 0.0),
        'p_detect': (_prob, 1.0),
        'ping_interval': (_int_pos, 1),
    },
    # acoustic channel between every pair of vehicles (auv_acomms, the acoustic_channel
    # node; the medium keys bit_rate .. tdma are off by default)
    'acomms': {
        'enabled': (_bool, False),             # false: perfect links (the thesis)
        'sound_speed': (_pos, 1500.0),         # m/s
        'modem_latency': (_nonneg, 0.0),       # s, added to range / sound_speed
        'max_range': (_pos_or_inf, math.inf),  # m
        'loss_prob': (_prob, 0.0),             # loss at zero range
        'loss_range_exponent': (_nonneg, 0.0),  # p = p0 + (1-p0)(r/max_range)^e; 0 = off
        'min_interval': (_nonneg, 0.0),        # s between one sender's messages (modem rate)
        'max_bytes': (_int_nonneg, 0),         # bytes per message, 0 = unlimited
        'oversize': (_choice('truncate', 'drop'), 'truncate'),
        'bit_rate': (_nonneg, 0.0),            # bit/s: frames last 8 size / rate; 0 = none
        'half_duplex': (_bool, False),         # deaf while sending; overlaps collide
        'tx_jitter': (_nonneg, 0.0),           # s, uniform random start delay of a frame
        'tdma_slot': (_nonneg, 0.0),           # s per vehicle, index order; 0 = no TDMA
        'tdma_guard': (_nonneg, 0.0),          # s silent at the end of each slot
    },
    # the water (auv_dynamics_sim.current): map frame, direction the water moves toward,
    # counter-clockwise from x; applied by the dynamics of every vehicle, not to the target
    # (its track is over ground)
    'current': {
        'model': (_choice('constant', 'random_walk'), 'constant'),
        'speed': (_nonneg, 0.0),               # m/s (random walk: mean and initial value)
        'direction_deg': (_num, 0.0),          # deg (random walk: mean and initial value)
        'speed_sigma': (_nonneg, 0.0),         # (m/s)/sqrt(s), random walk diffusion
        'direction_sigma_deg': (_nonneg, 0.0),  # deg/sqrt(s)
        'speed_tau_s': (_pos_or_inf_s, 100.0),  # s, correlation time (MSS SIMremus100: 100)
        'direction_tau_s': (_pos_or_inf_s, 200.0),  # s (SIMremus100: 200)
        'speed_limits': (_limits, None),       # [min, max] m/s; null: [0, unlimited]
        'direction_limits_deg': (_limits, None),  # [min, max] deg; null: unbounded
        'sample_interval_s': (_pos, 1.0),      # s, linear in between (SIMremus100: 1 s)
        'seed': (_seed_or_null, None),         # null: the scenario seed
    },
    # lost and late vehicles (formation_planner.planner)
    'peers': {
        'stale_timeout': (_pos, 2.0),          # s: older than this -> 'stale', extrapolated
        'lost_timeout': (_pos, 6.0),           # s: older than this -> lost, slots re-formed
        'startup_grace': (_grace, None),       # s: unheard vehicles presumed alive (null =
                                               # lost_timeout)
        'slot_policy': (_choice('nearest', 'index'), 'nearest'),
    },
}
for _sec in SCHEMA['formation.search'], SCHEMA['formation.track']:
    _sec['slots'][0].expected = 'a list of [along, cross] pairs (m)'
SCHEMA['']['description'][0].expected = 'a string'
SCHEMA['vehicle']['u_max'][0].expected = 'a positive speed (m/s), or null (U_max of params_file)'
_SECTIONS = [s for s in SCHEMA if s]


@dataclass(frozen=True)
class Scenario:
    """A validated scenario: ``data`` is the full nested dict with defaults filled in."""

    name: str
    path: Path
    data: dict = field(repr=False)

    # convenience accessors -------------------------------------------------
    @property
    def dt(self) -> float:
        return float(self.data['time']['dt'])

    @property
    def n_steps(self) -> int:
        return int(round(self.data['time']['duration'] / self.dt))

    @property
    def n_vehicles(self) -> int:
        return int(self.data['formation']['n_vehicles'])

    @property
    def seed(self) -> int:
        return int(self.data['seed'])

    def section(self, name: str) -> dict:
        node = self.data
        for part in name.split('.'):
            node = node[part]
        return node


def resolve_scenario_path(name_or_path) -> Path:
    """``scenario1`` / ``scenario1.yaml`` / a path -> an existing file path."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    name = p.name if p.suffix in ('.yaml', '.yml') else p.name + '.yaml'
    if p.parent != Path('.') and not p.exists():
        raise ScenarioError(f'{p}: scenario file not found')
    try:
        return find_config(name, 'auv_bringup')
    except FileNotFoundError:
        shipped = sorted(x.stem for x in
                         find_config('scenario1.yaml', 'auv_bringup').parent.glob('*.yaml'))
        raise ScenarioError(
            f'{name_or_path}: unknown scenario; expected a file path or one of '
            f'{", ".join(shipped)}') from None


def _check_section(src: str, sec: str, given: Any, out: dict) -> None:
    spec = SCHEMA[sec]
    label = sec + '.' if sec else ''
    if given is None:
        given = {}
    if not isinstance(given, dict):
        raise ScenarioError(f'{src}: key {sec!r}: expected a mapping, found {given!r}')
    nested = {s.split('.', 1)[1] for s in SCHEMA if sec and s.startswith(sec + '.')
              and s.count('.') == sec.count('.') + 1}
    if not sec:
        nested = {s for s in SCHEMA if s and '.' not in s}
    for key in given:
        if key not in spec and key not in nested:
            known = ', '.join(sorted(list(spec) + list(nested)))
            raise ScenarioError(
                f'{src}: unknown key {label}{key}; expected one of: {known}')
    for key, (check, default) in spec.items():
        if key in given:
            value = given[key]
            if not check(value):
                expected = getattr(check, 'expected', 'a valid value')
                raise ScenarioError(
                    f'{src}: key {label}{key}: expected {expected}, found {value!r}')
            out[key] = value
        elif default is REQUIRED:
            raise ScenarioError(f'{src}: missing required key {label}{key}')
        else:
            out[key] = copy.deepcopy(default)


def validate_data(raw: Any, src: str) -> dict:
    """
    Check a parsed scenario mapping against :data:`SCHEMA`; return it with defaults.

    A ``plants`` section still in ``raw`` (a stored scenario file) is resolved first, for
    the file's own plant (:func:`resolve_plant`).
    """
    if isinstance(raw, dict) and 'plants' in raw:
        raw = resolve_plant(raw, {}, src)
    if not isinstance(raw, dict):
        raise ScenarioError(f'{src}: expected a YAML mapping at the top level, found '
                            f'{type(raw).__name__}')
    data: dict = {}
    _check_section(src, '', raw, data)
    for sec in _SECTIONS:
        parts = sec.split('.')
        given = raw
        for p in parts:
            given = given.get(p) if isinstance(given, dict) else None
        target = data
        for p in parts[:-1]:
            target = target[p]
        target[parts[-1]] = {}
        _check_section(src, sec, given, target[parts[-1]])
    # cross-field checks
    n = data['formation']['n_vehicles']
    for which in ('search', 'track'):
        f = data['formation'][which]
        if f['type'] == 'slots' and len(f['slots']) < n:
            raise ScenarioError(
                f'{src}: key formation.{which}.slots: expected at least {n} slots '
                f'(n_vehicles), found {len(f["slots"])}')
    _check_peers_acomms(src, data)
    _check_current(src, data['current'])
    data['failures'] = _check_failures(src, data['failures'], n)
    if data['time']['duration'] < data['time']['dt']:
        raise ScenarioError(
            f'{src}: key time.duration: expected >= time.dt ({data["time"]["dt"]}), found '
            f'{data["time"]["duration"]}')
    return data


def loss_free_age(data: dict) -> float:
    """
    Return the largest age (s) of the newest message on a loss-free link of the channel.

    ``modem_latency + max(min_interval, dt) + dt`` (+ ``max_range / sound_speed`` when the
    range is limited); ``dt`` for perfect links.
    """
    a = data['acomms']
    dt = float(data['time']['dt'])
    if not a['enabled']:
        return dt
    age = a['modem_latency'] + max(a['min_interval'], dt) + dt
    if math.isfinite(a['max_range']):
        age += a['max_range'] / a['sound_speed']
    return float(age)


def _check_peers_acomms(src: str, data: dict) -> None:
    p = data['peers']
    a = data['acomms']
    if p['stale_timeout'] > p['lost_timeout']:
        raise ScenarioError(
            f'{src}: key peers.stale_timeout: expected <= peers.lost_timeout '
            f'({p["lost_timeout"]}), found {p["stale_timeout"]}')
    if a['loss_range_exponent'] > 0 and not math.isfinite(a['max_range']):
        raise ScenarioError(
            f'{src}: key acomms.max_range: expected a finite range when '
            f'acomms.loss_range_exponent > 0, found {a["max_range"]!r}')
    age = loss_free_age(data)
    if a['enabled'] and p['lost_timeout'] <= age:
        raise ScenarioError(
            f'{src}: key peers.lost_timeout: expected > {age:g} s (the age of the newest '
            f'message on a loss-free link: acomms.modem_latency + max(acomms.min_interval, '
            f'dt) + dt [+ max_range / sound_speed]), found {p["lost_timeout"]}')
    if p['startup_grace'] is None:
        p['startup_grace'] = p['lost_timeout']


def _check_current(src: str, c: dict) -> None:
    """Check that the random walk's limits contain its mean (MSS oceanCurrents: same rule)."""
    if c['model'] != 'random_walk':
        return
    lim = c['speed_limits']
    if lim is not None and not (0.0 <= lim[0] <= c['speed'] <= lim[1]):
        raise ScenarioError(
            f'{src}: key current.speed_limits: expected [min, max] with 0 <= min <= '
            f'current.speed ({c["speed"]:g} m/s) <= max, found {lim!r}')
    lim = c['direction_limits_deg']
    d = c['direction_deg']
    if lim is not None and not (d - 180.0 <= lim[0] <= d <= lim[1] <= d + 180.0):
        raise ScenarioError(
            f'{src}: key current.direction_limits_deg: expected [min, max] with '
            f'current.direction_deg - 180 <= min <= current.direction_deg ({d:g} deg) <= max '
            f'<= current.direction_deg + 180, found {lim!r}')


def _check_failures(src: str, given: list, n: int) -> list:
    out = []
    for i, item in enumerate(given):
        f = {}
        label = f'failures[{i}]'
        for key in item:
            if key not in FAILURE_KEYS:
                raise ScenarioError(f'{src}: unknown key {label}.{key}; expected one of: '
                                    f'{", ".join(sorted(FAILURE_KEYS))}')
        for key, (check, default) in FAILURE_KEYS.items():
            if key in item:
                if not check(item[key]):
                    raise ScenarioError(f'{src}: key {label}.{key}: expected '
                                        f'{check.expected}, found {item[key]!r}')
                f[key] = item[key]
            elif default is REQUIRED:
                raise ScenarioError(f'{src}: missing required key {label}.{key}')
            else:
                f[key] = default
        if f['vehicle'] >= n:
            raise ScenarioError(f'{src}: key {label}.vehicle: expected an integer in '
                                f'[0, {n - 1}] (formation.n_vehicles), found {f["vehicle"]}')
        if f['rejoin'] is not None and f['rejoin'] <= f['t']:
            raise ScenarioError(f'{src}: key {label}.rejoin: expected a time after '
                                f'{label}.t ({f["t"]}), found {f["rejoin"]}')
        for j, g in enumerate(out):
            if g['vehicle'] != f['vehicle']:
                continue
            g_end = math.inf if g['rejoin'] is None else g['rejoin']
            f_end = math.inf if f['rejoin'] is None else f['rejoin']
            if f['t'] < g_end and g['t'] < f_end:
                raise ScenarioError(
                    f'{src}: key {label}.t: expected a failure of vehicle {f["vehicle"]} '
                    f'outside failures[{j}] ([{g["t"]}, {g_end}] s), found {f["t"]}')
        out.append(f)
    return out


def load_scenario(name_or_path, n_vehicles: int | None = None,
                  duration: float | None = None, overrides: dict | None = None) -> Scenario:
    """
    Load and validate a scenario.

    Parameters
    ----------
    name_or_path : str or Path
        ``scenario1`` (shipped) or a path to a YAML file.
    n_vehicles : int, optional
        Scale the formation to this many vehicles (slots are generated for any n).
    duration : float, optional
        Override ``time.duration`` (s).
    overrides : dict, optional
        Nested mapping merged over the file before validation (e.g. from tests, or
        :func:`cli_overrides`); a plant other than the file's own (``vehicle.profile``)
        brings its :data:`PLANT_DEFAULTS` and the file's ``plants.<plant>`` section
        (module docstring, "The plant and its defaults").

    Raises
    ------
    ScenarioError
        One line naming the file, the key, the expected and the found value.

    """
    path = resolve_scenario_path(name_or_path)
    src = str(path)
    try:
        raw = load_yaml_strict(path)
    except YamlFileError as exc:
        raise ScenarioError(str(exc)) from None
    except OSError as exc:
        raise ScenarioError(f'{src}: cannot read: {exc.strerror}') from None
    raw = resolve_plant(raw, overrides or {}, src)
    if isinstance(raw, dict):
        if n_vehicles is not None:
            raw.setdefault('formation', {})
            if isinstance(raw['formation'], dict):
                raw['formation']['n_vehicles'] = n_vehicles
        if duration is not None:
            raw.setdefault('time', {})
            if isinstance(raw['time'], dict):
                raw['time']['duration'] = duration
    data = validate_data(raw, src)
    return Scenario(name=data['name'], path=path, data=data)


def _profile_of(d: Any) -> Any:
    v = d.get('vehicle') if isinstance(d, dict) else None
    return v.get('profile') if isinstance(v, dict) else None


def resolve_plant(raw: Any, overrides: dict, src: str) -> Any:
    """
    Merge the layers of a scenario for its plant.

    Module docstring, "The plant and its defaults": plant defaults and the file (the file
    wins for its own plant, the defaults for another), the file's ``plants.<plant>``
    section, then ``overrides``.

    The ``plants`` section is checked here (keys and values, errors named
    ``plants.<plant>.<section>.<key>``) and removed.  ``raw`` is not modified.
    """
    if not isinstance(raw, dict):
        return _merge(raw, overrides)
    raw = dict(raw)
    plants = _check_plants(src, raw.pop('plants', None))
    own = _profile_of(raw) or 'seed'
    plant = _profile_of(overrides) or own
    defaults = PLANT_DEFAULTS.get(plant, {}) if isinstance(plant, str) else {}
    merged = _merge(defaults, raw) if plant == own else _merge(raw, defaults)
    merged = _merge(merged, plants.get(plant) or {}) if isinstance(plant, str) else merged
    return _merge(merged, overrides)


def _check_plants(src: str, plants: Any) -> dict:
    """Validate a ``plants: {<plant>: {<section>: {<key>: value}}}`` section."""
    if plants is None:
        return {}
    if not isinstance(plants, dict):
        raise ScenarioError(f'{src}: key plants: expected a mapping of plant names '
                            f'({", ".join(PLANTS)}) to scenario sections, found {plants!r}')
    top = [sec for sec in _SECTIONS if '.' not in sec]
    for name, sections in plants.items():
        if name not in PLANTS:
            raise ScenarioError(f'{src}: unknown key plants.{name}; expected one of: '
                                f'{", ".join(PLANTS)}')
        if sections is None:
            continue
        if not isinstance(sections, dict):
            raise ScenarioError(f'{src}: key plants.{name}: expected a mapping of scenario '
                                f'sections, found {sections!r}')
        for sec, given in sections.items():
            if sec not in top:
                raise ScenarioError(f'{src}: unknown key plants.{name}.{sec}; expected one '
                                    f'of: {", ".join(sorted(top))}')
            if sec == 'vehicle' and isinstance(given, dict) and 'profile' in given:
                raise ScenarioError(f'{src}: key plants.{name}.vehicle.profile: expected '
                                    f'nothing (the plant is vehicle.profile or --plant), '
                                    f'found {given["profile"]!r}')
            _check_partial(src, f'plants.{name}.', sec, given)
    return plants


def _check_partial(src: str, prefix: str, sec: str, given: Any) -> None:
    """Check the keys and values of a partial section (no required keys, no defaults)."""
    if given is None:
        return
    label = prefix + sec
    if not isinstance(given, dict):
        raise ScenarioError(f'{src}: key {label}: expected a mapping, found {given!r}')
    spec = SCHEMA[sec]
    nested = {s.split('.')[-1]: s for s in SCHEMA
              if s.startswith(sec + '.') and s.count('.') == sec.count('.') + 1}
    for key, value in given.items():
        if key in nested:
            _check_partial(src, prefix, nested[key], value)
        elif key in spec:
            check = spec[key][0]
            if not check(value):
                raise ScenarioError(f'{src}: key {label}.{key}: expected '
                                    f'{getattr(check, "expected", "a valid value")}, found '
                                    f'{value!r}')
        else:
            known = ', '.join(sorted(list(spec) + list(nested)))
            raise ScenarioError(f'{src}: unknown key {label}.{key}; expected one of: {known}')


def parse_current(value: Any) -> tuple[float, float]:
    """
    Parse ``--current SPEED,DIRECTION_DEG`` to ``(speed m/s, direction deg)``.

    ``value`` is the option's text (``'0.3,90'``) or a pair of numbers.  The direction is
    the one the water moves toward, map frame, counter-clockwise from x.

    Raises
    ------
    ScenarioError
        One line: ``--current: expected SPEED,DIRECTION_DEG ..., found ...``.

    """
    expected = ('--current: expected SPEED,DIRECTION_DEG (speed >= 0 m/s, direction in deg '
                'the water moves toward, counter-clockwise from map x, e.g. 0.3,90)')
    try:
        if isinstance(value, str):
            parts = [p.strip() for p in value.split(',')]
            if len(parts) != 2:
                raise ValueError
            speed, direction = float(parts[0]), float(parts[1])
        else:
            speed, direction = (float(v) for v in value)
    except (TypeError, ValueError):
        raise ScenarioError(f'{expected}, found {value!r}') from None
    if not (math.isfinite(speed) and math.isfinite(direction) and speed >= 0.0):
        raise ScenarioError(f'{expected}, found {value!r}')
    return speed, direction


def cli_overrides(plant: str | None = None, current: Any = None) -> dict:
    """
    Return the ``--plant`` and ``--current`` options as scenario overrides.

    The options of the launcher and the runner, as the ``overrides=`` of
    :func:`load_scenario`.

    Parameters
    ----------
    plant : {'seed', 'coupled', 'fossen'} or None
        ``vehicle.profile``; a plant other than the file's brings its
        :data:`PLANT_DEFAULTS` (module docstring).
    current : str or (float, float) or None
        ``'SPEED,DIRECTION_DEG'`` (:func:`parse_current`): a constant current, replacing
        the scenario's ``current`` model, speed and direction (and its limits).

    Returns
    -------
    dict
        ``{'vehicle': {'profile': plant}, 'current': {...}}`` (only what was given).

    Raises
    ------
    ScenarioError
        One line naming the option, what is expected and what was found.

    """
    out: dict = {}
    if plant is not None:
        if plant not in PLANTS:
            raise ScenarioError(f'--plant: expected one of {", ".join(PLANTS)}, found '
                                f'{plant!r}')
        out['vehicle'] = {'profile': plant}
    if current is not None:
        speed, direction = parse_current(current)
        out['current'] = {'model': 'constant', 'speed': speed, 'direction_deg': direction,
                          'speed_limits': None, 'direction_limits_deg': None}
    return out


def _merge(base, over):
    if not isinstance(base, dict) or not isinstance(over, dict):
        return copy.deepcopy(over) if over else base
    out = copy.deepcopy(base)
    for k, v in over.items():
        if isinstance(v, dict) and isinstance(out.get(k), dict):
            out[k] = _merge(out[k], v)
        else:
            out[k] = copy.deepcopy(v)
    return out
