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

"""QoS profiles of the graph, by the kinds named in :mod:`auv_common.core.topics`."""

from __future__ import annotations

from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy

# Lockstep topics, readers: reliable, volatile.  In the graph an input runs only a few steps
# ahead of its consumer; the depth is for a paced replay (player) into a node that a loaded
# machine starves for a while (100 lost a sample at 5x; 1000 costs < 1 MB per process).
LOCKSTEP_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE,
                          history=HistoryPolicy.KEEP_LAST)
# ... writers: KEEP_ALL, so that a reader outside the barrier (the recorder) that falls
# behind is never dropped from (a KEEP_LAST writer overwrites unacknowledged samples).
LOCKSTEP_PUB_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE,
                              history=HistoryPolicy.KEEP_ALL)
# Latched topics (mode, gain, ready, status, alive): the last value for late subscribers.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST)
# Reader of /sim/ready: one sample from each of many writers.
READY_READER_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL,
                              history=HistoryPolicy.KEEP_LAST)
DIAG_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)
# /tf as tf2's TransformBroadcaster offers it
TF_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                    durability=DurabilityPolicy.VOLATILE, history=HistoryPolicy.KEEP_LAST)

BY_KIND = {'lockstep': LOCKSTEP_PUB_QOS, 'latched': LATCHED_QOS, 'ready': LATCHED_QOS,
           'diag': DIAG_QOS, 'tf': TF_QOS}
