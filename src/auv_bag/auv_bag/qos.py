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
QoS profiles as rosbag2 (metadata version 9) stores them, and back to rclpy profiles.

``metadata.yaml`` holds ``offered_qos_profiles`` as a YAML *sequence* of mappings with enum
names (``reliable``, ``transient_local``, ...); the MCAP channel metadata holds the same
sequence dumped to a YAML *string*, as rosbag2's ``serialize_rclcpp_qos_vector`` does (an
empty list is ``[]``).  :func:`parse_qos_profiles` also reads the integer form of metadata
versions <= 8 and the "infinite" durations older RMWs reported.

Pure module: rclpy is imported inside the functions that build rclpy profiles.
"""

from __future__ import annotations

from typing import Any, Dict, List

from auv_bag.base import BagError, load_yaml
import yaml

__all__ = ['qos_to_dict', 'parse_qos_profiles', 'dump_qos_profiles', 'qos_from_dicts',
           'is_latched', 'subscription_qos']

_INFINITE_NS = 2**63 - 1                  # RMW_DURATION_INFINITE = {9223372036, 854775807}
_INFINITE = {'sec': 9223372036, 'nsec': 854775807}
_TIME_KEYS = ('deadline', 'lifespan', 'liveliness_lease_duration')
# the "infinite" values older RMWs reported (rosbag2_storage/qos.cpp)
_FOXY_INFINITE = {(0x7FFFFFFF, 0xFFFFFFFF), (0x7FFFFFFF, 0x7FFFFFFF), (9223372036, 854775807)}
# rmw enum values, for the integer form (metadata version <= 8)
_HISTORY = ('system_default', 'keep_last', 'keep_all', 'unknown')
_RELIABILITY = ('system_default', 'reliable', 'best_effort', 'unknown', 'best_available')
_DURABILITY = ('system_default', 'transient_local', 'volatile', 'unknown', 'best_available')
_LIVELINESS = ('system_default', 'automatic', 'manual_by_node', 'manual_by_topic', 'unknown',
               'best_available')


def _time_dict(duration_ns: int) -> Dict[str, int]:
    if duration_ns >= _INFINITE_NS:
        return dict(_INFINITE)
    return {'sec': duration_ns // 1_000_000_000, 'nsec': duration_ns % 1_000_000_000}


def _policy_name(value, table) -> str:
    if isinstance(value, int):
        return table[value] if 0 <= value < len(table) else 'unknown'
    return str(value).lower()


def qos_to_dict(profile) -> Dict[str, Any]:
    """Return an ``rclpy.qos.QoSProfile`` as rosbag2 (metadata version 9) serializes it."""
    return {
        'history': _policy_name(int(profile.history), _HISTORY),
        'depth': int(profile.depth),
        'reliability': _policy_name(int(profile.reliability), _RELIABILITY),
        'durability': _policy_name(int(profile.durability), _DURABILITY),
        'deadline': _time_dict(profile.deadline.nanoseconds),
        'lifespan': _time_dict(profile.lifespan.nanoseconds),
        'liveliness': _policy_name(int(profile.liveliness), _LIVELINESS),
        'liveliness_lease_duration': _time_dict(profile.liveliness_lease_duration.nanoseconds),
        'avoid_ros_namespace_conventions': bool(profile.avoid_ros_namespace_conventions),
    }


def _normalize(item: Dict[str, Any]) -> Dict[str, Any]:
    """One profile mapping (v9 names or the <= v8 integers) -> the v9 mapping."""
    qos = dict(item)
    qos['history'] = _policy_name(item.get('history', 'unknown'), _HISTORY)
    qos['reliability'] = _policy_name(item.get('reliability', 'unknown'), _RELIABILITY)
    qos['durability'] = _policy_name(item.get('durability', 'unknown'), _DURABILITY)
    qos['liveliness'] = _policy_name(item.get('liveliness', 'unknown'), _LIVELINESS)
    qos['depth'] = int(item.get('depth', 0))
    for key in _TIME_KEYS:
        t = item.get(key) or {'sec': 0, 'nsec': 0}
        pair = (int(t.get('sec', 0)), int(t.get('nsec', 0)))
        qos[key] = dict(_INFINITE) if pair in _FOXY_INFINITE else {'sec': pair[0], 'nsec': pair[1]}
    qos['avoid_ros_namespace_conventions'] = bool(
        item.get('avoid_ros_namespace_conventions', False))
    return qos


def parse_qos_profiles(value) -> List[Dict[str, Any]]:
    """
    Parse QoS profiles from ``metadata.yaml`` (a sequence) or MCAP channel metadata (a string).

    Accepts both the version-9 form (enum names) and the older integer form; returns v9 mappings.
    """
    if value is None or value == '':
        return []
    if isinstance(value, str):
        try:
            value = load_yaml(value)
        except yaml.YAMLError as exc:
            raise BagError(f'offered_qos_profiles is not YAML: {exc}'.splitlines()[0]) from None
    if value is None:
        return []
    if not isinstance(value, list):
        raise BagError(f'offered_qos_profiles: expected a sequence, found {type(value).__name__}')
    for item in value:
        if not isinstance(item, dict):
            raise BagError(f'offered_qos_profiles: expected mappings, found {item!r}')
    return [_normalize(item) for item in value]


def dump_qos_profiles(profiles: List[Dict[str, Any]]) -> str:
    """Return the YAML rosbag2 puts in the MCAP channel metadata (``[]`` for no profiles)."""
    return yaml.safe_dump(list(profiles), default_flow_style=False, sort_keys=False)


def is_latched(profiles: List[Dict[str, Any]]) -> bool:
    """Return True when any recorded offer was transient local."""
    return any(p.get('durability') == 'transient_local' for p in profiles)


def qos_from_dicts(profiles: List[Dict[str, Any]], depth: int = 10, keep_all: bool = False):
    """
    Return an ``rclpy.qos.QoSProfile`` to offer when replaying a topic recorded with ``profiles``.

    Reliable unless every recorded offer was best effort; transient local when any offer was
    (a reliable / transient-local publisher matches every subscriber the original one matched).
    History is not recorded by DDS (``unknown``), so it is ``keep_last(depth)`` or keep-all.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    best_effort = bool(profiles) and all(p.get('reliability') == 'best_effort' for p in profiles)
    return QoSProfile(
        history=HistoryPolicy.KEEP_ALL if keep_all else HistoryPolicy.KEEP_LAST,
        depth=max(1, int(depth)),
        reliability=ReliabilityPolicy.BEST_EFFORT if best_effort else ReliabilityPolicy.RELIABLE,
        durability=(DurabilityPolicy.TRANSIENT_LOCAL if is_latched(profiles)
                    else DurabilityPolicy.VOLATILE))


def subscription_qos(endpoints, depth: int):
    """
    rosbag2's ``adapt_request_to_offers`` with a deep (``depth`` 0: keep-all) history.

    Reliable when every publisher is reliable, transient local when every publisher is.
    """
    from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
    reliable = all(e.qos_profile.reliability == ReliabilityPolicy.RELIABLE for e in endpoints)
    latched = all(e.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for e in endpoints)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST if depth > 0 else HistoryPolicy.KEEP_ALL,
        depth=depth if depth > 0 else 1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)
