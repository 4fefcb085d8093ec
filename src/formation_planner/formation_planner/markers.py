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
Foxglove / RViz markers of one planner: where it steers and what it knows (ROS shell).

``/auvN/formation/markers`` (visualization_msgs/MarkerArray, frame ``map``, every
``viz_period`` steps): the reference point (a sphere, green in track mode, grey while
searching), the line from the vehicle to it, a label ``auvN slot k (lead j)`` and the
target estimate (a red disc; deleted while there is none).
"""

from __future__ import annotations

from geometry_msgs.msg import Point
from visualization_msgs.msg import Marker, MarkerArray

TRACK_RGBA = (0.1, 0.8, 0.2, 0.9)
SEARCH_RGBA = (0.6, 0.6, 0.6, 0.7)
TARGET_RGB = (0.9, 0.2, 0.1)


def formation_markers(index: int, ns: int, x, out) -> MarkerArray:
    """Markers of vehicle ``index`` at sim time ``ns`` (state ``x``, PlannerOutput ``out``)."""
    ref = Point(x=float(out.x_ref[3]), y=float(out.x_ref[4]))
    here = Point(x=float(x[3]), y=float(x[4]))
    rgba = TRACK_RGBA if out.mode == 'track' else SEARCH_RGBA
    ms = []
    for mid, kind in enumerate((Marker.SPHERE, Marker.LINE_STRIP, Marker.TEXT_VIEW_FACING,
                                Marker.CYLINDER)):
        m = Marker(type=kind, id=mid, action=Marker.ADD, ns=f'auv{index}')
        m.header.stamp.sec, m.header.stamp.nanosec = divmod(ns, 1_000_000_000)
        m.header.frame_id = 'map'
        m.pose.orientation.w = 1.0
        m.color.r, m.color.g, m.color.b, m.color.a = rgba
        ms.append(m)
    ms[0].pose.position = ref
    ms[0].scale.x = ms[0].scale.y = ms[0].scale.z = 1.0
    ms[1].points = [here, ref]
    ms[1].scale.x = 0.2
    ms[2].pose.position = Point(x=ref.x, y=ref.y, z=1.5)
    ms[2].scale.z = 1.2
    ms[2].text = f'auv{index} slot {out.slot} (lead {out.lead_index})'
    est = out.target
    if est is None:
        ms[3].action = Marker.DELETE
    else:
        ms[3].pose.position = Point(x=float(est.x), y=float(est.y))
        ms[3].scale.x = ms[3].scale.y = 1.5
        ms[3].scale.z = 0.2
        ms[3].color.r, ms[3].color.g, ms[3].color.b = TARGET_RGB
    return MarkerArray(markers=ms)
