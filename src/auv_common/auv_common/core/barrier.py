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
The sim clock's lockstep barrier and its live set (pure, no ROS; wall time passed in).

The clock publishes ``t_{k+1}`` only when every vehicle of the live set has answered step
k with its command.  When step k has waited ``vehicle_timeout`` wall seconds and some
vehicles did answer, the clock declares DOWN from step k the vehicles whose odometry of
step k is missing (a dead dynamics node), or, when every odometry is there, the vehicles
whose command is missing; a down vehicle that comes back (its commands arrive again)
catches up on the steps it missed while the others wait, and is in again from the step
its command reaches the current one.  ``barrier_timeout`` ends the run when a step waits
that long and nobody is declared down.

:class:`Barrier` holds that policy; the node feeds it the stamps it receives and the
wall clock, and carries out the :class:`Action` s it returns (publish the live set,
print, fail).  Tests drive it with made-up times.
"""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ['Action', 'Barrier']


@dataclass(frozen=True)
class Action:
    """
    What the clock must do: publish the live set, print a note, or end the run.

    ``kind`` 'alive' (vehicle ``i`` is ``alive`` from step ``k``: publish the live set),
    'note' (print ``text``) or 'fail' (end the run).
    """

    kind: str
    i: int = -1
    alive: bool = True
    k: int = -1
    text: str = ''


@dataclass
class Barrier:
    """
    The lockstep barrier of ``n_vehicles`` (see the module docstring).

    Parameters
    ----------
    n_vehicles : int
    vehicle_timeout : float
        Wall s a step waits for a vehicle before it is declared down (0: never).
    barrier_timeout : float
        Wall s a step may wait before the run fails.
    dt : float
        s, step (for the messages).

    """

    n_vehicles: int
    vehicle_timeout: float
    barrier_timeout: float
    dt: float = 0.1
    k: int = -1                                 # the step published last
    t_step: float = 0.0                         # wall time it was published
    alive: set = field(default_factory=set)
    events: list = field(default_factory=list)  # [vehicle, from step, alive]
    pending: dict = field(default_factory=dict)  # step -> vehicles that answered
    rejoin: dict = field(default_factory=dict)  # vehicle catching up -> wall time
    odom_k: list = field(default_factory=list)  # latest odometry step per vehicle

    def __post_init__(self) -> None:
        self.alive = set(range(self.n_vehicles))
        self.odom_k = [-1] * self.n_vehicles

    # ---- inputs ---------------------------------------------------------------------------
    def published(self, k: int, now: float) -> None:
        """``t_k`` went out at wall time ``now``."""
        self.k = k
        self.t_step = now

    def on_odom(self, i: int, k: int) -> None:
        if self.odom_k[i] < k <= self.k + 1:
            self.odom_k[i] = k

    def down_from(self, i: int) -> int:
        """Return the step from which vehicle ``i`` is down (0 if it never was)."""
        for j, k, a in reversed(self.events):
            if j == i and not a:
                return k
        return 0

    def cmd_window(self, i: int) -> int:
        """Lowest acceptable command step of vehicle ``i`` (a down vehicle catches up)."""
        return max(self.k, 0) if i in self.alive else self.down_from(i)

    def on_cmd(self, i: int, k: int, now: float) -> list[Action]:
        """Vehicle ``i`` answered step ``k``; returns what to publish or print."""
        out: list[Action] = []
        if i not in self.alive:
            if k < self.down_from(i):
                return out
            if k < self.k:                      # restarted, catching up: the others wait
                if i not in self.rejoin:
                    out.append(Action('note', text=f'auv{i} is back at step {k}: waiting '
                                                   f'for it to catch up with step {self.k}'))
                self.rejoin[i] = now
                self.t_step = now
                return out
            self.rejoin.pop(i, None)
            out.append(self._set_alive(i, True, self.k))    # caught up: in from step k
        self.pending.setdefault(k, set()).add(i)
        return out

    def _set_alive(self, i: int, alive: bool, k: int) -> Action:
        if alive:
            self.alive.add(i)
        else:
            self.alive.discard(i)
        self.events.append([i, k, alive])
        return Action('alive', i, alive, k)

    # ---- the step -------------------------------------------------------------------------
    def complete(self) -> bool:
        """Return whether every vehicle of the live set answered this step (none catching up)."""
        return self.alive <= self.pending.get(self.k, set()) and not self.rejoin

    def finish_step(self) -> None:
        """Forget the current step's answers (and any older ones)."""
        for old in [kk for kk in self.pending if kk <= self.k]:
            del self.pending[old]

    def check(self, now: float) -> list[Action]:
        """
        Check the timeouts at wall time ``now``.

        Returns the actions for vehicles that stopped catching up, vehicles declared down,
        or a failed run.
        """
        out: list[Action] = []
        vt = self.vehicle_timeout
        for i, t in list(self.rejoin.items()):
            if now - t > vt:
                del self.rejoin[i]
                out.append(Action('note', text=f'auv{i} stopped catching up: stays down'))
                self.t_step = now
        waited = now - self.t_step
        if 0.0 < vt < waited <= self.barrier_timeout:
            down = self._unanswered()
            # somebody must still answer: a graph where no vehicle does is a failed run
            if down and len(down) < len(self.alive):
                out += [self._set_alive(i, False, self.k) for i in down]
                self.t_step = now
                return out
        if waited > self.barrier_timeout:
            got = self.pending.get(self.k, set())
            missing = [f'/auv{i}/cmd' for i in sorted(self.alive) if i not in got]
            t = self.k * self.dt
            out.append(Action('fail', text=f'barrier timeout: step {self.k} (t = {t:.3f} s) '
                                           f'waited {waited:.1f} s for {", ".join(missing)} '
                                           f'stamped {t:.3f} s'))
        return out

    def _unanswered(self) -> list[int]:
        got = self.pending.get(self.k, set())
        no_odom = [i for i in sorted(self.alive) if self.odom_k[i] < self.k]
        return no_odom or [i for i in sorted(self.alive) if i not in got]

    def alive_doc(self) -> dict:
        """Return the ``/sim/alive`` document of the current live set."""
        return {'step': self.events[-1][1] if self.events else 0,
                'alive': sorted(self.alive), 'events': self.events}
