"""The message codecs the analysis decodes bags with: the graph's own, in one place.

The lockstep topics travel as CDR bytes encoded by small codecs (docs/INTERFACES.md,
"Topics"); the analysis decodes the recorded bytes with the very same functions the nodes
use, so there is no second copy of any message layout here.  They live in the domain
packages today and are moving to the common package (``auv_common.core``); repoint these
imports and nothing else in auv_analysis changes.

Pure module (struct and the cores; no ROS).
"""

from __future__ import annotations

# -> auv_common.core (codecs): Odometry state, JointState command, stamps
from auv_dynamics_sim.conversions import raw_cmd, raw_odom_state, raw_stamp_ns
# -> auv_common.core (find_config): scenario names given to --scenario
from auv_dynamics_sim.util import find_config
# -> auv_common.core (codecs): the acoustic packet /acomms/auvN/state
from formation_planner.conversions import raw_packet_to_peer
# std_msgs/String (the latched /auvN/mode), a bag-level helper
from auv_bag.serialize import raw_string

__all__ = ['raw_cmd', 'raw_odom_state', 'raw_stamp_ns', 'raw_packet_to_peer', 'raw_string',
           'raw_target', 'find_config']


def raw_target(buf: bytes) -> list:
    """``/target/odom`` -> ``[X, Y, psi, speed]``: the Odometry state's pose and ``u``.

    target_sim writes the speed as ``twist.linear.x`` (``target_sim.conversions``), which is
    ``u`` of :func:`raw_odom_state`.
    """
    u, _v, _r, X, Y, psi = raw_odom_state(buf)
    return [X, Y, psi, u]
