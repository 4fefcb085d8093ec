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
The one adapter to the project's other packages (scenarios, runner, metrics, bags).

Every import of ``auv_bringup`` (and, through it, of the core packages) is in this module,
inside the functions that need it, so that the packages can be reorganised by repointing
the imports here.  Importing this module imports nothing of them, and nothing here imports
ROS: bags are read through :func:`auv_analysis.inputs.load_bag` (which deserialises with
rclpy, imported only when a bag is read).

What the rest of ``auv_sweep`` gets from here:

* :func:`scenario_file`, :func:`resolve_scenario` (validation through
  :func:`auv_bringup.scenario.load_scenario`, errors as :class:`ScenarioInvalid`),
  :func:`vehicle_params_sha256`, :func:`code_version`, :func:`find_sweep_spec`;
* :func:`run_runner` and :func:`run_graph`: one case through the monolithic runner or one
  launcher run of the node graph -> (metrics, :class:`~auv_sweep.conditions.Series`);
* :func:`load_run`: a runner output folder or a bag -> (metrics, series, info), for
  ``auv_evaluate``.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path
import platform
import signal
import subprocess
import sys

from auv_sweep.conditions import Series
import numpy as np

# packages whose sources compute a case (their fingerprint is part of every case key)
CODE_PACKAGES = ('auv_common', 'auv_dynamics_sim', 'auv_lq_controller', 'formation_planner',
                 'target_sim', 'auv_analysis', 'auv_bringup')
# this package's modules that shape a case record (series, verdicts)
OWN_MODULES = ('backends.py', 'conditions.py')


class ScenarioInvalid(ValueError):
    """The scenario loader refused a scenario: ``detail`` without the file, ``src`` it."""

    def __init__(self, detail: str, src: str):
        super().__init__(f'{src}: {detail}')
        self.detail = detail
        self.src = src


class RunLoadError(ValueError):
    """A run folder or bag cannot be read (one line)."""


# -- scenarios ---------------------------------------------------------------------------------

def _split_scenario_error(msg: str, src: str) -> str:
    prefix = f'{src}: '
    return msg[len(prefix):] if msg.startswith(prefix) else msg


def scenario_file(name_or_path) -> Path:
    """Resolve a shipped scenario name or a path to the scenario file (absolute)."""
    from auv_bringup.scenario import ScenarioError, resolve_scenario_path
    try:
        return Path(resolve_scenario_path(name_or_path)).resolve()
    except ScenarioError as exc:
        raise ScenarioInvalid(_split_scenario_error(str(exc), str(name_or_path)),
                              str(name_or_path)) from None


def resolve_scenario(base: Path, overrides: dict) -> dict:
    """
    ``load_scenario(base, overrides=overrides).data``: validated, defaults filled.

    Raises
    ------
    ScenarioInvalid
        The loader's one-line message split into the file and the rest.

    """
    from auv_bringup.scenario import ScenarioError, load_scenario
    try:
        return load_scenario(base, overrides=overrides).data
    except ScenarioError as exc:
        raise ScenarioInvalid(_split_scenario_error(str(exc), str(base)), str(base)) from None


def scenario_from_data(data: dict, base: Path):
    """
    Build a :class:`~auv_bringup.scenario.Scenario` of already resolved data.

    Relative file names in it are looked up beside ``base``, as the loader does.
    """
    from auv_bringup.scenario import Scenario
    return Scenario(name=data['name'], path=Path(base), data=data)


def vehicle_params_path(data: dict, base: Path) -> Path:
    from auv_bringup.graph_params import vehicle_params_path as vpp
    return Path(vpp(scenario_from_data(data, base)))


def vehicle_params_sha256(data: dict, base: Path) -> str:
    """SHA-256 of the vehicle parameter file the scenario names."""
    return hashlib.sha256(vehicle_params_path(data, base).read_bytes()).hexdigest()


def find_sweep_spec(name: str) -> Path | None:
    """Find a shipped sweep spec, ``share/auv_sweep/config/sweeps/<name>.yaml``, or None."""
    from auv_common.core.util import find_config
    stem = name if name.endswith(('.yaml', '.yml')) else name + '.yaml'
    try:
        return find_config(f'sweeps/{stem}', 'auv_sweep')
    except FileNotFoundError:
        return None


def shipped_conditions() -> Path:
    """
    Return the shipped mission conditions file.

    ``share/auv_sweep/config/sweeps/conditions/formation.yaml``.
    """
    from auv_common.core.util import find_config
    return find_config('sweeps/conditions/formation.yaml', 'auv_sweep')


# -- code fingerprint ----------------------------------------------------------------------------

def _package_dir(name: str) -> Path:
    import importlib.util
    spec = importlib.util.find_spec(name)
    if spec is None or not spec.submodule_search_locations:
        raise RuntimeError(f'package {name} not importable (make build; source scripts/env.sh)')
    return Path(list(spec.submodule_search_locations)[0]).resolve()


def workspace() -> Path:
    """Return the workspace root (``$AUV_WS``, else the checkout this file lives in)."""
    ws = os.environ.get('AUV_WS')
    if ws and (Path(ws) / 'scripts' / 'run_formation.sh').is_file():
        return Path(ws)
    return Path(__file__).resolve().parents[3]


@functools.lru_cache(maxsize=None)
def code_version(backend: str = 'runner') -> str:
    """
    Fingerprint the code that computes a case.

    SHA-256 (16 hex digits) over the ``*.py`` sources of :data:`CODE_PACKAGES` (tests
    excluded), this package's :data:`OWN_MODULES`, the launcher script for the graph
    backend, and the Python, numpy and scipy versions.  Comments count: any edit of those
    files is a new version.
    """
    import scipy
    h = hashlib.sha256()
    files = []
    for pkg in CODE_PACKAGES:
        root = _package_dir(pkg)
        for p in sorted(root.rglob('*.py')):
            rel = p.relative_to(root)
            if '__pycache__' in rel.parts or 'test' in rel.parts:
                continue
            files.append((f'{pkg}/{rel.as_posix()}', p))
    here = Path(__file__).resolve().parent
    files += [(f'auv_sweep/{m}', here / m) for m in OWN_MODULES]
    if backend == 'graph':
        files.append(('scripts/run_formation.sh', workspace() / 'scripts' / 'run_formation.sh'))
    for name, p in files:
        h.update(name.encode() + b'\0' + p.read_bytes() + b'\0')
    h.update(f'python {platform.python_version()} numpy {np.__version__} scipy '
             f'{scipy.__version__} {backend}'.encode())
    return h.hexdigest()[:16]


def git_describe() -> str | None:
    """``git describe --always --dirty`` of the workspace, or None (informational only)."""
    try:
        out = subprocess.run(['git', 'describe', '--always', '--dirty', '--tags'],
                             cwd=workspace(), capture_output=True, text=True, timeout=10)
    except (OSError, subprocess.SubprocessError):
        return None
    return out.stdout.strip() or None if out.returncode == 0 else None


# -- metrics and series ---------------------------------------------------------------------------

def json_ready(obj):
    """
    Return metrics as plain JSON data (numpy scalars and arrays converted).

    Via a JSON round trip, so that a serial run and a Dask worker hand back the very same
    types.
    """
    from auv_analysis.metrics import json_default
    return json.loads(json.dumps(obj, default=json_default))


def series_from_histories(h) -> Series:
    """Return the time series the conditions can name (:data:`auv_sweep.conditions.SERIES`)."""
    from auv_analysis.metrics import alive_spacing_error, formation_errors, target_frame
    t = np.asarray(h.t, float)
    n = h.n_vehicles
    alive = (np.ones((len(t), n), bool) if h.alive is None else np.asarray(h.alive, bool))
    tracking = np.any(h.mode == 1, axis=1)
    along, cross = target_frame(h)
    li = h.lead.astype(int)
    rows = np.arange(len(t))
    la = np.where(tracking, along[rows, li], np.nan)
    lc = np.where(tracking, cross[rows, li], np.nan)
    pos = h.x[:, :, 3:5]
    lead_range = np.linalg.norm(h.target[:, 0:2] - pos[rows, li], axis=1)
    ea, ec = formation_errors(h)
    switch = float(t[np.argmax(tracking)]) if np.any(tracking) else None
    sep = np.full(len(t), np.nan)
    for a in range(n):
        for b in range(a + 1, n):
            d = np.where(alive[:, a] & alive[:, b],
                         np.linalg.norm(pos[:, a] - pos[:, b], axis=1), np.nan)
            sep = np.fmin(sep, d)
    labels = [int(v) for v in h.extra.get('vehicles', range(n))]
    return Series(
        t=t,
        group={
            'lead_along_offset_m': la,
            'lead_along_error_m': la + float(h.L),
            'lead_cross_offset_m': lc,
            'lead_range_error_m': lead_range - float(h.L),
            'spacing_error_m': alive_spacing_error(h, alive),
            'min_separation_m': sep,
            'lead_index': np.asarray([labels[i] for i in li], float),
        },
        vehicle={
            'along_error_m': ea,
            'cross_error_m': ec,
            'slot_error_m': np.hypot(ea, ec),
            'range_error_m': np.linalg.norm(pos - h.x_ref[:, :, 3:5], axis=2),
            'speed_mps': np.asarray(h.x[:, :, 0], float),
            'alive': alive.astype(float),
            'mode': np.asarray(h.mode, float),
        },
        vehicles=labels,
        lead0=labels[int(li[0])] if len(li) else 0,
        switch_time=switch,
    )


def run_runner(data: dict, base: Path) -> tuple[dict, Series]:
    """
    Run one case through the monolithic runner.

    Returns (metrics as in run_scenario's metrics.json without its wall-clock and gain
    entries, series).
    """
    from auv_analysis.metrics import compute_metrics
    from auv_bringup.runner import run
    result = run(scenario_from_data(data, base))
    metrics = compute_metrics(result.histories, links=result.links)
    return json_ready(metrics), series_from_histories(result.histories)


def _info(loaded) -> dict:
    """Return what the evaluation reports of a loaded run (kind, scenario, notes)."""
    return {'kind': loaded.kind, 'scenario': loaded.scenario, 'config': loaded.config,
            'notes': list(loaded.notes), 'topics': list(loaded.topics)}


def _load_bag(bag: Path, scenario=None):
    from auv_analysis.histories import AnalyzeError
    from auv_analysis.inputs import load_bag
    try:
        loaded = load_bag(bag, scenario=scenario)      # h.alive: the bag's /sim/alive
        h, info = loaded.histories, _info(loaded)
    except (AnalyzeError, OSError, ValueError) as exc:
        raise RunLoadError(' '.join(str(exc).split())) from None
    return h, info


def _launch(case_yaml: Path, out_dir: Path, log_path: Path, timeout: float | None) -> int:
    """One launcher run on a claimed domain; its exit code."""
    from auv_common.core.domains import claim_domain
    with claim_domain() as dom, open(log_path, 'wb') as log:
        cmd = ['bash', str(workspace() / 'scripts' / 'run_formation.sh'), str(case_yaml),
               '--out', str(out_dir), '--domain-id', str(dom.id), '--no-analysis']
        proc = subprocess.Popen(cmd, stdout=log, stderr=subprocess.STDOUT,
                                stdin=subprocess.DEVNULL, start_new_session=True,
                                pass_fds=(dom.fd,))
        try:
            return proc.wait(timeout)
        except BaseException:
            for sig in (signal.SIGINT, signal.SIGKILL):
                try:
                    os.killpg(proc.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    proc.wait(15)
                    break
                except subprocess.TimeoutExpired:
                    continue
            proc.wait()
            raise


def run_graph(data: dict, base: Path, out_dir: Path, timeout: float | None = None,
              retries: int = 1) -> tuple[dict, Series, list]:
    """
    Run one case through the node graph.

    ``scripts/run_formation.sh OUT.yaml --out OUT --domain-id D --no-analysis`` on a
    domain claimed with :mod:`auv_common.core.domains` (the lock is handed to the launcher
    and its nodes, so the id stays reserved until the last of them exits), then the
    metrics of its bag through ``auv_analysis``.

    A failed launcher run (exit code != 0, or an incomplete bag) is kept as
    ``OUT.failed<N>`` (and its log) and run again, up to ``retries`` times.  Returns
    (metrics, series, the failures that were retried).

    Raises
    ------
    RuntimeError
        The last attempt failed (its exit code and last line, or the missing steps).

    """
    import shutil

    import yaml

    from auv_analysis.metrics import compute_metrics
    out_dir = Path(out_dir)
    out_dir.parent.mkdir(parents=True, exist_ok=True)
    scen = json.loads(json.dumps(data))             # a copy; inf survives (Infinity)
    scen['vehicle']['params_file'] = str(vehicle_params_path(data, base))
    case_yaml = out_dir.with_suffix('.yaml')
    case_yaml.write_text(yaml.safe_dump(scen, sort_keys=False))
    log_path = out_dir.with_suffix('.log')
    failures: list = []
    for attempt in range(retries + 1):
        if out_dir.exists():                        # a run of an interrupted sweep
            shutil.rmtree(out_dir)
        rc = _launch(case_yaml, out_dir, log_path, timeout)
        error = None
        if rc != 0:
            lines = [ln for ln in log_path.read_text(errors='replace').splitlines()
                     if ln.strip()]
            errs = [ln for ln in lines if 'FAILED' in ln or 'exited with code' in ln]
            error = (f'launcher exited {rc} (log {log_path}): '
                     f'{(errs or lines or ["no output"])[0]}')
        else:
            h, info = _load_bag(out_dir / 'bag')
            dropped = [n for n in info.get('notes', []) if n.startswith('dropped')]
            if dropped:
                error = f'{out_dir / "bag"}: incomplete recording: {"; ".join(dropped)}'
        if error is None:
            return json_ready(compute_metrics(h)), series_from_histories(h), failures
        failures.append(error)
        if attempt < retries:
            keep = out_dir.with_name(f'{out_dir.name}.failed{attempt + 1}')
            keep_log = out_dir.with_name(f'{keep.name}.log')
            if keep.exists():
                shutil.rmtree(keep)
            if out_dir.exists():
                out_dir.rename(keep)
            log_path.rename(keep_log)
            failures[-1] = error.replace(str(log_path), str(keep_log))
    raise RuntimeError(error)


# -- existing runs (auv_evaluate) ----------------------------------------------------------------

def load_run(path, scenario: str | None = None) -> tuple[dict, Series, dict]:
    """
    Load a run: a runner or launcher output folder, or a bag -> (metrics, series, info).

    A runner output folder (``histories.npz``), a launcher output folder (``bag/``) or
    a bag (folder or ``.mcap``).

    Runner folders: the histories plus the live set the runner stored (``alive``), metrics
    as ``run_scenario`` computes them (with the link counters of its ``metrics.json``).
    Bags: the histories of ``auv_analysis.inputs.load_bag`` and the live set of
    ``/sim/alive``.
    """
    from auv_analysis.histories import AnalyzeError
    from auv_analysis.inputs import load_run_folder
    from auv_analysis.metrics import compute_metrics
    p = Path(path)
    if not p.exists():
        raise RunLoadError(f'{p}: no such file or folder; expected a runner output folder '
                           f'(histories.npz), a launcher output folder (bag/) or a bag')
    if p.is_dir() and (p / 'histories.npz').is_file():
        try:
            loaded = load_run_folder(p)
            h, info = loaded.histories, _info(loaded)
            with np.load(p / 'histories.npz') as d:
                if 'alive' in d.files:
                    h.alive = np.asarray(d['alive'], bool)
        except (AnalyzeError, OSError, ValueError) as exc:
            raise RunLoadError(' '.join(str(exc).split())) from None
        links = None
        mfile = p / 'metrics.json'
        if mfile.is_file():
            try:
                stored = json.loads(mfile.read_text())
                links = (stored.get('links') or {}).get('per_link')
            except (OSError, ValueError, AttributeError):
                links = None
        metrics = compute_metrics(h, links=links)
        info = dict(info, source=str(p))
    else:
        bag = p / 'bag' if p.is_dir() and (p / 'bag').is_dir() else p
        h, info = _load_bag(bag, scenario=scenario)
        metrics = compute_metrics(h)
        info = dict(info, source=str(bag))
    return json_ready(metrics), series_from_histories(h), info


def one_line(exc: BaseException) -> str:
    text = ' '.join(str(exc).split())
    return text or type(exc).__name__


def python() -> str:
    return sys.executable
