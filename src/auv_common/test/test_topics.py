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

"""The topic table: consumers, per-step topics, the graph's nodes, and docs/INTERFACES.md."""

from pathlib import Path

from auv_common.core import topics as T
import pytest

ROOT = Path(__file__).resolve().parents[3]


def test_consumers_of_each_lockstep_topic():
    assert T.consumers('odom', 2) == ['/auv2/lq_controller', '/auv2/formation_planner',
                                      '/target_sim', '/acoustic_channel', '/sim_clock']
    assert T.consumers('odom', 2, lockstep=False) == [
        '/auv2/lq_controller', '/auv2/formation_planner', '/target_sim', '/acoustic_channel']
    assert T.consumers('cmd', 0) == ['/auv0/dynamics_sim', '/sim_clock']
    # each packet goes to the channel alone, each delivery to its receiver alone: O(N)
    assert T.consumers('packet', 1, 30) == ['/acoustic_channel']
    assert T.consumers('delivery', 4, 30) == ['/auv4/formation_planner']
    assert T.consumers('contacts', 4) == ['/auv4/formation_planner']


def test_per_step_and_lockstep_topics():
    per_step = T.per_step_topics(2)
    assert '/clock' in per_step and '/target/odom' in per_step
    assert '/ocean/current' in per_step and per_step.count('/ocean/current') == 1
    assert {'/auv1/odom', '/auv1/cmd', '/auv1/reference', '/auv1/sonar/contacts',
            '/acomms/auv1/state', '/acomms/auv1/delivery'} <= set(per_step)
    assert '/auv0/mode' not in per_step and '/auv0/mode' in T.lockstep_topics(2)
    assert T.expected_nodes(1, ('/recorder',)) == [
        '/auv0/dynamics_sim', '/auv0/lq_controller', '/auv0/formation_planner',
        '/target_sim', '/acoustic_channel', '/recorder']


def test_interfaces_document_shows_the_table():
    doc = (ROOT / 'docs' / 'INTERFACES.md').read_text()
    assert T.markdown_table() in doc, 'regenerate: python -m auv_common.core.topics'


@pytest.mark.parametrize('name, count, consumers, observers, wait, expected', [
    # a graph consumer and the recorder on a per-step topic: both by name
    ('/auv1/cmd', 0, ['/auv1/dynamics_sim'], ['/recorder'], True,
     (2, ('/auv1/dynamics_sim', '/recorder'))),
    # a bare count of readers: the observer on top of it
    ('/clock', 1, [], ['/recorder'], True, (2, ('/recorder',))),
    # not a per-step topic: observers are not waited for
    ('/auv1/mode', 0, ['/auv0/formation_planner'], ['/recorder'], True,
     (1, ('/auv0/formation_planner',))),
    # an observer that is also a consumer counts once
    ('/auv1/odom', 0, ['/recorder'], ['/recorder'], True, (1, ('/recorder',))),
    # a node run on its own (wait_for_consumers false): one reader of any name, no observers
    ('/auv1/cmd', 0, ['/auv1/dynamics_sim'], ['/recorder'], False, (1, ())),
    ('/clock', 2, [], ['/recorder'], False, (2, ())),
    ('/auv1/cmd', 0, [], ['/recorder'], False, (0, ())),
])
def test_readers_to_wait_for(name, count, consumers, observers, wait, expected):
    assert T.readers_to_wait_for(name, count, consumers, observers, wait) == expected
