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

"""The lockstep core without DDS: screening, the step inbox, the live set, the barrier."""

import json
import math
from types import SimpleNamespace

from auv_common.core import codecs as C
from auv_common.core import lockstep as L
from auv_common.core.barrier import Barrier
import numpy as np
import pytest

DT_NS = 50_000_000


def _cmd(k, thrust=1.0, rudder=0.1, frame=''):
    return C.CmdCodec(frame).encode(k * DT_NS, thrust, rudder)


# ---- screening ------------------------------------------------------------------------------

def test_bad_numbers_names_the_first_defect():
    assert L.bad_numbers([1.0, (2.0, 3)]) is None
    assert L.bad_numbers([1.0, (math.nan,)]) == 'nan'
    assert L.bad_numbers([[-math.inf]]) == 'inf'
    assert L.bad_numbers((0.0, 1e12)) == 'huge'
    assert L.bad_numbers([]) is None


@pytest.mark.parametrize('value, reason', [
    ((1.0, None, 'x', 2.0), None),                  # strings and None are skipped
    ((1.0, None, math.nan), 'nan'),                 # a mixed sequence: one at a time
    ((math.inf, math.nan), 'nan'),                  # a flat run names nan first
    ((math.inf, 2e7), 'inf'), ((-2e7, 1.0), 'huge'),
    (np.array([1.0, np.inf]), 'inf'), (np.array([[np.nan]]), 'nan'),
    (np.array([1, 2 ** 40]), 'huge'), (np.array([True, False]), None),
    (np.array(['a', 'b']), None), (np.array([1.0, 1e8], dtype=np.float32), 'huge'),
    ([np.zeros(3), (3.0, -1e8)], 'huge'), ((True, 2), None), ((1.0, [math.inf, 2.0]), 'inf'),
    (SimpleNamespace(a=1.0, b=SimpleNamespace(c=(0.0, math.nan))), 'nan'),
])
def test_bad_numbers_wherever_the_numbers_are(value, reason):
    assert L.bad_numbers(value) == reason


def test_frame_id_of_serialized_messages():
    odom = C.OdomCodec('map', 'auv0/base_link').encode_state(5, [1, 0, 0, 2, 3, 0.5])
    assert L.raw_frame_id(odom) == 'map'
    assert L.raw_frame_id(C.CmdCodec().encode(0, 1.0, 0.1)) == ''
    assert L.raw_frame_id(C.PoseArrayCodec('auv2/base_link').encode(0, [])) == 'auv2/base_link'


@pytest.mark.parametrize('buf, k_min, k_max, frame, expect', [
    (_cmd(7), 0, 100, '', (7, (1.0, 0.1), None)),
    (_cmd(7), 8, 100, '', (None, None, 'past')),
    (_cmd(700), 0, 100, '', (None, None, 'future')),
    (_cmd(7, frame='x'), 0, 100, '', (7, L.REJECTED, 'frame')),
    (_cmd(7, thrust=math.nan), 0, 100, '', (7, L.REJECTED, 'nan')),
    (_cmd(7, rudder=1e9), 0, 100, '', (7, L.REJECTED, 'huge')),
    (b'\x00\x01', 0, 100, '', (None, None, 'malformed')),
])
def test_screen_message(buf, k_min, k_max, frame, expect):
    r = L.screen_message(buf, C.raw_cmd, DT_NS, k_min, k_max, frame)
    assert (r.k, r.value, r.reason) == expect


def test_screen_counts_a_decoder_rejection_by_its_reason():
    def decode(buf):
        raise L.RejectInput('bad_cov')
    r = L.screen_message(_cmd(3), decode, DT_NS, 0, 10)
    assert (r.k, r.value, r.reason) == (3, L.REJECTED, 'bad_cov')


# ---- the inbox ------------------------------------------------------------------------------

def test_inbox_holds_the_last_good_value_and_waits_without_one():
    box = L.StepInbox()
    box.add('odom')
    box.put('odom', 0, L.REJECTED)
    assert box.has('odom', 0) and not box.usable('odom', 0)     # nothing good to hold yet
    box.put('odom', 0, 'x0')                                     # the good one replaces it
    box.put('odom', 0, L.REJECTED)                               # ... and is never replaced
    assert box.take('odom', 0) == 'x0'
    box.put('odom', 1, L.REJECTED)
    assert box.usable('odom', 1) and box.take('odom', 1) == 'x0' and box.held == 1
    assert box.good('odom') == 'x0' and box.buffered() == 0


def test_inbox_substitute_and_initial_values():
    box = L.StepInbox()
    box.add('contacts', 'substitute', substitute=[])
    box.add('cmd', initial=(0.0, 0.0))
    box.put('contacts', 4, L.REJECTED)
    box.put('cmd', 4, L.REJECTED)
    assert box.ready(4, ['contacts', 'cmd'])
    assert box.take('contacts', 4) == [] and box.take('cmd', 4) == (0.0, 0.0)
    assert box.held == 1                                         # substitutes are not held
    assert box.missing(5, ['contacts', 'cmd']) == ['contacts', 'cmd']
    with pytest.raises(ValueError, match='on_reject expected hold or substitute'):
        box.add('x', 'ignore')


def test_inbox_steps_and_discard():
    box = L.StepInbox()
    box.add('p')
    for k in (3, 1, 2):
        box.put('p', k, k)
    assert box.steps('p') == [1, 2, 3]
    box.discard_before('p', 3)
    assert box.steps('p') == [3]
    box.discard('p', 3)
    box.discard('p', 3)
    assert box.buffered('p') == 0


# ---- the live set ---------------------------------------------------------------------------

def test_alive_history():
    text = json.dumps({'step': 9, 'alive': [1, 2],
                       'events': [[0, 400, False], [0, 596, True], [2, 700, False]]})
    h = L.parse_alive(text)
    assert L.alive_at(h, 0, 399) and not L.alive_at(h, 0, 400)
    assert not L.alive_at(h, 0, 595) and L.alive_at(h, 0, 596)
    assert L.alive_at(h, 1, 10 ** 6)
    assert L.alive_at(h, 2, 699) and not L.alive_at(h, 2, 700)


# ---- the sim clock's barrier (wall time passed in) ------------------------------------------

def _step(b, k, now, vehicles):
    b.published(k, now)
    for i in vehicles:
        b.on_odom(i, k)
        assert b.on_cmd(i, k, now) == []
    return b.complete()


def test_barrier_completes_when_every_vehicle_answered():
    b = Barrier(3, vehicle_timeout=3.0, barrier_timeout=10.0, dt=0.05)
    b.published(0, 0.0)
    b.on_cmd(0, 0, 0.1)
    b.on_cmd(1, 0, 0.1)
    assert not b.complete()
    b.on_cmd(2, 0, 0.2)
    assert b.complete()
    b.finish_step()
    assert b.pending == {}


def test_barrier_declares_a_silent_vehicle_down_then_lets_it_rejoin():
    b = Barrier(3, vehicle_timeout=3.0, barrier_timeout=10.0, dt=0.05)
    for k in range(5):
        assert _step(b, k, float(k), range(3))
        b.finish_step()
    b.published(5, 5.0)
    for i in (0, 2):                    # vehicle 1's dynamics died: no odometry, no command
        b.on_odom(i, 5)
        b.on_cmd(i, 5, 5.1)
    assert not b.complete() and b.check(7.0) == []           # 2 s: still waiting
    (down,) = b.check(8.5)                                    # 3.5 s: declared down
    assert (down.kind, down.i, down.alive, down.k) == ('alive', 1, False, 5)
    assert b.complete() and b.alive == {0, 2}
    assert json.loads(json.dumps(b.alive_doc()))['events'] == [[1, 5, False]]
    b.finish_step()
    # a restarted vehicle 1 catches up on the steps it missed; the others wait for it
    b.published(9, 9.0)
    for i in (0, 2):
        b.on_cmd(i, 9, 9.0)
    (note,) = b.on_cmd(1, 6, 9.1)
    assert note.kind == 'note' and 'back at step 6' in note.text and not b.complete()
    assert b.on_cmd(1, 8, 9.2) == [] and not b.complete()
    (back,) = b.on_cmd(1, 9, 9.3)
    assert (back.kind, back.i, back.alive, back.k) == ('alive', 1, True, 9)
    assert b.complete() and b.alive == {0, 1, 2}
    assert b.down_from(1) == 5 and b.cmd_window(1) == 9


def test_barrier_down_by_command_when_every_odometry_arrived():
    b = Barrier(2, vehicle_timeout=1.0, barrier_timeout=10.0)
    b.published(0, 0.0)
    for i in (0, 1):
        b.on_odom(i, 0)
    b.on_cmd(0, 0, 0.0)                 # vehicle 1's controller is silent
    (down,) = b.check(1.5)
    assert down.i == 1 and not down.alive


def test_barrier_fails_when_nobody_answers():
    b = Barrier(2, vehicle_timeout=1.0, barrier_timeout=4.0, dt=0.1)
    b.published(12, 0.0)
    assert b.check(2.0) == []           # nobody answered: nobody is declared down
    (fail,) = b.check(4.5)
    assert fail.kind == 'fail'
    assert fail.text == ('barrier timeout: step 12 (t = 1.200 s) waited 4.5 s for '
                         '/auv0/cmd, /auv1/cmd stamped 1.200 s')


def test_barrier_catching_up_vehicle_that_stops_stays_down():
    b = Barrier(2, vehicle_timeout=1.0, barrier_timeout=10.0)
    b.published(0, 0.0)
    b.on_odom(0, 0)
    b.on_cmd(0, 0, 0.0)
    (down,) = b.check(1.5)               # vehicle 1 down from step 0
    assert down.i == 1 and b.complete()
    b.finish_step()
    b.published(5, 2.0)
    b.on_cmd(0, 5, 2.0)
    b.on_cmd(1, 2, 2.1)                  # back, catching up ...
    assert not b.complete()
    (note,) = b.check(3.5)               # ... then silent again for > vehicle_timeout
    assert 'stopped catching up' in note.text and b.complete()


def test_inbox_inputs_of_different_steps():
    box = L.StepInbox()
    box.add('odom')
    box.add('packet1', 'substitute')
    box.put('odom', 5, 'x5')
    box.put('packet1', 4, 'p4')
    assert box.ready_at([('odom', 5), ('packet1', 4)])
    assert not box.ready(5, ['odom', 'packet1'])      # the packet of step 5 is not there
