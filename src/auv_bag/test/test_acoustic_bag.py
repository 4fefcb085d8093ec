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
The project's acoustic messages in bags: the stored schema text, decoded by other readers.

mcap_ros2 and rosbags decode them from that text alone (what Foxglove and ros2 bag do with
a recording).
"""

import random

from auv_common.core import acoustic as A
from auv_common.testing.acoustic_samples import delivery_msg, random_delivery
from auv_common.testing.proc import to_plain
import pytest

DELIVERY = 'auv_interfaces/msg/AcousticDelivery'


def test_schema_text_of_the_recorder():
    from auv_bag.schema import message_definition
    encoding, text = message_definition(DELIVERY)
    assert encoding == 'ros2msg'
    sections = text.split('\n' + '=' * 80 + '\n')
    assert [s.split('\n', 1)[0] for s in sections[1:]] == [
        'MSG: auv_interfaces/AcousticPacket', 'MSG: auv_interfaces/TargetEstimate',
        'MSG: builtin_interfaces/Time', 'MSG: geometry_msgs/Point', 'MSG: geometry_msgs/Pose',
        'MSG: geometry_msgs/Quaternion', 'MSG: geometry_msgs/Twist', 'MSG: geometry_msgs/Vector3',
        'MSG: std_msgs/Header']


@pytest.fixture(scope='module')
def delivery_bag(tmp_path_factory):
    """Return a bag written by the recorder's BagWriter with deliveries encoded by our codec."""
    from auv_bag.writer import BagWriter
    rng = random.Random(14)
    sizes = [0, 1, 2, 30] + [rng.randint(0, 30) for _ in range(12)]
    sent = [random_delivery(rng, n) for n in sizes]
    path = tmp_path_factory.mktemp('bags') / 'acomms'
    with BagWriter(path) as writer:
        writer.add_topic('/acomms/auv1/delivery', DELIVERY)
        for k, d in enumerate(sent):
            writer.write('/acomms/auv1/delivery',
                         A.encode_delivery(d.stamp_ns, d.receiver, d.packets), 1000 + k)
    return path, [to_plain(delivery_msg(d)) for d in sent]


def test_mcap_ros2_decodes_deliveries_from_the_stored_schema(delivery_bag):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    path, expected = delivery_bag
    with open(path / 'acomms_0.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        got = [to_plain(m) for _, _, _, m in reader.iter_decoded_messages()]
    assert got == expected


def test_rosbags_decodes_deliveries_from_the_stored_schema(delivery_bag):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    from auv_bag.schema import type_description_hash
    path, expected = delivery_bag
    store = get_typestore(Stores.EMPTY)        # types only from the definition in the bag
    with Reader(path) as reader:
        (conn,) = reader.connections
        store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        got = [to_plain(store.deserialize_cdr(data, conn.msgtype))
               for _, _, data in reader.messages()]
    assert got == expected
    # the stored text describes exactly the built type: rosbags' hash of it = the built one
    assert store.hash_rihs01(DELIVERY) == type_description_hash(DELIVERY) != ''
