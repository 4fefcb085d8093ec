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
