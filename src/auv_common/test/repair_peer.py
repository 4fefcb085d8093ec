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
One side of test_transport_dds: ``writer COUNT SIZE GO`` or ``reader OUT``.

The writer waits for its reader, prints ``matched``, waits for the file GO, publishes
COUNT reliable KEEP_ALL messages of SIZE bytes (as the graph's lockstep writers are), prints
``published`` and sleeps until it is killed.  The reader counts what it receives and writes
the count to OUT on SIGTERM.
"""

import os
import signal
import sys
import time

import rclpy
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from std_msgs.msg import UInt8MultiArray

TOPIC = '/repair_test'
QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                 history=HistoryPolicy.KEEP_ALL)


def writer(count: int, size: int, go: str) -> None:
    node = rclpy.create_node('repair_writer')
    pub = node.create_publisher(UInt8MultiArray, TOPIC, QOS)
    while pub.get_subscription_count() < 1:
        rclpy.spin_once(node, timeout_sec=0.05)
    print('matched', flush=True)
    while not os.path.exists(go):
        time.sleep(0.01)
    msg = UInt8MultiArray(data=bytes(size))
    for _ in range(count):
        pub.publish(msg)
    print('published', flush=True)
    while True:
        time.sleep(1.0)


def reader(out: str) -> None:
    node = rclpy.create_node('repair_reader')
    got = [0]

    def on_message(_msg):
        got[0] += 1

    node.create_subscription(UInt8MultiArray, TOPIC, on_message, QOS)
    stop = []
    signal.signal(signal.SIGTERM, lambda *_: stop.append(1))
    while not stop:
        rclpy.spin_once(node, timeout_sec=0.05)
    with open(out, 'w', encoding='utf-8') as fh:
        fh.write(str(got[0]))


if __name__ == '__main__':
    rclpy.init()
    if sys.argv[1] == 'writer':
        writer(int(sys.argv[2]), int(sys.argv[3]), sys.argv[4])
    else:
        reader(sys.argv[2])
