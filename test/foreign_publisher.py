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
A stray ROS node on the graph's domain (test helper; run as a script, reaped by the test).

``foreign_publisher.py cmd NAME`` publishes ``/auv0/cmd`` (a full-thrust, hard-over
command) stamped with the latest ``/clock`` it has seen, every 2 ms: what a second
controller, a teleop tool or a replayed bag would send.  ``foreign_publisher.py clock NAME``
publishes ``/clock`` every 2 ms with jumps (back to 0, far ahead): a second clock.  The node
is named NAME (``sim_clock``: the same name as the graph's clock).  Runs until SIGINT.
"""

import random
import signal
import sys


def main() -> int:
    import rclpy
    from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
    from rclpy.signals import SignalHandlerOptions
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState

    what, name = sys.argv[1], sys.argv[2]
    stop = []
    rclpy.init(signal_handler_options=SignalHandlerOptions.NO)
    signal.signal(signal.SIGINT, lambda *_: stop.append(1))
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    node = rclpy.create_node(name)
    qos = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                     history=HistoryPolicy.KEEP_LAST)
    last = Clock()
    node.create_subscription(Clock, '/clock', lambda m: setattr(last, 'clock', m.clock), qos)
    pub = node.create_publisher(JointState if what == 'cmd' else Clock,
                                '/auv0/cmd' if what == 'cmd' else '/clock', qos)
    rng = random.Random(1)
    sent = 0
    try:
        while not stop:
            rclpy.spin_once(node, timeout_sec=0.002)
            if what == 'cmd':
                msg = JointState()
                msg.header.stamp = last.clock
                msg.name = ['propeller', 'rudder']
                msg.position = [0.0, 0.4]
                msg.effort = [60.0, 0.0]
            else:
                msg = Clock()
                msg.clock.sec = rng.choice((0, 10 ** 6, last.clock.sec + 500))
            pub.publish(msg)
            sent += 1
            if sent == 1:
                print(f'{name}: publishing {pub.topic_name}', flush=True)
    finally:
        print(f'{name}: sent {sent}', flush=True)
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


if __name__ == '__main__':
    sys.exit(main())
