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
``metadata.yaml``: the ``rosbag2_bagfile_information`` mapping, written and read.

Keys follow rosbag2 Jazzy's ``rosbag2_storage/yaml.hpp``, version 9: ``offered_qos_profiles``
is a YAML sequence of QoS mappings (:mod:`auv_bag.qos`), an empty one written as ``[]``.
``compression_format`` / ``compression_mode`` stay empty: they are rosbag2's file/message
compression, which this project does not use; MCAP *chunk* compression (``compression:=zstd``)
lives inside the MCAP file, as with ``ros2 bag record -s mcap --storage-preset-profile
zstd_fast``.  The same mapping is stored in the MCAP file as the ``rosbag2`` metadata record
(``serialized_metadata``), so a lone ``.mcap`` file still knows its bag.

Pure module (yaml only).
"""

from __future__ import annotations

import os
from pathlib import Path
from typing import Any, Dict, Iterable, List

from auv_bag.base import BagError, load_yaml, METADATA_VERSION
import yaml

__all__ = ['FILE_NAME', 'bag_information', 'write_metadata', 'read_metadata',
           'serialized_metadata']

FILE_NAME = 'metadata.yaml'
KEY = 'rosbag2_bagfile_information'


def _topic_entry(topic: Dict[str, Any]) -> Dict[str, Any]:
    return {
        'topic_metadata': {
            'name': topic['name'],
            'type': topic['type'],
            'serialization_format': topic['serialization_format'],
            'offered_qos_profiles': [dict(q) for q in topic['qos']],
            'type_description_hash': topic['type_hash'],
        },
        'message_count': topic['count'],
    }


def bag_information(topics: Iterable[Dict[str, Any]], file_name: str, message_count: int,
                    start_ns: int | None, end_ns: int | None, custom_data: Dict[str, str],
                    ros_distro: str) -> Dict[str, Any]:
    """
    Return the ``rosbag2_bagfile_information`` mapping of a one-file bag.

    ``topics``: mappings with ``name, type, serialization_format, qos, type_hash, count``.
    ``start_ns`` / ``end_ns``: first and last log time (None: no message).
    """
    start = start_ns or 0
    duration = (end_ns - start_ns) if start_ns is not None else 0
    return {
        'version': METADATA_VERSION,
        'storage_identifier': 'mcap',
        'duration': {'nanoseconds': duration},
        'starting_time': {'nanoseconds_since_epoch': start},
        'message_count': message_count,
        'topics_with_message_count': [_topic_entry(t) for t in topics],
        'compression_format': '',
        'compression_mode': '',
        'relative_file_paths': [file_name],
        'files': [{
            'path': file_name,
            'starting_time': {'nanoseconds_since_epoch': start},
            'duration': {'nanoseconds': duration},
            'message_count': message_count,
        }],
        'custom_data': dict(custom_data),
        'ros_distro': ros_distro,
    }


def serialized_metadata(info: Dict[str, Any]) -> str:
    """Return the ``serialized_metadata`` of the MCAP ``rosbag2`` record."""
    return yaml.safe_dump(info, sort_keys=False)


def write_metadata(folder: Path, info: Dict[str, Any]) -> Path:
    """Write ``folder/metadata.yaml`` atomically (a temporary file, then a rename)."""
    text = yaml.safe_dump({KEY: info}, sort_keys=False, default_flow_style=False)
    tmp = folder / (FILE_NAME + '.tmp')
    tmp.write_text(text, encoding='utf-8')
    os.replace(tmp, folder / FILE_NAME)
    return folder / FILE_NAME


def _load(meta: Path) -> Dict[str, Any]:
    try:
        doc = load_yaml(meta.read_text(encoding='utf-8'))
    except (OSError, yaml.YAMLError) as exc:
        raise BagError(f'{meta}: unreadable metadata.yaml ({str(exc).splitlines()[0]})') \
            from None
    info = doc.get(KEY) if isinstance(doc, dict) else None
    if not isinstance(info, dict):
        raise BagError(f'{meta}: not a rosbag2 metadata file (expected key {KEY})')
    return info


def read_metadata(folder: Path) -> tuple[Dict[str, Any], List[Path]]:
    """
    ``(information mapping, paths of its files)`` of ``folder/metadata.yaml``.

    Raises BagError (one line naming the file) for unreadable YAML, another storage than MCAP,
    rosbag2 file/message compression, no files listed or a listed file that does not exist.
    """
    meta = folder / FILE_NAME
    info = _load(meta)
    storage = info.get('storage_identifier')
    if storage != 'mcap':
        raise BagError(f'{meta}: storage_identifier {storage!r} is not supported '
                       '(expected mcap)')
    if info.get('compression_mode'):
        raise BagError(f'{meta}: compression_mode {info["compression_mode"]!r} is not '
                       'supported (expected none; MCAP chunk compression is)')
    rel = info.get('relative_file_paths') or []
    if not rel:
        raise BagError(f'{meta}: relative_file_paths is empty')
    paths = [folder / r for r in rel]
    missing = [p.name for p in paths if not p.exists()]
    if missing:
        raise BagError(f'{folder}: metadata.yaml lists {missing[0]}, which does not exist')
    return info, paths
