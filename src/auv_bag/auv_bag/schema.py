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
Message types: names, the definitions stored as MCAP schemas, type hashes, Python classes.

:func:`message_definition` builds the full concatenated ``ros2msg`` text exactly as
``rosbag2_storage_mcap``'s ``message_definition_cache.cpp`` does, from the installed
``share/<pkg>/msg/*.msg`` files (found through the ament index or ``AMENT_PREFIX_PATH``), so
``mcap_ros2``, ``rosbags`` and Foxglove decode a bag from its own schemas.  The type hash
comes from the installed ``share/<pkg>/msg/<Type>.json``.  ``rosidl_runtime_py`` is not among
the PyPI wheels used here; :func:`get_message_class` stands in for its ``get_message``.

Pure module: ROS packages are imported only inside :func:`get_message_class`.
"""

from __future__ import annotations

import functools
import json
import os
from pathlib import Path
import re
from typing import List, Optional, Tuple

from auv_bag.base import BagError

__all__ = ['normalize_type', 'split_type', 'message_definition', 'type_description_hash',
           'get_message_class', 'interface_text']

_PRIMITIVES = frozenset((
    'bool', 'byte', 'char', 'float32', 'float64', 'int8', 'uint8', 'int16', 'uint16', 'int32',
    'uint32', 'int64', 'uint64', 'string', 'wstring'))
# the field-type regex rosbag2 uses on the raw .msg text (comment lines never match)
_MSG_FIELD_TYPE = re.compile(r'(?:^|\n)\s*([a-zA-Z0-9_/]+)(?:\[[^\]]*\])?\s+')
_IDL_INCLUDE = re.compile(r'(?:^|\n)#include\s+(?:"|<)([a-zA-Z0-9_/]+)\.idl(?:"|>)')
_TYPENAME = re.compile(r'^([a-zA-Z][a-zA-Z0-9_]*)/(?:(msg|srv|action)/)?([a-zA-Z][a-zA-Z0-9_]*)$')
_DELIMITER = '=' * 80 + '\n'


def split_type(msgtype: str) -> Tuple[str, str, str]:
    """``pkg/msg/Type`` or ``pkg/Type`` -> ``(pkg, 'msg', Type)``; BagError otherwise."""
    match = _TYPENAME.match(msgtype)
    if not match:
        raise BagError(f'message type {msgtype!r}: expected pkg/msg/Type or pkg/Type')
    return match.group(1), match.group(2) or 'msg', match.group(3)


def normalize_type(msgtype: str) -> str:
    """``pkg/Type`` or ``pkg/msg/Type`` -> ``pkg/msg/Type``."""
    pkg, sub, name = split_type(msgtype)
    return f'{pkg}/{sub}/{name}'


@functools.lru_cache(maxsize=None)
def share_dir(pkg: str) -> Optional[Path]:
    """``share/<pkg>`` of an installed package (ament index, else AMENT_PREFIX_PATH)."""
    try:
        from ament_index_python.packages import get_package_share_directory
        return Path(get_package_share_directory(pkg))
    except Exception:  # noqa: BLE001 - not indexed: fall back to scanning the prefixes
        pass
    for prefix in os.environ.get('AMENT_PREFIX_PATH', '').split(os.pathsep):
        if prefix and (Path(prefix) / 'share' / pkg).is_dir():
            return Path(prefix) / 'share' / pkg
    return None


@functools.lru_cache(maxsize=None)
def interface_text(pkg: str, sub: str, name: str, ext: str) -> Optional[str]:
    """Text of ``share/<pkg>/<sub>/<name><ext>`` (``.msg``, ``.idl``, ``.json``), or None."""
    share = share_dir(pkg)
    if share is None:
        return None
    try:
        return (share / sub / f'{name}{ext}').read_text(encoding='utf-8')
    except OSError:
        return None


def _msg_dependencies(text: str, pkg: str) -> List[str]:
    deps = set()
    for match in _MSG_FIELD_TYPE.finditer(text):
        field_type = match.group(1)
        if field_type in _PRIMITIVES:
            continue
        deps.add(field_type if '/' in field_type else f'{pkg}/{field_type}')
    return sorted(deps)       # rosbag2 keeps them in a std::set


def _full_text(root: str, ext: str) -> str:
    seen = set()

    def append(type_name: str, depth: int) -> str:
        if depth <= 0:
            raise BagError(f'message definition of {root}: recursion too deep at {type_name}')
        pkg, sub, name = split_type(type_name)
        text = interface_text(pkg, sub, name, ext)
        if text is None:
            raise FileNotFoundError(type_name)
        if ext == '.msg':
            deps = _msg_dependencies(text, pkg)
        else:
            deps = sorted(set(_IDL_INCLUDE.findall(text)))
        result = text
        for dep in deps:
            if dep not in seen:
                seen.add(dep)
                result += '\n' + _DELIMITER + ('MSG: ' if ext == '.msg' else 'IDL: ') + dep + '\n'
                result += append(dep, depth - 1)
        return result

    return append(root, 50)


@functools.lru_cache(maxsize=None)
def message_definition(msgtype: str) -> Tuple[str, str]:
    """
    Full concatenated definition of ``msgtype`` as rosbag2 stores it in an MCAP schema.

    The main ``.msg`` text, then for each dependency (sorted, depth first, each once) a line of 80
    ``=``, ``MSG: pkg/Type`` and that type's text.  Falls back to the ``.idl`` files
    (``ros2idl``) when there is no ``.msg``, like rosbag2.

    Returns
    -------
    (encoding, text) : (str, str)
        encoding is ``'ros2msg'``, ``'ros2idl'`` or ``''`` (definition not found: text empty).

    """
    pkg, sub, name = split_type(msgtype)
    try:
        return 'ros2msg', _full_text(f'{pkg}/{name}' if sub == 'msg' else msgtype, '.msg')
    except FileNotFoundError:
        pass
    try:
        root = f'{pkg}/{sub}/{name}'
        return 'ros2idl', _DELIMITER + 'IDL: ' + root + '\n' + _full_text(root, '.idl')
    except FileNotFoundError:
        return '', ''


@functools.lru_cache(maxsize=None)
def type_description_hash(msgtype: str) -> str:
    """RIHS01 hash of ``msgtype`` from the installed ``share/<pkg>/msg/<Type>.json`` ('': none)."""
    pkg, sub, name = split_type(msgtype)
    text = interface_text(pkg, sub, name, '.json')
    if not text:
        return ''
    try:
        full = f'{pkg}/{sub}/{name}'
        for entry in json.loads(text).get('type_hashes', []):
            if entry.get('type_name') == full:
                return str(entry.get('hash_string', ''))
    except (ValueError, AttributeError):
        pass
    return ''


@functools.lru_cache(maxsize=None)
def get_message_class(msgtype: str):
    """
    Return the Python class of ``pkg/msg/Type`` (``rosidl_runtime_py.utilities.get_message``).

    Without ``rosidl_runtime_py`` the class is imported from ``<pkg>.msg`` the same way.
    Raises :class:`BagError` when the type is not installed.
    """
    try:
        from rosidl_runtime_py.utilities import get_message
    except ImportError:
        get_message = None
    if get_message is not None:
        try:
            return get_message(msgtype)
        except (AttributeError, ModuleNotFoundError, ValueError):
            raise BagError(f'message type {msgtype}: not installed') from None
    pkg, sub, name = split_type(msgtype)
    try:
        import importlib
        cls = getattr(importlib.import_module(f'{pkg}.{sub}'), name)
    except (ImportError, AttributeError):
        raise BagError(f'message type {msgtype}: not installed') from None
    if not hasattr(cls, '_TYPE_SUPPORT') and not hasattr(type(cls), '__import_type_support__'):
        raise BagError(f'message type {msgtype}: {pkg}.{sub}.{name} is not a ROS message')
    return cls
