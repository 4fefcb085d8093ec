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
Real DDS between two processes (acoustic_peer.py): our codec against the generated class.

Our encoder's bytes reach a subscriber of the generated AcousticDelivery class with every
value, and rclpy's messages reach a ``raw=True`` subscriber whose bytes our decoder reads.

Own ROS domain (conftest's ``unique_domain_id``), discovery on localhost only; both
processes are stopped and reaped by the ``process_manager`` fixture even when the test
fails.
"""

import dataclasses
import json
from pathlib import Path
import sys
import time

from auv_common.testing.acoustic_samples import delivery_as_received, delivery_msg, peer_deliveries
from auv_common.testing.proc import ros_env, to_plain, unique_domain_id
import pytest

HERE = Path(__file__).resolve().parent


SEED, COUNT = 7, 25

pytestmark = pytest.mark.graph


def test_deliveries_over_dds_both_ways(process_manager, tmp_path):  # noqa: F811
    env = ros_env(unique_domain_id())       # + ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST
    procs = {role: process_manager.start(
        [sys.executable, HERE / 'acoustic_peer.py', role, SEED, COUNT, tmp_path / f'{role}.json'],
        env, name=f'acoustic_peer_{role}') for role in ('generated', 'codec')}
    deadline = time.monotonic() + 90
    while any(p.poll() is None for p in procs.values()) and time.monotonic() < deadline:
        time.sleep(0.1)
    for role, proc in procs.items():
        assert proc.poll() == 0, proc.describe()
    sent = peer_deliveries(SEED, COUNT)
    assert [len(d.packets) for d in sent][:3] == [0, 1, 30]
    # the generated class got our encoder's bytes: every field equals the message built
    # field by field from the same values
    by_class = json.loads((tmp_path / 'generated.json').read_text())
    assert by_class == json.loads(json.dumps([to_plain(delivery_msg(d)) for d in sent]))
    # our decoder read what rclpy serialized and Fast DDS delivered
    by_codec = json.loads((tmp_path / 'codec.json').read_text())
    assert by_codec == json.loads(json.dumps(
        [dataclasses.asdict(delivery_as_received(d)) for d in sent]))
