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

"""The DDS transport profile of a run (auv_common.ros.transport), without DDS."""

import xml.etree.ElementTree as ET

from auv_common.ros.transport import (
    HEARTBEAT_PERIOD_NS, localhost_udp_profile, PEER_MARGIN, PROFILE_ENV, transport_env)
import pytest

NS = {'f': 'http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles'}


def test_profile_is_udp_on_localhost_only_with_the_peer_range():
    root = ET.fromstring(localhost_udp_profile(40))
    td = root.find('f:profiles/f:transport_descriptors/f:transport_descriptor', NS)
    assert td.find('f:type', NS).text == 'UDPv4'
    assert td.find('f:maxInitialPeersRange', NS).text == '40'
    assert [a.text for a in td.findall('f:interfaceWhiteList/f:address', NS)] == ['127.0.0.1']
    part = root.find('f:profiles/f:participant', NS)
    assert part.get('is_default_profile') == 'true'
    rtps = part.find('f:rtps', NS)
    assert rtps.find('f:useBuiltinTransports', NS).text == 'false'
    assert rtps.find('f:userTransports/f:transport_id', NS).text == \
        td.find('f:transport_id', NS).text
    for path in ('f:builtin/f:metatrafficUnicastLocatorList', 'f:builtin/f:initialPeersList',
                 'f:defaultUnicastLocatorList'):
        addrs = [a.text for a in rtps.findall(f'{path}/f:locator/f:udpv4/f:address', NS)]
        assert addrs == ['127.0.0.1'], path
    writer = root.find('f:profiles/f:data_writer', NS)
    assert writer.get('is_default_profile') == 'true'
    hb = writer.find('f:times/f:heartbeatPeriod', NS)
    assert (int(hb.find('f:sec', NS).text), int(hb.find('f:nanosec', NS).text)) == \
        (0, HEARTBEAT_PERIOD_NS) == (0, 100_000_000)
    with pytest.raises(ValueError, match='participants: expected >= 1, found 0'):
        localhost_udp_profile(0)


def test_transport_env(tmp_path):
    env = transport_env({'A': '1', 'ROS_AUTOMATIC_DISCOVERY_RANGE': 'LOCALHOST'}, 'udp',
                        tmp_path, 10)
    assert env == {'A': '1', PROFILE_ENV: str(tmp_path / 'fastdds.xml'),
                   'ROS_AUTOMATIC_DISCOVERY_RANGE': 'SYSTEM_DEFAULT'}
    assert f'<maxInitialPeersRange>{10 + PEER_MARGIN}<' in (tmp_path / 'fastdds.xml').read_text()
    # the user's own profile is kept; shm: Fast DDS's defaults, nothing written
    mine = {PROFILE_ENV: '/home/me/fastdds.xml'}
    assert transport_env(mine, 'udp', tmp_path / 'x', 10) == mine
    assert transport_env({'A': '1'}, 'shm', tmp_path / 'y', 10) == {'A': '1'}
    assert not (tmp_path / 'x').exists() and not (tmp_path / 'y').exists()
    with pytest.raises(ValueError, match="--dds-transport: expected one of udp, shm, found 'tcp'"):
        transport_env({}, 'tcp', tmp_path, 10)
