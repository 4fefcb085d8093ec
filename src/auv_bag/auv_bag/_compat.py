"""Everything auv_bag takes from the graph runtime, in one place.

These live in ``auv_dynamics_sim`` today and are moving to the common package
(``auv_common.core.params_spec``, ``auv_common.core`` codecs, ``auv_common.ros``); repoint the
imports here and nothing else in auv_bag changes.

Importing this module pulls in no ROS: the ROS helpers (:func:`declare_specs`,
:func:`fatal_line`) import the node base when they are called.
"""

from __future__ import annotations

# -> auv_common.core (codecs)
from auv_dynamics_sim.conversions import raw_stamp_ns
# -> auv_common.core.params_spec
from auv_dynamics_sim.params_spec import ParamSpec, check_value, validate_flat

__all__ = ['ParamSpec', 'check_value', 'validate_flat', 'declare_specs', 'fatal_line',
           'raw_stamp_ns', 'params_file_from_argv']


def declare_specs(node, specs, source: str) -> dict:
    """Validate the node's overrides against ``specs``, declare them, return the flat dict.

    ParameterDescriptor with description, unit, range and read_only; ValueError (one line)
    for a wrong type, range, choice or an unknown name.
    """
    from auv_dynamics_sim.base_node import declare_specs as declare  # -> auv_common.ros
    return declare(node, specs, source)


def fatal_line(fqn: str, message: str) -> None:
    """The graph nodes' one-line start-up error on stderr: ``FATAL <fqn>: <message>``."""
    from auv_dynamics_sim.base_node import fatal_line as fatal  # -> auv_common.ros
    fatal(fqn, message)


def params_file_from_argv(argv=None):
    """The ``--params-file`` arguments of the command line, comma separated, or None."""
    from auv_dynamics_sim.base_node import params_file_from_argv as files  # -> auv_common.ros
    return files(argv)
