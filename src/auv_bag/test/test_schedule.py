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

"""The player's timeline (auv_bag.schedule), without DDS: what is published when."""

from types import SimpleNamespace as NS

from auv_bag import schedule
from auv_bag.schedule import Send, Tick

MS = 1_000_000
T0 = 1_000_000_000_000


def msgs(*offsets_ms, topic='/a'):
    return [NS(topic=topic, log_time_ns=T0 + int(o * MS), data=b'') for o in offsets_ms]


def test_paced_messages_at_their_spacing_divided_by_the_rate():
    events = list(schedule.paced(msgs(0, 50, 100, 400), T0, rate=2.0))
    assert [e.due_ns for e in events] == [0, 25 * MS, 50 * MS, 200 * MS]
    assert all(isinstance(e, Send) for e in events)


def test_paced_from_an_offset_starts_at_zero():
    events = list(schedule.paced(msgs(250, 300), T0 + 250 * MS, rate=1.0))
    assert [e.due_ns for e in events] == [0, 50 * MS]


def test_paced_clock_ticks_every_period_of_wall_time_with_the_bag_time_then():
    events = list(schedule.paced(msgs(0, 100), T0, rate=2.0, clock_period_ns=20 * MS))
    ticks = [e for e in events if isinstance(e, Tick)]
    # wall 0, 20, 40 ms (message 2 due at 50 ms): bag time = start + wall * rate
    assert ticks == [Tick(0, T0), Tick(20 * MS, T0 + 40 * MS), Tick(40 * MS, T0 + 80 * MS)]
    assert [type(e).__name__ for e in events] == ['Tick', 'Send', 'Tick', 'Tick', 'Send']
    dues = [e.due_ns for e in events]
    assert dues == sorted(dues)


def test_burst_ticks_per_clock_period_of_bag_time():
    events = list(schedule.burst(msgs(0, 3, 9, 10, 25), clock_period_ns=10 * MS))
    assert [(type(e).__name__, e.due_ns) for e in events][:2] == [('Tick', 0), ('Send', 0)]
    assert [e.bag_ns - T0 for e in events if isinstance(e, Tick)] == [0, 10 * MS, 25 * MS]
    assert sum(isinstance(e, Send) for e in events) == 5
    assert list(schedule.burst(msgs(0, 1))) == [Send(0, m) for m in msgs(0, 1)]


def test_timeline_chooses_burst_or_paced():
    m = msgs(0, 100)
    assert [e.due_ns for e in schedule.timeline(m, T0, 4.0, fast=False)] == [0, 25 * MS]
    assert [e.due_ns for e in schedule.timeline(m, T0, 4.0, fast=True)] == [0, 0]


def test_a_tick_a_period_late_is_superseded():
    assert schedule.superseded(Tick(20 * MS, 0), now_ns=45 * MS, clock_period_ns=20 * MS)
    assert not schedule.superseded(Tick(20 * MS, 0), now_ns=39 * MS, clock_period_ns=20 * MS)
    assert not schedule.superseded(Send(0, None), now_ns=10**12, clock_period_ns=20 * MS)
    assert not schedule.superseded(Tick(0, 0), now_ns=10**12, clock_period_ns=None)


def test_last_per_topic_before_a_start():
    stream = msgs(0, 10, topic='/mode') + msgs(5, topic='/other') + msgs(20, topic='/mode')
    stream.sort(key=lambda m: m.log_time_ns)
    last = schedule.last_per_topic(stream)
    assert {t: m.log_time_ns - T0 for t, m in last.items()} == {'/mode': 20 * MS,
                                                                '/other': 5 * MS}
