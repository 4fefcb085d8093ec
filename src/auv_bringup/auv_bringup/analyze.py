"""``analyze``: metrics and the chapter-6 figures of a run, from a bag or a runner folder.

Usage::

    analyze PATH [--out DIR] [--summary] [--no-figures] [--scenario NAME]

``PATH`` is either

* a monolithic-runner output folder (``run_scenario --out DIR``: ``histories.npz``), or
* a recorded bag: a rosbag2 folder (``metadata.yaml`` + ``*.mcap``) or one ``.mcap`` file,
  read with :class:`auv_bringup.bag.BagReader`.

It writes ``DIR/metrics.json`` (:func:`auv_bringup.metrics.compute_metrics` plus
``source``) and the figures of :mod:`auv_bringup.plots` into ``DIR`` (default
``PATH/analysis``, or ``analysis/`` beside a ``.mcap`` file), then prints the metrics
summary and the paths of the input and of every file written. ``--summary`` prints the
summary only and writes nothing; ``--no-figures`` writes ``metrics.json`` only.

Rebuilding the histories from a bag (:func:`histories_from_messages`)
----------------------------------------------------------------------
Messages are matched by ``header.stamp`` (sim time ``t_k = k dt``, docs/INTERFACES.md, "Step semantics"):

* ``/auvN/odom`` (nav_msgs/Odometry) -> ``x[k, N] = [u, v, r, X, Y, psi]``: twist
  ``linear.x, linear.y, angular.z``, pose ``position.x, .y``, yaw of the orientation;
* ``/auvN/cmd`` (sensor_msgs/JointState) -> ``tau[k, N] = [effort[0], position[1]]``;
* ``/auvN/reference`` (nav_msgs/Odometry, same layout) -> ``x_ref[k, N]``;
* ``/target/odom`` (nav_msgs/Odometry) -> ``target[k] = [X, Y, psi, twist linear.x]``;
* ``/auvN/mode`` (std_msgs/String, latched, published on change; it has no stamp): it
  belongs to the step of the latest sim time seen before it in the bag (the last
  ``/clock`` or odometry stamp in log-time order), and is forward-filled; ``search``
  until the first one.

The step grid is the union of the steps of every ``/auvN/odom`` stamp. Trailing steps
that are incomplete (a vehicle's odometry there but not its command or reference, or no
target odometry: the run ended or was killed mid-step) are **dropped**. Inside the run a
missing value is **forward-filled** from the same vehicle's previous step (the hold the
dynamics and controllers apply to a late input), before the first one back-filled from
the first value; every fill is counted in the notes. The lead at a step is the lowest
vehicle index whose odometry is present at that step.

L, W, the tracking slots, ``dt`` and the actuator limits come from the scenario stored in
the bag (an MCAP attachment or metadata record holding the scenario YAML, e.g.
``scenario.yaml``, or a scenario YAML file in the bag folder), else from ``--scenario``,
else defaults (L = 15 m, W = 10 m, line-abreast slots, dt from the odometry stamps).

Errors (missing path, not a bag, truncated or corrupt bag, no vehicle topics) print one
line ``analyze: <path>: <what is wrong>; expected ..., found ...`` on stderr and exit 2.
The message conversions take duck-typed message objects (attribute access only), so this
module imports neither ``rclpy`` nor any ``*_msgs`` package.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import sys
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterable

import numpy as np

from auv_bringup.metrics import Histories, compute_metrics, summary_lines

__all__ = ['AnalyzeError', 'Analysis', 'analyze', 'histories_from_messages',
           'load_run_folder', 'load_bag', 'stamp_ns', 'yaw_from_quaternion',
           'odom_to_state', 'odom_to_target', 'cmd_to_tau', 'mode_to_int', 'clock_ns',
           'main']

DEFAULT_L = 15.0      # m, section 4.7
DEFAULT_W = 10.0      # m, config/scenario*.yaml
VEHICLE_TOPIC = re.compile(r'^/auv(\d+)/(odom|cmd|reference|mode)$')
# the acoustic packet carries the sender's mode with the stamp of its step
PACKET_TOPIC = re.compile(r'^/acomms/auv(\d+)/state$')
PACKET_MODE_INDEX = 30          # pose.covariance[30]: mode code (formation_planner.conversions)
TARGET_TOPIC = '/target/odom'
CLOCK_TOPIC = '/clock'
RUNNER_FILE = 'histories.npz'
_RUNNER_KEYS = ('t', 'x', 'tau', 'x_ref', 'target', 'mode', 'lead', 'L', 'W')


class AnalyzeError(ValueError):
    """The input cannot be analysed; the message is one line naming path, expected, found."""


# -- message -> array conversions (duck-typed: attribute access only) ---------------------

def stamp_ns(stamp: Any) -> int:
    """``builtin_interfaces/Time`` -> integer nanoseconds."""
    return int(stamp.sec) * 1_000_000_000 + int(stamp.nanosec)


def clock_ns(msg: Any) -> int:
    """``rosgraph_msgs/Clock`` -> sim time in integer nanoseconds."""
    return stamp_ns(msg.clock)


def yaw_from_quaternion(q: Any) -> float:
    """Yaw (rad, in (-pi, pi]) of a ``geometry_msgs/Quaternion`` (ZYX convention)."""
    x, y, z, w = float(q.x), float(q.y), float(q.z), float(q.w)
    return math.atan2(2.0 * (w * z + x * y), 1.0 - 2.0 * (y * y + z * z))


def odom_to_state(msg: Any) -> np.ndarray:
    """``nav_msgs/Odometry`` -> state ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).

    Twist in the body frame (``linear.x = u``, ``linear.y = v``, ``angular.z = r``), pose in
    ``map``; the same layout serves ``/auvN/odom`` and ``/auvN/reference``.
    """
    p = msg.pose.pose
    tw = msg.twist.twist
    return np.array([tw.linear.x, tw.linear.y, tw.angular.z, p.position.x, p.position.y,
                     yaw_from_quaternion(p.orientation)], dtype=float)


def odom_to_target(msg: Any) -> np.ndarray:
    """``nav_msgs/Odometry`` of ``/target/odom`` -> ``[X, Y, psi, speed]`` (m, m, rad, m/s)."""
    p = msg.pose.pose
    return np.array([p.position.x, p.position.y, yaw_from_quaternion(p.orientation),
                     msg.twist.twist.linear.x], dtype=float)


def cmd_to_tau(msg: Any) -> np.ndarray:
    """``sensor_msgs/JointState`` ``[propeller, rudder]`` -> ``[thrust N, rudder rad]``.

    Raises
    ------
    ValueError
        If ``effort`` has no element 0 or ``position`` no element 1.
    """
    effort, position = list(msg.effort), list(msg.position)
    if len(effort) < 1 or len(position) < 2:
        raise ValueError(f'command: expected effort[0] (thrust) and position[1] (rudder), '
                         f'found {len(effort)} efforts and {len(position)} positions')
    return np.array([effort[0], position[1]], dtype=float)


def mode_to_int(msg: Any) -> int:
    """``std_msgs/String`` ``'search'`` / ``'track'`` -> 0 / 1 (anything but track is 0)."""
    return 1 if str(msg.data).strip().lower() == 'track' else 0


# -- histories from messages ---------------------------------------------------------------

def _ffill(stream: dict[int, np.ndarray], grid: np.ndarray, width: int
           ) -> tuple[np.ndarray, int]:
    """Values of ``stream`` (step -> value) on ``grid``: forward-filled, back-filled at start.

    Returns the (len(grid), width) array and the number of grid steps that were filled.
    """
    keys = np.array(sorted(stream), dtype=np.int64)
    vals = np.array([stream[k] for k in keys], dtype=float).reshape(len(keys), width)
    idx = np.searchsorted(keys, grid, side='right') - 1
    filled = int(np.count_nonzero(~np.isin(grid, keys)))
    return vals[np.maximum(idx, 0)], filled


def histories_from_messages(messages: Iterable[tuple[str, int, Any]], *,
                            dt: float | None = None, L: float = DEFAULT_L,
                            W: float = DEFAULT_W, track_slots: np.ndarray | None = None,
                            thrust_max: float | None = None,
                            rudder_max: float | None = None,
                            source: str = 'messages') -> tuple[Histories, list[str]]:
    """Rebuild :class:`Histories` from recorded messages (rules in the module docstring).

    Parameters
    ----------
    messages : iterable of (topic, log_time_ns, msg)
        In the bag's (log-time) order, which places each ``/auvN/mode`` message; ``msg``
        is any object with the ROS message's attributes.
    dt : float, optional
        Step (s); None: the median spacing of the odometry stamps.
    L, W : float
        Lead range (m) and tracking spacing (m) for the metrics.
    track_slots : (M, 2) array, optional
        Track slot per vehicle index (rows picked by the indices found); None: line abreast.
    thrust_max, rudder_max : float, optional
        Actuator limits (N, rad); None: the :class:`Histories` defaults.
    source : str
        Named in error messages.

    Returns
    -------
    (Histories, notes)
        ``extra['vehicles']`` holds the vehicle indices (Histories column j is
        ``/auv<vehicles[j]>``); ``notes`` lists dropped and filled steps.

    Raises
    ------
    AnalyzeError
        No vehicle odometry, no target odometry, a vehicle without command or reference,
        fewer than 2 complete steps, or a malformed message.
    """
    odom: dict[int, dict[int, np.ndarray]] = {}
    cmd: dict[int, dict[int, np.ndarray]] = {}
    ref: dict[int, dict[int, np.ndarray]] = {}
    target: dict[int, np.ndarray] = {}
    now_ns: int | None = None                            # latest sim time seen so far
    mode_events: list[tuple[int, int | None, int]] = []  # (vehicle, sim ns, mode)
    packet_modes: list[tuple[int, int, int]] = []        # (vehicle, stamp ns, mode)
    for topic, _log_time, msg in messages:
        try:
            pm = PACKET_TOPIC.match(topic)
            if pm is not None:
                code = float(msg.pose.covariance[PACKET_MODE_INDEX])
                packet_modes.append((int(pm.group(1)), stamp_ns(msg.header.stamp),
                                     1 if code == 1.0 else 0))
                continue
            if topic == TARGET_TOPIC:
                target[stamp_ns(msg.header.stamp)] = odom_to_target(msg)
                continue
            if topic == CLOCK_TOPIC:
                ns = clock_ns(msg)
                now_ns = ns if now_ns is None else max(now_ns, ns)
                continue
            m = VEHICLE_TOPIC.match(topic)
            if m is None:
                continue
            i, kind = int(m.group(1)), m.group(2)
            if kind == 'mode':
                mode_events.append((i, now_ns, mode_to_int(msg)))
                continue
            ns = stamp_ns(msg.header.stamp)
            if kind == 'odom':
                odom.setdefault(i, {})[ns] = odom_to_state(msg)
                now_ns = ns if now_ns is None else max(now_ns, ns)
            elif kind == 'cmd':
                cmd.setdefault(i, {})[ns] = cmd_to_tau(msg)
            else:
                ref.setdefault(i, {})[ns] = odom_to_state(msg)
        except (AttributeError, TypeError, ValueError, IndexError) as exc:
            raise AnalyzeError(f'{source}: malformed message on {topic}: '
                               f'{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}'
                               ) from None
    if not odom:
        raise AnalyzeError(f'{source}: no vehicle odometry; expected /auvN/odom '
                           f'(nav_msgs/msg/Odometry) messages, found none')
    vehicles = sorted(odom)
    missing = [f'/auv{i}/{k}' for i in vehicles for k, s in (('cmd', cmd), ('reference', ref))
               if i not in s]
    if not target:
        missing.append(TARGET_TOPIC)
    if missing:
        raise AnalyzeError(f'{source}: incomplete recording; expected messages on every '
                           f'vehicle\'s odom, cmd and reference and on {TARGET_TOPIC}, found '
                           f'none on {", ".join(missing)}')

    all_ns = np.unique(np.concatenate([np.fromiter(o, np.int64) for o in odom.values()]))
    if dt is None:
        if len(all_ns) < 2:
            raise AnalyzeError(f'{source}: expected at least 2 odometry stamps to infer the '
                               f'step, found {len(all_ns)}')
        dt = float(np.median(np.diff(all_ns))) * 1e-9
    dt_ns = dt * 1e9

    def steps(stream: dict[int, Any]) -> dict[int, Any]:
        return {int(round(ns / dt_ns)): v for ns, v in sorted(stream.items())}

    odom_k = {i: steps(odom[i]) for i in vehicles}
    cmd_k = {i: steps(cmd[i]) for i in vehicles}
    ref_k = {i: steps(ref[i]) for i in vehicles}
    target_k = steps(target)
    grid = np.array(sorted(set().union(*[set(o) for o in odom_k.values()])), dtype=np.int64)

    # drop the incomplete tail (the run ended or was killed between odometry and command)
    def complete(k: int) -> bool:
        return k in target_k and all(k in cmd_k[i] and k in ref_k[i]
                                     for i in vehicles if k in odom_k[i])

    n_keep = len(grid)
    while n_keep > 0 and not complete(int(grid[n_keep - 1])):
        n_keep -= 1
    notes = []
    if n_keep < len(grid):
        notes.append(f'dropped {len(grid) - n_keep} incomplete trailing step(s) '
                     f'(odometry without command, reference or target)')
    grid = grid[:n_keep]
    if len(grid) < 2:
        raise AnalyzeError(f'{source}: too short; expected at least 2 complete steps '
                           f'(odometry, command, reference and target at one stamp), found '
                           f'{len(grid)}')

    n, nv = len(grid), len(vehicles)
    X = np.zeros((n, nv, 6))
    TAU = np.zeros((n, nv, 2))
    XREF = np.zeros((n, nv, 6))
    filled = {'odom': 0, 'cmd': 0, 'reference': 0}
    for j, i in enumerate(vehicles):
        for name, stream, out, width in (('odom', odom_k[i], X, 6), ('cmd', cmd_k[i], TAU, 2),
                                         ('reference', ref_k[i], XREF, 6)):
            vals, nf = _ffill(stream, grid, width)
            out[:, j] = vals
            filled[name] += nf
    TGT, nf_target = _ffill(target_k, grid, 4)
    for name, nf in (*filled.items(), ('target', nf_target)):
        if nf:
            notes.append(f'forward-filled {nf} missing {name} value(s)')

    present = np.array([[int(k) in odom_k[i] for i in vehicles] for k in grid])
    lead = np.argmax(present, axis=1).astype(np.int16)

    # mode: from the stamped acoustic packets when recorded (exact step); else from
    # /auvN/mode at the step of the latest sim time seen before each message; forward-filled
    MODE = np.zeros((n, nv), dtype=np.int8)
    column = {i: j for j, i in enumerate(vehicles)}
    if packet_modes:
        events = [(i, ns, v) for i, ns, v in sorted(packet_modes, key=lambda e: e[1])]
    else:
        events = mode_events
    for i, ns, v in events:
        if i in column:
            k = int(grid[0]) if ns is None else int(round(ns / dt_ns))
            MODE[grid >= k, column[i]] = v
    if not events:
        notes.append('no /auvN/mode messages: every vehicle taken as searching')

    slots = None
    if track_slots is not None:
        ts = np.asarray(track_slots, float)
        if len(ts) > max(vehicles):
            slots = ts[vehicles]
    if slots is None:
        from formation_planner.formation import line_abreast
        slots = np.array(line_abreast(nv, W).slots, float)
    kw = {}
    if thrust_max is not None:
        kw['thrust_max'] = float(thrust_max)
    if rudder_max is not None:
        kw['rudder_max'] = float(rudder_max)
    h = Histories(t=grid.astype(float) * dt, x=X, tau=TAU, x_ref=XREF, target=TGT,
                  mode=MODE, lead=lead, L=float(L), W=float(W), track_slots=slots,
                  extra={'vehicles': vehicles, 'dt': dt}, **kw)
    return h, notes


# -- inputs ---------------------------------------------------------------------------------

def load_run_folder(folder: Path) -> tuple[Histories, dict]:
    """Histories of a monolithic-runner output folder (``histories.npz``).

    Returns
    -------
    (Histories, info)
        ``info['scenario']``: the scenario name from ``metrics.json`` when present.
    """
    npz = folder / RUNNER_FILE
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
                           f'{type(exc).__name__}: {_one_line(exc)}') from None
    limits = {k: float(opt[k]) for k in ('thrust_max', 'rudder_max') if k in opt}
    h = Histories(t=a['t'], x=a['x'], tau=a['tau'], x_ref=a['x_ref'], target=a['target'],
                  mode=a['mode'], lead=a['lead'], L=float(a['L']), W=float(a['W']),
                  track_slots=slots, current=opt.get('current'), **limits)
    info: dict = {'kind': 'runner', 'scenario': None}
    mfile = folder / 'metrics.json'
    if mfile.is_file():
        try:
            info['scenario'] = json.loads(mfile.read_text()).get('scenario')
        except (OSError, ValueError, AttributeError):
            pass
    return h, info


def _mcap_files(path: Path) -> list[Path]:
    return [path] if path.is_file() else sorted(path.glob('*.mcap'))


def _scenario_texts(path: Path) -> list[tuple[str, str]]:
    """(source name, YAML text) of the configuration stored with a bag, best first.

    MCAP attachments and metadata records of every ``.mcap`` file of the bag, then YAML
    files in the bag folder other than ``metadata.yaml``. Unreadable parts are skipped.
    """
    from mcap.reader import make_reader
    from mcap.stream_reader import StreamReader
    from mcap.records import Attachment, Metadata

    found: list[tuple[str, str]] = []

    def take(name: str, data: Any) -> None:
        text = data.decode('utf-8', 'replace') if isinstance(data, (bytes, bytearray)) \
            else str(data)
        found.append((name, text))

    for f in _mcap_files(path):
        try:
            with open(f, 'rb') as fh:
                reader = make_reader(fh)
                for att in reader.iter_attachments():
                    take(f'{f.name}#attachment:{att.name}', att.data)
                for md in reader.iter_metadata():
                    for key, value in md.metadata.items():
                        take(f'{f.name}#metadata:{md.name}/{key}', value)
            continue
        except Exception:               # no summary (unfinished file): stream the records
            pass
        try:
            with open(f, 'rb') as fh:
                for rec in StreamReader(fh, skip_magic=False).records:
                    if isinstance(rec, Attachment):
                        take(f'{f.name}#attachment:{rec.name}', rec.data)
                    elif isinstance(rec, Metadata):
                        for key, value in rec.metadata.items():
                            take(f'{f.name}#metadata:{rec.name}/{key}', value)
        except Exception:
            pass
    if path.is_dir():
        for y in sorted(list(path.glob('*.yaml')) + list(path.glob('*.yml'))):
            if y.name != 'metadata.yaml':
                try:
                    found.append((str(y), y.read_text()))
                except OSError:
                    pass
    # attachments named like scenario*.yaml first
    found.sort(key=lambda s: 0 if re.search(r'scenario[^/]*\.ya?ml$', s[0]) else 1)
    return found


def bag_scenario(path: Path, n_vehicles: int):
    """The scenario stored with a bag, scaled to ``n_vehicles``, or None.

    A stored text is a scenario when it parses as a YAML mapping with ``name`` and
    ``formation`` keys; it is validated with :func:`auv_bringup.scenario.validate_data`.
    """
    import yaml

    from auv_bringup.scenario import Scenario, validate_data

    for src, text in _scenario_texts(path):
        try:
            raw = yaml.safe_load(text)
        except yaml.YAMLError:
            continue
        if not (isinstance(raw, dict) and 'formation' in raw and 'name' in raw):
            continue
        if isinstance(raw['formation'], dict):
            raw['formation']['n_vehicles'] = n_vehicles
        data = validate_data(raw, src)
        return Scenario(name=data['name'], path=path / 'scenario.yaml' if path.is_dir()
                        else path.parent / 'scenario.yaml', data=data), src
    return None


def load_bag(path: Path, scenario: str | None = None) -> tuple[Histories, dict]:
    """Histories of a recorded bag (rosbag2 folder or ``.mcap`` file).

    Parameters
    ----------
    path : Path
        The bag.
    scenario : str, optional
        Scenario name or file used when the bag stores none.

    Returns
    -------
    (Histories, info)
        ``info``: ``kind`` ``'bag'``, ``scenario`` (name or None), ``config`` (where L, W,
        slots and dt came from), ``notes``, ``topics``.
    """
    try:
        from auv_bringup.bag import BagReader
    except ImportError as exc:
        raise AnalyzeError(f'{path}: cannot read bags; expected the module auv_bringup.bag '
                           f'(BagReader), found {_one_line(exc)}') from None
    reader = BagReader(path)
    try:
        topics = reader.topics()
        veh = sorted({int(m.group(1)) for t in topics
                      if (m := VEHICLE_TOPIC.match(t)) and m.group(2) == 'odom'})
        if not veh:
            names = ', '.join(sorted(topics)) if topics else 'no topics'
            raise AnalyzeError(f'{path}: no vehicle topics; expected /auvN/odom '
                               f'(nav_msgs/msg/Odometry), found {names}')
        n_config = max(veh) + 1
        info: dict = {'kind': 'bag', 'scenario': None, 'notes': [], 'topics': sorted(topics)}
        kw: dict = {}
        stored = bag_scenario(path, n_config)
        sc = None
        if stored is not None:
            sc, info['config'] = stored
        elif scenario is not None:
            from auv_bringup.scenario import load_scenario
            sc = load_scenario(scenario, n_vehicles=n_config)
            info['config'] = f'--scenario {scenario}'
        if sc is not None:
            from auv_bringup.graph_params import build_configs
            cfg = build_configs(sc)
            kw = dict(dt=sc.dt, L=cfg.L, W=cfg.W, track_slots=cfg.track_slots,
                      thrust_max=cfg.vehicle_params.thrust_max,
                      rudder_max=cfg.vehicle_params.rudder_max)
            info['scenario'] = sc.name
        else:
            info['config'] = (f'defaults (no scenario stored in the bag, no --scenario): '
                              f'L = {DEFAULT_L:g} m, W = {DEFAULT_W:g} m, line-abreast '
                              f'slots, dt from the stamps')
            info['notes'].append(info['config'])
        wanted = [t for t in topics if t in (TARGET_TOPIC, CLOCK_TOPIC)
                  or VEHICLE_TOPIC.match(t) or PACKET_TOPIC.match(t)]
        msgs = ((topic, log_time, msg)
                for topic, _type, log_time, msg in reader.messages(topics=wanted))
        h, notes = histories_from_messages(msgs, source=str(path), **kw)
        info['notes'] += notes
    finally:
        close = getattr(reader, 'close', None)
        if callable(close):
            close()
    return h, info


# -- the analysis ---------------------------------------------------------------------------

@dataclass
class Analysis:
    """What :func:`analyze` produced."""

    source: Path
    kind: str                       # 'runner' | 'bag'
    histories: Histories
    metrics: dict
    scenario: str | None
    out_dir: Path | None
    metrics_path: Path | None
    figures: list[Path] = field(default_factory=list)
    notes: list[str] = field(default_factory=list)


def _classify(path: Path) -> str:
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


def analyze(path, out=None, scenario: str | None = None, write: bool = True,
            figures: bool = True) -> Analysis:
    """Load a run, compute its metrics, write ``metrics.json`` and the figures.

    Parameters
    ----------
    path : str or Path
        Runner output folder, rosbag2 folder or ``.mcap`` file.
    out : str or Path, optional
        Output folder (default ``PATH/analysis``; ``analysis/`` beside a ``.mcap`` file).
    scenario : str, optional
        Scenario for a bag that stores none (L, W, slots, dt).
    write : bool
        False: compute only, write nothing.
    figures : bool
        Write the figures (with ``write``).

    Raises
    ------
    AnalyzeError, ValueError
        One-line messages (see :func:`main`).
    """
    src = Path(path)
    kind = _classify(src)
    if kind == 'runner':
        h, info = load_run_folder(src)
        info.setdefault('notes', [])
    else:
        h, info = load_bag(src, scenario=scenario)
    metrics = compute_metrics(h)
    metrics['source'] = str(src)
    metrics['source_kind'] = kind
    if info.get('scenario'):
        metrics['scenario'] = info['scenario']
    if kind == 'bag':
        metrics['vehicle_topics'] = [f'/auv{i}' for i in h.extra['vehicles']]
        metrics['config_source'] = info.get('config')
        metrics['analysis_notes'] = list(info['notes'])
    res = Analysis(source=src, kind=kind, histories=h, metrics=metrics,
                   scenario=info.get('scenario'), out_dir=None, metrics_path=None,
                   notes=list(info['notes']))
    if not write:
        return res
    out_dir = Path(out) if out is not None else (
        src / 'analysis' if src.is_dir() else src.parent / 'analysis')
    out_dir.mkdir(parents=True, exist_ok=True)
    from auv_bringup.runner import _json_default
    res.out_dir = out_dir
    res.metrics_path = out_dir / 'metrics.json'
    res.metrics_path.write_text(json.dumps(metrics, indent=2, default=_json_default))
    if figures:
        from auv_bringup.plots import write_figures
        title = res.scenario or (src.name if src.is_dir() else src.stem)
        res.figures = write_figures(h, metrics, out_dir, title=title)
    return res


def _one_line(exc: BaseException) -> str:
    text = ' '.join(str(exc).split())
    return text or type(exc).__name__


def main(argv=None) -> int:
    """The ``analyze`` executable (exit 0, or 2 with one line on stderr)."""
    ap = argparse.ArgumentParser(
        prog='analyze',
        description='Metrics (metrics.json) and the thesis chapter-6 figures (PNG) of a '
                    'recorded bag or a run_scenario output folder.')
    ap.add_argument('path', help='bag folder, .mcap file, or run_scenario output folder')
    ap.add_argument('--out', default=None,
                    help='output folder (default: PATH/analysis, or analysis/ beside a '
                         '.mcap file)')
    ap.add_argument('--summary', action='store_true',
                    help='print the metrics summary only; write nothing')
    ap.add_argument('--no-figures', action='store_true', help='write metrics.json only')
    ap.add_argument('--require-complete', action='store_true',
                    help='exit 1 (after writing everything) when the analysis had to drop '
                         'steps at the end: the recording lacks the end of the run')
    ap.add_argument('--scenario', default=None,
                    help='scenario name or YAML for a bag that stores none '
                         '(default: L = 15 m, W = 10 m, line abreast)')
    args = ap.parse_args(argv)
    try:
        res = analyze(args.path, out=args.out, scenario=args.scenario,
                      write=not args.summary, figures=not args.no_figures)
    except KeyboardInterrupt:
        return 130
    except Exception as exc:            # one line, no traceback, whatever went wrong
        msg = _one_line(exc)
        if not isinstance(exc, (ValueError, OSError)):
            msg = f'{type(exc).__name__}: {msg}'
        if args.path not in msg:
            msg = f'{args.path}: {msg}'
        print(f'analyze: {msg}', file=sys.stderr)
        return 2
    for note in res.notes:
        print(f'analyze: note: {note}', file=sys.stderr)
    for line in summary_lines(res.metrics):
        print(line)
    if args.summary:
        return 0
    print(f'{"bag" if res.kind == "bag" else "run"}: {res.source}')
    print(f'metrics: {res.metrics_path}')
    if res.figures:
        print(f'figures: {len(res.figures)} in {res.out_dir}')
        for p in res.figures:
            print(f'  {p}')
    gaps = [n for n in res.notes if n.startswith('dropped')]
    if args.require_complete and gaps:
        print(f'analyze: {args.path}: incomplete recording: {"; ".join(gaps)}',
              file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
