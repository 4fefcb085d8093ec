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

"""Scenario sections acomms, peers, failures: defaults, one-line errors, node parameters."""

import math

from auv_acomms import params as acomms_params
from auv_acomms.channel import ChannelConfig
from auv_bringup.graph_params import build_configs, node_flat_params
from auv_bringup.scenario import load_scenario, loss_free_age, ScenarioError
from formation_planner import params as plan_params
import pytest


def test_defaults_are_perfect_links_and_no_failures():
    sc = load_scenario('scenario1')
    a, p = sc.data['acomms'], sc.data['peers']
    assert a == {'enabled': False, 'sound_speed': 1500.0, 'modem_latency': 0.0,
                 'max_range': math.inf, 'loss_prob': 0.0, 'loss_range_exponent': 0.0,
                 'min_interval': 0.0, 'max_bytes': 0, 'oversize': 'truncate',
                 'bit_rate': 0.0, 'half_duplex': False, 'tx_jitter': 0.0, 'tdma_slot': 0.0,
                 'tdma_guard': 0.0}
    assert p == {'stale_timeout': 2.0, 'lost_timeout': 6.0, 'startup_grace': 6.0,
                 'slot_policy': 'nearest'}
    assert sc.data['failures'] == []
    cfg = build_configs(sc)
    assert cfg.channels[1] == ChannelConfig(seed=1, dt=0.05, n_vehicles=3)
    assert (cfg.planners[1].stale_timeout, cfg.planners[1].peer_timeout,
            cfg.planners[1].startup_grace, cfg.planners[1].slot_policy) == \
        (2.0, 6.0, 6.0, 'nearest')


def test_acomms_reach_the_channel_node_and_peers_the_planner_node_parameters():
    sc = load_scenario('scenario1', overrides={
        'acomms': {'enabled': True, 'loss_prob': 0.3, 'modem_latency': 2.0,
                   'max_range': 500, 'loss_range_exponent': 2, 'min_interval': 3.2,
                   'max_bytes': 32, 'oversize': 'drop', 'bit_rate': 80,
                   'half_duplex': True, 'tdma_slot': 4.0, 'tdma_guard': 0.5},
        'peers': {'stale_timeout': 6.0, 'lost_timeout': 15.0, 'slot_policy': 'index'}})
    flat = node_flat_params(sc)
    plan, chan = flat['/auv2/formation_planner'], flat['/acoustic_channel']
    assert not any(k.startswith('acomms') for k in plan)
    assert chan['enabled'] is True and chan['max_range'] == 500.0
    assert isinstance(chan['loss_range_exponent'], float)     # ints coerced
    assert (plan['peer_timeout'], plan['stale_timeout'], plan['startup_grace']) == \
        (15.0, 6.0, 15.0)
    ch = acomms_params.build(chan, '/acoustic_channel')
    assert ch == ChannelConfig(enabled=True, sound_speed=1500.0, modem_latency=2.0,
                               max_range=500.0, loss_prob=0.3, loss_range_exponent=2.0,
                               min_interval=3.2, max_bytes=32, oversize='drop', seed=1,
                               dt=0.05, bit_rate=80.0, half_duplex=True, tdma_slot=4.0,
                               tdma_guard=0.5, n_vehicles=3)
    assert build_configs(sc).channels == (ch,) * 3
    assert build_configs(sc).planners[2].slot_policy == 'index'
    # unlimited range travels as 0.0 (a ROS double cannot be .inf in every params parser)
    chan = node_flat_params(load_scenario('scenario1'))['/acoustic_channel']
    assert chan['max_range'] == 0.0
    assert acomms_params.build(chan).max_range == math.inf


def test_channel_parameter_errors_name_the_parameter():
    flat = node_flat_params(load_scenario('scenario1'))['/acoustic_channel']
    with pytest.raises(ValueError, match='/acoustic_channel: parameter '
                                         'loss_prob: expected <= 1.0'):
        acomms_params.build({**flat, 'loss_prob': 1.5}, '/acoustic_channel')
    with pytest.raises(ValueError, match='parameter max_bytes: expected an integer'):
        acomms_params.build({**flat, 'max_bytes': 32.0})
    with pytest.raises(ValueError, match='acomms.max_range: expected a finite range'):
        acomms_params.build({**flat, 'loss_range_exponent': 2.0})
    with pytest.raises(ValueError, match='acomms.bit_rate: expected a bit rate > 0'):
        acomms_params.build({**flat, 'half_duplex': True})
    plan = node_flat_params(load_scenario('scenario1'))['/auv0/formation_planner']
    with pytest.raises(ValueError, match='stale_timeout: expected <= peer_timeout'):
        plan_params.build({**plan, 'stale_timeout': 9.0})


@pytest.mark.parametrize('overrides, key, found', [
    ({'acomms': {'enabled': 'yes'}}, 'acomms.enabled', "'yes'"),
    ({'acomms': {'loss_prob': 1.3}}, 'acomms.loss_prob', '1.3'),
    ({'acomms': {'modem_latency': -2.0}}, 'acomms.modem_latency', '-2.0'),
    ({'acomms': {'max_range': 0}}, 'acomms.max_range', 'found 0'),
    ({'acomms': {'max_bytes': 31.5}}, 'acomms.max_bytes', '31.5'),
    ({'acomms': {'oversize': 'squeeze'}}, 'acomms.oversize', "'squeeze'"),
    ({'acomms': {'loss_range_exponent': 2.0}}, 'acomms.max_range', 'inf'),
    ({'acomms': {'bitrate': 80}}, 'acomms.bitrate', 'unknown key'),
    ({'peers': {'lost_timeout': 0}}, 'peers.lost_timeout', 'found 0'),
    ({'peers': {'stale_timeout': 7.0}}, 'peers.stale_timeout', '7.0'),
    ({'peers': {'slot_policy': 'any'}}, 'peers.slot_policy', "'any'"),
    ({'acomms': {'enabled': True, 'modem_latency': 2.0, 'min_interval': 3.2},
      'peers': {'lost_timeout': 5.0}}, 'peers.lost_timeout', 'expected > 5.25 s'),
    ({'failures': {'vehicle': 0}}, 'failures', "{'vehicle': 0}"),
    ({'failures': [{'vehicle': 3, 't': 60.0}]}, 'failures[0].vehicle', 'found 3'),
    ({'failures': [{'vehicle': 0, 't': -1.0}]}, 'failures[0].t', '-1.0'),
    ({'failures': [{'vehicle': 0}]}, 'failures[0].t', 'missing required key'),
    ({'failures': [{'vehicle': 0, 't': 60.0, 'rejoin': 50.0}]}, 'failures[0].rejoin', '50.0'),
    ({'failures': [{'vehicle': 1, 't': 6.0, 'motion': 'sink'}]}, 'failures[0].motion',
     "'sink'"),
    ({'failures': [{'vehicle': 1, 't': 6.0, 'when': 1}]}, 'failures[0].when', 'unknown key'),
    ({'failures': [{'vehicle': 1, 't': 6.0, 'rejoin': 20.0}, {'vehicle': 1, 't': 10.0}]},
     'failures[1].t', 'found 10.0'),
])
def test_bad_values_name_file_key_expected_found(overrides, key, found):
    with pytest.raises(ScenarioError) as exc:
        load_scenario('scenario1', overrides=overrides)
    msg = str(exc.value)
    assert 'scenario1.yaml' in msg and key in msg and found in msg
    assert 'expected' in msg or 'missing' in msg
    assert '\n' not in msg


def test_failures_are_normalised_and_yaml_inf_is_accepted(tmp_path):
    p = tmp_path / 'lossy.yaml'
    text = (load_scenario('scenario1').path.read_text()
            + 'acomms:\n  enabled: true\n  max_range: .inf\n  modem_latency: 2.0\n'
            + 'failures:\n  - {vehicle: 0, t: 60.0}\n  - {vehicle: 2, t: 10, rejoin: 20.0,'
            + ' motion: freeze}\n  - {vehicle: 2, t: 20.0}\n')
    p.write_text(text)
    sc = load_scenario(p)
    assert sc.data['acomms']['max_range'] == math.inf
    assert sc.data['failures'] == [
        {'vehicle': 0, 't': 60.0, 'rejoin': None, 'motion': 'drift'},
        {'vehicle': 2, 't': 10, 'rejoin': 20.0, 'motion': 'freeze'},
        {'vehicle': 2, 't': 20.0, 'rejoin': None, 'motion': 'drift'}]
    assert loss_free_age(sc.data) == pytest.approx(2.1)   # 2 s + 2 dt
    assert build_configs(sc).failures == tuple(sc.data['failures'])


def test_scaling_down_invalidates_a_failure_of_a_missing_vehicle():
    with pytest.raises(ScenarioError, match=r'failures\[0\]\.vehicle: expected an integer in '
                                            r'\[0, 1\]'):
        load_scenario('scenario1', n_vehicles=2,
                      overrides={'failures': [{'vehicle': 2, 't': 1.0}]})
