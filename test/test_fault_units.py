"""Unit tests of the bad-input and live-set helpers of base_node (no node processes)."""

import json
import math

from auv_dynamics_sim import base_node as B
from auv_dynamics_sim import conversions as C


def test_bad_numbers_names_the_first_defect():
    assert B.bad_numbers([1.0, (2.0, 3)]) is None
    assert B.bad_numbers([1.0, (math.nan,)]) == 'nan'
    assert B.bad_numbers([[-math.inf]]) == 'inf'
    assert B.bad_numbers((0.0, 1e12)) == 'huge'
    assert B.bad_numbers([]) is None


def test_frame_id_of_serialized_messages():
    odom = C.OdomCodec('map', 'auv0/base_link').encode_state(5, [1, 0, 0, 2, 3, 0.5])
    assert B.raw_frame_id(odom) == 'map'
    assert B.raw_frame_id(C.CmdCodec().encode(0, 1.0, 0.1)) == ''
    assert B.raw_frame_id(C.PoseArrayCodec('auv2/base_link').encode(0, [])) == 'auv2/base_link'


def test_alive_history():
    text = json.dumps({'step': 9, 'alive': [1, 2],
                       'events': [[0, 400, False], [0, 596, True], [2, 700, False]]})
    h = B.parse_alive(text)
    assert B.alive_at(h, 0, 399) and not B.alive_at(h, 0, 400)
    assert not B.alive_at(h, 0, 595) and B.alive_at(h, 0, 596)
    assert B.alive_at(h, 1, 10 ** 6)
    assert B.alive_at(h, 2, 699) and not B.alive_at(h, 2, 700)
