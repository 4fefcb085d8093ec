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
What every bag module shares: the error type, the records the reader yields, constants.

Pure module (no ROS, no mcap import).
"""

from __future__ import annotations

from typing import Any, Dict, List, NamedTuple

import yaml

__all__ = ['BagError', 'TopicInfo', 'BagMessage', 'RawMessage', 'Attachment',
           'METADATA_VERSION', 'MCAP_MAGIC', 'ROSBAG2_RECORD', 'load_yaml']

METADATA_VERSION = 9                      # rosbag2_bagfile_information version (Jazzy)
MCAP_MAGIC = b'\x89MCAP0\r\n'
ROSBAG2_RECORD = 'rosbag2'                # the MCAP metadata record rosbag2 writes
_YAML_LOADER = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)   # libyaml when PyYAML has it


def load_yaml(text: str):
    """``yaml.safe_load`` with libyaml's loader when available (a bag has ~30 QoS texts)."""
    return yaml.load(text, Loader=_YAML_LOADER)


class BagError(ValueError):
    """A bag cannot be written or read; the message names the path and what is wrong."""


class TopicInfo(NamedTuple):
    """One topic of a bag."""

    name: str
    type: str                   # noqa: A003 - ``pkg/msg/Type`` (the rosbag2 field name)
    count: int                  # messages in the bag
    qos: List[Dict[str, Any]]   # offered QoS profiles, rosbag2 v9 mappings
    type_hash: str              # RIHS01_... or ''
    serialization_format: str = 'cdr'


class BagMessage(NamedTuple):
    """A deserialized message as yielded by :meth:`BagReader.messages`."""

    topic: str
    msgtype: str
    log_time_ns: int
    message: Any


class RawMessage(NamedTuple):
    """A serialized (CDR) message as yielded by :meth:`BagReader.raw_messages`."""

    topic: str
    msgtype: str
    log_time_ns: int
    publish_time_ns: int
    data: bytes


class Attachment(NamedTuple):
    """An MCAP attachment (a file stored with the recording)."""

    name: str
    media_type: str
    data: bytes
    log_time_ns: int
    create_time_ns: int
