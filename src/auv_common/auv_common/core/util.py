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
    """Raise ``ValueError('<owner>.<name>: expected a finite number >= lo, found v')``.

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
    """Locate a shipped configuration file: ``share/<package>/config/<name>``.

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
