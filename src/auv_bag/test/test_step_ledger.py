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

"""StepLedger: which lockstep steps a recording holds (the recorder's completeness check)."""

import json
import struct

from auv_bag.step_ledger import (
    down_steps, parse_done, raw_stamp_ns, raw_string, StepLedger, vehicle_of)
import pytest

DT = 50_000_000


def test_complete_only_when_every_topic_holds_every_step():
    led = StepLedger(['/clock', '/auv0/odom'], DT)
    for k in range(10):
        led.add('/clock', k * DT)
        if k != 7:
            led.add('/auv0/odom', k * DT + 3)       # rounding to the nearest step
    led.add('/auv0/other', 0)                       # not a ledger topic: ignored
    assert not led.complete(10)
    assert led.missing(10) == {'/auv0/odom': [7]}
    assert led.describe_missing(10) == '/auv0/odom lacks 1 of 10 steps (7)'
    led.add('/auv0/odom', 7 * DT)
    assert led.complete() and led.complete(10)
    assert not led.complete(11)                     # one more step expected: incomplete again


def test_steps_of_a_down_vehicle_are_excused():
    led = StepLedger(['/clock', '/auv1/cmd', '/acomms/auv1/state'], DT)
    for k in range(20):
        led.add('/clock', k * DT)
        if not 5 <= k < 12:
            led.add('/auv1/cmd', k * DT)
            led.add('/acomms/auv1/state', k * DT)
    led.expect(20)
    assert not led.complete()
    led.excuse_down(down_steps(json.dumps({'events': [[1, 5, False], [1, 12, True]]})))
    assert led.complete()
    assert down_steps(json.dumps({'events': [[2, 9, False]]})) == {2: [(9, None)]}


def test_describe_missing_ranges_and_limits():
    led = StepLedger([f'/t{i}' for i in range(5)], DT)
    assert 'lacks 100 of 100 steps (0..99)' in led.describe_missing(100)
    assert led.describe_missing(100).endswith('and 2 more topics')


def test_raw_helpers():
    buf = b'\x00\x01\x00\x00' + struct.pack('<iI', 12, 345)
    assert raw_stamp_ns(buf) == 12_000_000_345
    text = 'done: 3000 steps, 150.000 s sim'
    s = b'\x00\x01\x00\x00' + struct.pack('<I', len(text) + 1) + text.encode() + b'\x00'
    assert raw_string(s) == text
    assert parse_done(text) == 3000 and parse_done('running') is None
    assert vehicle_of('/auv12/odom') == 12 and vehicle_of('/acomms/auv3/state') == 3
    assert vehicle_of('/clock') is None
    with pytest.raises(ValueError, match='dt_ns: expected > 0, found 0'):
        StepLedger([], 0)
