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
auv_common.core.acoustic against ROS: generated classes, bag schema and type hashes.

The generated auv_interfaces classes (rclpy serialization), the bag schema (mcap_ros2,
rosbags) and the type hashes (tf2_msgs).

Byte equality with rclpy is no test (Fast CDR leaves its padding bytes uninitialised):
our bytes are decoded by rclpy into the generated class and compared with the message
built field by field, and rclpy's bytes are decoded by ours.
"""

import json
from pathlib import Path
import random

from auv_common.core import acoustic as A
from auv_common.testing.acoustic_samples import (
    as_received, delivery_as_received, delivery_from_msg, delivery_msg, packet_from_msg,
    packet_msg, random_delivery, random_packet)
from auv_common.testing.proc import ros_context, unique_domain_id
from rclpy.serialization import deserialize_message, serialize_message


DELIVERY = 'auv_interfaces/msg/AcousticDelivery'
# ROS 2 Jazzy's type hash of tf2_msgs/msg/TFMessage (what every Jazzy system announces)
ROS_JAZZY_TFMESSAGE_HASH = \
    'RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087'


def _sizes(rng):
    return [0, 0, 1, 30] + list(range(1, 31)) + [rng.randint(0, 30) for _ in range(30)]


def test_our_packets_deserialize_into_the_generated_class():
    from auv_interfaces.msg import AcousticPacket
    rng = random.Random(11)
    for _ in range(300):
        p = random_packet(rng)
        msg = deserialize_message(A.encode_packet(p), AcousticPacket)
        assert msg == packet_msg(p)
        assert packet_from_msg(msg) == as_received(p)


def test_our_deliveries_deserialize_into_the_generated_class():
    from auv_interfaces.msg import AcousticDelivery
    rng = random.Random(12)
    for n in _sizes(rng):
        d = random_delivery(rng, n)
        msg = deserialize_message(A.encode_delivery(d.stamp_ns, d.receiver, d.packets),
                                  AcousticDelivery)
        assert msg == delivery_msg(d), f'{n} packets'
        assert len(msg.packets) == n
        assert delivery_from_msg(msg) == delivery_as_received(d)


def test_rclpy_serialized_messages_decode_with_ours():
    rng = random.Random(13)
    for _ in range(300):
        p = random_packet(rng)
        assert A.decode_packet(serialize_message(packet_msg(p))) == as_received(p)
    for n in _sizes(rng):
        d = random_delivery(rng, n)
        assert A.decode_delivery(serialize_message(delivery_msg(d))) == \
            delivery_as_received(d), f'{n} packets'


def test_constants_match_the_message():
    from auv_interfaces.msg import AcousticPacket
    assert (A.MODE_SEARCH, A.MODE_TRACK) == (AcousticPacket.MODE_SEARCH,
                                             AcousticPacket.MODE_TRACK)


# ---- bags: what the recorder stores ----------------------------------------------------------
# ---- type hashes ----------------------------------------------------------------------------
def _installed_hash(full: str) -> str:
    from ament_index_python.packages import get_package_share_directory
    pkg, kind, name = full.split('/')
    with open(Path(get_package_share_directory(pkg)) / kind / f'{name}.json') as f:
        hashes = {h['type_name']: h['hash_string'] for h in json.load(f)['type_hashes']}
    return hashes[full]


def test_tfmessage_hash_is_ros_jazzys():
    assert _installed_hash('tf2_msgs/msg/TFMessage') == ROS_JAZZY_TFMESSAGE_HASH
    # an independent computation: rosbags' own copy of ROS 2 Jazzy's types
    from rosbags.typesys import Stores, get_typestore
    jazzy = get_typestore(Stores.ROS2_JAZZY)
    for full in ('tf2_msgs/msg/TFMessage', 'tf2_msgs/msg/TF2Error'):
        assert _installed_hash(full) == jazzy.hash_rihs01(full), full


def test_typesupport_announces_the_same_hashes():
    """The hash the rmw announces for a publisher (from the C typesupport) = the .json's."""
    from auv_interfaces.msg import AcousticDelivery, AcousticPacket, TargetEstimate
    from tf2_msgs.msg import TFMessage
    import rclpy
    types = {'tf2_msgs/msg/TFMessage': TFMessage, DELIVERY: AcousticDelivery,
             'auv_interfaces/msg/AcousticPacket': AcousticPacket,
             'auv_interfaces/msg/TargetEstimate': TargetEstimate}
    with ros_context(unique_domain_id()) as ctx:
        node = rclpy.create_node('hash_probe', context=ctx)
        try:
            for i, cls in enumerate(types.values()):
                node.create_publisher(cls, f'/hash_probe/t{i}', 1)
            for i, full in enumerate(types):
                (info,) = node.get_publishers_info_by_topic(f'/hash_probe/t{i}')
                assert info.topic_type == full
                assert str(info.topic_type_hash) == _installed_hash(full), full
        finally:
            node.destroy_node()
    assert _installed_hash('tf2_msgs/msg/TFMessage') == ROS_JAZZY_TFMESSAGE_HASH
