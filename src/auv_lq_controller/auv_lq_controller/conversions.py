"""Messages <-> arrays for the LQ controller node.

* ``/auvN/odom``, ``/auvN/reference`` (nav_msgs/Odometry) -> ``[u, v, r, X, Y, psi]``:
  :func:`auv_dynamics_sim.conversions.odom_to_state` (the reference carries ``x_ref``
  the same way: pose X, Y, psi; twist u, v, r).
* ``tau`` -> ``/auvN/cmd`` (sensor_msgs/JointState): names ``['propeller', 'rudder']``,
  ``effort[0]`` = thrust (N), ``position[1]`` = rudder angle (rad); the unused entries
  are 0.
* Gain ``K`` (2x6) -> ``/auvN/lq/gain`` (std_msgs/Float64MultiArray, row-major, layout
  dims ``rows`` (size 2, stride 12) and ``cols`` (size 6, stride 6)); the linearisation
  point -> ``/auvN/lq/operating_point`` (Float64MultiArray ``[u, v, r, X, Y, psi]``,
  dim ``state`` size 6).
"""

from __future__ import annotations

from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray, MultiArrayDimension

from auv_dynamics_sim.conversions import odom_to_state, set_time  # noqa: F401 (re-export)

JOINT_NAMES = ['propeller', 'rudder']


def make_cmd() -> JointState:
    """A reusable command message (names set, two entries per array)."""
    msg = JointState()
    msg.name = list(JOINT_NAMES)
    msg.position = [0.0, 0.0]
    msg.effort = [0.0, 0.0]
    return msg


def fill_cmd(msg: JointState, ns: int, tau) -> JointState:
    """Write ``tau = [thrust N, rudder rad]`` and stamp ``ns`` (in place)."""
    set_time(msg.header.stamp, ns)
    msg.effort = [float(tau[0]), 0.0]
    msg.position = [0.0, float(tau[1])]
    return msg


def gain_msg(K) -> Float64MultiArray:
    """2x6 gain -> Float64MultiArray, row-major with dims rows/cols."""
    rows, cols = len(K), len(K[0])
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='rows', size=rows, stride=rows * cols),
                      MultiArrayDimension(label='cols', size=cols, stride=cols)]
    msg.data = [float(v) for row in K for v in row]
    return msg


def operating_point_msg(x_lin) -> Float64MultiArray:
    """Linearisation point ``[u, v, r, X, Y, psi]`` -> Float64MultiArray."""
    msg = Float64MultiArray()
    msg.layout.dim = [MultiArrayDimension(label='state', size=6, stride=6)]
    msg.data = [float(v) for v in x_lin]
    return msg


def gain_from_msg(msg: Float64MultiArray):
    """Float64MultiArray -> list of rows (for tests and analysis)."""
    rows = msg.layout.dim[0].size
    cols = msg.layout.dim[1].size
    d = list(msg.data)
    return [d[r * cols:(r + 1) * cols] for r in range(rows)]
