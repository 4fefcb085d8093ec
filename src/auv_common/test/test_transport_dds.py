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
The launcher's UDP profile over real DDS: a reader that fell behind loses nothing.

A reader stopped (SIGSTOP) while its writer sends 3 MB overflows its socket buffer: the
kernel drops datagrams, and only the writer's heartbeat makes the reader ask for them
again.  Fast DDS's default heartbeat period is 3 s; a writer killed within it (a vehicle
process that dies) takes the repairs with it, and a reader outside the lockstep barrier
(the recorder) loses every later sample of that writer.  With the profile's 0.1 s period
the reader has everything 0.8 s after it resumes, when the writer is SIGKILLed here.
"""

from pathlib import Path
import signal
import sys
import time

from auv_common.ros.transport import transport_env
from auv_common.testing.proc import ros_env, unique_domain_id, wait_for_output
import pytest

HERE = Path(__file__).resolve().parent
COUNT, SIZE = 400, 8000         # 3.2 MB: 15 times the default 208 KiB socket buffer

pytestmark = pytest.mark.graph


def test_a_reader_that_fell_behind_gets_every_sample_of_a_writer_killed_soon_after(
        process_manager, tmp_path):
    env = transport_env(ros_env(unique_domain_id()), 'udp', tmp_path, 2)
    out = tmp_path / 'count.txt'
    reader = process_manager.start([sys.executable, HERE / 'repair_peer.py', 'reader', out],
                                   env, name='reader')
    go = tmp_path / 'go'
    writer = process_manager.start([sys.executable, HERE / 'repair_peer.py', 'writer', COUNT,
                                    SIZE, go], env, name='writer')
    wait_for_output(writer, 'matched', 60.0, 'stdout')
    time.sleep(0.5)                 # the reader's side of the match settles
    reader.send_signal(signal.SIGSTOP)
    try:
        go.write_text('go')
        wait_for_output(writer, 'published', 60.0, 'stdout')
        time.sleep(0.3)
    finally:
        reader.send_signal(signal.SIGCONT)
    time.sleep(0.8)
    writer.send_signal(signal.SIGKILL)
    writer.wait(10)
    time.sleep(1.0)
    reader.send_signal(signal.SIGTERM)
    assert reader.wait(20) == 0, reader.describe()
    got = int(out.read_text())
    assert got == COUNT, f'the reader received {got} of {COUNT} samples'
