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
Declaring a node's parameters from its :class:`~auv_common.core.params_spec.ParamSpec` s.

One style for every node of the project (graph nodes, recorder, player): the node is
created with ``automatically_declare_parameters_from_overrides=True``, so what the
command line and the params files set is visible through the public parameter API;
:func:`declare_specs` validates those values against the specs (one-line error naming the
parameter, expected and found), then declares every spec with a descriptor (description
with unit, range, ``read_only``) and the validated value.
"""

from __future__ import annotations

import sys
from typing import Sequence

from auv_common.core.params_spec import check_value, ParamSpec, validate_flat
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.node import Node
from rclpy.parameter import Parameter

__all__ = ['BUILTIN_PARAMS', 'ParamError', 'descriptor_for', 'declare_specs',
           'params_file_from_argv', 'source_of', 'fatal_line']

BUILTIN_PARAMS = ('use_sim_time', 'start_type_description_service')

_TYPE_IDS = {
    'double': ParameterType.PARAMETER_DOUBLE, 'integer': ParameterType.PARAMETER_INTEGER,
    'string': ParameterType.PARAMETER_STRING, 'bool': ParameterType.PARAMETER_BOOL,
    'double_array': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'integer_array': ParameterType.PARAMETER_INTEGER_ARRAY,
    'string_array': ParameterType.PARAMETER_STRING_ARRAY,
}
_TYPE_ENUMS = {
    'double_array': Parameter.Type.DOUBLE_ARRAY, 'integer_array': Parameter.Type.INTEGER_ARRAY,
    'string_array': Parameter.Type.STRING_ARRAY,
}


class ParamError(Exception):
    """A node's parameters are invalid; carries the node for a clean shutdown."""

    def __init__(self, node: Node | None, fqn: str, message: str):
        super().__init__(message)
        self.node = node
        self.fqn = fqn


def params_file_from_argv(argv: Sequence[str] | None = None) -> str | None:
    """Return the ``--params-file`` arguments of the command line, comma separated (for errors)."""
    argv = list(sys.argv if argv is None else argv)
    found = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == '--params-file']
    return ', '.join(found) if found else None


def source_of(fqn: str) -> str:
    """Where a node's parameters come from, for error messages (params file and node)."""
    pfile = params_file_from_argv()
    return f'{pfile} [{fqn}]' if pfile else fqn


def fatal_line(fqn: str, message: str) -> None:
    """Print the one-line start-up error on stderr: ``FATAL <fqn>: <message>``."""
    print(f'FATAL {fqn}: {" ".join(message.split())}', file=sys.stderr, flush=True)


def descriptor_for(spec: ParamSpec) -> ParameterDescriptor:
    """Build the ParameterDescriptor of a spec: description with unit, range, read-only."""
    d = ParameterDescriptor(name=spec.name, type=_TYPE_IDS[spec.type],
                            description=spec.full_description(), read_only=True)
    if spec.choices is not None:
        d.additional_constraints = 'one of: ' + ', '.join(str(c) for c in spec.choices)
    if spec.min is None and spec.max is None:
        return d
    if spec.type == 'double':
        d.floating_point_range = [FloatingPointRange(
            from_value=float(spec.min if spec.min is not None else -sys.float_info.max),
            to_value=float(spec.max if spec.max is not None else sys.float_info.max),
            step=0.0)]
    elif spec.type == 'integer':
        d.integer_range = [IntegerRange(
            from_value=int(spec.min if spec.min is not None else -2 ** 63),
            to_value=int(spec.max if spec.max is not None else 2 ** 63 - 1), step=1)]
    else:
        d.additional_constraints += f' every element in [{spec.min}, {spec.max}]'
    return d


def given_parameters(node: Node) -> dict:
    """
    Return what the command line and params files set for ``node`` (name -> value).

    Needs a node created with ``automatically_declare_parameters_from_overrides=True``.
    """
    names = node.list_parameters([], 0).names
    return {n: node.get_parameter(n).value for n in names if n not in BUILTIN_PARAMS}


def declare_specs(node: Node, specs: Sequence[ParamSpec], source: str) -> dict:
    """
    Validate the node's given parameters, declare every spec, read the values back.

    Returns the flat dict (arrays as tuples).  Raises ValueError (one line) for a wrong
    type, range, choice, a missing required or an unknown parameter.
    """
    given = given_parameters(node)
    flat = validate_flat(specs, given, source, allow_unknown=BUILTIN_PARAMS)
    out = {}
    for spec in specs:
        if node.has_parameter(spec.name):
            node.undeclare_parameter(spec.name)     # auto-declared from the overrides
        value = flat[spec.name]
        desc = descriptor_for(spec)
        if spec.is_array and len(value) == 0:
            node.declare_parameter(spec.name, _TYPE_ENUMS[spec.type], desc,
                                   ignore_override=True)
            out[spec.name] = ()
            continue
        declared = node.declare_parameter(
            spec.name, list(value) if spec.is_array else value, desc, ignore_override=True)
        out[spec.name] = check_value(spec, declared.value, source)
    return out
