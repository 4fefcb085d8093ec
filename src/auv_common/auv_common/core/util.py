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

"""Small helpers shared by every package's core (no ROS imports)."""

from __future__ import annotations

import math
from numbers import Real
import os
from pathlib import Path

import numpy as np


def wrap_to_pi(angle):
    """Wrap an angle (rad, scalar or array) to the interval (-pi, pi]."""
    a = np.asarray(angle, dtype=float)
    w = np.mod(a + np.pi, 2.0 * np.pi) - np.pi
    w = np.where(w <= -np.pi, w + 2.0 * np.pi, w)
    if np.ndim(w) == 0:
        return float(w)
    return w


def wrap_scalar(angle: float) -> float:
    """Fast scalar version of :func:`wrap_to_pi` (rad -> rad in (-pi, pi])."""
    w = math.fmod(angle + math.pi, 2.0 * math.pi)
    if w < 0.0:
        w += 2.0 * math.pi
    w -= math.pi
    if w <= -math.pi:
        w += 2.0 * math.pi
    return w


def check_number(owner: str, name: str, v, lo: float | None = None, strict: bool = False,
                 allow_inf: bool = False) -> None:
    """
    Raise ``ValueError('<owner>.<name>: expected a finite number >= lo, found v')``.

    ``v`` must be a real number (not a bool), not NaN, finite unless ``allow_inf``, and
    ``>= lo`` (``> lo`` when ``strict``) when ``lo`` is given. Shared by the core configs'
    ``validate_*`` functions so their messages read the same.
    """
    ok = isinstance(v, Real) and not isinstance(v, bool) and not math.isnan(v)
    ok = ok and (allow_inf or math.isfinite(v))
    if ok and lo is not None:
        ok = v > lo if strict else v >= lo
    if not ok:
        bound = '' if lo is None else (f' > {lo}' if strict else f' >= {lo}')
        kind = 'a number' if allow_inf else 'a finite number'
        raise ValueError(f'{owner}.{name}: expected {kind}{bound}, found {v!r}')


def find_config(name: str, package: str) -> Path:
    """
    Locate a shipped configuration file: ``share/<package>/config/<name>``.

    Search order: ``$AUV_CONFIG_DIR/<name>`` (a user's override), then the package's
    installed share directory (``ament_index_python.get_package_share_directory``; with
    ``colcon build --symlink-install`` the file there is a link into ``src/<package>/config``).

    Raises
    ------
    FileNotFoundError
        naming the file, the package and every place that was searched.

    """
    candidates = []
    env = os.environ.get('AUV_CONFIG_DIR')
    if env:
        candidates.append(Path(env) / name)
    try:
        from ament_index_python.packages import (PackageNotFoundError,
                                                 get_package_share_directory)
        try:
            candidates.append(Path(get_package_share_directory(package)) / 'config' / name)
        except PackageNotFoundError:
            pass
    except ImportError:
        pass
    for c in candidates:
        if c.is_file():
            return c
    where = ', '.join(str(c) for c in candidates) or 'nothing (no AUV_CONFIG_DIR, package ' \
        f'{package} not installed: source scripts/env.sh)'
    raise FileNotFoundError(f'config file {name!r} of package {package} not found; '
                            f'searched: {where}')


# ---- YAML files: strict reading (one-line errors naming the file) -----------------------------

class YamlFileError(ValueError):
    """A YAML file that cannot be used: one line naming the file, what and where."""


def read_text_utf8(path) -> str:
    """
    Return the text of ``path`` decoded as UTF-8 (``OSError`` when it cannot be read).

    Raises
    ------
    YamlFileError
        ``<path>: not UTF-8 text: byte 0xNN at offset N (line L) cannot be decoded``.

    """
    p = Path(path)
    data = p.read_bytes()
    try:
        return data.decode('utf-8')
    except UnicodeDecodeError as exc:
        line = data.count(b'\n', 0, exc.start) + 1
        raise YamlFileError(f'{p}: not UTF-8 text: byte 0x{data[exc.start]:02x} at offset '
                            f'{exc.start} (line {line}) cannot be decoded; expected a UTF-8 '
                            f'file') from None


def _strict_loader():
    """Build a yaml SafeLoader (libyaml's when present) whose mappings refuse duplicates."""
    import yaml
    base = getattr(yaml, 'CSafeLoader', yaml.SafeLoader)

    class StrictLoader(base):
        def construct_mapping(self, node, deep=False):
            if isinstance(node, yaml.MappingNode):
                seen = {}
                for key_node, _value in node.value:
                    if key_node.tag == 'tag:yaml.org,2002:merge':
                        continue            # '<<': merged keys may be overridden
                    key = self.construct_object(key_node, deep=True)
                    try:
                        first = seen.get(key)
                    except TypeError:       # unhashable key: yaml's own error below
                        continue
                    if first is not None:
                        raise _DuplicateKey(key, key_node.start_mark.line + 1, first + 1)
                    seen[key] = key_node.start_mark.line
            return super().construct_mapping(node, deep=deep)

    StrictLoader.add_constructor('tag:yaml.org,2002:map', StrictLoader.construct_yaml_map)
    return StrictLoader


class _DuplicateKey(Exception):
    def __init__(self, key, line: int, first: int):
        super().__init__(key)
        self.key, self.line, self.first = key, line, first


_LOADER = []


def parse_yaml_strict(text: str, source) -> object:
    """
    YAML ``text`` (from ``source``, named in errors) -> data; duplicate keys refused.

    Raises
    ------
    YamlFileError
        ``<source>: duplicate key 'k' at line L (first at line F); expected each key once
        in a mapping`` or ``<source>: not valid YAML (line L): <problem>``.

    """
    import yaml
    if not _LOADER:
        _LOADER.append(_strict_loader())
    try:
        return yaml.load(text, Loader=_LOADER[0])   # noqa: S506 - a SafeLoader
    except _DuplicateKey as exc:
        raise YamlFileError(f'{source}: duplicate key {exc.key!r} at line {exc.line} (first '
                            f'at line {exc.first}); expected each key once in a '
                            f'mapping') from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, 'problem_mark', None)
        where = f' (line {mark.line + 1})' if mark else ''
        problem = ' '.join(str(getattr(exc, 'problem', None) or exc).split())
        raise YamlFileError(f'{source}: not valid YAML{where}: {problem}') from None


def load_yaml_strict(path) -> object:
    """
    Read a YAML file strictly: UTF-8 only, no duplicate keys (:func:`parse_yaml_strict`).

    ``OSError`` when the file cannot be read; :class:`YamlFileError` (one line naming the
    file and the byte offset, or the key and its line) when its content is not usable.
    """
    return parse_yaml_strict(read_text_utf8(path), Path(path))
