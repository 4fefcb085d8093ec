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
Case keys: a hash of everything that determines a case's row.  Pure (stdlib only).

A case's key is the SHA-256 (first 16 hex digits) of the canonical JSON of

* ``scenario``: the fully resolved scenario (``load_scenario(...).data``: the file with
  the sweep's values merged in and every default filled), without ``name`` and
  ``description`` (labels that change no number);
* ``vehicle_params_sha256``: the content of the vehicle parameter file it names;
* ``code``: the code fingerprint (:func:`auv_sweep.backends.code_version`: the sources of
  the packages that compute a case, and the numpy / scipy / Python versions);
* ``backend``: ``runner`` or ``graph`` (the graph's numbers agree with the runner's to
  1e-6, not bit for bit);
* ``conditions``: the parsed mission-evaluation conditions (their verdicts are part of the
  row), or null.

Canonical JSON: keys sorted, tuples as lists, every int (not bool) written as a float
(``120`` and ``120.0`` are one case), NaN and infinities as the strings ``nan``, ``inf``,
``-inf``.
"""

from __future__ import annotations

import hashlib
import json
import math

KEY_LENGTH = 16          # hex digits: 64 bits


def canonical(obj):
    """``obj`` as plain JSON data, normalised as the module docstring says."""
    if isinstance(obj, dict):
        return {str(k): canonical(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [canonical(v) for v in obj]
    if isinstance(obj, bool) or obj is None or isinstance(obj, str):
        return obj
    if isinstance(obj, int):
        return float(obj)
    if isinstance(obj, float):
        if math.isnan(obj):
            return 'nan'
        if math.isinf(obj):
            return 'inf' if obj > 0 else '-inf'
        return obj
    if hasattr(obj, 'item'):          # numpy scalar
        return canonical(obj.item())
    if hasattr(obj, 'tolist'):        # numpy array
        return canonical(obj.tolist())
    raise TypeError(f'cannot hash a {type(obj).__name__}: {obj!r}')


def digest(obj) -> str:
    """Full SHA-256 hex digest of the canonical JSON of ``obj``."""
    text = json.dumps(canonical(obj), sort_keys=True, separators=(',', ':'))
    return hashlib.sha256(text.encode()).hexdigest()


def sha256_bytes(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def case_key(scenario: dict, vehicle_params_sha256: str, code: str, backend: str,
             conditions) -> str:
    """Return the key of one case (see the module docstring)."""
    payload = {
        'scenario': {k: v for k, v in scenario.items() if k not in ('name', 'description')},
        'vehicle_params_sha256': vehicle_params_sha256,
        'code': code,
        'backend': backend,
        'conditions': conditions,
    }
    return digest(payload)[:KEY_LENGTH]
