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
Parameters of the recorder and the player, in the graph nodes' one style (ParamSpec).

Each node declares its :data:`RECORDER_SPECS` / :data:`PLAYER_SPECS` with ``declare_specs``
(ParameterDescriptor with description, unit, range, read-only) and turns the flat values
into a frozen config with :func:`build_recorder` / :func:`build_player`; a bad parameter is
one line ``FATAL <node>: <source>: parameter <name>: expected ..., found ...`` and exit code 2,
as for every node of the graph.  The player's command-line options are the same parameters
(:data:`PLAYER_OPTIONS`, :func:`cli_overrides`); an option given on the command line wins.

Pure module (no ROS).
"""

from __future__ import annotations

from dataclasses import dataclass
import re
from typing import Any, Optional, Pattern

from auv_bag._compat import ParamSpec
from auv_bag.writer import COMPRESSIONS, ZSTD_LEVELS

__all__ = ['RECORDER_SPECS', 'PLAYER_SPECS', 'PLAYER_OPTIONS', 'RecorderConfig',
           'PlayerConfig', 'build_recorder', 'build_player', 'cli_overrides']

RECORDER_SPECS = [
    ParamSpec('output', '', 'bag folder to create; refused when it exists and is not empty '
              "('' = rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory)"),
    ParamSpec('topics', [], 'exact topic names to record; empty = every topic',
              type='string_array'),
    ParamSpec('topic_regex', '', "record only topics matching this regex ('' = no "
              'restriction)'),
    ParamSpec('exclude_regex', r'^/(rosout|parameter_events)$',
              "never record topics matching this regex ('' = exclude nothing)"),
    ParamSpec('discovery_period', 0.25, 'topic discovery period', 's', min=0.001),
    ParamSpec('config_files', [], 'files stored in the bag as MCAP attachments (scenario, '
              'vehicle parameters, run.json)', type='string_array'),
    ParamSpec('seed', -1, 'run seed stored in the bag metadata (-1 = none)'),
    ParamSpec('qos_depth', 0, 'subscription history depth; 0 = keep all (lossless while '
              'memory lasts)', min=0),
    ParamSpec('compression', 'none', 'MCAP chunk compression (rosbag2 default: none)',
              choices=COMPRESSIONS),
    ParamSpec('compression_preset', 'default', 'zstd level preset (fastest = zstd -5, '
              'default = 3, slowest = 19); only with compression zstd',
              choices=tuple(ZSTD_LEVELS)),
    ParamSpec('flush_period', 1.0, 'time between flushes of the open chunk: at most this much '
              'is lost on SIGKILL', 's', min=0.001),
    ParamSpec('ready_topics', [], 'topics that must be subscribed, each with a matched '
              'publisher, before the recorder reports its name on /sim/ready (the lockstep '
              'clock waits for it)', type='string_array'),
    ParamSpec('dt', 0.0, 'lockstep step: > 0 checks that the bag holds every step of '
              'complete_topics once the clock is done (0 = no check)', 's', min=0.0),
    ParamSpec('complete_topics', [], 'topics with one message per step whose completeness is '
              'checked (empty = ready_topics)', type='string_array'),
]

PLAYER_SPECS = [
    ParamSpec('bag', None, 'bag folder, its metadata.yaml or an .mcap file', type='string'),
    ParamSpec('rate', 1.0, 'playback rate factor (2.0 = twice as fast as recorded)'),
    ParamSpec('topics', [], 'topics to play (exact names); empty = all', type='string_array'),
    ParamSpec('start_offset', 0.0, 'time into the bag to start from', 's'),
    ParamSpec('loop', False, 'play again from the start when done, until stopped'),
    ParamSpec('clock', False, "publish /clock (the bag's own /clock if recorded, else "
              'synthesized)'),
    ParamSpec('clock_rate', 100.0, 'rate of the synthesized /clock', 'Hz', min=0.001),
    ParamSpec('fast', False, 'burst: publish as fast as subscribers take it (keep-all '
              'reliable)'),
    ParamSpec('wait_for_subscribers', 0, 'before starting, wait until every topic has this '
              'many matched subscribers', min=0),
    ParamSpec('wait_timeout', 10.0, 'how long to wait for subscribers before playing anyway',
              's', min=0.0),
    ParamSpec('remap_prefix', '', "publish every topic under this prefix, e.g. '/replay'"),
    ParamSpec('recover', False, 'play a bag whose recorder was killed (linear read of '
              'complete chunks)'),
    ParamSpec('qos_depth', 0, 'history depth of the (non-latched) publishers; 0 = keep all, '
              'so DDS keeps every message until each reliable subscriber has acknowledged it',
              min=0),
    ParamSpec('latched_depth', 1, 'history depth of transient-local publishers (late joiners '
              'get these)', min=1),
    ParamSpec('ack_timeout', 30.0, 'at the end, how long to wait for reliable subscribers to '
              'acknowledge the keep-all topics (returns as soon as they have)', 's', min=0.0),
    ParamSpec('linger', 1.0, 'at the end, how long to wait for acknowledgements on keep-last '
              'topics', 's', min=0.0),
]

# command-line option -> (parameter, argparse keyword arguments besides help)
PLAYER_OPTIONS = {
    ('--rate', '-r'): ('rate', {'type': float}),
    ('--topics',): ('topics', {'nargs': '+', 'metavar': 'TOPIC'}),
    ('--start-offset',): ('start_offset', {'type': float, 'metavar': 'S'}),
    ('--loop', '-l'): ('loop', {'action': 'store_true', 'default': None}),
    ('--clock',): ('clock', {'nargs': '?', 'type': float, 'const': -1.0, 'metavar': 'HZ'}),
    ('--fast', '--burst'): ('fast', {'action': 'store_true', 'default': None}),
    ('--wait-for-subscribers',): ('wait_for_subscribers', {'type': int, 'metavar': 'N'}),
    ('--wait-timeout',): ('wait_timeout', {'type': float, 'metavar': 'S'}),
    ('--remap-prefix',): ('remap_prefix', {'metavar': 'PREFIX'}),
    ('--recover',): ('recover', {'action': 'store_true', 'default': None}),
    ('--qos-depth',): ('qos_depth', {'type': int, 'metavar': 'N'}),
    ('--ack-timeout',): ('ack_timeout', {'type': float, 'metavar': 'S'}),
    ('--linger',): ('linger', {'type': float, 'metavar': 'S'}),
}


@dataclass(frozen=True)
class RecorderConfig:
    """What the recorder does, from its parameters (:func:`build_recorder`)."""

    output: str
    topics: frozenset
    include: Optional[Pattern]
    exclude: Optional[Pattern]
    discovery_period: float
    config_files: tuple
    seed: int
    qos_depth: int
    compression: str
    compression_preset: str
    flush_period: float
    ready_topics: frozenset
    dt: float
    complete_topics: tuple          # ``complete_topics`` or, when empty, the ready topics

    def wanted(self, name: str) -> bool:
        """Whether topic ``name`` is recorded (``topics``, ``topic_regex``, ``exclude_regex``)."""
        if self.topics and name not in self.topics:
            return False
        if self.include is not None and not self.include.search(name):
            return False
        return not (self.exclude is not None and self.exclude.search(name))


@dataclass(frozen=True)
class PlayerConfig:
    """What the player does, from its parameters (:func:`build_player`)."""

    bag: str
    rate: float
    topics: tuple
    start_offset_ns: int
    loop: bool
    clock: bool
    clock_period_ns: int
    fast: bool
    wait_for_subscribers: int
    wait_timeout: float
    remap_prefix: str               # without a trailing '/'; '' = none
    recover: bool
    qos_depth: int
    latched_depth: int
    ack_timeout: float
    linger: float


def _regex(source: str, name: str, pattern: str) -> Optional[Pattern]:
    try:
        return re.compile(pattern) if pattern else None
    except re.error as exc:
        raise ValueError(f'{source}: parameter {name}: expected a valid regex, found '
                         f'{pattern!r} ({exc})') from None


def build_recorder(flat: dict, source: str) -> RecorderConfig:
    """Return the recorder's config from its validated flat parameters (ValueError: the key)."""
    if flat['compression_preset'] != 'default' and flat['compression'] != 'zstd':
        raise ValueError(f'{source}: parameter compression_preset: expected default unless '
                         f'compression is zstd, found {flat["compression_preset"]!r} with '
                         f'compression {flat["compression"]!r}')
    ready = frozenset(flat['ready_topics'])
    return RecorderConfig(
        output=flat['output'], topics=frozenset(flat['topics']),
        include=_regex(source, 'topic_regex', flat['topic_regex']),
        exclude=_regex(source, 'exclude_regex', flat['exclude_regex']),
        discovery_period=flat['discovery_period'], config_files=tuple(flat['config_files']),
        seed=flat['seed'], qos_depth=flat['qos_depth'], compression=flat['compression'],
        compression_preset=flat['compression_preset'], flush_period=flat['flush_period'],
        ready_topics=ready, dt=flat['dt'],
        complete_topics=tuple(flat['complete_topics']) or tuple(sorted(ready)))


def build_player(flat: dict, source: str) -> PlayerConfig:
    """Return the player's config from its validated flat parameters; ValueError names the key."""
    prefix = flat['remap_prefix']
    if not flat['fast'] and not flat['rate'] > 0.0:
        raise ValueError(f'{source}: parameter rate: expected > 0 (or fast), found '
                         f'{flat["rate"]}')
    if prefix and (not prefix.startswith('/') or prefix.endswith('/') and prefix != '/'):
        raise ValueError(f'{source}: parameter remap_prefix: expected a prefix like '
                         f"'/replay', found {prefix!r}")
    if not flat['bag']:
        raise ValueError(f'{source}: parameter bag: expected a bag (play BAG or -p bag:=PATH), '
                         'found nothing')
    return PlayerConfig(
        bag=flat['bag'], rate=flat['rate'], topics=tuple(flat['topics']),
        start_offset_ns=int(flat['start_offset'] * 1e9), loop=flat['loop'],
        clock=flat['clock'], clock_period_ns=int(1e9 / flat['clock_rate']),
        fast=flat['fast'], wait_for_subscribers=flat['wait_for_subscribers'],
        wait_timeout=flat['wait_timeout'], remap_prefix=prefix.rstrip('/'),
        recover=flat['recover'], qos_depth=flat['qos_depth'],
        latched_depth=flat['latched_depth'], ack_timeout=flat['ack_timeout'],
        linger=flat['linger'])


def cli_overrides(ns: Any) -> dict:
    """
    ``{parameter: value}`` for the player options given on the command line.

    ``ns``: the argparse namespace (positional ``bag``, then :data:`PLAYER_OPTIONS`);
    ``--clock HZ`` sets ``clock`` and ``clock_rate``.
    """
    out = {}
    if getattr(ns, 'bag', None):
        out['bag'] = ns.bag
    for name, _ in PLAYER_OPTIONS.values():
        value = getattr(ns, name, None)
        if value is None:
            continue
        if name == 'clock':
            out['clock'] = True
            if value > 0:
                out['clock_rate'] = float(value)
        else:
            out[name] = list(value) if name == 'topics' else value
    return out
