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

"""Who may publish a node's inputs (auv_common.core.trust, topics.producers): pure."""

from auv_common.core import topics as T
from auv_common.core.trust import (DUPLICATE, FOREIGN, PENDING, PublisherCheck, TRUSTED,
                                   UNKNOWN_TIMEOUT_S)
import pytest

G1, G2, G3 = bytes(range(16)), bytes(range(1, 17)), bytes(range(2, 18))


@pytest.mark.parametrize('name, per_step', [
    ('/auv3/odom', True), ('/auv12/cmd', True), ('/target/odom', True), ('/clock', True),
    ('/ocean/current', True), ('/acomms/auv0/state', True), ('/acomms/auv2/delivery', True),
    ('/auv3/mode', False), ('/tf', False), ('/sim/ready', False), ('/auv03/odom', False),
    ('/auvx/odom', False), ('/other', False)])
def test_per_step_topics_by_name(name, per_step):
    assert T.is_per_step(name) is per_step
    assert (name in T.per_step_topics(13)) is per_step      # the recorder's list agrees


def test_producers_from_the_topic_table():
    assert T.producers('/auv3/cmd') == ('/auv3/lq_controller',)
    assert T.producers('/auv0/odom') == ('/auv0/dynamics_sim',)
    assert T.producers('/acomms/auv2/state') == ('/auv2/formation_planner',)
    assert T.producers('/clock') == ('/sim_clock',)
    assert T.producers('/auv12/sonar/contacts') == ('/target_sim',)
    for name in ('/diagnostics', '/sim/ready', '/auv03/cmd', '/auvx/cmd', '/nothing'):
        assert T.producers(name) == (), name
    assert '/sim_clock' in T.SINGLETON_PRODUCERS


def test_expected_producer_is_trusted_and_takes_the_fast_path():
    c = PublisherCheck('/auv0/cmd', ['/auv0/lq_controller'])
    assert not c.deliver(G1)
    v = c.decide(G1, '/auv0/lq_controller', 0.0)
    assert v.kind == TRUSTED and v.name == '/auv0/lq_controller'
    assert c.deliver(G1)


def test_other_node_is_foreign_for_good():
    c = PublisherCheck('/auv0/cmd', ['/auv0/lq_controller'])
    v = c.decide(G1, '/intruder', 0.0)
    assert v.kind == FOREIGN and not c.deliver(G1)
    assert v.text.startswith('/auv0/cmd: foreign publisher: node /intruder (gid 00.01.02')
    assert v.text.endswith('expected /auv0/lq_controller')
    # the name cannot be changed afterwards: the verdict stays
    assert c.decide(G1, '/auv0/lq_controller', 1.0).kind == FOREIGN


def test_trusted_names_are_accepted_and_named_in_the_message():
    c = PublisherCheck('/auv1/odom', ['/auv1/dynamics_sim'], trusted=['/player', ''])
    assert c.decide(G1, '/player', 0.0).kind == TRUSTED
    v = c.decide(G2, '/fuzzer', 0.0)
    assert v.kind == FOREIGN and 'expected /auv1/dynamics_sim (or trusted /player)' in v.text


def test_nameless_gid_is_pending_then_foreign_after_the_timeout():
    c = PublisherCheck('/auv0/cmd', ['/auv0/lq_controller'], unknown_timeout=2.0)
    assert c.decide(G1, None, 10.0).kind == PENDING
    assert c.decide(G1, None, 11.9).kind == PENDING
    v = c.decide(G1, None, 12.0)
    assert v.kind == FOREIGN and 'of no known ROS node after 2 s' in v.text
    # a pending GID named in time is decided on its name
    assert c.decide(G2, None, 20.0).kind == PENDING
    assert c.decide(G2, '/auv0/lq_controller', 21.0).kind == TRUSTED
    assert UNKNOWN_TIMEOUT_S > 0


def test_restarted_producer_takes_over_and_the_old_gid_is_a_duplicate():
    c = PublisherCheck('/auv1/cmd', ['/auv1/lq_controller'])
    assert c.decide(G1, '/auv1/lq_controller', 0.0).kind == TRUSTED
    assert c.decide(G2, '/auv1/lq_controller', 5.0).kind == TRUSTED   # the restarted one
    assert c.deliver(G2) and not c.deliver(G1)
    v = c.decide(G1, '/auv1/lq_controller', 6.0)                      # the old one again
    assert v.kind == DUPLICATE and 'two live publishers named /auv1/lq_controller' in v.text
    assert c.decide(G3, '/auv1/lq_controller', 7.0).kind == TRUSTED   # a further restart


def test_second_clock_is_a_duplicate_at_once():
    c = PublisherCheck('/clock', ['/sim_clock'], restartable=False)
    assert c.decide(G1, '/sim_clock', 0.0).kind == TRUSTED
    v = c.decide(G2, '/sim_clock', 0.1)
    assert v.kind == DUPLICATE and 'a second publisher named /sim_clock' in v.text
    assert c.deliver(G1) and not c.deliver(G2)


def test_halt_delivers_nothing():
    c = PublisherCheck('/clock', ['/sim_clock'], restartable=False)
    c.decide(G1, '/sim_clock', 0.0)
    c.halt()
    assert not c.deliver(G1)
