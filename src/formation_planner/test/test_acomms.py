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

"""Acoustic channel: delay, range gate, loss statistics, modem interval, size, counters."""

import math

from formation_planner.acomms import (
    AcousticChannel, ChannelConfig, COV_BYTES, encoded_size, STATE_BYTES, TARGET_BYTES,
    total_counters, validate_channel)
from formation_planner.estimator import TargetEstimate
from formation_planner.planner import PeerMessage
import numpy as np
from numpy.testing import assert_allclose
import pytest

DT = 0.1


def msg(j, k, X=0.0, Y=0.0, target=None):
    return PeerMessage(j, k * DT, np.array([1.5, 0.0, 0.0, X, Y, 0.0]), 'track', target)


def on(**kw):
    return ChannelConfig(enabled=True, dt=DT, **kw)


def run_link(ch, n_steps, sender=1, X=0.0, Y=0.0, own=(0.0, 0.0), target=None):
    """
    Feed one message of ``sender`` per step (stamp t_{k-1}, as the runner does).

    Return {stamp: delivery time} of every delivered message.
    """
    delivered = {}
    last = None
    for k in range(1, n_steps + 1):
        t = k * DT
        out = ch.receive(k, t, own, {sender: msg(sender, k - 1, X, Y, target)})
        m = out.get(sender)
        if m is not None and (last is None or m.stamp != last):
            delivered[round(m.stamp / DT)] = t
            last = m.stamp
    return delivered


# -- configuration -------------------------------------------------------------------------
def test_defaults_are_perfect_links():
    cfg = validate_channel(ChannelConfig())
    assert cfg.enabled is False and cfg.sound_speed == 1500.0 and cfg.max_range == math.inf
    assert (cfg.loss_prob, cfg.modem_latency, cfg.min_interval, cfg.max_bytes) == (0, 0, 0, 0)


@pytest.mark.parametrize('kw, match', [
    ({'sound_speed': 0.0}, 'acomms.sound_speed.*> 0.*found 0.0'),
    ({'modem_latency': -1.0}, 'acomms.modem_latency.*>= 0.*found -1.0'),
    ({'max_range': 0.0}, 'acomms.max_range.*> 0.*found 0.0'),
    ({'loss_prob': 1.5}, r'acomms.loss_prob.*\[0, 1\].*found 1.5'),
    ({'loss_range_exponent': 2.0}, 'acomms.max_range.*finite range.*found inf'),
    ({'loss_range_exponent': -1.0}, 'loss_range_exponent.*found -1.0'),
    ({'min_interval': float('nan')}, 'min_interval'),
    ({'max_bytes': 3.5}, 'max_bytes.*integer.*found 3.5'),
    ({'oversize': 'shrink'}, "oversize.*found 'shrink'"),
    ({'seed': -1}, 'seed.*found -1'),
    ({'dt': 0.0}, 'acomms.dt.*found 0.0'),
    ({'enabled': 1}, 'enabled.*bool.*found 1'),
])
def test_config_errors_name_the_field(kw, match):
    with pytest.raises(ValueError, match=match):
        validate_channel(ChannelConfig(**kw))
    with pytest.raises(ValueError, match=match):
        AcousticChannel(ChannelConfig(**kw), 0)


def test_receive_input_errors():
    ch = AcousticChannel(on(), 0)
    with pytest.raises(ValueError, match='k expected an integer >= 0, found -1'):
        ch.receive(-1, 0.0, (0, 0), {})
    with pytest.raises(ValueError, match=r'raw\[2\].*vehicle 2.*found index 1'):
        ch.receive(1, 0.1, (0, 0), {2: msg(1, 0)})
    with pytest.raises(ValueError, match='receiver_index'):
        AcousticChannel(on(), -1)


# -- perfect links ---------------------------------------------------------------------------
def test_disabled_channel_passes_the_raw_messages_through_at_once():
    # every impairment set, but disabled: exactly the raw messages, same objects
    cfg = ChannelConfig(enabled=False, modem_latency=5.0, loss_prob=1.0, max_range=1.0,
                        min_interval=10.0, max_bytes=1, dt=DT)
    ch = AcousticChannel(cfg, 0)
    for k in range(1, 50):
        raw = {1: msg(1, k - 1, 500.0), 2: msg(2, k - 1, 0.0, -900.0), 0: msg(0, k - 1)}
        out = ch.receive(k, k * DT, (0.0, 0.0), raw)
        assert list(out) == [1, 2]
        assert out[1] is raw[1] and out[2] is raw[2]
    c = ch.counters()
    assert c['1->0']['sent'] == c['1->0']['delivered'] == 49
    assert_allclose(c['1->0']['mean_age_s'], DT)
    assert c['1->0']['dropped_total'] == 0


def test_silent_sender_stays_with_its_last_message():
    ch = AcousticChannel(ChannelConfig(), 0)
    m = msg(1, 4)
    ch.receive(5, 0.5, (0, 0), {1: m})
    out = ch.receive(6, 0.6, (0, 0), {})
    assert out[1] is m                        # its age (0.2 s) grows: the planner decides


# -- delay -------------------------------------------------------------------------------------
@pytest.mark.parametrize('rng, latency', [(300.0, 0.5), (310.0, 0.5), (15.0, 2.0),
                                          (1234.5, 0.0), (0.0, 0.25)])
def test_delivered_at_the_first_step_after_range_over_1500_plus_latency(rng, latency):
    ch = AcousticChannel(on(modem_latency=latency), 0)
    got = run_link(ch, 80, X=rng)
    delay = rng / 1500.0 + latency
    for km in range(0, 40):
        due = km * DT + delay
        k_first = math.ceil(round(due / DT, 9))          # first step with t >= due
        k_first = max(k_first, km + 1)                   # not before it is offered
        assert round(got[km] / DT) == k_first, (km, got[km], due)
    c = ch.counters()['1->0']
    assert c['dropped_total'] == 0
    # age at delivery: the delay rounded up to the step grid
    exp = max(math.ceil(round(delay / DT, 9)), 1) * DT
    assert_allclose(c['mean_age_s'], exp, atol=1e-9)
    assert_allclose(c['max_age_s'], exp, atol=1e-9)


def test_in_flight_messages_and_latest_by_stamp():
    ch = AcousticChannel(on(modem_latency=1.0), 0)      # range 0: due = stamp + 1.0 s
    out = ch.receive(1, 0.1, (0, 0), {1: msg(1, 0)})
    assert out == {} and ch.counters()['1->0']['in_flight'] == 1
    for k in range(2, 10):
        out = ch.receive(k, k * DT, (0, 0), {1: msg(1, k - 1)})
    assert out == {}                                     # t = 0.9 < 0.0 + 1.0
    out = ch.receive(10, 1.0, (0, 0), {1: msg(1, 9)})
    assert out[1].stamp == 0.0
    out = ch.receive(11, 1.1, (0, 0), {1: msg(1, 10)})
    assert out[1].stamp == pytest.approx(0.1)
    c = ch.counters()['1->0']
    assert (c['sent'], c['delivered'], c['in_flight']) == (11, 2, 9)
    # an older message overtaken in flight does not replace a newer one
    ch = AcousticChannel(on(modem_latency=0.3), 0)
    ch.receive(1, 0.1, (0, 0), {1: msg(1, 0, X=1500.0)})        # due 0.0 + 1.3
    ch.receive(2, 0.2, (0, 0), {1: msg(1, 1)})                  # due 0.1 + 0.3
    assert ch.receive(4, 0.4, (0, 0), {})[1].stamp == pytest.approx(0.1)
    assert ch.receive(13, 1.3, (0, 0), {})[1].stamp == pytest.approx(0.1)
    assert ch.counters()['1->0']['delivered'] == 2


# -- range gate and loss -------------------------------------------------------------------------
def test_range_gate():
    ch = AcousticChannel(on(max_range=100.0), 0)
    near = run_link(ch, 20, sender=1, X=99.0)
    ch2 = AcousticChannel(on(max_range=100.0), 0)
    far = run_link(ch2, 20, sender=1, X=60.0, Y=80.0001)         # 100.00006 m
    assert len(near) == 20 and far == {}
    c = ch2.counters()['1->0']
    assert c['dropped'] == {'size': 0, 'range': 20, 'loss': 0, 'down': 0}
    assert c['sent'] == 20 and c['delivered'] == 0


def binomial_ok(k, n, p, z=4.0):
    return abs(k - n * p) <= z * math.sqrt(n * p * (1 - p))


def test_loss_statistics_30_percent():
    n = 20000
    ch = AcousticChannel(on(loss_prob=0.3, seed=7), 2)
    got = run_link(ch, n, sender=0)
    c = ch.counters()['0->2']
    lost = c['dropped']['loss']
    assert lost + c['delivered'] + c['in_flight'] == c['sent'] == n
    assert binomial_ok(lost, n, 0.3), lost / n
    assert abs(lost / n - 0.3) < 0.015
    # independent draws: the loss of consecutive messages is uncorrelated
    ok = np.array([km in got for km in range(n)], float)
    r = np.corrcoef(ok[:-1], ok[1:])[0, 1]
    assert abs(r) < 4.0 / math.sqrt(n)


def test_loss_rising_with_range():
    cfg = on(loss_prob=0.1, loss_range_exponent=2.0, max_range=1000.0, seed=3)
    ch = AcousticChannel(cfg, 0)
    assert_allclose([ch.loss_probability(r) for r in (0.0, 500.0, 1000.0, 2000.0)],
                    [0.1, 0.1 + 0.9 * 0.25, 1.0, 1.0])
    n = 8000
    run_link(ch, n, X=500.0)
    lost = ch.counters()['1->0']['dropped']['loss']
    assert binomial_ok(lost, n, 0.325), lost / n


def test_loss_probability_one_and_zero():
    a = AcousticChannel(on(loss_prob=1.0), 0)
    b = AcousticChannel(on(loss_prob=0.0), 0)
    assert run_link(a, 50) == {} and len(run_link(b, 50)) == 50


# -- determinism -------------------------------------------------------------------------------
def deliveries(order, seed=11, n=300):
    """Three receivers fed in the given order; {receiver: {sender: delivered stamps}}."""
    cfg = on(loss_prob=0.3, modem_latency=0.35, seed=seed)
    chans = {i: AcousticChannel(cfg, i) for i in range(3)}
    pos = {0: (0.0, 0.0), 1: (-8.0, -10.0), 2: (8.0, -10.0)}
    got = {i: {j: [] for j in range(3) if j != i} for i in range(3)}
    for k in range(1, n):
        raw = {j: msg(j, k - 1, *pos[j]) for j in range(3)}
        for i in order(k):
            out = chans[i].receive(k, k * DT, pos[i], {j: m for j, m in raw.items() if j != i})
            for j, m in out.items():
                if not got[i][j] or got[i][j][-1] != m.stamp:
                    got[i][j].append(m.stamp)
    return got, {i: chans[i].counters() for i in range(3)}


def test_same_seed_same_deliveries_whatever_the_call_order():
    a, ca = deliveries(lambda k: [0, 1, 2])
    b, cb = deliveries(lambda k: [2, 1, 0])
    c, cc = deliveries(lambda k: [(k + i) % 3 for i in range(3)])
    assert a == b == c and ca == cb == cc
    d, _ = deliveries(lambda k: [0, 1, 2], seed=12)
    assert d != a                                        # the seed matters
    # each link lost about 30 % (299 messages): a real draw per link
    for i in range(3):
        for j in a[i]:
            assert 150 < len(a[i][j]) < 260


def test_draw_is_keyed_on_seed_sender_receiver_and_message_step():
    ch = AcousticChannel(on(seed=5), 2)
    expect = np.random.default_rng((5, 1, 2, 37)).random()
    assert ch.draw(1, 3.7000000000000002) == expect
    assert AcousticChannel(on(), 2, seed=5).draw(1, 3.7) == expect


# -- modem interval ------------------------------------------------------------------------------
@pytest.mark.parametrize('interval, first', [
    (3.2, [0, 32, 64, 96]),
    (1.0, [0, 10, 20, 30, 40]),
    (0.25, [0, 3, 5, 8, 10, 13, 15, 18, 20]),
    (0.05, list(range(0, 12))),
])
def test_modem_interval_sends_the_first_message_of_each_interval(interval, first):
    for receiver in (0, 2):                    # every receiver agrees on what was sent
        ch = AcousticChannel(on(min_interval=interval), receiver)
        got = run_link(ch, 110, sender=1)
        assert sorted(got)[:len(first)] == first
        c = ch.counters()[f'1->{receiver}']
        assert c['offered'] == 110 and c['sent'] == len(got)
        assert c['not_sent'] == 110 - len(got)


def test_micro_modem_rate0_one_frame_per_3_2_s():
    ch = AcousticChannel(on(min_interval=3.2, max_bytes=32, modem_latency=2.0), 0)
    tgt = TargetEstimate(0.0, 10.0, 10.0, 0.0, 1.5, None)
    got = run_link(ch, 320, target=tgt)
    assert sorted(got) == [0, 32, 64, 96, 128, 160, 192, 224, 256, 288]
    c = ch.counters()['1->0']
    assert c['truncated'] == c['sent'] == 10 and c['delivered'] == 10


# -- size limit ----------------------------------------------------------------------------------
def test_encoded_size():
    cov = np.eye(4)
    assert (STATE_BYTES, TARGET_BYTES, COV_BYTES) == (30, 20, 40)
    assert encoded_size(msg(1, 0)) == 30
    assert encoded_size(msg(1, 0, target=TargetEstimate(0.0, 1.0, 2.0))) == 50
    assert encoded_size(msg(1, 0, target=TargetEstimate(0.0, 1.0, 2.0, cov=cov))) == 90


@pytest.mark.parametrize('max_bytes, oversize, delivered, target_kept, counts', [
    (0, 'truncate', True, True, (0, 0)),          # unlimited
    (90, 'drop', True, True, (0, 0)),             # fits exactly
    (89, 'truncate', True, False, (1, 0)),        # state only
    (32, 'truncate', True, False, (1, 0)),
    (89, 'drop', False, None, (0, 1)),
    (29, 'truncate', False, None, (0, 1)),        # even the state does not fit
])
def test_size_limit(max_bytes, oversize, delivered, target_kept, counts):
    tgt = TargetEstimate(0.0, 1.0, 2.0, 0.5, 1.2, np.eye(4))
    ch = AcousticChannel(on(max_bytes=max_bytes, oversize=oversize), 0)
    out = ch.receive(1, 0.1, (0, 0), {1: msg(1, 0, target=tgt)})
    assert (1 in out) == delivered
    if delivered:
        assert (out[1].target is not None) == target_kept
        assert out[1].mode == 'track' and out[1].stamp == 0.0
    c = ch.counters()['1->0']
    assert (c['truncated'], c['dropped']['size']) == counts


# -- counters ------------------------------------------------------------------------------------
def test_counters_invariants_and_totals():
    cfg = on(loss_prob=0.3, modem_latency=1.0, max_range=50.0, min_interval=0.3, seed=2)
    ch = AcousticChannel(cfg, 0)
    for k in range(1, 400):
        raw = {1: msg(1, k - 1, 10.0), 2: msg(2, k - 1, 0.0, 60.0 if k % 4 == 0 else 40.0)}
        ch.receive(k, k * DT, (0.0, 0.0), raw)
    c = ch.counters()
    assert set(c) == {'1->0', '2->0'}
    for v in c.values():
        assert v['offered'] == 399 == v['not_sent'] + v['sent']
        assert v['sent'] == v['delivered'] + v['dropped_total'] + v['in_flight']
        assert v['dropped_total'] == sum(v['dropped'].values())
    assert c['1->0']['dropped']['range'] == 0
    assert c['2->0']['dropped']['range'] > 0
    assert_allclose(c['1->0']['mean_age_s'], 1.1, atol=1e-9)   # 1 s + 10/1500 -> next step
    tot = total_counters(c)
    assert tot['sent'] == c['1->0']['sent'] + c['2->0']['sent']
    assert tot['delivery_ratio'] == pytest.approx(tot['delivered'] / tot['sent'])


def test_reset_counts_in_flight_as_down():
    ch = AcousticChannel(on(modem_latency=1.0), 0)
    for k in range(1, 6):
        ch.receive(k, k * DT, (0, 0), {1: msg(1, k - 1)})
    ch.reset()
    c = ch.counters()['1->0']
    assert c['dropped']['down'] == 5 and c['in_flight'] == 0
    assert ch.receive(6, 0.6, (0, 0), {}) == {}
