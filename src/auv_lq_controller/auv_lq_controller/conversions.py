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
Messages of the LQ controller node that are not lockstep codecs.

The lockstep ``/auvN/odom``, ``/auvN/reference`` and ``/auvN/cmd`` go through the raw
codecs of :mod:`auv_common.core.codecs`.  Here: the gain ``K`` (2x6) -> ``/auvN/lq/gain``
(std_msgs/Float64MultiArray, row-major, layout dims ``rows`` (size 2, stride 12) and
``cols`` (size 6, stride 6)); the linearisation point -> ``/auvN/lq/operating_point``
(Float64MultiArray ``[u, v, r, X, Y, psi]``, dim ``state`` size 6; NaN for the printed
gain, which has no linearisation point).
"""

from __future__ import annotations

from std_msgs.msg import Float64MultiArray, MultiArrayDimension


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
