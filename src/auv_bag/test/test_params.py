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

"""Recorder and player parameters (auv_bag.params): one ParamSpec style, checked without DDS."""

import argparse

from auv_bag import params
from auv_bag._compat import validate_flat
import pytest


def recorder(**given):
    src = '/recorder'
    return params.build_recorder(validate_flat(params.RECORDER_SPECS, given, src), src)


def player(**given):
    src = '/player'
    return params.build_player(validate_flat(params.PLAYER_SPECS, given, src), src)


def test_recorder_defaults_are_rosbag2s_and_todays():
    cfg = recorder()
    assert cfg.compression == 'none' and cfg.compression_preset == 'default'
    assert (cfg.discovery_period, cfg.flush_period, cfg.qos_depth, cfg.seed) == (0.25, 1.0, 0, -1)
    assert cfg.wanted('/auv0/odom') and not cfg.wanted('/rosout')
    assert not cfg.wanted('/parameter_events')


def test_recorder_topic_selection_and_complete_topics_default():
    cfg = recorder(topics=['/a', '/b'], topic_regex='^/a', ready_topics=['/x', '/clock'])
    assert cfg.wanted('/a') and not cfg.wanted('/b') and not cfg.wanted('/c')
    assert cfg.complete_topics == ('/clock', '/x')
    assert recorder(ready_topics=['/x'], complete_topics=['/y']).complete_topics == ('/y',)


@pytest.mark.parametrize('given, match', [
    ({'topic_regex': '(['}, r"parameter topic_regex: expected a valid regex, found '\(\['"),
    ({'compression': 'bz2'}, "parameter compression: expected one of 'none', 'zstd', 'lz4'"),
    ({'compression_preset': 'slowest'}, 'compression_preset: expected default unless '
                                        'compression is zstd'),
    ({'discovery_period': 0.0}, r'parameter discovery_period: expected >= 0.001 s'),
    ({'qos_depth': -1}, 'parameter qos_depth: expected >= 0'),
    ({'dt': 1}, r'parameter dt: expected a double \(e.g. 2.0, not 2\)'),
    ({'seed': 'x'}, 'parameter seed: expected an integer'),
    ({'outptu': 'x'}, 'parameter outptu: expected one of the declared parameters'),
])
def test_recorder_bad_parameters_name_the_key(given, match):
    with pytest.raises(ValueError, match=match) as err:
        recorder(**given)
    assert str(err.value).startswith('/recorder: ') and '\n' not in str(err.value)


def test_zstd_presets():
    assert recorder(compression='zstd', compression_preset='slowest').compression_preset == \
        'slowest'
    assert recorder(compression='zstd').compression_preset == 'default'


def test_player_config_from_parameters():
    cfg = player(bag='b', rate=2.0, start_offset=0.25, clock_rate=50.0, remap_prefix='/replay')
    assert (cfg.bag, cfg.rate, cfg.start_offset_ns, cfg.clock_period_ns) == (
        'b', 2.0, 250_000_000, 20_000_000)
    assert cfg.remap_prefix == '/replay' and not cfg.fast and cfg.latched_depth == 1
    assert player(bag='b', remap_prefix='/').remap_prefix == ''
    assert player(bag='b', rate=0.0, fast=True).fast     # the rate does not matter in a burst


@pytest.mark.parametrize('given, match', [
    ({}, 'parameter bag: expected a string'),
    ({'bag': ''}, 'parameter bag: expected a bag'),
    ({'bag': 'b', 'rate': -1.0}, r'parameter rate: expected > 0 \(or fast\), found -1.0'),
    ({'bag': 'b', 'remap_prefix': 'replay/'}, 'parameter remap_prefix: expected a prefix'),
    ({'bag': 'b', 'latched_depth': 0}, 'parameter latched_depth: expected >= 1'),
    ({'bag': 'b', 'loop': 1}, 'parameter loop: expected a bool'),
])
def test_player_bad_parameters_name_the_key(given, match):
    with pytest.raises(ValueError, match=match):
        player(**given)


def test_every_player_option_is_a_parameter():
    names = {s.name for s in params.PLAYER_SPECS}
    assert {name for name, _ in params.PLAYER_OPTIONS.values()} <= names


def test_cli_overrides_only_what_was_given():
    from auv_bag.player_node import build_parser
    ns = build_parser().parse_args(['bag1', '--rate', '2', '--clock', '50', '--topics', '/a',
                                    '/b', '--fast'])
    assert params.cli_overrides(ns) == {'bag': 'bag1', 'rate': 2.0, 'clock': True,
                                        'clock_rate': 50.0, 'topics': ['/a', '/b'],
                                        'fast': True}
    assert params.cli_overrides(build_parser().parse_args(['b', '--clock'])) == {
        'bag': 'b', 'clock': True}
    assert params.cli_overrides(argparse.Namespace()) == {}
