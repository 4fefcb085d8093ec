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
Node parameter specifications and their validation (pure Python, no ROS).

Every node of the graph declares its parameters from a list of :class:`ParamSpec`.  The
same list validates a *flat* parameter dict -- the ``ros__parameters`` mapping of one node
in a ROS 2 params file, or what the scenario loader produces for the monolithic runner --
so that the node and the runner build their core configs from equal inputs.

Types follow ROS 2 parameter types and, like rclpy, never convert silently: a double
parameter given an integer (``2`` instead of ``2.0``) is an error here, as it is in rclpy
(which takes the type from the default).  Generators of params files write floats.

Type names: ``'double'``, ``'integer'``, ``'string'``, ``'bool'``, ``'double_array'``,
``'integer_array'``, ``'string_array'``.  The type is taken from the default unless given
explicitly (required for a spec with ``default=None``, which means: must be supplied).
"""

from __future__ import annotations

from dataclasses import dataclass
import math
from typing import Any, Iterable, Sequence

TYPES = ('double', 'integer', 'string', 'bool', 'double_array', 'integer_array',
         'string_array')

_SCALAR_OF = {'double_array': 'double', 'integer_array': 'integer',
              'string_array': 'string'}


def _type_of_value(value: Any) -> str:
    """ROS 2 parameter type name of a Python value (as rclpy would infer it)."""
    if isinstance(value, bool):
        return 'bool'
    if isinstance(value, int):
        return 'integer'
    if isinstance(value, float):
        return 'double'
    if isinstance(value, str):
        return 'string'
    if isinstance(value, (list, tuple)) or hasattr(value, 'typecode') or (
            hasattr(value, 'dtype') and hasattr(value, 'ndim')):
        items = list(value)
        if not items:
            return 'empty_array'
        kinds = {_type_of_value(v) for v in items}
        if len(kinds) == 1:
            kind = kinds.pop()
            for arr, scalar in _SCALAR_OF.items():
                if kind == scalar:
                    return arr
            if kind == 'bool':
                return 'bool_array'
        return 'mixed_array'
    if hasattr(value, 'dtype'):     # numpy scalar
        kind = value.dtype.kind
        return {'f': 'double', 'i': 'integer', 'u': 'integer', 'b': 'bool'}.get(kind, 'other')
    return type(value).__name__


def _show(value: Any) -> str:
    if isinstance(value, str):
        return repr(value)
    if hasattr(value, 'typecode') or hasattr(value, 'dtype'):
        value = list(value)
    text = repr(value)
    return text if len(text) <= 60 else text[:57] + '...'


@dataclass(frozen=True)
class ParamSpec:
    """
    One node parameter.

    Parameters
    ----------
    name : str
        ROS 2 parameter name (flat, no namespace).
    default
        Default value; its Python type gives the ROS type (``2.0`` double, ``2`` integer,
        ``[0.0]`` double array ...).  ``None`` means required (then ``type`` is needed).
    description : str
        What it is; shown in the ParameterDescriptor together with ``unit``.
    unit : str
        SI unit ('' for dimensionless).
    min, max : float, optional
        Inclusive range (for arrays: of every element).
    choices : sequence, optional
        Allowed values (strings or numbers).
    type : str, optional
        One of :data:`TYPES`; inferred from ``default`` when omitted.
    length : int or tuple of int, optional
        Allowed array lengths.

    """

    name: str
    default: Any
    description: str
    unit: str = ''
    # min, max, type: ParamSpec's public keyword fields (every package's parameter table)
    min: float | None = None  # noqa: A003
    max: float | None = None  # noqa: A003
    choices: Sequence[Any] | None = None
    type: str | None = None  # noqa: A003
    length: int | tuple[int, ...] | None = None

    def __post_init__(self):
        kind = self.type
        if kind is None:
            if self.default is None:
                raise ValueError(f'ParamSpec {self.name}: a required parameter needs type=')
            kind = _type_of_value(self.default)
            object.__setattr__(self, 'type', kind)
        if kind not in TYPES:
            raise ValueError(f'ParamSpec {self.name}: type {kind!r} not one of {TYPES}')
        if self.default is not None:
            try:
                object.__setattr__(self, 'default', check_value(self, self.default, 'spec'))
            except ValueError as exc:
                raise ValueError(f'ParamSpec default invalid: {exc}') from None

    @property
    def required(self) -> bool:
        return self.default is None

    @property
    def is_array(self) -> bool:
        return self.type.endswith('_array')

    def full_description(self) -> str:
        text = self.description
        if self.unit:
            text += f' [{self.unit}]'
        if self.choices is not None:
            text += ' (one of: ' + ', '.join(str(c) for c in self.choices) + ')'
        return text


def _expected(spec: ParamSpec) -> str:
    words = {'double': 'a double (e.g. 2.0, not 2)', 'integer': 'an integer',
             'string': 'a string', 'bool': 'a bool (true/false)',
             'double_array': 'a double array (e.g. [1.0, 2.0])',
             'integer_array': 'an integer array', 'string_array': 'a string array'}
    return words[spec.type]


def check_value(spec: ParamSpec, value: Any, source: str) -> Any:
    """
    Check one value against its spec; return it normalised (arrays as tuples).

    Raises
    ------
    ValueError
        ``'<source>: parameter <name>: expected <...>, found <...>'``.

    """
    def fail(expected: str, found: str):
        raise ValueError(f'{source}: parameter {spec.name}: expected {expected}, found {found}')

    kind = _type_of_value(value)
    if spec.is_array:
        if kind == 'empty_array':
            kind = spec.type
        if kind != spec.type:
            fail(_expected(spec), f'{kind.replace("_", " ")} {_show(value)}')
        items = tuple(value)
        if spec.type == 'double_array':
            items = tuple(float(v) for v in items)
        elif spec.type == 'integer_array':
            items = tuple(int(v) for v in items)
        else:
            items = tuple(str(v) for v in items)
        if spec.length is not None:
            allowed = (spec.length,) if isinstance(spec.length, int) else tuple(spec.length)
            if len(items) not in allowed:
                fail('length ' + ' or '.join(str(n) for n in allowed),
                     f'length {len(items)}')
        scalars: Iterable[Any] = items
        result: Any = items
    else:
        if kind != spec.type:
            fail(_expected(spec), f'{kind} {_show(value)}')
        if spec.type == 'double':
            value = float(value)
        scalars = (value,)
        result = value
    for v in scalars:
        if spec.type in ('double', 'double_array') and not math.isfinite(v):
            fail('a finite number', _show(v))
        if spec.min is not None and v < spec.min:
            fail(f'>= {spec.min}' + (f' {spec.unit}' if spec.unit else ''), _show(v))
        if spec.max is not None and v > spec.max:
            fail(f'<= {spec.max}' + (f' {spec.unit}' if spec.unit else ''), _show(v))
        if spec.choices is not None and v not in spec.choices:
            fail('one of ' + ', '.join(_show(c) for c in spec.choices), _show(v))
    return result


def validate_flat(specs: Sequence[ParamSpec], flat: dict, source: str,
                  allow_unknown: Iterable[str] = ()) -> dict:
    """
    Validate a flat parameter dict against ``specs``; fill in the defaults.

    Parameters
    ----------
    specs : sequence of ParamSpec
        The parameters the values are checked against (name, default, limits).
    flat : dict
        name -> value, e.g. one node's ``ros__parameters``.
    source : str
        Where the values come from (node name, file); starts every error message.
    allow_unknown : iterable of str
        Names that may appear without a spec (e.g. ``use_sim_time``); dropped.

    Returns
    -------
    dict
        name -> value for every spec (arrays as tuples), in spec order.

    Raises
    ------
    ValueError
        one line, ``'<source>: parameter <name>: expected <...>, found <...>'``, for a wrong
        type, an out-of-range value, a value not among the choices, a missing required
        parameter or an unknown parameter name.

    """
    names = {s.name for s in specs}
    allowed = set(allow_unknown)
    for key in flat:
        if key not in names and key not in allowed and not key.startswith('qos_overrides.'):
            raise ValueError(f'{source}: parameter {key}: expected one of the declared '
                             f'parameters ({", ".join(sorted(names))}), found an unknown name')
    out = {}
    for spec in specs:
        if spec.name in flat and flat[spec.name] is not None:
            out[spec.name] = check_value(spec, flat[spec.name], source)
        elif spec.required:
            raise ValueError(f'{source}: parameter {spec.name}: expected {_expected(spec)} '
                             f'({spec.description}), found nothing (required, not set)')
        else:
            out[spec.name] = spec.default
    return out


# ---------------------------------------------------------------------------------------
# pieces shared by the nodes of every package

MODES = ('lockstep', 'realtime')

INDEX_SPEC = ParamSpec('index', None, 'vehicle index N (the node runs in namespace /auvN)',
                       type='integer', min=0, max=999)
TRUST_SPEC = ParamSpec('trusted_publishers', [], 'inputs: further node names (fqn) whose '
                       'messages are accepted besides the producer the topic table names '
                       '(a player replaying a bag, a test fuzzer); a message from any other '
                       'publisher is rejected (lockstep: the node stops, exit 3)',
                       type='string_array')
OBSERVERS_SPEC = ParamSpec('observers', [], 'start-up: readers outside the graph (fqn: '
                           'the recorder, a test probe) that read every per-step topic; the '
                           "node's per-step publishers are ready only once each of them is "
                           'matched, so none misses t_0', type='string_array')
TIME_SPECS = [
    ParamSpec('dt', 0.1, 'fixed step t_k = k dt (scenario time.dt)', 's', min=1e-6,
              max=10.0),
    ParamSpec('mode', 'lockstep', 'time mode: lockstep (input-complete barrier) or '
              'realtime (clock paced by the wall clock, inputs held)', choices=MODES),
    ParamSpec('wait_for_consumers', True, 'start-up: wait until the graph nodes that read '
              "this node's lockstep outputs are matched, by name; false: any matched reader "
              'will do (a node run on its own, fed by the player)'),
    TRUST_SPEC,
    OBSERVERS_SPEC,
]


def flat_pairs(values: Sequence[float], name: str) -> tuple:
    """
    Flat ``[a0, b0, a1, b1, ...]`` -> ``((a0, b0), (a1, b1), ...)``.

    Raises ValueError naming ``name`` when the length is odd.
    """
    vals = [float(v) for v in values]
    if len(vals) % 2:
        raise ValueError(f'parameter {name}: expected an even number of values (pairs), '
                         f'found {len(vals)}')
    return tuple((vals[i], vals[i + 1]) for i in range(0, len(vals), 2))


def coerce_numbers(specs: Sequence[ParamSpec], flat: dict) -> dict:
    """
    For generators of params files: ints -> floats where the spec is a double (array).

    YAML ``2`` for a double parameter would be rejected by rclpy (and by
    :func:`validate_flat`); a generator calls this before writing.  Other values are
    left alone (a string stays a string and fails validation later).
    """
    by_name = {s.name: s for s in specs}
    out = dict(flat)
    for k, val in flat.items():
        s = by_name.get(k)
        if s is None:
            continue
        if s.type == 'double' and isinstance(val, int) and not isinstance(val, bool):
            out[k] = float(val)
        elif s.type == 'double_array' and isinstance(val, (list, tuple)) and all(
                isinstance(e, (int, float)) and not isinstance(e, bool) for e in val):
            out[k] = [float(e) for e in val]
        elif hasattr(val, 'tolist'):
            out[k] = val.tolist()
    return out
