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

"""Acoustic channel core: timing as the planner's channel, loss/range/collision, TDMA."""

from dataclasses import replace
import math
import random

from auv_acomms import params as P
from auv_acomms.channel import (AcousticChannel, ChannelConfig, frame_duration, STATE_BYTES,
                                tdma_capacity, total_counters)
from auv_common.core import acoustic as A
import numpy as np
import pytest

DT = 0.05
NS = 50_000_000


def pkt(j, k, X=0.0, Y=0.0, target=False, cov=False):
    t = None
    if target:
        t = A.TargetFields(k * NS, 10.0, 20.0, 0.5, 1.0, (0.1,) * 16 if cov else None)
    return A.Packet(k * NS, j, A.MODE_TRACK, 0, j, (0.0, 0.0), (1.5, 0.0, 0.0, X, Y, 0.0), t)


def on(**kw):
    return ChannelConfig(enabled=True, dt=DT, **kw)


def run(cfg, n, steps, pos, receivers=None):
    """
    Run n vehicles that send at every step; return ``{(j, i): [(km, k)]}``.

    As the node and the runner do: at step k each receiver gets the packets of step k-1
    (its own too).
    """
    chans = [AcousticChannel(cfg, i) for i in range(n)]
    got = {}
    for k in range(1, steps + 1):
        raw = {j: pkt(j, k - 1, *pos(j, k - 1)) for j in range(n)}
        for i in receivers or range(n):
            for p in chans[i].deliver(k, k * DT, pos(i, k), raw):
                got.setdefault((p.sender, i), []).append((p.stamp_ns // NS, k))
    return chans, got


def test_perfect_links_deliver_the_very_packets_of_the_last_step():
    cfg = ChannelConfig(enabled=False, modem_latency=5.0, loss_prob=1.0, max_range=1.0,
                        min_interval=10.0, max_bytes=1, dt=DT)
    ch = AcousticChannel(cfg, 0)
    for k in range(1, 30):
        raw = {j: pkt(j, k - 1, 500.0 * j) for j in range(3)}
        out = ch.deliver(k, k * DT, (0.0, 0.0), raw)
        assert out == [raw[1], raw[2]] and out[0] is raw[1] and out[1] is raw[2]
        assert ch.deliver(k, k * DT, (0.0, 0.0), raw) == []      # seen already: once
    assert ch.counters()['1->0']['delivered'] == 29


@pytest.mark.parametrize('rng, latency', [(0.0, 0.0), (300.0, 0.5), (1234.5, 0.0),
                                          (15.0, 2.0)])
def test_delivered_at_the_first_step_after_range_over_sound_speed_plus_latency(rng,
                                                                               latency):
    _, got = run(on(modem_latency=latency), 2, 120, lambda j, k: (rng * j, 0.0), [0])
    delay = rng / 1500.0 + latency
    for km, k in got[(1, 0)]:
        assert k == max(math.ceil(round((km * DT + delay) / DT, 9)), km + 1), (km, k)
    assert len(got[(1, 0)]) == 120 - max(math.ceil(round(delay / DT, 9)), 1) + 1


def _as_msg(p):
    from formation_planner.planner import PeerMessage
    return PeerMessage(p.sender, p.stamp_ns // NS * DT, np.array(p.state), 'track', None)


@pytest.mark.parametrize('seed', range(4))
def test_medium_off_same_timing_draws_and_counters_as_the_planner_channel(seed):
    # the channel the planners (and the runner) ran until now, on random links: same
    # deliveries at the same steps, same counters
    from formation_planner import acomms as old
    r = random.Random(seed)
    kw = {'modem_latency': r.choice([0.0, 0.3, 1.0]),
          'max_range': r.choice([math.inf, 900.0]), 'loss_prob': r.choice([0.0, 0.2, 0.5]),
          'min_interval': r.choice([0.0, 0.25]), 'seed': seed}
    if math.isfinite(kw['max_range']):
        kw['loss_range_exponent'] = 2.0
    new_ch = AcousticChannel(on(**kw), 0)
    old_ch = old.AcousticChannel(old.ChannelConfig(enabled=True, dt=DT, **kw), 0)
    xy = [(r.uniform(-800, 800), r.uniform(-800, 800)) for _ in range(4)]
    was = {}
    for k in range(1, 200):
        raw = {j: pkt(j, k - 1, *xy[j]) for j in range(4)}
        new = {p.sender: p.stamp_ns for p in new_ch.deliver(k, k * DT, xy[0], raw)}
        heard = {j: _as_msg(p) for j, p in raw.items() if j != 0}
        now = old_ch.receive(k, k * DT, xy[0], heard)
        changed = {j: round(m.stamp / DT) * NS for j, m in now.items()
                   if j not in was or was[j].stamp != m.stamp}
        assert new == changed, k
        was = dict(now)
    for name, c in old_ch.counters().items():
        d = new_ch.counters()[name]
        assert {q: d['dropped'][q] for q in c['dropped']} == c['dropped']
        assert sum(d['dropped'].values()) == sum(c['dropped'].values())
        assert {q: d[q] for q in c if q != 'dropped'} == {q: c[q] for q in c if q != 'dropped'}


def test_loss_statistics_and_range_gate():
    cfg = on(loss_prob=0.3, max_range=1000.0, seed=7)
    xy = ((0.0, 0.0), (400.0, 0.0), (0.0, 900.0), (1200.0, 0.0))
    chans, got = run(cfg, 4, 500, lambda j, k: xy[j], [0])
    c = chans[0].counters()
    for j in (1, 2):
        assert c[f'{j}->0']['dropped']['loss'] / 500 == pytest.approx(0.3, abs=0.06)
        assert len(got[(j, 0)]) == c[f'{j}->0']['delivered']
    assert (3, 0) not in got and c['3->0']['dropped']['range'] == 500
    # independent draws per link: the two links lose different packets
    assert {km for km, _ in got[(1, 0)]} != {km for km, _ in got[(2, 0)]}


def test_loss_rising_with_range_reaches_one_at_max_range():
    ch = AcousticChannel(on(loss_prob=0.1, max_range=1000.0, loss_range_exponent=2.0), 0)
    assert ch.loss_probability(0.0) == pytest.approx(0.1)
    assert ch.loss_probability(500.0) == pytest.approx(0.1 + 0.9 * 0.25)
    assert ch.loss_probability(1000.0) == pytest.approx(1.0)


def test_half_duplex_everyone_at_once_hears_nothing():
    # 90-byte-or-less frames at 80 bit/s last > 3 s: every step everyone transmits
    cfg = on(bit_rate=80.0, half_duplex=True)
    chans, got = run(cfg, 3, 200, lambda j, k: (100.0 * j, 0.0))
    assert got == {}
    tot = total_counters({k: v for ch in chans for k, v in ch.counters().items()})
    d = tot['dropped']
    assert d['half_duplex'] + d['collision'] > 0 and tot['delivered'] == 0


def test_collisions_at_a_receiver_that_does_not_transmit():
    # receiver 0 stays silent (not passed its own packet); 1 and 2 overlap at it
    cfg = on(bit_rate=800.0, half_duplex=True, min_interval=1.0)
    ch = AcousticChannel(cfg, 0)
    out = []
    for k in range(1, 100):
        raw = {j: pkt(j, k - 1, 0.0, 50.0 * j) for j in (1, 2)}
        out += ch.deliver(k, k * DT, (0.0, 0.0), raw)
    c = ch.counters()
    assert out == [] and c['1->0']['dropped']['collision'] == c['1->0']['sent'] > 0
    # alone on the water, the same frames arrive
    ch = AcousticChannel(cfg, 0)
    out = [p for k in range(1, 100)
           for p in ch.deliver(k, k * DT, (0.0, 0.0), {1: pkt(1, k - 1, 0.0, 50.0)})]
    assert len(out) == ch.counters()['1->0']['sent'] == 5
    dur = frame_duration(STATE_BYTES, 800.0)
    assert ch.counters()['1->0']['max_age_s'] == pytest.approx(
        math.ceil((50.0 / 1500.0 + dur) / DT - 1e-9) * DT)


def test_tdma_with_a_guard_gives_every_packet_the_water():
    n = 4
    # guard 0.45 s >= 600 m / 1500 m/s; a 30-byte frame at 800 bit/s (0.3 s) fits 0.35 s
    cfg = on(bit_rate=800.0, half_duplex=True, tdma_slot=0.8, tdma_guard=0.45, n_vehicles=n)
    assert tdma_capacity(cfg) == 35
    chans, got = run(cfg, n, 400, lambda j, k: (200.0 * j, 0.0))
    links = {k: v for ch in chans for k, v in ch.counters().items()}
    tot = total_counters(links)
    assert tot['dropped']['collision'] == tot['dropped']['half_duplex'] == 0
    # one frame per sender per TDMA cycle (3.2 s = 64 steps), heard by every other one
    for j in range(n):
        for i in range(n):
            if i != j:
                assert len(got[(j, i)]) in (6, 7)
                ks = [km for km, _ in got[(j, i)]]
                assert all(b - a == 64 for a, b in zip(ks, ks[1:]))
    # without TDMA the same medium collides
    _, got = run(replace(cfg, tdma_slot=0.0, tdma_guard=0.0), n, 400,
                 lambda j, k: (200.0 * j, 0.0))
    assert got == {}


def test_counters_invariants_with_the_medium():
    cfg = on(bit_rate=400.0, half_duplex=True, tx_jitter=2.0, loss_prob=0.1,
             min_interval=1.0, max_range=700.0, seed=3)
    chans, _ = run(cfg, 5, 300, lambda j, k: (150.0 * j, 10.0 * math.sin(k)))
    for ch in chans:
        for v in ch.counters().values():
            assert v['offered'] == v['not_sent'] + v['sent']
            assert v['sent'] == v['delivered'] + v['dropped_total'] + v['in_flight']
    d = total_counters({k: v for ch in chans for k, v in ch.counters().items()})
    assert d['delivered'] > 0 and d['dropped']['collision'] > 0


def test_truncated_to_the_size_limit():
    ch = AcousticChannel(on(max_bytes=40), 0)
    out = ch.deliver(1, DT, (0, 0), {1: pkt(1, 0, target=True, cov=True)})
    assert out[0].target is None and ch.counters()['1->0']['truncated'] == 1


def test_params_build_and_errors():
    cfg = P.build({'dt': DT, 'n_vehicles': 3, 'enabled': True, 'max_range': 0.0,
                   'bit_rate': 80.0, 'half_duplex': True})
    assert cfg.max_range == math.inf and cfg.half_duplex and cfg.n_vehicles == 3
    with pytest.raises(ValueError, match='bit_rate.*half_duplex'):
        P.build({'dt': DT, 'n_vehicles': 3, 'half_duplex': True})
    with pytest.raises(ValueError, match='tdma_guard.*less than tdma_slot'):
        P.build({'dt': DT, 'n_vehicles': 3, 'tdma_slot': 1.0, 'tdma_guard': 1.0})
    with pytest.raises(ValueError, match='k expected an integer'):
        AcousticChannel(cfg, 0).deliver(-1, 0.0, (0, 0), {})


def _random_packet(r, j):
    t = None if r.random() < 0.3 else A.TargetFields(
        r.randrange(10**12), r.uniform(-1e4, 1e4), r.uniform(-1e4, 1e4),
        None if r.random() < 0.3 else r.uniform(-3.0, 3.0),
        None if r.random() < 0.3 else r.uniform(0.0, 5.0),
        None if r.random() < 0.3 else tuple(r.uniform(-1, 1) for _ in range(16)))
    return A.Packet(r.randrange(10**12), j, A.MODE_SEARCH, r.randrange(-1, 9), j,
                    (r.uniform(-9, 9), 0.0),
                    tuple(r.uniform(-1e3, 1e3) for _ in range(5)) + (r.uniform(-3, 3),), t)


@pytest.mark.parametrize('frame', ['map', 'odom_frame'])
def test_splice_is_the_encoded_delivery(frame):
    r = random.Random(5)
    for n in range(6):
        ps = [_random_packet(r, j) for j in range(n)]
        bodies = [A.packet_body(A.encode_packet(p, frame)) for p in ps]
        got = A.splice_delivery(123 * NS, 7, bodies)
        assert got == A.encode_delivery(123 * NS, 7, ps, packet_frame_id=frame)
        assert A.decode_delivery(got).packets == A.decode_delivery(
            A.encode_delivery(123 * NS, 7, ps)).packets
