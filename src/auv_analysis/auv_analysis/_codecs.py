# Copyright 2026 AUV formation team  # noqa: A005 (a module of this package, not the builtin)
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
The message codecs the analysis decodes bags with: the graph's own, in one place.

The lockstep topics travel as CDR bytes encoded by small codecs (docs/INTERFACES.md,
"Topics"); the analysis decodes the recorded bytes with the very same functions the nodes
use (``auv_common.core``), so there is no second copy of any message layout here.

Pure module (struct and the cores; no ROS).
"""

from __future__ import annotations

# std_msgs/String (the latched /auvN/mode), a bag-level helper
from auv_bag.serialize import raw_string
# the acoustic packet /acomms/auvN/state (auv_interfaces/msg/AcousticPacket)
from auv_common.core.acoustic import decode_packet, MODE_TRACK
# Odometry state, JointState command, stamps, the ocean current (TwistStamped)
from auv_common.core.codecs import raw_cmd, raw_odom_state, raw_stamp_ns, raw_twist_linear_xy
# the sim clock's live set /sim/alive (std_msgs/String, JSON events), as alive_at reads it
from auv_common.core.lockstep import alive_at, parse_alive
# scenario names given to --scenario
from auv_common.core.util import find_config

__all__ = ['raw_cmd', 'raw_odom_state', 'raw_stamp_ns', 'raw_twist_linear_xy',
           'decode_packet', 'MODE_TRACK', 'raw_string', 'raw_target', 'find_config',
           'parse_alive', 'alive_at']


def raw_target(buf: bytes) -> list:
    """
    ``/target/odom`` -> ``[X, Y, psi, speed]``: the Odometry state's pose and ``u``.

    target_sim writes the speed as ``twist.linear.x`` (``target_sim.conversions``), which is
    ``u`` of :func:`raw_odom_state`.
    """
    u, _v, _r, X, Y, psi = raw_odom_state(buf)
    return [X, Y, psi, u]
