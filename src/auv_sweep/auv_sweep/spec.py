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
Sweep specs: parse, check, expand into cases and key them.  Pure (no ROS, no Dask).

A spec is YAML::

    base: scenario1              # a shipped scenario name, or a path (relative to the spec)
    description: ...             # optional
    set:                         # dotted scenario keys applied to every case
      time.duration: 120.0
      acomms.enabled: true
    seeds: [1, 2, 3]             # every design point runs once per seed (top-level `seed`)
    grid:                        # full factorial over dotted scenario keys
      acomms.loss_prob: [0.0, 0.1, 0.3, 0.5]
      acomms.modem_latency: [0.0, 1.0, 2.0, 4.0]
    # or, instead of grid, a seeded random design:
    # samples: {n: 200, seed: 7, method: lhs, ranges: {formation.W: [6.0, 16.0]}}
    conditions: conditions/formation.yaml   # optional, relative to the spec
    metrics: [formation.spacing_error_max_after_switch_m]   # optional, for the figures

A dotted key maps into the scenario's nested sections (``acomms.loss_prob`` ->
``acomms: {loss_prob: ...}``, ``formation.search.along``); ``seed`` is set through
``seeds`` only.  ``samples``: ``method: lhs`` (default; Latin hypercube,
``scipy.stats.qmc``) or ``random`` (independent uniform draws), both from ``seed``; a range
of two integers draws integers, otherwise floats rounded to 6 significant digits.

Every case is validated by the scenario loader before anything runs; a bad key or value
raises :class:`SpecError`, one line naming the spec, the key, expected and found.
"""

from __future__ import annotations

from dataclasses import dataclass, field
import itertools
import math
from pathlib import Path
import re

from auv_sweep import backends
from auv_sweep.hashing import case_key

SPEC_KEYS = ('base', 'description', 'set', 'seeds', 'grid', 'samples', 'conditions',
             'metrics')
SAMPLE_KEYS = ('n', 'seed', 'method', 'ranges')
_DOTTED = re.compile(r'^[A-Za-z_][A-Za-z0-9_]*(\.[A-Za-z_][A-Za-z0-9_]*)*$')


class SpecError(ValueError):
    """A sweep spec is missing, malformed, or makes an invalid case (one line)."""


@dataclass
class Case:
    """One run of a sweep: a design point and a seed."""

    index: int
    params: dict                  # dotted key -> value, the design's columns
    seed: int
    overrides: dict               # nested mapping merged over the base
    data: dict = field(repr=False, default_factory=dict)   # the resolved scenario
    key: str = ''


@dataclass
class Spec:
    path: Path
    text: str
    base: str
    base_path: Path
    description: str
    # the spec file's ``set:`` section under its own name (a public field of Spec)
    set: dict  # noqa: A003
    seeds: list | None
    design: str                    # 'grid' | 'samples' | 'seeds'
    grid: dict
    samples: dict | None
    conditions: Path | None
    metrics: list

    @property
    def keys(self) -> list[str]:
        """Return the design's columns (grid axes or sampled keys), in spec order."""
        if self.design == 'grid':
            return list(self.grid)
        if self.design == 'samples':
            return list(self.samples['ranges'])
        return []


def _fmt(v) -> str:
    return repr(v)


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _int(v) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def nest(dotted: dict) -> dict:
    """``{'a.b': 1, 'a.c': 2, 'd': 3}`` -> ``{'a': {'b': 1, 'c': 2}, 'd': 3}``."""
    out: dict = {}
    for key, value in dotted.items():
        parts = key.split('.')
        node = out
        for p in parts[:-1]:
            node = node.setdefault(p, {})
        node[parts[-1]] = value
    return out


def find_spec_path(name_or_path) -> Path:
    """Find a spec by path, or by a name shipped in ``share/auv_sweep/config/sweeps/``."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    if p.parent == Path('.'):
        shipped = backends.find_sweep_spec(p.name)
        if shipped is not None:
            return shipped
    raise SpecError(f'{name_or_path}: no such sweep spec; expected a YAML file or the name '
                    f'of one in share/auv_sweep/config/sweeps/')


def _check_dotted(src: str, where: str, key) -> None:
    if not isinstance(key, str) or not _DOTTED.match(key):
        raise SpecError(f'{src}: {where}: expected a dotted scenario key such as '
                        f'acomms.loss_prob, found {key!r}')
    if key == 'seed' or key.startswith('seed.'):
        raise SpecError(f'{src}: {where}: expected a scenario key other than seed (seeds '
                        f'go in the top-level seeds list), found {key!r}')


def _resolve_base(src: Path, base) -> Path:
    if not isinstance(base, str) or not base:
        raise SpecError(f'{src}: base: expected a shipped scenario name or a path, found '
                        f'{base!r}')
    beside = (src.parent / base)
    if beside.is_file():
        return beside.resolve()
    try:
        return backends.scenario_file(base)
    except backends.ScenarioInvalid as exc:
        raise SpecError(f'{src}: base: expected a shipped scenario name or a scenario '
                        f'file, found {base!r} ({exc.detail})') from None


def parse_spec(raw, src: Path, text: str = '') -> Spec:
    """Check the spec's own structure (types, shapes); the scenario checks come later."""
    s = str(src)
    if not isinstance(raw, dict):
        raise SpecError(f'{s}: expected a YAML mapping at the top level, found '
                        f'{type(raw).__name__}')
    for key in raw:
        if key not in SPEC_KEYS:
            raise SpecError(f'{s}: unknown key {key}; expected one of: {", ".join(SPEC_KEYS)}')
    if 'base' not in raw:
        raise SpecError(f'{s}: missing key base; expected a shipped scenario name or a path')
    base_path = _resolve_base(src, raw['base'])
    desc = raw.get('description', '')
    if not isinstance(desc, str):
        raise SpecError(f'{s}: description: expected a string, found {desc!r}')
    sets = raw.get('set') or {}
    if not isinstance(sets, dict):
        raise SpecError(f'{s}: set: expected a mapping of dotted scenario keys to values, '
                        f'found {sets!r}')
    for key in sets:
        _check_dotted(s, f'set key {key!r}', key)
    seeds = raw.get('seeds')
    if seeds is not None:
        if not (isinstance(seeds, list) and seeds and all(_int(x) and x >= 0 for x in seeds)):
            raise SpecError(f'{s}: seeds: expected a non-empty list of integers >= 0, found '
                            f'{seeds!r}')
        if len(set(seeds)) != len(seeds):
            raise SpecError(f'{s}: seeds: expected distinct seeds, found {seeds!r}')
    if 'grid' in raw and 'samples' in raw:
        raise SpecError(f'{s}: grid and samples: expected one design, found both')
    grid, samples, design = {}, None, 'seeds'
    if 'grid' in raw:
        design = 'grid'
        grid = raw['grid']
        if not isinstance(grid, dict) or not grid:
            raise SpecError(f'{s}: grid: expected a mapping of dotted scenario keys to lists '
                            f'of values, found {grid!r}')
        for key, values in grid.items():
            _check_dotted(s, f'grid key {key!r}', key)
            if not isinstance(values, list) or not values:
                raise SpecError(f'{s}: grid.{key}: expected a non-empty list of values, '
                                f'found {values!r}')
            seen = []
            for v in values:
                if v in seen:
                    raise SpecError(f'{s}: grid.{key}: expected distinct values, found '
                                    f'{v!r} twice')
                seen.append(v)
    elif 'samples' in raw:
        design = 'samples'
        samples = raw['samples']
        if not isinstance(samples, dict):
            raise SpecError(f'{s}: samples: expected a mapping with n, seed, ranges, found '
                            f'{samples!r}')
        for key in samples:
            if key not in SAMPLE_KEYS:
                raise SpecError(f'{s}: unknown key samples.{key}; expected one of: '
                                f'{", ".join(SAMPLE_KEYS)}')
        n = samples.get('n')
        if not (_int(n) and n >= 1):
            raise SpecError(f'{s}: samples.n: expected an integer >= 1, found {n!r}')
        seed = samples.get('seed', 0)
        if not (_int(seed) and seed >= 0):
            raise SpecError(f'{s}: samples.seed: expected an integer >= 0, found {seed!r}')
        method = samples.get('method', 'lhs')
        if method not in ('lhs', 'random'):
            raise SpecError(f'{s}: samples.method: expected lhs or random, found {method!r}')
        ranges = samples.get('ranges')
        if not isinstance(ranges, dict) or not ranges:
            raise SpecError(f'{s}: samples.ranges: expected a mapping of dotted scenario keys '
                            f'to [low, high], found {ranges!r}')
        for key, r in ranges.items():
            _check_dotted(s, f'samples.ranges key {key!r}', key)
            if not (isinstance(r, list) and len(r) == 2 and all(_num(x) for x in r)
                    and r[0] <= r[1]):
                raise SpecError(f'{s}: samples.ranges.{key}: expected [low, high] with '
                                f'finite numbers low <= high, found {r!r}')
        samples = {'n': n, 'seed': seed, 'method': method, 'ranges': dict(ranges)}
    design_keys = list(grid) if design == 'grid' else (
        list(samples['ranges']) if design == 'samples' else [])
    for key in design_keys:
        if key in sets:
            raise SpecError(f'{s}: {design}.{key}: expected a key not also in set, found it '
                            f'in both')
    every = list(sets) + design_keys
    for a, b in itertools.permutations(every, 2):
        if b.startswith(a + '.'):
            raise SpecError(f'{s}: key {b!r}: expected keys that do not overlap, found it '
                            f'inside {a!r}')
    cond = raw.get('conditions')
    cond_path = None
    if cond is not None:
        if not isinstance(cond, str) or not cond:
            raise SpecError(f'{s}: conditions: expected a path to a conditions file, found '
                            f'{cond!r}')
        cond_path = Path(cond) if Path(cond).is_absolute() else (src.parent / cond)
        if not cond_path.is_file():
            raise SpecError(f'{s}: conditions: expected a conditions file, found no file '
                            f'{cond_path}')
    metrics = raw.get('metrics', [])
    if isinstance(metrics, str):
        metrics = [metrics]
    if not (isinstance(metrics, list) and all(isinstance(m, str) and m for m in metrics)):
        raise SpecError(f'{s}: metrics: expected a metric name or a list of them, found '
                        f'{metrics!r}')
    return Spec(path=src, text=text, base=raw['base'], base_path=base_path, description=desc,
                set=dict(sets), seeds=list(seeds) if seeds is not None else None,
                design=design, grid=dict(grid), samples=samples, conditions=cond_path,
                metrics=list(metrics))


def load_spec(name_or_path) -> Spec:
    """Read and structurally check a spec (:func:`parse_spec`)."""
    from auv_common.core.util import YamlFileError, parse_yaml_strict, read_text_utf8
    path = find_spec_path(name_or_path)
    try:
        text = read_text_utf8(path)
        raw = parse_yaml_strict(text, path)
    except OSError as exc:
        raise SpecError(f'{path}: cannot read: {exc.strerror or exc}') from None
    except YamlFileError as exc:
        raise SpecError(str(exc)) from None
    return parse_spec(raw, path, text)


# -- the design ----------------------------------------------------------------------------------

def _round6(x: float) -> float:
    return float(f'{x:.6g}')


def design_points(spec: Spec) -> list[dict]:
    """Return the design's points (``{dotted key: value}``) in order, before seeds."""
    if spec.design == 'grid':
        keys = list(spec.grid)
        return [dict(zip(keys, combo)) for combo in itertools.product(*spec.grid.values())]
    if spec.design == 'seeds':
        return [{}]
    import numpy as np
    smp = spec.samples
    keys = list(smp['ranges'])
    rng = np.random.default_rng(smp['seed'])
    if smp['method'] == 'lhs':
        from scipy.stats import qmc
        u = qmc.LatinHypercube(d=len(keys), rng=rng).random(smp['n'])
    else:
        u = rng.random((smp['n'], len(keys)))
    points = []
    for row in u:
        p = {}
        for key, x in zip(keys, row):
            lo, hi = smp['ranges'][key]
            if _int(lo) and _int(hi):
                p[key] = int(min(hi, lo + math.floor(x * (hi - lo + 1))))
            else:
                p[key] = _round6(lo + x * (hi - lo))
        points.append(p)
    return points


def expand(spec: Spec) -> list[Case]:
    """Every case (design points x seeds), unvalidated (no scenario data yet)."""
    cases = []
    for point in design_points(spec):
        for seed in (spec.seeds if spec.seeds is not None else [None]):
            dotted = dict(spec.set)
            dotted.update(point)
            if seed is not None:
                dotted['seed'] = seed
            cases.append(Case(index=len(cases), params=dict(point), seed=seed,
                              overrides=nest(dotted)))
    return cases


# -- validation through the scenario loader -------------------------------------------------------

def _scenario_key_of(detail: str) -> str | None:
    m = re.match(r'^(?:unknown |missing required )?key ([^\s:;]+)', detail)
    return m.group(1) if m else None


def _reword(spec: Spec, where: str, key: str | None, value, exc: backends.ScenarioInvalid
            ) -> SpecError:
    """Reword a loader error as one line naming the spec and its key, expected and found."""
    detail = exc.detail
    skey = _scenario_key_of(detail)
    if key is not None and skey == key:
        # 'key acomms.loss_prob: expected ..., found ...' -> '<where>: expected ..., found ...'
        rest = detail.split(':', 1)[1].strip() if detail.startswith('key ') else detail
        return SpecError(f'{spec.path}: {where}: {rest} (base {exc.src})')
    found = '' if key is None else f' = {_fmt(value)}'
    return SpecError(f'{spec.path}: {where}{found}: {detail} (base {exc.src})')


def resolve(spec: Spec, conditions=None, backend: str = 'runner') -> list[Case]:
    """
    Validate every case through the scenario loader and key it.

    Checks ``set`` alone, then each grid value (or sampled value) alone, then every
    combination, so that an error names the spec key that causes it.

    Raises
    ------
    SpecError
        One line: the spec file, the key (and case), expected and found.

    """
    try:
        backends.resolve_scenario(spec.base_path, nest(spec.set))
    except backends.ScenarioInvalid as exc:
        keys = [k for k in spec.set if _scenario_key_of(exc.detail) == k]
        k = keys[0] if keys else None
        raise _reword(spec, f'set.{k}' if k else 'set', k,
                      spec.set.get(k), exc) from None
    if spec.design == 'grid':
        for key, values in spec.grid.items():
            for i, v in enumerate(values):
                dotted = dict(spec.set)
                dotted[key] = v
                try:
                    backends.resolve_scenario(spec.base_path, nest(dotted))
                except backends.ScenarioInvalid as exc:
                    raise _reword(spec, f'grid.{key}[{i}]', key, v, exc) from None
    cases = expand(spec)
    code = backends.code_version(backend)
    sha_cache: dict = {}
    for c in cases:
        try:
            c.data = backends.resolve_scenario(spec.base_path, c.overrides)
        except backends.ScenarioInvalid as exc:
            label = ', '.join(f'{k} = {_fmt(v)}' for k, v in c.params.items())
            if c.seed is not None:
                label += (', ' if label else '') + f'seed = {c.seed}'
            raise _reword(spec, f'case {c.index} ({label})',
                          None, None, exc) from None
        if c.seed is None:
            c.seed = int(c.data['seed'])
        pfile = c.data['vehicle']['params_file']
        if pfile not in sha_cache:
            sha_cache[pfile] = backends.vehicle_params_sha256(c.data, spec.base_path)
        c.key = case_key(c.data, sha_cache[pfile], code, backend, conditions)
    return cases
