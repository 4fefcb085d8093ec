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

"""Deliveries to PeerMessages (formation_planner.conversions), without ROS."""

import math

from auv_common.core import acoustic as A
from auv_common.core.lockstep import bad_numbers, RejectInput
from formation_planner import conversions as C
from formation_planner.estimator import covariance_defect, TargetEstimate
from formation_planner.planner import PeerMessage
import numpy as np
import pytest

DT = 0.05


def _packet(j, k, state=None, target=None, mode='track'):
    codec = C.PacketCodec(DT)
    msg = PeerMessage(j, k * DT, np.array(state or [1.0, 0.1, 0.01, 10.0 * j, -5.0, 0.3]),
                      mode, target)
    return A.decode_packet(codec.encode(k * codec.stamps.dt_ns, msg))


def _target(cov=None):
    return TargetEstimate(0.5, 100.0, -20.0, 0.25, 1.5,
                          np.eye(4) * 2.0 if cov is None else np.asarray(cov, float))


def _delivery(receiver, packets, k=10):
    return A.encode_delivery(k * 50_000_000, receiver, packets)


def test_a_packet_decodes_once_per_process_whoever_hears_it():
    C._PEERS.clear()
    codec = C.PacketCodec(DT)
    packets = [_packet(j, 9, target=_target() if j == 2 else None) for j in (1, 2, 3)]
    to0 = C.delivery_peers(codec, 0, 4, _delivery(0, packets), covariance_defect)
    to4 = C.delivery_peers(codec, 4, 5, _delivery(4, packets), covariance_defect)
    assert [j for j, _ in to0] == [1, 2, 3]
    assert all(a is b for (_, a), (_, b) in zip(to0, to4))       # the same objects
    assert to0[1][1].target.x == 100.0 and to0[0][1].state[3] == 10.0
    # what a packet decodes to depends on the step length: another dt decodes again
    other = C.delivery_peers(C.PacketCodec(0.1), 0, 4, _delivery(0, packets),
                             covariance_defect)
    assert other[0][1] is not to0[0][1] and other[0][1].stamp == to0[0][1].stamp
    assert len(C._PEERS) == 6


def test_the_cache_empties_when_full(monkeypatch):
    C._PEERS.clear()
    monkeypatch.setattr(C, 'PEER_CACHE_SIZE', 2)
    codec = C.PacketCodec(DT)
    for k in range(5):
        C.delivery_peers(codec, 0, 2, _delivery(0, [_packet(1, k)]), covariance_defect)
        assert len(C._PEERS) <= 2


@pytest.mark.parametrize('where, value, reason', [
    ('state', math.nan, 'nan'), ('state', math.inf, 'inf'), ('state', 2e7, 'huge'),
    ('cov', math.nan, 'nan'), ('cov', -math.inf, 'inf'), ('cov', 1e9, 'huge'),
    ('target_x', math.inf, 'inf')])
def test_bad_numbers_in_a_packet_reject_the_delivery(where, value, reason):
    """The per-packet screen names what the generic walk of the decoded value names."""
    C._PEERS.clear()
    state, cov, tx = [1.0, 0.1, 0.01, 10.0, -5.0, 0.3], np.eye(4), 100.0
    if where == 'state':
        state[1 if value != math.inf else 3] = value
    elif where == 'cov':
        cov[1, 2] = value
    p = _packet(1, 9, state=state, target=TargetEstimate(0.5, tx, -20.0, 0.25, 1.5, cov))
    if where == 'target_x':
        p = A.Packet(p.stamp_ns, p.sender, p.mode, p.lead, p.slot, p.slot_offset, p.state,
                     A.TargetFields(p.target.stamp_ns, value, p.target.y, p.target.heading,
                                    p.target.speed, p.target.covariance))
    codec = C.PacketCodec(DT)
    with pytest.raises(RejectInput) as exc:
        C.delivery_peers(codec, 0, 3, _delivery(0, [_packet(2, 9), p]), covariance_defect)
    assert exc.value.reason == reason
    assert bad_numbers(codec.peer(p)) == reason     # the walk the screen did before


@pytest.mark.parametrize('receiver, n, senders, reason', [
    (1, 3, (1,), 'receiver'), (0, 3, (0,), 'sender'), (0, 2, (2,), 'sender')])
def test_whom_a_delivery_may_name(receiver, n, senders, reason):
    C._PEERS.clear()
    buf = _delivery(receiver, [_packet(j, 9) for j in senders])
    with pytest.raises(RejectInput) as exc:
        C.delivery_peers(C.PacketCodec(DT), 0, n, buf, covariance_defect)
    assert exc.value.reason == reason


def test_an_unusable_covariance_is_named():
    C._PEERS.clear()
    bad = np.diag([1.0, 1.0, 1.0, -1.0])
    p = _packet(1, 9, target=_target(bad))
    with pytest.raises(RejectInput) as exc:
        C.delivery_peers(C.PacketCodec(DT), 0, 2, _delivery(0, [p]), covariance_defect)
    assert exc.value.reason == covariance_defect(bad)
