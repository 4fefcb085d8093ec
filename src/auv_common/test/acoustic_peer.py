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
One process of the DDS test (test_acoustic_dds.py): ``acoustic_peer.py ROLE SEED COUNT OUT``.

ROLE ``codec``: publishes the COUNT deliveries of ``peer_deliveries(SEED, COUNT)`` as bytes
from our encoder (``Publisher.publish(bytes)``) on ``/acoustic_test/codec``, and takes
``/acoustic_test/generated`` with a ``raw=True`` subscription, decoded by our decoder.

ROLE ``generated``: subscribes to ``/acoustic_test/codec`` with the generated
AcousticDelivery class, and publishes the same deliveries as generated messages (built field
by field, serialized by rclpy) on ``/acoustic_test/generated``.

Each process waits until both of its endpoints are matched, publishes, waits until it has
received COUNT messages and (up to 10 s) the other side has acknowledged its own, then
writes what it received to OUT (JSON) and exits 0; 1 when it did not get them all in time.
"""

import dataclasses
import json
from pathlib import Path
import sys
import time

from auv_common.core.acoustic import decode_delivery, encode_delivery
from auv_common.testing.acoustic_samples import delivery_msg, peer_deliveries
from auv_common.testing.proc import to_plain
import rclpy
from rclpy.duration import Duration
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy

TIMEOUT = 60.0
QOS = QoSProfile(depth=1, history=HistoryPolicy.KEEP_ALL, reliability=ReliabilityPolicy.RELIABLE)


def main() -> int:
    role, seed, count, out = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), sys.argv[4]
    from auv_interfaces.msg import AcousticDelivery
    deliveries = peer_deliveries(seed, count)
    rclpy.init()
    node = rclpy.create_node(f'acoustic_peer_{role}')
    got = []
    if role == 'codec':
        pub = node.create_publisher(AcousticDelivery, '/acoustic_test/codec', QOS)
        sub = node.create_subscription(
            AcousticDelivery, '/acoustic_test/generated',
            lambda data: got.append(dataclasses.asdict(decode_delivery(data))), QOS, raw=True)
        outgoing = [encode_delivery(d.stamp_ns, d.receiver, d.packets) for d in deliveries]
    else:
        pub = node.create_publisher(AcousticDelivery, '/acoustic_test/generated', QOS)
        sub = node.create_subscription(AcousticDelivery, '/acoustic_test/codec',
                                       lambda msg: got.append(to_plain(msg)), QOS)
        outgoing = [delivery_msg(d) for d in deliveries]
    deadline = time.monotonic() + TIMEOUT
    try:
        while pub.get_subscription_count() < 1 or sub.get_publisher_count() < 1:
            rclpy.spin_once(node, timeout_sec=0.05)
            if time.monotonic() > deadline:
                print(f'{role}: endpoints not matched within {TIMEOUT} s', flush=True)
                return 1
        print(f'{role}: matched, publishing {len(outgoing)}', flush=True)
        for item in outgoing:
            pub.publish(item)
        while len(got) < count and time.monotonic() < deadline:
            rclpy.spin_once(node, timeout_sec=0.05)
        acked = pub.wait_for_all_acked(Duration(seconds=10))
        Path(out).write_text(json.dumps(got))
        print(f'{role}: received {len(got)} of {count}, own acked: {acked}', flush=True)
        # (not acknowledged in time is no failure: the other side may have exited already,
        # after it had received everything it waited for)
        return 0 if len(got) == count else 1
    finally:
        node.destroy_node()
        rclpy.try_shutdown()


if __name__ == '__main__':
    sys.exit(main())
