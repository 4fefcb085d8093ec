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

"""The latched search -> track mode machine."""

from formation_planner.modes import ModeMachine, SEARCH, TRACK
import pytest


def test_starts_in_search_and_stays_without_reason():
    m = ModeMachine()
    assert m.mode == SEARCH and m.switch_time is None and m.reason is None
    for k in range(5):
        assert m.update(0.1 * k) is False
    assert m.mode == SEARCH and not m.tracking


def test_own_detection_switches_and_latches():
    m = ModeMachine()
    assert m.update(1.0) is False
    assert m.update(1.1, own_detection=True) is True
    assert (m.mode, m.switch_time, m.reason) == (TRACK, 1.1, 'own detection')
    # latched: nothing brings it back, time and reason are kept
    assert m.update(1.2) is False
    assert m.update(1.3, own_detection=True, peers_tracking=[2]) is False
    assert (m.mode, m.switch_time, m.reason) == (TRACK, 1.1, 'own detection')


@pytest.mark.parametrize('kwargs, reason', [
    ({'peers_tracking': [2, 1]}, 'peer 1 reports track'),
    ({'peers_with_target': {3}}, 'peer 3 relays a target estimate'),
    ({'peers_tracking': [2], 'peers_with_target': [1]}, 'peer 2 reports track'),
    ({'own_detection': True, 'peers_tracking': [0]}, 'own detection'),
])
def test_peer_reports_switch(kwargs, reason):
    m = ModeMachine()
    assert m.update(4.5, **kwargs) is True
    assert (m.mode, m.switch_time, m.reason) == (TRACK, 4.5, reason)
