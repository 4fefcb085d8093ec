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

"""Acoustic channel core: timing, range, loss, modem rate, size, collisions, TDMA, counters."""

from dataclasses import replace
import math
import random

from auv_acomms import params as P
from auv_acomms.channel import (AcousticChannel, ChannelConfig, COV_BYTES, DROP_CAUSES,
                                encoded_size, frame_duration, STATE_BYTES, TARGET_BYTES,
                                tdma_capacity, total_counters, validate_channel)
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


# -- configuration and inputs --------------------------------------------------------------
def test_defaults_are_perfect_links_with_every_impairment_off():
    cfg = validate_channel(ChannelConfig())
    assert cfg.enabled is False and cfg.sound_speed == 1500.0 and cfg.max_range == math.inf
    assert (cfg.loss_prob, cfg.loss_range_exponent, cfg.modem_latency, cfg.min_interval,
            cfg.max_bytes, cfg.seed) == (0, 0, 0, 0, 0, 0)
    assert cfg.oversize == 'truncate' and not cfg.medium and not cfg.tdma


@pytest.mark.parametrize('kw, match', [
    ({'sound_speed': 0.0}, 'acomms.sound_speed.*> 0.*found 0.0'),
    ({'modem_latency': -1.0}, 'acomms.modem_latency.*>= 0.*found -1.0'),
    ({'max_range': 0.0}, 'acomms.max_range.*> 0.*found 0.0'),
    ({'loss_prob': 1.5}, r'acomms.loss_prob.*\[0, 1\].*found 1.5'),
    ({'loss_range_exponent': 2.0}, 'acomms.max_range.*finite range.*found inf'),
    ({'loss_range_exponent': -1.0}, 'acomms.loss_range_exponent.*found -1.0'),
    ({'min_interval': float('nan')}, 'acomms.min_interval.*found nan'),
    ({'max_bytes': 3.5}, 'acomms.max_bytes.*integer.*found 3.5'),
    ({'oversize': 'shrink'}, "acomms.oversize.*found 'shrink'"),
    ({'seed': -1}, 'acomms.seed.*found -1'),
    ({'dt': 0.0}, 'acomms.dt.*found 0.0'),
    ({'enabled': 1}, 'acomms.enabled.*bool.*found 1'),
    ({'bit_rate': -1.0}, 'acomms.bit_rate.*>= 0.*found -1.0'),
    ({'half_duplex': 1}, 'acomms.half_duplex.*bool.*found 1'),
    ({'tx_jitter': math.inf}, 'acomms.tx_jitter.*finite.*found inf'),
    ({'tdma_slot': -1.0}, 'acomms.tdma_slot.*found -1.0'),
    ({'tdma_guard': -0.5}, 'acomms.tdma_guard.*found -0.5'),
    ({'n_vehicles': True}, 'acomms.n_vehicles.*integer.*found True'),
    ({'tdma_slot': 1.0}, 'acomms.n_vehicles.*>= 1 with TDMA.*found 0'),
    ({'tdma_slot': 0.25, 'n_vehicles': 2, 'bit_rate': 800.0},
     r'acomms.tdma_slot.*30-byte state frame at 800 bit/s \(>= 0.3 s\), found 0.25'),
])
def test_config_errors_name_the_field(kw, match):
    with pytest.raises(ValueError, match=match):
        validate_channel(ChannelConfig(**kw))
    with pytest.raises(ValueError, match=match):
        AcousticChannel(ChannelConfig(**kw), 0)


@pytest.mark.parametrize('cfg', [ChannelConfig(dt=DT), on()])
def test_deliver_input_errors(cfg):
    ch = AcousticChannel(cfg, 0)
    with pytest.raises(ValueError, match='k expected an integer >= 0, found -1'):
        ch.deliver(-1, 0.0, (0, 0), {})
    with pytest.raises(ValueError, match=r'raw\[2\].*vehicle 2.*found sender 1'):
        ch.deliver(1, DT, (0, 0), {2: pkt(1, 0)})
    with pytest.raises(ValueError, match='receiver_index.*found -1'):
        AcousticChannel(cfg, -1)


# -- perfect links and what the receiver knows -----------------------------------------------
def feed(ch, steps, sender=1, X=0.0, Y=0.0, **kw):
    """Give ``ch`` at each step k the packet of step k-1 of ``sender``; return ``{km: k}``."""
    got = {}
    for k in range(1, steps + 1):
        for p in ch.deliver(k, k * DT, (0.0, 0.0), {sender: pkt(sender, k - 1, X, Y, **kw)}):
            got[p.stamp_ns // NS] = k
    return got


def test_perfect_links_count_every_packet_delivered_one_step_old():
    cfg = ChannelConfig(enabled=False, modem_latency=5.0, loss_prob=1.0, max_range=1.0,
                        min_interval=10.0, max_bytes=1, dt=DT)
    ch = AcousticChannel(cfg, 0)
    for k in range(1, 50):
        ch.deliver(k, k * DT, (0.0, 0.0),
                   {j: pkt(j, k - 1, 0.0, -900.0 * j, target=True, cov=True) for j in range(3)})
    c = ch.counters()
    assert set(c) == {'1->0', '2->0'}                  # its own packets are no link
    for v in c.values():
        assert v['offered'] == v['sent'] == v['delivered'] == 49
        assert v['not_sent'] == v['dropped_total'] == v['truncated'] == v['in_flight'] == 0
        assert v['mean_age_s'] == pytest.approx(DT) and v['max_age_s'] == pytest.approx(DT)


@pytest.mark.parametrize('cfg', [ChannelConfig(dt=DT), on()])
def test_a_silent_sender_stays_with_its_last_packet(cfg):
    ch = AcousticChannel(cfg, 0)
    p = pkt(1, 4)
    assert ch.deliver(5, 5 * DT, (0, 0), {1: p}) == [p]
    assert ch.deliver(6, 6 * DT, (0, 0), {}) == []       # nothing new this step
    assert ch.latest() == {1: p} and ch.latest()[1] is p
    assert ch.receive(7, 7 * DT, (0, 0), {})[1] is p    # its age grows: the planner decides


# -- delay -----------------------------------------------------------------------------------
@pytest.mark.parametrize('rng, latency', [(300.0, 0.5), (310.0, 0.5), (15.0, 2.0),
                                          (1234.5, 0.0), (0.0, 0.25)])
def test_age_at_delivery_is_the_delay_rounded_up_to_the_step(rng, latency):
    ch = AcousticChannel(on(modem_latency=latency), 0)
    feed(ch, 120, X=rng)
    c = ch.counters()['1->0']
    delay = rng / 1500.0 + latency
    exp = max(math.ceil(round(delay / DT, 9)), 1) * DT
    assert c['mean_age_s'] == pytest.approx(exp, abs=1e-9)
    assert c['max_age_s'] == pytest.approx(exp, abs=1e-9)
    assert c['dropped_total'] == 0 and c['delivered'] + c['in_flight'] == c['sent'] == 120


def test_in_flight_packets_and_latest_by_stamp():
    ch = AcousticChannel(on(modem_latency=1.0), 0)       # range 0: due = stamp + 1.0 s
    assert ch.deliver(1, DT, (0, 0), {1: pkt(1, 0)}) == []
    assert ch.counters()['1->0']['in_flight'] == 1
    for k in range(2, 20):
        assert ch.deliver(k, k * DT, (0, 0), {1: pkt(1, k - 1)}) == []    # t < 1.0
    (p,) = ch.deliver(20, 20 * DT, (0, 0), {1: pkt(1, 19)})
    assert p.stamp_ns == 0
    (p,) = ch.deliver(21, 21 * DT, (0, 0), {1: pkt(1, 20)})
    assert p.stamp_ns == NS
    c = ch.counters()['1->0']
    assert (c['sent'], c['delivered'], c['in_flight']) == (21, 2, 19)
    # an older packet overtaken in flight is counted delivered but does not replace a newer one
    ch = AcousticChannel(on(modem_latency=0.3), 0)
    far, near = pkt(1, 0, X=1500.0), pkt(1, 1)
    assert ch.deliver(1, DT, (0, 0), {1: far}) == []            # due 0.0 + 1.0 + 0.3
    assert ch.deliver(2, 2 * DT, (0, 0), {1: near}) == []       # due 0.05 + 0.3
    assert ch.deliver(7, 7 * DT, (0, 0), {}) == [near]
    assert ch.deliver(26, 26 * DT, (0, 0), {}) == []
    assert ch.latest()[1] is near
    c = ch.counters()['1->0']
    assert (c['delivered'], c['in_flight']) == (2, 0)
    assert c['max_age_s'] == pytest.approx(1.3)


# -- range gate and loss ---------------------------------------------------------------------
def test_range_gate_at_max_range():
    near = AcousticChannel(on(max_range=100.0), 0)
    far = AcousticChannel(on(max_range=100.0), 0)
    got = feed(near, 20, X=60.0, Y=80.0)                        # exactly 100 m: heard
    c = near.counters()['1->0']
    assert c['dropped_total'] == 0 and len(got) == c['delivered'] == 19   # + 1 in flight
    assert feed(far, 20, X=60.0, Y=80.0001) == {}               # 100.00006 m
    c = far.counters()['1->0']
    assert c['dropped'] == dict(dict.fromkeys(DROP_CAUSES, 0), range=20)
    assert c['sent'] == 20 and c['delivered'] == 0


def binomial_ok(k, n, p, z=4.0):
    return abs(k - n * p) <= z * math.sqrt(n * p * (1 - p))


def test_loss_statistics_30_percent_independent_from_packet_to_packet():
    n = 20000
    ch = AcousticChannel(on(loss_prob=0.3, seed=7), 2)
    got = feed(ch, n, sender=0)
    c = ch.counters()['0->2']
    lost = c['dropped']['loss']
    assert lost + c['delivered'] + c['in_flight'] == c['sent'] == n
    assert len(got) == c['delivered']
    assert binomial_ok(lost, n, 0.3), lost / n
    # the loss of consecutive packets is uncorrelated
    ok = np.array([km in got for km in range(n)], float)
    r = np.corrcoef(ok[:-1], ok[1:])[0, 1]
    assert abs(r) < 4.0 / math.sqrt(n)


def test_loss_rising_with_range_is_what_a_link_loses():
    ch = AcousticChannel(on(loss_prob=0.1, loss_range_exponent=2.0, max_range=1000.0,
                            seed=3), 0)
    assert ch.loss_probability(2000.0) == pytest.approx(1.0)   # saturates beyond max_range
    n = 8000
    feed(ch, n, X=500.0)
    lost = ch.counters()['1->0']['dropped']['loss']
    assert binomial_ok(lost, n, 0.1 + 0.9 * 0.25), lost / n


def test_loss_probability_one_and_zero():
    a = AcousticChannel(on(loss_prob=1.0), 0)
    b = AcousticChannel(on(loss_prob=0.0), 0)
    assert feed(a, 50) == {} and a.counters()['1->0']['dropped']['loss'] == 50
    assert len(feed(b, 50)) == 50 and b.counters()['1->0']['dropped']['loss'] == 0


# -- determinism -----------------------------------------------------------------------------
def deliveries(order, seed=11, n=300):
    """Three receivers fed in the given order; ``({(j, i): delivered steps}, counters)``."""
    cfg = on(loss_prob=0.3, modem_latency=0.35, seed=seed)
    chans = [AcousticChannel(cfg, i) for i in range(3)]
    pos = ((0.0, 0.0), (-8.0, -10.0), (8.0, -10.0))
    got = {(j, i): [] for i in range(3) for j in range(3) if j != i}
    for k in range(1, n):
        raw = {j: pkt(j, k - 1, *pos[j]) for j in range(3)}
        for i in order(k):
            for p in chans[i].deliver(k, k * DT, pos[i], raw):
                got[(p.sender, i)].append(p.stamp_ns // NS)
    return got, [ch.counters() for ch in chans]


def test_same_seed_same_deliveries_whatever_the_call_order():
    a, ca = deliveries(lambda k: [0, 1, 2])
    b, cb = deliveries(lambda k: [2, 1, 0])
    c, cc = deliveries(lambda k: [(k + i) % 3 for i in range(3)])
    assert a == b == c and ca == cb == cc
    d, _ = deliveries(lambda k: [0, 1, 2], seed=12)
    assert d != a                                        # the seed matters
    # each link lost about 30 % of its 299 packets: a real draw per link
    for kms in a.values():
        assert 150 < len(kms) < 260


def test_the_loss_draw_is_keyed_on_seed_sender_receiver_and_packet_step():
    expect = np.random.default_rng((5, 1, 2, 37)).random()
    assert AcousticChannel(on(seed=5), 2).draw(1, 37 * DT) == expect
    assert AcousticChannel(on(), 2, seed=5).draw(1, 1.85) == expect
    # and that draw decides: lost are exactly the packets whose draw is < loss_prob
    ch = AcousticChannel(on(loss_prob=0.4, seed=5), 2)
    got = feed(ch, 200, sender=1)
    lost = {km for km in range(200) if np.random.default_rng((5, 1, 2, km)).random() < 0.4}
    assert 40 < len(lost) < 120 and set(got) == set(range(200)) - lost


# -- modem interval --------------------------------------------------------------------------
@pytest.mark.parametrize('interval, first', [
    (3.2, [0, 64, 128, 192]),
    (1.0, [0, 20, 40, 60, 80, 100]),
    (0.12, [0, 3, 5, 8, 10, 12, 15, 17, 20]),
    (0.03, list(range(12))),
])
def test_modem_interval_sends_the_first_packet_of_each_interval(interval, first):
    steps = 220
    chans, got = run(on(min_interval=interval), 3, steps, lambda j, k: (0.0, 0.0), [0, 2])
    kms = [km for km, _ in got[(1, 0)]]
    assert kms[:len(first)] == first
    assert [km for km, _ in got[(1, 2)]] == kms          # every receiver agrees
    for i in (0, 2):
        c = chans[i].counters()[f'1->{i}']
        assert c['offered'] == steps and c['sent'] == c['delivered'] == len(kms)
        assert c['not_sent'] == steps - len(kms)


def test_micro_modem_rate0_one_truncated_frame_per_3_2_s():
    ch = AcousticChannel(on(min_interval=3.2, max_bytes=32, modem_latency=2.0), 0)
    out = [p for k in range(1, 641)
           for p in ch.deliver(k, k * DT, (0, 0), {1: pkt(1, k - 1, target=True)})]
    assert [p.stamp_ns // NS for p in out] == list(range(0, 640, 64))
    assert all(p.target is None for p in out)
    c = ch.counters()['1->0']
    assert c['truncated'] == c['sent'] == c['delivered'] == 10


# -- size limit ------------------------------------------------------------------------------
def test_encoded_size():
    assert (STATE_BYTES, TARGET_BYTES, COV_BYTES) == (30, 20, 40)
    assert encoded_size(pkt(1, 0)) == 30
    assert encoded_size(pkt(1, 0, target=True)) == 50
    assert encoded_size(pkt(1, 0, target=True, cov=True)) == 90


@pytest.mark.parametrize('max_bytes, oversize, delivered, target_kept, counts', [
    (0, 'truncate', True, True, (0, 0)),          # unlimited
    (90, 'drop', True, True, (0, 0)),             # fits exactly
    (89, 'truncate', True, False, (1, 0)),        # state only
    (32, 'truncate', True, False, (1, 0)),
    (89, 'drop', False, None, (0, 1)),
    (29, 'truncate', False, None, (0, 1)),        # even the state does not fit
])
def test_size_limit(max_bytes, oversize, delivered, target_kept, counts):
    ch = AcousticChannel(on(max_bytes=max_bytes, oversize=oversize), 0)
    sent = pkt(1, 0, 3.0, 4.0, target=True, cov=True)
    out = ch.deliver(1, DT, (0, 0), {1: sent})
    assert len(out) == int(delivered)
    if delivered:
        assert (out[0].target is not None) == target_kept
        assert out[0] == (sent if target_kept else replace(sent, target=None))
    c = ch.counters()['1->0']
    assert (c['truncated'], c['dropped']['size']) == counts


# -- counters --------------------------------------------------------------------------------
def test_counters_invariants_and_totals_with_the_medium_off():
    cfg = on(loss_prob=0.3, modem_latency=1.0, max_range=200.0, min_interval=0.3, seed=2)
    ch = AcousticChannel(cfg, 0)
    for k in range(1, 400):
        km = k - 1
        raw = {1: pkt(1, km, 10.0), 2: pkt(2, km, 0.0, 250.0 if km % 4 == 0 else 150.0)}
        ch.deliver(k, k * DT, (0.0, 0.0), raw)
    c = ch.counters()
    assert set(c) == {'1->0', '2->0'}
    for v in c.values():
        assert v['offered'] == 399 == v['not_sent'] + v['sent']
        assert v['sent'] == v['delivered'] + v['dropped_total'] + v['in_flight']
        assert v['dropped_total'] == sum(v['dropped'].values())
        assert v['dropped']['loss'] > 0 and v['in_flight'] > 0
    c1, c2 = c['1->0'], c['2->0']
    assert c1['dropped']['range'] == 0 < c2['dropped']['range']
    # 1 s + 10 m / 1500 m/s (+ 150 m / 1500 m/s) -> the next step
    assert c1['mean_age_s'] == pytest.approx(1.05, abs=1e-9)
    assert c2['mean_age_s'] == pytest.approx(1.1, abs=1e-9)
    tot = total_counters(c)
    for key in ('offered', 'not_sent', 'sent', 'delivered', 'dropped_total', 'truncated',
                'in_flight'):
        assert tot[key] == c1[key] + c2[key]
    assert tot['dropped'] == {q: c1['dropped'][q] + c2['dropped'][q] for q in DROP_CAUSES}
    n1, n2 = c1['delivered'], c2['delivered']
    assert n1 != n2                                      # weighted mean != plain mean
    assert tot['mean_age_s'] == pytest.approx(
        (n1 * c1['mean_age_s'] + n2 * c2['mean_age_s']) / (n1 + n2))
    assert tot['max_age_s'] == max(c1['max_age_s'], c2['max_age_s'])
    assert tot['delivery_ratio'] == pytest.approx(tot['delivered'] / tot['sent'])


def test_total_counters_of_no_link():
    tot = total_counters({})
    assert tot['sent'] == tot['delivered'] == tot['dropped_total'] == 0
    assert tot['dropped'] == dict.fromkeys(DROP_CAUSES, 0)
    assert tot['mean_age_s'] is None and tot['max_age_s'] is None
    assert tot['delivery_ratio'] is None


def test_reset_counts_in_flight_as_down_and_forgets_the_delivered():
    ch = AcousticChannel(on(modem_latency=0.2), 0)      # due = stamp + 0.2 s
    feed(ch, 10)                                         # stamps 0..6 delivered, 7..9 flying
    assert set(ch.latest()) == {1}
    ch.reset()
    c = ch.counters()['1->0']
    assert c['dropped']['down'] == 3 and c['in_flight'] == 0
    assert (c['sent'], c['delivered']) == (10, 7)        # counters are kept
    assert ch.latest() == {}
    assert [ch.deliver(k, k * DT, (0, 0), {}) for k in range(11, 15)] == [[]] * 4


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
