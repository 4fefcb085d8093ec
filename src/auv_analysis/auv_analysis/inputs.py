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
The two inputs of the analysis: a monolithic-runner folder and a recorded bag.

A bag is read with :class:`auv_bag.reader.BagReader` as raw CDR bytes (no deserialization:
:mod:`auv_analysis.histories` decodes them with the graph's codecs); its run description
(L, W, slots, dt) comes from the ``run.json`` attachment, else the scenario attachment, else
``--scenario``, else defaults (:mod:`auv_analysis.run_info`).

Pure module (no ROS).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import json
from pathlib import Path
import re
from typing import Optional

from auv_analysis import run_info
from auv_analysis.histories import AnalyzeError, histories_from_messages, route
from auv_analysis.metrics import Histories
import numpy as np

__all__ = ['Loaded', 'RUNNER_FILE', 'classify', 'load_run_folder', 'load_bag', 'stored_texts']

RUNNER_FILE = 'histories.npz'
_RUNNER_KEYS = ('t', 'x', 'tau', 'x_ref', 'target', 'mode', 'lead', 'L', 'W')
_ODOM = re.compile(r'^/auv(\d+)/odom$')


@dataclass
class Loaded:
    """A run's histories and where they came from."""

    histories: Histories
    kind: str                              # 'runner' | 'bag'
    scenario: Optional[str] = None
    config: Optional[str] = None           # where L, W, slots and dt came from (bags)
    plant: Optional[str] = None            # vehicle.profile, when the run says (run.json)
    notes: list = field(default_factory=list)
    topics: list = field(default_factory=list)


def one_line(exc: BaseException) -> str:
    text = ' '.join(str(exc).split())
    return text or type(exc).__name__


def classify(path: Path) -> str:
    """``'runner'`` or ``'bag'`` for an input path, or raise :class:`AnalyzeError`."""
    if not path.exists():
        raise AnalyzeError(f'{path}: no such file or folder; expected a runner output '
                           f'folder (histories.npz) or a bag (folder or .mcap), found nothing')
    if path.is_file():
        if path.suffix == '.mcap':
            return 'bag'
        if path.name == RUNNER_FILE:
            raise AnalyzeError(f'{path}: a file; expected its folder (runner output), '
                               f'found the histories file itself')
        raise AnalyzeError(f'{path}: not a bag; expected a .mcap file or a folder, found a '
                           f'{path.suffix or "suffix-less"} file')
    if (path / RUNNER_FILE).is_file():
        return 'runner'
    if (path / 'metadata.yaml').is_file() or any(path.glob('*.mcap')):
        return 'bag'
    entries = sorted(p.name for p in path.iterdir())
    found = ('an empty folder' if not entries else
             'a folder holding ' + ', '.join(entries[:6]) + (', ...' if len(entries) > 6
                                                             else ''))
    raise AnalyzeError(f'{path}: not a run folder or a bag; expected {RUNNER_FILE} (runner '
                       f'output), metadata.yaml or *.mcap (bag), found {found}')


def _npz_arrays(npz: Path) -> tuple[dict, Optional[np.ndarray], dict]:
    """
    Return the arrays of a runner histories file.

    The required arrays, ``track_slots`` (or None) and the optional arrays (``current``,
    ``thrust_max``, ``rudder_max``).
    """
    try:
        with np.load(npz) as d:
            missing = [k for k in _RUNNER_KEYS if k not in d.files]
            if missing:
                raise AnalyzeError(f'{npz}: not a runner histories file; expected arrays '
                                   f'{", ".join(_RUNNER_KEYS)}, found {", ".join(d.files)}')
            a = {k: d[k] for k in _RUNNER_KEYS}
            try:
                slots = d['track_slots'] if 'track_slots' in d.files else None
            except ValueError:          # saved as None (object array)
                slots = None
            opt = {k: d[k] for k in ('current', 'thrust_max', 'rudder_max') if k in d.files}
    except AnalyzeError:
        raise
    except Exception as exc:            # zipfile / numpy / OS errors of a damaged file
        raise AnalyzeError(f'{npz}: unreadable; expected a numpy .npz archive, found '
                           f'{type(exc).__name__}: {one_line(exc)}') from None
    return a, slots, opt


def load_run_folder(folder: Path) -> Loaded:
    """Load a monolithic-runner output folder (``histories.npz``; scenario: metrics.json)."""
    a, slots, opt = _npz_arrays(folder / RUNNER_FILE)
    limits = {k: float(opt[k]) for k in ('thrust_max', 'rudder_max') if k in opt}
    h = Histories(t=a['t'], x=a['x'], tau=a['tau'], x_ref=a['x_ref'], target=a['target'],
                  mode=a['mode'], lead=a['lead'], L=float(a['L']), W=float(a['W']),
                  track_slots=slots, current=opt.get('current'), **limits)
    loaded = Loaded(histories=h, kind='runner')
    mfile = folder / 'metrics.json'
    if mfile.is_file():
        try:
            loaded.scenario = json.loads(mfile.read_text()).get('scenario')
        except (OSError, ValueError, AttributeError):
            pass
    return loaded


def stored_texts(reader, path: Path) -> list[tuple[str, str]]:
    """
    Return the ``(name, text)`` of the configuration stored with a bag.

    Attachments, metadata records, then YAML files in the bag folder other than
    ``metadata.yaml``.
    """
    files = {f.path for f in reader.mcap_files}
    prefix = next(iter(files)).name if len(files) == 1 else path.name
    found = [(f'{prefix}#attachment:{a.name}', a.data.decode('utf-8', 'replace'))
             for a in reader.attachments()]
    found += [(f'{prefix}#metadata:{name}/{key}', str(value))
              for name, record in reader.metadata().items() for key, value in record.items()]
    if path.is_dir():
        for y in sorted(list(path.glob('*.yaml')) + list(path.glob('*.yml'))):
            if y.name != 'metadata.yaml':
                try:
                    found.append((str(y), y.read_text()))
                except OSError:
                    pass
    return found


def _in_log_time_order(reader, topics) -> list[tuple[str, int, bytes]]:
    """
    Return ``(topic, log_time, data)`` of the analysed topics in log-time order.

    Log-time order places the unstamped /auvN/mode messages: read in file order, sorted
    only if the file is not.
    """
    wanted = [t for t in topics if route(t) is not None]
    out = [(m.topic, m.log_time_ns, m.data) for m in reader.raw_messages(wanted, order='file')]
    if any(b[1] < a[1] for a, b in zip(out, out[1:])):
        out.sort(key=lambda m: m[1])            # stable: ties stay in file order, as mcap's
    return out


def _bag_run_info(reader, path: Path, n_vehicles: int, scenario: Optional[str]):
    info = run_info.from_texts(stored_texts(reader, path), n_vehicles)
    if info is None and scenario is not None:
        info = run_info.from_argument(scenario, n_vehicles)
    return info or run_info.defaults('no run.json or scenario stored in the bag, no --scenario')


def load_bag(path: Path, scenario: Optional[str] = None, recover: bool = False) -> Loaded:
    """
    Load a recorded bag (rosbag2 folder or ``.mcap`` file).

    ``scenario`` for a bag without a stored run description (a run.json, a scenario file
    or name); ``recover``: a bag whose recorder was killed, read linearly
    (``BagReader(recover=True)``; its warnings become notes).
    """
    from auv_bag.reader import BagReader
    path = Path(path)
    reader = BagReader(path, recover=recover)
    topics = reader.topics()
    vehicles = sorted({int(m.group(1)) for t in topics if (m := _ODOM.match(t))})
    if not vehicles:
        names = ', '.join(sorted(topics)) if topics else 'no topics'
        raise AnalyzeError(f'{path}: no vehicle topics; expected /auvN/odom '
                           f'(nav_msgs/msg/Odometry), found {names}')
    info = _bag_run_info(reader, path, max(vehicles) + 1, scenario)
    messages = _in_log_time_order(reader, topics)
    lost = reader.integrity_line()          # corrupt chunks skipped while reading
    if lost is not None and not recover:
        raise AnalyzeError(f'{path}: incomplete recording: {lost}; expected intact chunks '
                           f'(--recover analyses the rest)')
    h, notes = histories_from_messages(messages, source=str(path), **info.histories_kwargs())
    return Loaded(histories=h, kind='bag', scenario=info.scenario, config=info.source,
                  plant=info.plant,
                  notes=([f'lost: {lost}'] if lost else [])
                  + [f'recovered: {w}' for w in reader.warnings] + list(info.notes) + notes,
                  topics=sorted(topics))
