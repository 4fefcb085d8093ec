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
Search / track mode machine of one vehicle, thesis section 5.2 (pure, no ROS).

Every vehicle starts in ``'search'``.  "Once a target vehicle has been detected within
the range of any one of the AUVs in the search formation, a tracking mode will be
initialized": the vehicle switches to ``'track'`` on its own detection or when any
peer reports track mode or a target estimate.  The switch is latched (no way back to
search in the thesis); the time and the reason are recorded.
"""

from __future__ import annotations

from typing import Iterable

__all__ = ['SEARCH', 'TRACK', 'MODES', 'ModeMachine']

SEARCH = 'search'
TRACK = 'track'
MODES = (SEARCH, TRACK)


class ModeMachine:
    """
    Latched search -> track switch.

    Attributes
    ----------
    mode : str
        ``'search'`` or ``'track'``.
    switch_time : float or None
        Time (s) of the switch to track, None while searching.
    reason : str or None
        Why it switched: ``'own detection'``, ``'peer 2 reports track'`` or
        ``'peer 2 relays a target estimate'``.

    """

    def __init__(self):
        self.mode = SEARCH
        self.switch_time: float | None = None
        self.reason: str | None = None

    @property
    def tracking(self) -> bool:
        return self.mode == TRACK

    def update(self, t: float, own_detection: bool = False,
               peers_tracking: Iterable[int] = (),
               peers_with_target: Iterable[int] = ()) -> bool:
        """
        Advance the machine at time ``t`` (s); return True if it switched now.

        Parameters
        ----------
        t : float
            Time of this update, s.
        own_detection : bool
            This vehicle has a sonar contact (now or earlier).
        peers_tracking : iterable of int
            Indices of peers whose last message reports track mode.
        peers_with_target : iterable of int
            Indices of peers whose last message carries a target estimate.

        The first applicable reason wins, in the order own detection, lowest peer in
        track mode, lowest peer relaying an estimate.

        """
        if self.mode == TRACK:
            return False
        reason = None
        if own_detection:
            reason = 'own detection'
        else:
            tracking = sorted(peers_tracking)
            if tracking:
                reason = f'peer {tracking[0]} reports track'
            else:
                with_target = sorted(peers_with_target)
                if with_target:
                    reason = f'peer {with_target[0]} relays a target estimate'
        if reason is None:
            return False
        self.mode = TRACK
        self.switch_time = t
        self.reason = reason
        return True
