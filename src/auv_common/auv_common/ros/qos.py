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
