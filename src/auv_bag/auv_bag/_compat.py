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
Everything auv_bag takes from the graph runtime, in one place.

The common package: ``auv_common.core.params_spec``, ``auv_common.core.codecs`` and the
ROS helpers of ``auv_common.ros.params``.

Importing this module pulls in no ROS: the ROS helpers (:func:`declare_specs`,
:func:`fatal_line`) import the node base when they are called.
"""

from __future__ import annotations

from auv_common.core.codecs import raw_stamp_ns
from auv_common.core.params_spec import check_value, ParamSpec, validate_flat

__all__ = ['ParamSpec', 'check_value', 'validate_flat', 'declare_specs', 'fatal_line',
           'raw_stamp_ns', 'params_file_from_argv', 'bounded_teardown', 'shutdown_rclpy']


def bounded_teardown():
    """Return auv_common.ros.main's bounded teardown: a DDS teardown that cannot hang."""
    from auv_common.ros.main import bounded_teardown as bounded
    return bounded()


def shutdown_rclpy() -> None:
    """Shut rclpy down and destroy its context now (auv_common.ros.main's, as every node)."""
    from auv_common.ros.main import shutdown_rclpy as shutdown
    shutdown()


def declare_specs(node, specs, source: str) -> dict:
    """
    Validate the node's overrides against ``specs``, declare them, return the flat dict.

    ParameterDescriptor with description, unit, range and read_only; ValueError (one line)
    for a wrong type, range, choice or an unknown name.
    """
    from auv_common.ros.params import declare_specs as declare
    return declare(node, specs, source)


def fatal_line(fqn: str, message: str) -> None:
    """Return the graph nodes' one-line start-up error on stderr: ``FATAL <fqn>: <message>``."""
    from auv_common.ros.params import fatal_line as fatal
    fatal(fqn, message)


def params_file_from_argv(argv=None):
    """Return the ``--params-file`` arguments of the command line, comma separated, or None."""
    from auv_common.ros.params import params_file_from_argv as files
    return files(argv)
