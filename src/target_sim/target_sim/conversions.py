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
Serialized messages for the target node (pure module, no ROS import).

* ``/target/odom`` (nav_msgs/Odometry, ground truth): frame ``map``, child ``target``,
  pose ``(x, y, 0)`` with heading ``psi`` as a quaternion about z, ``twist.linear.x`` =
  speed (body frame), ``twist.angular.z`` = heading rate of the last step
  (:func:`encode_target_odom`).
* Vehicle poses from ``/auvN/odom``: :func:`raw_odom_pose`.
* Contacts -> ``/auvN/sonar/contacts``: :func:`auv_common.core.codecs.contacts_poses`
  with :class:`~auv_common.core.codecs.PoseArrayCodec` (PoseArray in
  ``auvN/base_link``, empty = no detection).
"""

from __future__ import annotations

from auv_common.core.codecs import odom_fields, OdomCodec, quat_to_yaw, yaw_to_quat


def raw_odom_pose(buf: bytes) -> tuple[float, float, float]:
    """Decode a serialized Odometry to ``(X, Y, psi)``."""
    d = odom_fields(buf)
    return d[0], d[1], quat_to_yaw(d[5], d[6])


def encode_target_odom(codec: OdomCodec, ns: int, x: float, y: float, psi: float,
                       speed: float, rate: float = 0.0) -> bytes:
    """Target ground truth ``(x, y, psi, speed, rate)`` -> serialized Odometry."""
    qz, qw = yaw_to_quat(float(psi))
    return codec.encode(ns, (float(x), float(y), 0.0, 0.0, 0.0, qz, qw),
                        twist=(float(speed), 0.0, 0.0, 0.0, 0.0, float(rate)))
