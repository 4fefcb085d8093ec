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
The DDS transport of a run: UDP on localhost (default) or Fast DDS's defaults (``shm``).

With ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and no profile, Fast DDS 2.14 (Jazzy)
moves the data over shared memory (``/dev/shm/fastrtps_*`` ports and segments) and UDP.
At 30 vehicles (33 processes) that transport is where a graph stops for good:

* a publisher waits forever in ``SharedMemManager::Port::regenerate_port`` for a port's
  inter-process mutex (start-up never completes; 1 of 13 runs here);
* ports and segments of a SIGKILLed process stay in ``/dev/shm``; about 1 900 of them made
  every 9-vehicle start-up fail on this machine until they were removed by hand.

The ``udp`` profile (:func:`localhost_udp_profile`) is what the launcher gives every
process it starts (``FASTRTPS_DEFAULT_PROFILES_FILE``, written into the run folder):
UDPv4 only, bound to 127.0.0.1, discovery by unicast to the localhost ports of the first
``participants`` participant ids of the domain (``maxInitialPeersRange``; Fast DDS's
default is 4, and a 30-vehicle graph has up to 94 participants).  The profile is itself
the localhost-only discovery range, so those processes run with
``ROS_AUTOMATIC_DISCOVERY_RANGE=SYSTEM_DEFAULT`` ("leave the middleware's settings"):
with ``LOCALHOST`` rmw_fastrtps still creates a shared-memory segment per participant.
No file in ``/dev/shm``, no inter-process lock.  Nodes started without the profile
(LOCALHOST and Fast DDS's defaults, as ``ros2 topic echo`` runs) and the run's nodes
find each other over UDP on localhost: checked both ways with an rclpy talker and listener.
Discovery stays on this machine (only 127.0.0.1 is used) and the domain id still
separates runs.  Measured here at 9 vehicles, vehicle layout: 13.7 ms per step against
14.0 to 15.7 ms in three runs with shared memory: no cost.  A user's own
``FASTRTPS_DEFAULT_PROFILES_FILE`` is left alone.

The profile also sets the reliable writers' heartbeat period to 0.1 s (Fast DDS: 3 s).  A
reader repairs a datagram the kernel dropped (a socket buffer that overflowed while the
reader's process was starved) only when the next heartbeat asks it; until then every later
sample of that writer waits behind the gap.  A writer that dies in between (a vehicle
killed during a run) takes the repairs with it, and the recorder lost the vehicle's last
100 to 331 steps on a loaded machine.  ``test_transport_dds.py``: a reader that was stopped
while 3.2 MB arrived got 12 of 400 samples with the 3 s period and all 400 with 0.1 s.
No cost measured at 9 vehicles (12.5 ms per step against 12.0 and 12.8 without it).

Pure (no rclpy): the launcher and the benchmark call it before any process starts.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ['TRANSPORTS', 'PROFILE_ENV', 'PEER_MARGIN', 'HEARTBEAT_PERIOD_NS',
           'localhost_udp_profile', 'transport_env']

TRANSPORTS = ('udp', 'shm')
PROFILE_ENV = 'FASTRTPS_DEFAULT_PROFILES_FILE'      # Fast DDS 2.x (Jazzy)
PEER_MARGIN = 16        # participant ids beyond the run's own: ros2 CLI, Foxglove, a probe
HEARTBEAT_PERIOD_NS = 100_000_000   # reliable writers' periodic heartbeat (Fast DDS: 3 s)


def localhost_udp_profile(participants: int) -> str:
    """Return the Fast DDS XML profile: UDPv4 on 127.0.0.1, ``participants`` peer ids."""
    if participants < 1:
        raise ValueError(f'participants: expected >= 1, found {participants}')
    local = '<locator><udpv4><address>127.0.0.1</address></udpv4></locator>'
    return f"""<?xml version="1.0" encoding="UTF-8" ?>
<!-- written by the AUV formation launcher: UDP on localhost, no shared memory -->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>auv_udp_localhost</transport_id>
        <type>UDPv4</type>
        <maxInitialPeersRange>{int(participants)}</maxInitialPeersRange>
        <interfaceWhiteList><address>127.0.0.1</address></interfaceWhiteList>
      </transport_descriptor>
    </transport_descriptors>
    <participant profile_name="auv_udp_localhost" is_default_profile="true">
      <rtps>
        <builtin>
          <metatrafficUnicastLocatorList>{local}</metatrafficUnicastLocatorList>
          <initialPeersList>{local}</initialPeersList>
        </builtin>
        <defaultUnicastLocatorList>{local}</defaultUnicastLocatorList>
        <userTransports><transport_id>auv_udp_localhost</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>
    <data_writer profile_name="auv_writer" is_default_profile="true">
      <times>
        <heartbeatPeriod><sec>0</sec><nanosec>{HEARTBEAT_PERIOD_NS}</nanosec></heartbeatPeriod>
      </times>
    </data_writer>
  </profiles>
</dds>
"""


def transport_env(env: dict, transport: str, folder: Path, processes: int) -> dict:
    """
    Return ``env`` for the processes of a run over ``transport`` (``udp`` or ``shm``).

    ``udp``: writes ``folder/fastdds.xml`` for ``processes`` + :data:`PEER_MARGIN`
    participants, points :data:`PROFILE_ENV` at it and sets the discovery range to
    ``SYSTEM_DEFAULT`` (the profile's), unless ``env`` names a profile already (the
    user's: ``env`` unchanged).  ``shm``: ``env`` unchanged (Fast DDS's defaults).
    """
    if transport not in TRANSPORTS:
        raise ValueError(f'--dds-transport: expected one of {", ".join(TRANSPORTS)}, '
                         f'found {transport!r}')
    env = dict(env)
    if transport == 'shm' or env.get(PROFILE_ENV):
        return env
    path = Path(folder) / 'fastdds.xml'
    path.write_text(localhost_udp_profile(processes + PEER_MARGIN))
    env[PROFILE_ENV] = os.fspath(path)
    env['ROS_AUTOMATIC_DISCOVERY_RANGE'] = 'SYSTEM_DEFAULT'    # the profile: localhost only
    return env
