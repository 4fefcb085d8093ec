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
Rebuilding the run's :class:`~auv_analysis.metrics.Histories` from recorded messages.

Input: ``(topic, log_time_ns, data)`` with ``data`` the message's CDR bytes, as the bag
stores them, decoded with the graph's own codecs (:mod:`auv_analysis._codecs`).  Messages are
matched by ``header.stamp`` (sim time ``t_k = k dt``, docs/INTERFACES.md, "Step semantics"):

* ``/auvN/odom`` (nav_msgs/Odometry) -> ``x[k, N] = [u, v, r, X, Y, psi]``;
* ``/auvN/cmd`` (sensor_msgs/JointState) -> ``tau[k, N] = [effort[0], position[1]]``;
* ``/auvN/reference`` (nav_msgs/Odometry, same layout) -> ``x_ref[k, N]``;
* ``/target/odom`` (nav_msgs/Odometry) -> ``target[k] = [X, Y, psi, twist linear.x]``;
* ``/ocean/current`` (geometry_msgs/TwistStamped, from the sim clock) -> ``current[k] =
  [twist.linear.x, twist.linear.y]`` (Vx, Vy m/s, map), forward-filled like the others;
  ``Histories.current`` is None for a bag without it;
* the mode: from the acoustic packets ``/acomms/auvN/state`` (stamped, exact step) when
  recorded; else ``/auvN/mode`` (std_msgs/String, latched, published on change, no stamp),
  placed at the step of the latest sim time seen before it in the bag (the last ``/clock`` or
  odometry stamp in log-time order); forward-filled, ``search`` until the first one;
* ``/sim/alive`` (std_msgs/String, latched, the sim clock's live set: JSON events ``[N, k,
  up]``) -> ``Histories.alive[k, N]``, decoded with the graph's own ``parse_alive`` /
  ``alive_at`` (the last message holds every event); None for a bag without it.

The step grid is the union of the steps of every ``/auvN/odom`` stamp. Trailing steps that
are incomplete (a vehicle's odometry there but not its command or reference, or no target
odometry: the run ended or was killed mid-step) are **dropped**. Inside the run a missing
value is **forward-filled** from the same vehicle's previous step (the hold the dynamics and
controllers apply to a late input), before the first one back-filled from the first value;
every fill is counted in the notes. The lead at a step is the lowest vehicle index whose
odometry is present at that step.

Pure module (numpy and the codecs; no ROS).
"""

from __future__ import annotations

from dataclasses import dataclass, field
import functools
import re
import struct
from typing import Any, Iterable, Optional

from auv_analysis import _codecs as codecs
from auv_analysis.metrics import Histories
from auv_analysis.run_info import DEFAULT_L, DEFAULT_W
import numpy as np

__all__ = ['AnalyzeError', 'histories_from_messages', 'route', 'collect', 'Streams',
           'VEHICLE_TOPIC', 'PACKET_TOPIC', 'TARGET_TOPIC', 'CLOCK_TOPIC', 'CURRENT_TOPIC',
           'ALIVE_TOPIC']

VEHICLE_TOPIC = re.compile(r'^/auv(\d+)/(odom|cmd|reference|mode)$')
PACKET_TOPIC = re.compile(r'^/acomms/auv(\d+)/state$')   # the packet carries the mode, stamped
TARGET_TOPIC = '/target/odom'
CLOCK_TOPIC = '/clock'
CURRENT_TOPIC = '/ocean/current'
ALIVE_TOPIC = '/sim/alive'


class AnalyzeError(ValueError):
    """The input cannot be analysed; the message is one line naming path, expected, found."""


@functools.lru_cache(maxsize=None)
def route(topic: str) -> Optional[tuple]:
    """
    Return ``(kind, vehicle)`` of a topic the analysis reads, or None for any other topic.

    For example ``('odom', 0)``, ``('clock', None)``, ``('packet', 2)`` ...
    """
    if topic == TARGET_TOPIC:
        return 'target', None
    if topic == CLOCK_TOPIC:
        return 'clock', None
    if topic == CURRENT_TOPIC:
        return 'current', None
    if topic == ALIVE_TOPIC:
        return 'alive', None
    m = PACKET_TOPIC.match(topic)
    if m is not None:
        return 'packet', int(m.group(1))
    m = VEHICLE_TOPIC.match(topic)
    return (m.group(2), int(m.group(1))) if m is not None else None


@dataclass
class Streams:
    """The decoded messages, before the step grid: stamp (ns) -> value, per vehicle."""

    odom: dict = field(default_factory=dict)            # vehicle -> {ns: state (6)}
    cmd: dict = field(default_factory=dict)             # vehicle -> {ns: [thrust, rudder]}
    reference: dict = field(default_factory=dict)       # vehicle -> {ns: state (6)}
    target: dict = field(default_factory=dict)          # ns -> [X, Y, psi, speed]
    mode_events: list = field(default_factory=list)     # (vehicle, sim ns or None, 0/1)
    packet_modes: list = field(default_factory=list)    # (vehicle, stamp ns, 0/1)
    slots: dict = field(default_factory=dict)           # vehicle -> {ns: (along, cross)}
    current: dict = field(default_factory=dict)         # ns -> (Vx, Vy)
    alive: Optional[dict] = None                        # parse_alive of the last /sim/alive
    now_ns: Optional[int] = None                        # latest sim time seen so far

    def _advance(self, ns: int) -> None:
        self.now_ns = ns if self.now_ns is None else max(self.now_ns, ns)

    def take(self, kind: str, i: Optional[int], data: bytes) -> None:
        """Decode one message of ``kind`` (:func:`route`) into the tables."""
        if kind == 'mode':                       # unstamped: at the latest sim time seen
            mode = 1 if codecs.raw_string(data).strip().lower() == 'track' else 0
            self.mode_events.append((i, self.now_ns, mode))
            return
        if kind == 'alive':                      # latched; each message holds every event
            self.alive = codecs.parse_alive(codecs.raw_string(data))
            return
        ns = codecs.raw_stamp_ns(data)
        if kind == 'odom':
            self.odom.setdefault(i, {})[ns] = codecs.raw_odom_state(data)
            self._advance(ns)
        elif kind == 'cmd':
            self.cmd.setdefault(i, {})[ns] = codecs.raw_cmd(data)
        elif kind == 'reference':
            self.reference.setdefault(i, {})[ns] = codecs.raw_odom_state(data)
        elif kind == 'target':
            self.target[ns] = codecs.raw_target(data)
        elif kind == 'clock':
            self._advance(ns)
        elif kind == 'current':
            self.current[ns] = codecs.raw_twist_linear_xy(data)
        elif kind == 'packet':
            p = codecs.decode_packet(data)
            if p.sender != i or p.mode not in (0, 1):
                raise ValueError(f'packet of sender {p.sender}, mode {p.mode}')
            self.packet_modes.append((i, ns, 1 if p.mode == codecs.MODE_TRACK else 0))
            self.slots.setdefault(i, {})[ns] = p.slot_offset


def collect(messages: Iterable[tuple[str, int, bytes]], source: str) -> Streams:
    """Decode every message the analysis reads (others are skipped); AnalyzeError if malformed."""
    streams = Streams()
    for topic, _log_time, data in messages:
        where = route(topic)
        if where is None:
            continue
        try:
            streams.take(where[0], where[1], data)
        except (struct.error, IndexError, KeyError, ValueError, TypeError) as exc:
            raise AnalyzeError(f'{source}: malformed message on {topic}: '
                               f'{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}'
                               ) from None
    return streams


def _vehicles(s: Streams, source: str) -> list[int]:
    """Return the vehicle indices, after checking that every needed stream has messages."""
    if not s.odom:
        raise AnalyzeError(f'{source}: no vehicle odometry; expected /auvN/odom '
                           f'(nav_msgs/msg/Odometry) messages, found none')
    vehicles = sorted(s.odom)
    missing = [f'/auv{i}/{k}' for i in vehicles
               for k, table in (('cmd', s.cmd), ('reference', s.reference)) if i not in table]
    if not s.target:
        missing.append(TARGET_TOPIC)
    if missing:
        raise AnalyzeError(f'{source}: incomplete recording; expected messages on every '
                           f"vehicle's odom, cmd and reference and on {TARGET_TOPIC}, found "
                           f'none on {", ".join(missing)}')
    return vehicles


def _infer_dt(s: Streams, source: str) -> float:
    """Return the step (s): the median spacing of the odometry stamps."""
    all_ns = np.unique(np.concatenate([np.fromiter(o, np.int64) for o in s.odom.values()]))
    if len(all_ns) < 2:
        raise AnalyzeError(f'{source}: expected at least 2 odometry stamps to infer the '
                           f'step, found {len(all_ns)}')
    return float(np.median(np.diff(all_ns))) * 1e-9


@dataclass
class _Steps:
    """The streams keyed by step k; ``grid``: the steps kept, ascending."""

    odom: dict
    cmd: dict
    reference: dict
    target: dict
    grid: np.ndarray
    dropped: int = 0


def _by_step(stream: dict, dt_ns: float) -> dict:
    return {int(round(ns / dt_ns)): v for ns, v in sorted(stream.items())}


def _steps(s: Streams, vehicles: list[int], dt_ns: float) -> _Steps:
    """Stamps -> steps, and the grid without its incomplete tail."""
    st = _Steps(odom={i: _by_step(s.odom[i], dt_ns) for i in vehicles},
                cmd={i: _by_step(s.cmd[i], dt_ns) for i in vehicles},
                reference={i: _by_step(s.reference[i], dt_ns) for i in vehicles},
                target=_by_step(s.target, dt_ns), grid=np.zeros(0, np.int64))
    grid = sorted(set().union(*[set(o) for o in st.odom.values()]))

    def complete(k: int) -> bool:
        return k in st.target and all(k in st.cmd[i] and k in st.reference[i]
                                      for i in vehicles if k in st.odom[i])

    n_keep = len(grid)
    while n_keep > 0 and not complete(grid[n_keep - 1]):
        n_keep -= 1
    st.grid = np.array(grid[:n_keep], dtype=np.int64)
    st.dropped = len(grid) - n_keep
    return st


def _ffill(stream: dict, grid: np.ndarray, width: int) -> tuple[np.ndarray, int]:
    """
    Values of ``stream`` (step -> value) on ``grid``: forward-filled, back-filled at start.

    Returns the (len(grid), width) array and the number of grid steps that were filled.
    """
    keys = np.array(sorted(stream), dtype=np.int64)
    vals = np.array([stream[k] for k in keys], dtype=float).reshape(len(keys), width)
    idx = np.searchsorted(keys, grid, side='right') - 1
    filled = int(np.count_nonzero(~np.isin(grid, keys)))
    return vals[np.maximum(idx, 0)], filled


def _arrays(st: _Steps, vehicles: list[int]) -> tuple[dict, list[str]]:
    """x, tau, x_ref, target on the grid (forward-filled) and the notes on what was filled."""
    n, nv = len(st.grid), len(vehicles)
    out = {'x': np.zeros((n, nv, 6)), 'tau': np.zeros((n, nv, 2)),
           'x_ref': np.zeros((n, nv, 6))}
    filled = {'odom': 0, 'cmd': 0, 'reference': 0}
    for j, i in enumerate(vehicles):
        for name, key, width in (('odom', 'x', 6), ('cmd', 'tau', 2), ('reference', 'x_ref', 6)):
            vals, nf = _ffill(getattr(st, name)[i], st.grid, width)
            out[key][:, j] = vals
            filled[name] += nf
    out['target'], filled['target'] = _ffill(st.target, st.grid, 4)
    notes = [f'forward-filled {nf} missing {name} value(s)' for name, nf in filled.items() if nf]
    return out, notes


def _modes(s: Streams, vehicles: list[int], grid: np.ndarray, dt_ns: float
           ) -> tuple[np.ndarray, list[str]]:
    """(n, N) mode on the grid: stamped packet modes when recorded, else /auvN/mode."""
    mode = np.zeros((len(grid), len(vehicles)), dtype=np.int8)
    column = {i: j for j, i in enumerate(vehicles)}
    events = sorted(s.packet_modes, key=lambda e: e[1]) if s.packet_modes else s.mode_events
    for i, ns, v in events:
        if i in column:
            k = int(grid[0]) if ns is None else int(round(ns / dt_ns))
            mode[grid >= k, column[i]] = v
    notes = [] if events else ['no /auvN/mode messages: every vehicle taken as searching']
    return mode, notes


def _slot_offsets(s: Streams, vehicles: list[int], grid: np.ndarray,
                  dt_ns: float) -> np.ndarray | None:
    """
    Return (n, N, 2) the slot each vehicle steered to, from its packets.

    Held while it sent none; None when the bag has no packets.
    """
    if not s.slots:
        return None
    out = np.zeros((len(grid), len(vehicles), 2))
    for j, i in enumerate(vehicles):
        if i in s.slots:
            by_step = {int(round(ns / dt_ns)): v for ns, v in s.slots[i].items()}
            out[:, j], _ = _ffill(by_step, grid, 2)
    return out


def _alive(s: Streams, vehicles: list[int], grid: np.ndarray) -> np.ndarray | None:
    """(n, N) bool: who the sim clock had in the run at each step; None without /sim/alive."""
    if s.alive is None:
        return None
    return np.array([[codecs.alive_at(s.alive, i, int(k)) for i in vehicles] for k in grid],
                    dtype=bool).reshape(len(grid), len(vehicles))


def _slots(track_slots: Any, vehicles: list[int], W: float) -> np.ndarray:
    """Track slot per Histories column: rows of ``track_slots`` by index, else line abreast."""
    if track_slots is not None:
        ts = np.asarray(track_slots, float)
        if len(ts) > max(vehicles):
            return ts[vehicles]
    from formation_planner.formation import line_abreast
    return np.array(line_abreast(len(vehicles), W).slots, float)


def histories_from_messages(messages: Iterable[tuple[str, int, bytes]], *,
                            dt: float | None = None, L: float = DEFAULT_L,
                            W: float = DEFAULT_W, track_slots: np.ndarray | None = None,
                            thrust_max: float | None = None,
                            rudder_max: float | None = None,
                            source: str = 'messages') -> tuple[Histories, list[str]]:
    """
    Rebuild :class:`Histories` from recorded messages (rules in the module docstring).

    ``messages``: ``(topic, log_time_ns, cdr_bytes)`` in the bag's (log-time) order, which
    places each ``/auvN/mode`` message.  ``dt`` None: the median spacing of the odometry
    stamps.  ``track_slots`` (M, 2): rows picked by the vehicle indices found; None: line
    abreast at ``W``.  ``thrust_max``, ``rudder_max`` None: the Histories defaults.

    Returns ``(Histories, notes)``: ``extra['vehicles']`` holds the vehicle indices (column j
    is ``/auv<vehicles[j]>``), ``notes`` the dropped and filled steps.  Raises AnalyzeError
    (no vehicle odometry, no target odometry, a vehicle without command or reference, fewer
    than 2 complete steps, a malformed message).
    """
    s = collect(messages, source)
    vehicles = _vehicles(s, source)
    dt = _infer_dt(s, source) if dt is None else dt
    st = _steps(s, vehicles, dt * 1e9)
    notes = ([f'dropped {st.dropped} incomplete trailing step(s) (odometry without '
              f'command, reference or target)'] if st.dropped else [])
    if len(st.grid) < 2:
        raise AnalyzeError(f'{source}: too short; expected at least 2 complete steps '
                           f'(odometry, command, reference and target at one stamp), found '
                           f'{len(st.grid)}')
    arrays, filled = _arrays(st, vehicles)
    mode, mode_notes = _modes(s, vehicles, st.grid, dt * 1e9)
    present = np.array([[int(k) in st.odom[i] for i in vehicles] for k in st.grid])
    limits = {k: float(v) for k, v in (('thrust_max', thrust_max), ('rudder_max', rudder_max))
              if v is not None}
    water = (_ffill(_by_step(s.current, dt * 1e9), st.grid, 2)[0] if s.current else None)
    h = Histories(t=st.grid.astype(float) * dt, mode=mode,
                  lead=np.argmax(present, axis=1).astype(np.int16), L=float(L), W=float(W),
                  track_slots=_slots(track_slots, vehicles, W),
                  slot_offset=_slot_offsets(s, vehicles, st.grid, dt * 1e9), current=water,
                  alive=_alive(s, vehicles, st.grid),
                  extra={'vehicles': vehicles, 'dt': dt}, **arrays, **limits)
    return h, notes + filled + mode_notes
