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
What the analysis needs to know about a run besides its messages: L, W, slots, dt, limits.

A run records it in a small description, ``run.json`` (written by ``make_params`` into the
run folder and attached to the bag by the recorder)::

    {"format": "auv_run/1", "scenario": "scenario1", "seed": 1, "n_vehicles": 3,
     "dt": 0.05, "n_steps": 3000, "mode": "lockstep", "L": 15.0, "W": 10.0,
     "track_slots": [[0.0, 0.0], [0.0, 10.0], [0.0, -10.0]], "search_slots": [...],
     "thrust_max": 19.845, "rudder_max": 0.2618, "plant": "seed", "current": {...}}

(``plant`` and ``current``: the effective ``vehicle.profile`` and ``current`` section of
the scenario, since the fossen plant and the ocean current; older run.json files lack them.)

Bags recorded before run.json carry the scenario file as an attachment: it is read as plain
YAML for the few keys needed (``name``, ``time.dt``, ``formation.L``, ``W``, ``track``), with
the track formation built by ``formation_planner.formation`` for the vehicles in the bag.
Without either: L = 15 m, W = 10 m, line-abreast slots, dt from the stamps, and a note.

Pure module (yaml, json and the formation core; no ROS).
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
import json
import math
from pathlib import Path
import re
from typing import Any, Optional

from auv_analysis._codecs import find_config
from auv_common.core.util import parse_yaml_strict, read_text_utf8
import numpy as np
import yaml

__all__ = ['RUN_FILE', 'RUN_FORMAT', 'RunInfo', 'from_run_json', 'from_scenario_yaml',
           'defaults', 'from_texts', 'from_argument', 'DEFAULT_L', 'DEFAULT_W']

RUN_FILE = 'run.json'
RUN_FORMAT = 'auv_run/1'
DEFAULT_L = 15.0      # m, section 4.7
DEFAULT_W = 10.0      # m, config/scenario*.yaml
_SCENARIO_NAME = re.compile(r'scenario[^/]*\.ya?ml$')


@dataclass(frozen=True)
class RunInfo:
    """The configuration the metrics need; None = not known (the analysis infers / defaults)."""

    source: str                                 # where it came from, for metrics.json
    scenario: Optional[str] = None
    dt: Optional[float] = None                  # s; None: the median spacing of the stamps
    L: float = DEFAULT_L
    W: float = DEFAULT_W
    track_slots: Optional[np.ndarray] = None    # (N, 2); None: line abreast at W
    thrust_max: Optional[float] = None          # N; None: the Histories default
    rudder_max: Optional[float] = None          # rad
    plant: Optional[str] = None                 # vehicle.profile (seed, coupled, fossen)
    current: Optional[dict] = None              # the scenario's current section
    notes: tuple = field(default=())

    def histories_kwargs(self) -> dict:
        """Keyword arguments of :func:`auv_analysis.histories.histories_from_messages`."""
        return {'dt': self.dt, 'L': self.L, 'W': self.W, 'track_slots': self.track_slots,
                'thrust_max': self.thrust_max, 'rudder_max': self.rudder_max}


def _number(doc: dict, key: str, source: str, positive: bool = True) -> float:
    value = doc.get(key)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(
            value) or (positive and value <= 0):
        raise ValueError(f'{source}: key {key}: expected a positive number, found {value!r}')
    return float(value)


def _slots(value: Any, source: str, key: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.ndim != 2 or arr.shape[1] != 2 or not np.all(np.isfinite(arr)):
        raise ValueError(f'{source}: key {key}: expected a list of [along, cross] pairs, '
                         f'found {value!r}')
    return arr


def from_run_json(text: str, source: str) -> RunInfo:
    """Parse a ``run.json`` text to a :class:`RunInfo`; ValueError (one line) if malformed."""
    try:
        doc = json.loads(text)
    except ValueError as exc:
        raise ValueError(f'{source}: not JSON ({exc})') from None
    if not isinstance(doc, dict) or doc.get('format') != RUN_FORMAT:
        found = doc.get('format') if isinstance(doc, dict) else type(doc).__name__
        raise ValueError(f'{source}: expected a run description (format {RUN_FORMAT}), '
                         f'found {found!r}')
    limits = {k: _number(doc, k, source) for k in ('thrust_max', 'rudder_max') if k in doc}
    plant, water = doc.get('plant'), doc.get('current')
    if plant is not None and not isinstance(plant, str):
        raise ValueError(f'{source}: key plant: expected a string, found {plant!r}')
    if water is not None and not isinstance(water, dict):
        raise ValueError(f'{source}: key current: expected a mapping, found {water!r}')
    return RunInfo(source=source, scenario=doc.get('scenario'), dt=_number(doc, 'dt', source),
                   L=_number(doc, 'L', source), W=_number(doc, 'W', source),
                   track_slots=_slots(doc.get('track_slots'), source, 'track_slots'),
                   plant=plant, current=water, **limits)


def _track_slots(track: Any, n: int, W: float, source: str) -> Optional[np.ndarray]:
    """Track slots of a scenario's ``formation.track`` for ``n`` vehicles (None: default)."""
    from formation_planner.formation import line_abreast, search_triangle
    if not isinstance(track, dict) or track.get('type', 'line_abreast') == 'line_abreast':
        return np.array(line_abreast(n, W).slots, float)
    if track.get('type') == 'triangle':
        return np.array(search_triangle(n, float(track['along']), float(track['cross'])).slots,
                        float)
    return _slots(track.get('slots'), source, 'formation.track.slots')[:n]


def from_scenario_yaml(text: str, n_vehicles: int, source: str) -> Optional[RunInfo]:
    """Read a scenario file as plain YAML (no bringup): RunInfo, or None if not a scenario."""
    try:
        doc = yaml.safe_load(text)
    except yaml.YAMLError:
        return None
    if not (isinstance(doc, dict) and isinstance(doc.get('formation'), dict) and 'name' in doc):
        return None
    form, when = doc['formation'], doc.get('time') or {}
    W = _number(form, 'W', source) if 'W' in form else DEFAULT_W
    dt = _number(when, 'dt', source) if isinstance(when, dict) and 'dt' in when else None
    return RunInfo(source=f'{source} (scenario read as plain YAML)', scenario=str(doc['name']),
                   dt=dt, L=_number(form, 'L', source) if 'L' in form else DEFAULT_L, W=W,
                   track_slots=_track_slots(form.get('track'), n_vehicles, W, source))


def defaults(why: str) -> RunInfo:
    """L = 15 m, W = 10 m, line abreast, dt from the stamps, with a note saying why."""
    text = (f'defaults ({why}): L = {DEFAULT_L:g} m, W = {DEFAULT_W:g} m, line-abreast '
            'slots, dt from the stamps')
    return RunInfo(source=text, notes=(text,))


def from_texts(texts, n_vehicles: int) -> Optional[RunInfo]:
    """
    Return the best description among ``(name, text)`` stored with a bag (run.json first).

    ``name`` ends with the file name (``...attachment:run.json``); scenario-like names first.
    """
    texts = list(texts)
    for name, text in texts:
        if name.endswith(RUN_FILE):
            return from_run_json(text, name)
    texts.sort(key=lambda nt: 0 if _SCENARIO_NAME.search(nt[0]) else 1)
    for name, text in texts:
        found = from_scenario_yaml(text, n_vehicles, name)
        if found is not None:
            return found
    return None


def from_argument(arg: str, n_vehicles: int) -> RunInfo:
    """``--scenario``: a run.json, a scenario YAML path, or a shipped scenario name."""
    path = Path(arg)
    if not path.is_file():
        name = path.name if path.suffix in ('.yaml', '.yml') else path.name + '.yaml'
        try:
            path = find_config(name, 'auv_bringup')     # the shipped scenarios
        except FileNotFoundError:
            raise ValueError(f'--scenario {arg}: expected a run.json, a scenario file or a '
                             'shipped scenario name, found no such file') from None
    text = read_text_utf8(path)                     # one line: file and byte offset
    if path.suffix == '.json':
        info = from_run_json(text, str(path))
    else:
        parse_yaml_strict(text, path)               # one line: a duplicate key, bad YAML
        info = from_scenario_yaml(text, n_vehicles, str(path))
    if info is None:
        raise ValueError(f'--scenario {arg}: expected a scenario (keys name, formation), found '
                         f'{path} without them')
    return replace(info, source=f'--scenario {arg}')
