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
The formation planner of one vehicle, thesis chapters 3 and 5 (pure, no ROS).

One :class:`FormationPlanner` per vehicle; :meth:`FormationPlanner.step` is called once
per control step ``t_k`` (INTERFACES.md, "Step semantics") with the vehicle's state, its
own sonar contacts of step k and the :class:`PeerMessage` s heard from the other
vehicles (produced at step k-1).  It returns the reference ``x_ref = [u, v, r, X, Y,
psi]`` for the LQ tracker and the message to broadcast.

Logic of one step
-----------------
1. Own contacts -> target positions by (6.1)-(6.3) from the own state -> estimator.
2. Best target estimate: the freshest of the own estimate and the estimates carried by
   alive peers' messages, freshness being the estimate's ``stamp`` = time of the last
   contact that went into it; ties go to the own estimate, then to the lowest peer index.
   (So a vehicle with current contacts always uses its own; one that lost contact uses
   a peer's newer information instead of coasting on its own old track.)  It is
   extrapolated to ``t`` at constant velocity.
3. Mode (:class:`~formation_planner.modes.ModeMachine`): track on own detection or a
   peer in track mode / relaying an estimate; latched.
4. Lead = lowest alive index; slots by :func:`~formation_planner.formation.reform_slots`
   (policy ``slot_policy``: ``'index'`` = :func:`~formation_planner.formation.assign_slots`,
   slots 1, 2, ... in index order; ``'nearest'`` = the compact set or its mirror image,
   whichever moves the survivors least).  Alive = self + peers whose message is present
   and not older than ``peer_timeout`` + during ``startup_grace`` after the planner's
   first step, every vehicle of the roster never heard from yet (at step 0 nobody has
   heard anybody: without this every vehicle would take itself for the lead for one
   step; over a channel with latency the grace must cover the first delivery).
   Lost and late vehicles: the *age* of a peer is ``t - stamp`` of the latest message
   heard from it (the caller -- the planner node, the monolithic runner -- keeps
   passing that message while nothing newer arrives).  ``age <= stale_timeout``:
   fresh; ``stale_timeout < age <= peer_timeout``: stale -- still alive, its position
   extrapolated at constant velocity from its message (as always), event ``'lead j
   stale ...'`` / ``'vehicle j stale ...'``; ``age > peer_timeout`` (or a vehicle heard
   before whose entry disappeared from ``peers``): lost -- out of the alive set, so the
   lowest-index survivor becomes the lead and the slots are re-assigned (event
   ``'... lost ...'``); a fresh message again: the vehicle rejoins (event
   ``'... rejoined ...'``) and the slots are re-assigned again.  All of it depends only on
   the inputs, so two planners with the same messages agree on who is alive.
5. Reference:
   - search, lead: the straight search path ``p(t) = origin + search_speed t (cos, sin)
     (search_heading)``, ``psi = search_heading``, ``u = search_speed``;
   - search, wing: its search slot around the lead's position (from the lead's message,
     extrapolated to t with the lead's velocity), frame heading = search_heading;
   - track, lead: (8.1)-(8.3) from its own position, ``u = target speed``; its heading
     is the line of sight (8.3), the look-ahead point lies on that line, so the lead
     pursues the target and settles L behind it on its track;
   - track, wing: the reading of (8.4)-(8.6) in
     :func:`formation_planner.geometry.wing_reference`: slot of the track formation
     around the lead's (extrapolated) position in the frame of the target heading,
     ``psi`` = the lead's line of sight to the target (with the look-ahead: toward the
     slot moved ``lookahead`` ahead along the target heading, which steers a wing that is
     off its slot sideways back onto it), ``u`` = target speed;
   - the speed reference never exceeds ``u_max`` (the rated speed);
   - ``v = r = 0`` always (8.8)-(8.9).  Target speed unknown (one contact only): the
     last known speed, else ``default_target_speed``.
   When the lead's message is missing (only possible during the start-up grace or with
   timeouts) the wing anchors on the search path point, the lead's nominal position.
   In track mode without any estimate (a peer reports track but no estimate has
   arrived yet) the search reference is kept.
6. Broadcast: own state, mode, and the best estimate *as received/estimated* (not
   extrapolated, so its stamp keeps meaning "time of the information").

Deterministic: no randomness and no clock; the output depends only on the inputs and
the planner's history of inputs.

"""

from __future__ import annotations

from dataclasses import dataclass, field
import math
from numbers import Integral

from auv_common.core.util import check_number, wrap_scalar
from formation_planner.estimator import (
    Contact, EstimatorConfig, polar_measurement_cov, TargetEstimate, TargetEstimator,
    validate_estimator)
from formation_planner.formation import (
    Formation, line_abreast, reform_slots, search_triangle, SLOT_POLICIES)
from formation_planner.geometry import (
    lead_reference, lookahead_heading, search_path_point, slot_reference, target_from_contact,
    wing_reference)
from formation_planner.guidance import GuidanceConfig, ILOS, validate_guidance
from formation_planner.modes import ModeMachine, MODES, SEARCH, TRACK
import numpy as np

__all__ = [
    'PeerMessage', 'PlannerConfig', 'PlannerOutput', 'validate_planner',
    'FormationPlanner', 'Contact', 'TargetEstimate',
]

_T_EPS = 1e-9     # s: ages within this of a timeout count as equal to it (float stamps)


@dataclass(frozen=True, eq=False)
class PeerMessage:
    """
    What a vehicle broadcasts every step (the acoustic link's payload).

    Attributes
    ----------
    index : int
        Sender's vehicle index.
    stamp : float
        Sim time (s) of the step at which the sender produced it.
    state : numpy.ndarray (6,)
        Sender's state ``[u, v, r, X, Y, psi]`` at ``stamp`` (read-only copy).
    mode : str
        ``'search'`` or ``'track'``.
    target : TargetEstimate or None
        Sender's best target estimate (own or relayed), stamped with the time of its
        last contact; None if it has none.

    """

    index: int
    stamp: float
    state: np.ndarray
    mode: str
    target: TargetEstimate | None = None

    def __post_init__(self):
        s = np.array(self.state, dtype=float).reshape(-1)
        if s.shape != (6,):
            raise ValueError(f'PeerMessage.state: expected shape (6,), found {s.shape}')
        s.setflags(write=False)
        object.__setattr__(self, 'state', s)
        if self.mode not in MODES:
            raise ValueError(f'PeerMessage.mode: expected one of {MODES}, found {self.mode!r}')

    def position_at(self, t: float) -> tuple[float, float]:
        """Sender's position (m) extrapolated from ``stamp`` to ``t`` with its velocity."""
        u, v, _, X, Y, psi = self.state
        dt = t - self.stamp
        c = math.cos(psi)
        s = math.sin(psi)
        return float(X + (u * c - v * s) * dt), float(Y + (u * s + v * c) * dt)


@dataclass(frozen=True)
class PlannerConfig:
    """
    Parameters of the formation planner (same for every vehicle).

    Attributes
    ----------
    n_vehicles : int
        Vehicles in the roster (indices 0 .. n_vehicles-1).
    L : float
        Lead-to-target distance (m), eqs (8.1)-(8.2).
    search_along, search_cross : float
        Spacing (m) of the default search triangle (Fig 5.1).
    track_spacing : float
        W (m), spacing of the default line-abreast tracking formation (Fig 5.2).
    search_formation, track_formation : Formation or None
        Explicit formations; None builds ``search_triangle(n_vehicles, search_along,
        search_cross)`` / ``line_abreast(n_vehicles, track_spacing)``.
    search_heading : float
        Heading of the search (rad).
    search_speed : float
        Speed of the search (m/s).
    search_origin : (float, float)
        Lead's search-path position at t = 0 (m).
    default_target_speed : float
        u_ref (m/s) in track mode while the target speed is unknown and none was known.
    estimator : EstimatorConfig
        Target estimator method and parameters.
    lookahead : float
        Look-ahead distance (m) of the cross-track heading law, our reading of eq (6.12):
        the desired heading points from the vehicle to its reference point moved
        ``lookahead`` metres ahead along a direction h, ``psi_des = atan2(y_err + D sin h,
        x_err + D cos h)``: h = the search heading in search mode; in track mode the
        target heading for the wings, and for the lead its line of sight to the target,
        which makes the lead's heading exactly eq (8.3) (its reference point lies on that
        line).  This is how a wing corrects a cross-track error, since the rudder gains on
        X and Y are masked (7.23).  0 disables it: headings are then exactly (8.3) / the
        wing reading of (8.6), and a wing that is off its slot sideways is never steered
        back.
    peer_timeout : float
        A peer whose latest message is older than this (s) is considered lost
        (math.inf = never); the "lost" timeout t2.
    startup_grace : float
        For this long (s) after the first step, roster vehicles never heard from are
        presumed alive (0.0: only at the first step).
    stale_timeout : float
        A peer whose latest message is older than this (s) but not older than
        ``peer_timeout`` is flagged stale (events) and still extrapolated; the "stale"
        timeout t1 (math.inf = never flagged; must be <= ``peer_timeout``).
    u_max : float
        Rated speed (m/s) of the vehicle, Table 2.1's ``U_max`` = 2.88 m/s by default in
        the shipped configuration: the speed reference is never above it (a target faster
        than that is followed at ``u_max``), and ``search_speed`` must not exceed it.
        math.inf = no limit.
    slot_policy : str
        How slots are re-assigned when the alive set changes: ``'index'`` (thesis,
        :func:`~formation_planner.formation.assign_slots`) or ``'nearest'``
        (:func:`~formation_planner.formation.reform_slots`).  Identical while every
        vehicle is alive.
    guidance : GuidanceConfig
        Heading law in a current (:mod:`formation_planner.guidance`): ``'lookahead'``
        (default, the headings above) or ``'ilos'`` (integral LOS: the aim points of the
        lead and of the look-ahead law shifted across their paths by the integral).

    """

    n_vehicles: int = 3
    L: float = 15.0
    search_along: float = 10.0
    search_cross: float = 10.0
    track_spacing: float = 10.0
    search_formation: Formation | None = None
    track_formation: Formation | None = None
    search_heading: float = math.pi / 2.0
    search_speed: float = 1.5
    search_origin: tuple[float, float] = (0.0, 0.0)
    default_target_speed: float = 1.5
    estimator: EstimatorConfig = field(default_factory=EstimatorConfig)
    lookahead: float = 0.0
    peer_timeout: float = math.inf
    startup_grace: float = 0.0
    stale_timeout: float = math.inf
    slot_policy: str = 'index'
    u_max: float = math.inf
    guidance: GuidanceConfig = field(default_factory=GuidanceConfig)

    def __post_init__(self):
        n = self.n_vehicles
        if isinstance(n, Integral) and not isinstance(n, bool) and n >= 1:
            if self.search_formation is None:
                object.__setattr__(self, 'search_formation', search_triangle(
                    int(n), self.search_along, self.search_cross, name='search'))
            if self.track_formation is None:
                object.__setattr__(self, 'track_formation', line_abreast(
                    int(n), self.track_spacing, name='track'))
        object.__setattr__(self, 'search_origin',
                           tuple(float(v) for v in self.search_origin))


def _finite(name: str, v, lo: float | None = None, strict: bool = False,
            allow_inf: bool = False) -> None:
    check_number('planner', name, v, lo, strict, allow_inf)


def validate_planner(cfg: PlannerConfig) -> PlannerConfig:
    """Check a :class:`PlannerConfig`; raise ``ValueError`` naming the bad quantity."""
    n = cfg.n_vehicles
    if isinstance(n, bool) or not isinstance(n, Integral) or n < 1:
        raise ValueError(f'planner.n_vehicles: expected an integer >= 1, found {n!r}')
    _finite('L', cfg.L, 0.0)
    _finite('search_heading', cfg.search_heading)
    _finite('search_speed', cfg.search_speed, 0.0)
    _finite('default_target_speed', cfg.default_target_speed, 0.0)
    _finite('u_max', cfg.u_max, 0.0, strict=True, allow_inf=True)
    if cfg.search_speed > cfg.u_max:
        raise ValueError(f'planner.search_speed: expected <= u_max ({cfg.u_max:g} m/s, the '
                         f'rated speed), found {cfg.search_speed:g} m/s')
    if len(cfg.search_origin) != 2:
        raise ValueError(f'planner.search_origin: expected 2 values (m), found '
                         f'{len(cfg.search_origin)}')
    for v in cfg.search_origin:
        _finite('search_origin', v)
    _finite('lookahead', cfg.lookahead, 0.0)
    _finite('peer_timeout', cfg.peer_timeout, 0.0, strict=True, allow_inf=True)
    _finite('startup_grace', cfg.startup_grace, 0.0, allow_inf=True)
    _finite('stale_timeout', cfg.stale_timeout, 0.0, strict=True, allow_inf=True)
    if cfg.stale_timeout > cfg.peer_timeout:
        raise ValueError(f'planner.stale_timeout: expected <= peer_timeout '
                         f'({cfg.peer_timeout} s), found {cfg.stale_timeout}')
    if cfg.slot_policy not in SLOT_POLICIES:
        raise ValueError(f'planner.slot_policy: expected one of {SLOT_POLICIES}, found '
                         f'{cfg.slot_policy!r}')
    for name in ('search_formation', 'track_formation'):
        f = getattr(cfg, name)
        if not isinstance(f, Formation):
            raise ValueError(f'planner.{name}: expected a Formation, found {f!r}')
        f.require(int(n))
    validate_estimator(cfg.estimator)
    validate_guidance(cfg.guidance)
    return cfg


@dataclass(frozen=True, eq=False)
class PlannerOutput:
    """
    Result of one planner step.

    Attributes
    ----------
    stamp : float
        Step time t (s).
    x_ref : numpy.ndarray (6,)
        Reference ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad).
    mode : str
        ``'search'`` or ``'track'``.
    broadcast : PeerMessage
        Message to send to the other vehicles.
    lead_index : int
        Index of the vehicle this planner takes for the lead.
    target : TargetEstimate or None
        Best target estimate extrapolated to ``stamp``.
    events : list of str
        What changed at this step (mode switch, lead/slot change, estimate source ...).
    slot : int
        Slot of this vehicle in the current formation (0 = lead).
    alive : tuple of int
        Vehicles this planner considers alive (sorted, includes itself).
    peer_age : dict int -> float
        Age ``t - stamp`` (s) of the latest message of every peer in ``peers``.
    stale : tuple of int
        Alive peers whose age exceeds ``stale_timeout`` (extrapolated further).
    slot_offset : (float, float)
        ``(along, cross)`` (m) of this vehicle's slot in the formation in use (mirrored
        if the slot policy mirrored the set).

    """

    stamp: float
    x_ref: np.ndarray
    mode: str
    broadcast: PeerMessage
    lead_index: int
    target: TargetEstimate | None
    events: list[str]
    slot: int = 0
    alive: tuple = ()
    peer_age: dict = field(default_factory=dict)
    stale: tuple = ()
    slot_offset: tuple = (0.0, 0.0)

    @property
    def target_std(self) -> float | None:
        """
        Return the 1-sigma position uncertainty (m) of ``target``.

        The sqrt of the largest eigenvalue of its position covariance; None without an
        estimate or covariance.
        """
        return None if self.target is None else self.target.position_std


class FormationPlanner:
    """
    Planner of vehicle ``index``; see the module docstring for the logic.

    Parameters
    ----------
    cfg : PlannerConfig
        Validated here.
    index : int
        This vehicle's index, 0 <= index < n_vehicles.

    """

    def __init__(self, cfg: PlannerConfig, index: int):
        self.cfg = validate_planner(cfg)
        if isinstance(index, bool) or not isinstance(index, Integral) \
                or not 0 <= index < cfg.n_vehicles:
            raise ValueError(f'FormationPlanner index: expected an integer in '
                             f'[0, {cfg.n_vehicles - 1}], found {index!r}')
        self.index = int(index)
        self.estimator = TargetEstimator(cfg.estimator)
        self.modes = ModeMachine()
        self._t_first: float | None = None
        self._heard: set[int] = set()
        self._last_speed: float | None = None
        self._lead: int | None = None
        self._slot: int | None = None
        self._offset: tuple | None = None
        self._source: str | None = None
        self._anchor_fallback = False
        self._waiting = False
        self._kalman = cfg.estimator.method == 'kalman'
        self._status: dict[int, str] = {}       # peer -> 'fresh' | 'stale' | 'lost'
        self._slot_cache: dict = {}
        self._guide = ILOS(cfg.guidance)

    @property
    def mode(self) -> str:
        return self.modes.mode

    # -- helpers -----------------------------------------------------------------------
    def _alive(self, t: float, peers: dict[int, PeerMessage]) -> list[int]:
        """Return the indices considered alive at t (sorted).  The hook for dead-peer timeouts."""
        cfg = self.cfg
        alive = {self.index}
        for j, msg in peers.items():
            if t - msg.stamp <= cfg.peer_timeout + _T_EPS:
                alive.add(j)
        if t - self._t_first <= cfg.startup_grace + _T_EPS:
            alive.update(j for j in range(cfg.n_vehicles) if j not in self._heard)
        return sorted(alive)

    def _update_status(self, t: float, peers: dict[int, PeerMessage], alive: list[int],
                       lead: int, events: list[str]) -> tuple[dict, tuple]:
        """Ages of the peers, stale set, and the fresh/stale/lost/rejoined events."""
        cfg = self.cfg
        ages = {j: float(t - m.stamp) for j, m in peers.items()}
        stale = []
        for j in range(cfg.n_vehicles):
            if j == self.index:
                continue
            old = self._status.get(j)
            if j in ages:
                age = ages[j]
                if j not in alive:
                    new = 'lost'
                elif age > cfg.stale_timeout + _T_EPS:
                    new = 'stale'
                    stale.append(j)
                else:
                    new = 'fresh'
            elif j in self._heard:
                age, new = math.inf, 'lost'
            else:
                continue                               # never heard: nothing to report
            if new == old:
                continue
            who = f'lead {j}' if j == lead or (new == 'lost' and j == self._lead) \
                else f'vehicle {j}'
            if new == 'stale':
                events.append(f'{who} stale: last heard {age:.2f} s ago '
                              f'(> {cfg.stale_timeout:g} s), extrapolating')
            elif new == 'lost':
                events.append(f'{who} lost: last heard {age:.2f} s ago '
                              f'(> {cfg.peer_timeout:g} s)')
            elif old == 'lost':
                events.append(f'{who} rejoined: heard {age:.2f} s ago')
            elif old == 'stale':
                events.append(f'{who} fresh again: heard {age:.2f} s ago')
            self._status[j] = new
        return ages, tuple(stale)

    def _slot_of(self, formation: Formation, alive: list[int]) -> tuple[int, tuple]:
        """(slot index, (along, cross) offset) of this vehicle; cached per alive set."""
        key = (id(formation), tuple(alive))
        hit = self._slot_cache.get(key)
        if hit is None:
            k, mirrored = reform_slots(formation, alive, self.cfg.slot_policy)[self.index]
            along, cross = formation.slots[k]
            hit = (k, (along, -cross if mirrored else cross))
            if len(self._slot_cache) > 64:
                self._slot_cache.clear()
            self._slot_cache[key] = hit
        return hit

    def _check_peers(self, peers: dict[int, PeerMessage]) -> dict[int, PeerMessage]:
        n = self.cfg.n_vehicles
        out = {}
        for j, msg in peers.items():
            if j == self.index:
                continue                     # an echo of our own message is ignored
            if msg.index != j or not (isinstance(j, Integral) and 0 <= j < n):
                raise ValueError(f'FormationPlanner.step: peers[{j!r}] expected a message '
                                 f'of vehicle {j} in [0, {n - 1}], found index {msg.index}')
            out[int(j)] = msg
        return out

    def _search_point(self, t: float) -> tuple[float, float]:
        cfg = self.cfg
        return search_path_point(cfg.search_origin[0], cfg.search_origin[1],
                                 cfg.search_heading, cfg.search_speed, t)

    # -- the step ----------------------------------------------------------------------
    def step(self, t: float, x, contacts: list[Contact],
             peers: dict[int, PeerMessage]) -> PlannerOutput:
        """
        One planner step at time ``t`` (s); the stages follow the module docstring.

        Parameters
        ----------
        t : float
            Step time (s).
        x : array_like (6,)
            Own state ``[u, v, r, X, Y, psi]``.
        contacts : list of Contact
            Own sonar contacts of this step (empty when nothing was detected).
        peers : dict int -> PeerMessage
            Latest message heard from each other vehicle (an entry for ``index`` itself
            is ignored).

        Returns
        -------
        PlannerOutput

        """
        events: list[str] = []
        xs = np.array(x, dtype=float).reshape(-1)
        if xs.shape != (6,):
            raise ValueError(f'FormationPlanner.step: state expected shape (6,), '
                             f'found {xs.shape}')
        if self._t_first is None:
            self._t_first = t
        peers = self._check_peers(peers)
        self._heard.update(peers)
        self._ingest(t, xs, contacts, events)                           # 1
        alive = self._alive(t, peers)                                   # 2
        alive_peers = [j for j in alive if j in peers]
        best, target_t = self._best_estimate(t, peers, alive_peers, events)
        mode = self._update_mode(t, peers, alive_peers, events)         # 3
        lead = alive[0]                                                 # 4
        use_track = mode == TRACK and target_t is not None
        formation = self.cfg.track_formation if use_track else self.cfg.search_formation
        slot, offset = self._slot_of(formation, alive)
        ages, stale = self._update_status(t, peers, alive, lead, events)
        self._note_formation(lead, slot, formation, offset, events)
        anchor = self._anchor(t, lead, peers, events)                   # 5
        if mode == TRACK and target_t is None and not self._waiting:
            events.append('track mode without a target estimate: search reference kept')
        self._waiting = mode == TRACK and target_t is None
        x_ref = self._reference(t, xs, target_t if use_track else None, anchor, offset,
                                lead, slot)
        broadcast = PeerMessage(self.index, t, xs, mode, best)          # 6
        return PlannerOutput(t, x_ref, mode, broadcast, lead, target_t, events, slot,
                             tuple(alive), ages, stale, offset)

    def _ingest(self, t: float, xs: np.ndarray, contacts: list[Contact],
                events: list[str]) -> None:
        """Own contacts -> target positions (6.1)-(6.3) -> the estimator."""
        X, Y, psi = float(xs[3]), float(xs[4]), float(xs[5])
        first = not self.estimator.has_contact
        for c in contacts:
            xt, yt = target_from_contact(X, Y, psi, c.rng, c.rel_bearing)
            R = None
            if self._kalman:
                e = self.cfg.estimator
                R = polar_measurement_cov(c.rng, psi - c.rel_bearing, e.range_noise_std,
                                          e.bearing_noise_std, e.min_meas_std)
            self.estimator.update((xt, yt), c.stamp, R)
        if first and self.estimator.has_contact:
            events.append(f'first contact at t={t:.3f} s')

    def _best_estimate(self, t: float, peers: dict, alive_peers: list,
                       events: list[str]) -> tuple:
        """
        Return the freshest estimate and its extrapolation to ``t``: ``(as received, at t)``.

        Own first, then the lowest peer index.
        """
        best = self.estimator.estimate()
        source = 'own' if best is not None else None
        for j in alive_peers:
            est = peers[j].target
            if est is not None and (best is None or est.stamp > best.stamp):
                best = est
                source = f'peer {j}'
        if source != self._source:
            events.append(f'target source {self._source} -> {source}')
            self._source = source
        if best is None:
            target_t = None
        elif source == 'own':
            target_t = self.estimator.predict(t)
        else:
            q = self.cfg.estimator.q if best.cov is not None else 0.0
            target_t = best.extrapolate(t, q)
        if target_t is not None and target_t.speed is not None:
            self._last_speed = target_t.speed
        return best, target_t

    def _update_mode(self, t: float, peers: dict, alive_peers: list,
                     events: list[str]) -> str:
        switched = self.modes.update(
            t, own_detection=self.estimator.has_contact,
            peers_tracking=[j for j in alive_peers if peers[j].mode == TRACK],
            peers_with_target=[j for j in alive_peers if peers[j].target is not None])
        if switched:
            events.append(f'mode {SEARCH} -> {TRACK} at t={t:.3f} s ({self.modes.reason})')
        return self.modes.mode

    def _note_formation(self, lead: int, slot: int, formation: Formation, offset: tuple,
                        events: list[str]) -> None:
        if lead != self._lead:
            events.append(f'lead {self._lead} -> {lead}')
            self._lead = lead
        if slot != self._slot:
            events.append(f'slot {self._slot} -> {slot}')
            self._slot = slot
        if (formation.name, offset) != self._offset:
            if self._offset is not None and self._offset[0] == formation.name:
                events.append(f'{formation.name} slot offset {self._offset[1]} -> {offset} m')
            self._offset = (formation.name, offset)

    def _anchor(self, t: float, lead: int, peers: dict, events: list[str]):
        """
        Return where a wing's formation is anchored.

        The lead's (extrapolated) position, the search path point while the lead is not
        heard, None for the lead itself.
        """
        if self.index == lead:
            anchor = None
        elif lead in peers:
            anchor = peers[lead].position_at(t)
        else:
            anchor = self._search_point(t)
        fallback = anchor is not None and lead not in peers
        if fallback != self._anchor_fallback:
            events.append(f'lead {lead} not heard: anchoring on the search path' if fallback
                          else f'lead {lead} heard: anchoring on its position')
            self._anchor_fallback = fallback
        return anchor

    def _reference(self, t: float, xs: np.ndarray, target_t, anchor, offset, lead: int,
                   slot: int) -> np.ndarray:
        """
        ``x_ref``: track (8.1)-(8.9) when ``target_t`` is given, else the search slot.

        ``(use_track, lead, slot)`` keys the ILOS integral of each path.
        """
        cfg = self.cfg
        X, Y = float(xs[3]), float(xs[4])
        use_track = target_t is not None
        if use_track:
            u_ref = self._track_speed(target_t)
            if anchor is None:
                xa, ya = self._guide.aim(t, (True, lead, slot), X, Y, target_t.x, target_t.y,
                                         target_t.heading, cfg.L)     # ILOS: the target's track
                xr, yr, pr = lead_reference(xa, ya, X, Y, cfg.L)
            else:
                xr, yr, pr = wing_reference(anchor[0], anchor[1], target_t.x, target_t.y,
                                            target_t.heading, offset[0], offset[1])
            if anchor is None or target_t.heading is None:
                # the lead looks ahead along its own line of sight (eq 8.3): its reference
                # point lies on that line, so the law returns exactly the LOS angle and
                # the lead pursues the target onto its track (a tractrix, lateral offset
                # decaying as exp(-s / L) over the distance s run)
                heading = pr
            else:
                heading = target_t.heading    # wings: cross-track correction to the slot
        else:
            u_ref = cfg.search_speed
            pr = heading = cfg.search_heading
            if anchor is None:
                xr, yr = self._search_point(t)
            else:
                xr, yr = slot_reference(anchor[0], anchor[1], pr, offset[0], offset[1])
        if cfg.lookahead > 0.0:
            xa, ya = (xr, yr) if use_track and anchor is None else self._guide.aim(
                t, (use_track, lead, slot), X, Y, xr, yr, heading, cfg.lookahead)   # ILOS
            pr = lookahead_heading(X, Y, xa, ya, heading, cfg.lookahead, default=pr)
        return np.array([u_ref, 0.0, 0.0, xr, yr, wrap_scalar(pr)])

    def _track_speed(self, target_t) -> float:
        """
        Return u_ref in track mode, never above the rated ``u_max``.

        The target's speed, else the last known, else the default.
        """
        if target_t.speed is not None:
            u_ref = target_t.speed
        elif self._last_speed is not None:
            u_ref = self._last_speed
        else:
            u_ref = self.cfg.default_target_speed
        return min(u_ref, self.cfg.u_max)
