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
Start-up readiness and late subscribers, with real rclpy and DDS (one process).

* A publisher with named consumers is not ready while only a reader outside the graph
  (a probe, the recorder, ``ros2 topic echo``) is matched: the first message would miss
  the consumer.  It becomes ready once the consumer's subscription is seen and matched;
  a transient-local reader (it cannot match a volatile writer) does not block it.
* ``observers`` (the recorder, the tests' probe): a publisher of a per-step topic is not
  ready until each of them is seen and matched, even with no graph consumer; others are
  not held.
* ``publish_kept``: a subscriber that matches right after a message was published gets
  that message again once the publisher has been quiet for ``LATE_REPUBLISH_S``.
"""

from pathlib import Path
import sys
import time

sys.path.insert(0, str(Path(__file__).resolve().parent))    # importlib mode: helpers
from proc_utils import ros_context, unique_domain_id  # noqa: E402
import pytest  # noqa: E402

pytestmark = pytest.mark.graph


@pytest.fixture
def ctx():
    with ros_context(unique_domain_id()) as c:
        nodes = []
        yield c, nodes
        for n in nodes:
            n.destroy_node()


def _spin_until(c, nodes, cond, timeout=10.0):
    from rclpy.executors import SingleThreadedExecutor
    ex = SingleThreadedExecutor(context=c)
    for n in nodes:
        ex.add_node(n)
    deadline = time.monotonic() + timeout
    try:
        while not cond():
            assert time.monotonic() < deadline, 'condition not met in time'
            ex.spin_once(timeout_sec=0.02)
    finally:
        for n in nodes:
            ex.remove_node(n)


def _graph_node(c, name, ns):
    from auv_common.ros.graph_node import GraphNode
    return GraphNode(name, [], None, namespace=ns, use_sim_time=False, context=c)


def _plain(c, name, ns='/'):
    import rclpy
    return rclpy.create_node(name, namespace=ns, context=c)


def test_foreign_reader_does_not_make_a_publisher_ready(ctx):
    from nav_msgs.msg import Odometry
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from auv_common.ros.graph_node import LOCKSTEP_PUB_QOS, LOCKSTEP_QOS
    c, nodes = ctx
    w = _graph_node(c, 'formation_planner', '/auv0')
    nodes.append(w)
    pub = w.create_publisher(Odometry, 'reference', LOCKSTEP_PUB_QOS)
    w.expect(pub, consumers=['/auv0/lq_controller'])
    probe = _plain(c, 'probe')
    nodes.append(probe)
    probe.create_subscription(Odometry, '/auv0/reference', lambda m: None, LOCKSTEP_QOS)
    latched = QoSProfile(depth=1, durability=DurabilityPolicy.TRANSIENT_LOCAL)
    probe.create_subscription(Odometry, '/auv0/reference', lambda m: None, latched)
    _spin_until(c, nodes, lambda: pub.get_subscription_count() >= 1
                and len(w.get_subscriptions_info_by_topic('/auv0/reference')) >= 2)
    time.sleep(0.3)
    _spin_until(c, nodes, lambda: True)
    missing = w.unmatched()
    # the bare count (1 matched, 1 wanted) would have said ready
    assert pub.get_subscription_count() == 1
    assert missing == ['/auv0/reference (1/2 subscribers; not yet seen: '
                       '/auv0/lq_controller)'], missing
    ctl = _plain(c, 'lq_controller', '/auv0')
    nodes.append(ctl)
    ctl.create_subscription(Odometry, 'reference', lambda m: None, LOCKSTEP_QOS)
    _spin_until(c, nodes, lambda: not w.unmatched())
    assert pub.get_subscription_count() == 2      # probe + controller; the latched one can't


def test_observers_hold_every_per_step_publisher_until_they_are_matched(ctx):
    """``observers`` (the recorder): per-step publishers wait for it, others do not."""
    from nav_msgs.msg import Odometry
    from tf2_msgs.msg import TFMessage
    from auv_common.ros.graph_node import LOCKSTEP_PUB_QOS, LOCKSTEP_QOS
    c, nodes = ctx
    w = _graph_node(c, 'target_sim', '/')
    nodes.append(w)
    w.flat['observers'] = ['/recorder']         # what the params file sets when recording
    target = w.create_publisher(Odometry, '/target/odom', LOCKSTEP_PUB_QOS)
    contacts = w.create_publisher(Odometry, '/auv0/sonar/contacts', LOCKSTEP_PUB_QOS)
    tf = w.create_publisher(TFMessage, '/tf', LOCKSTEP_PUB_QOS)
    w.expect(target)                            # no graph consumer: the observer only
    w.expect(contacts, consumers=['/auv0/formation_planner'])
    w.expect(tf)                                # not per-step: nothing to wait for
    planner = _plain(c, 'formation_planner', '/auv0')
    nodes.append(planner)
    planner.create_subscription(Odometry, '/auv0/sonar/contacts', lambda m: None,
                                LOCKSTEP_QOS)
    other = _plain(c, 'other_tool')             # a reader of another name does not count
    nodes.append(other)
    other.create_subscription(Odometry, '/target/odom', lambda m: None, LOCKSTEP_QOS)
    _spin_until(c, nodes, lambda: target.get_subscription_count() >= 1
                and contacts.get_subscription_count() >= 1)
    time.sleep(0.3)
    _spin_until(c, nodes, lambda: True)
    assert w.unmatched() == [
        '/target/odom (1/2 subscribers; not yet seen: /recorder)',
        '/auv0/sonar/contacts (1/2 subscribers; not yet seen: /recorder)'], w.unmatched()
    rec = _plain(c, 'recorder')
    nodes.append(rec)
    for topic in ('/target/odom', '/auv0/sonar/contacts'):
        rec.create_subscription(Odometry, topic, lambda m: None, LOCKSTEP_QOS)
    _spin_until(c, nodes, lambda: not w.unmatched())
    assert target.get_subscription_count() == 2 and contacts.get_subscription_count() == 2
    assert tf.get_subscription_count() == 0     # /tf never waited for anyone


def test_subscriber_matched_just_after_a_publish_gets_it_again(ctx):
    from std_msgs.msg import String
    from auv_common.ros.graph_node import LATE_REPUBLISH_S, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS
    c, nodes = ctx
    w = _graph_node(c, 'writer', '/auv0')
    nodes.append(w)
    pub = w.create_publisher(String, 'out', LOCKSTEP_PUB_QOS)
    slot = w.republish_to_late(pub)
    w.publish_kept(slot, String(data='step 0'))     # nobody matched yet: the message is lost
    got = []
    late = _plain(c, 'late', '/auv0')
    nodes.append(late)
    late.create_subscription(String, 'out', lambda m: got.append(m.data), LOCKSTEP_QOS)
    t0 = time.monotonic()
    _spin_until(c, nodes, lambda: got, timeout=5.0 + LATE_REPUBLISH_S)
    assert got == ['step 0']
    assert time.monotonic() - t0 >= LATE_REPUBLISH_S * 0.9


def test_local_bus_hands_inputs_over_in_process_and_keeps_dds_for_the_rest(ctx):
    """In a container the planner's reference reaches the controller without a DDS reader."""
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from auv_common.core.codecs import encode_clock
    from auv_common.ros.graph_node import LATCHED_QOS, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS
    from auv_common.ros.local_bus import close_bus, LocalSubscription, open_bus
    c, nodes = ctx
    bus = open_bus(['/auv0/formation_planner', '/auv0/lq_controller'])
    try:
        planner = _graph_node(c, 'formation_planner', '/auv0')
        ctl = _graph_node(c, 'lq_controller', '/auv0')
        nodes += [planner, ctl]
        pub = planner.create_publisher(Odometry, 'reference', LOCKSTEP_PUB_QOS)
        planner.expect(pub, consumers=['/auv0/lq_controller'])
        got, dds_got = [], []
        sub = ctl.subscribe_input(Odometry, 'reference', got.append)
        ctl.expect(sub, 1)
        # not local: a latched input, and /clock (its producer is in no node of this process)
        latched = ctl.subscribe_input(Odometry, 'reference', lambda m: None, LATCHED_QOS)
        clock = ctl.subscribe_input(Clock, '/clock', lambda m: None)
        assert isinstance(sub, LocalSubscription)
        assert not isinstance(latched, LocalSubscription)
        assert not isinstance(clock, LocalSubscription)
        probe = _plain(c, 'probe')
        nodes.append(probe)
        probe.create_subscription(Odometry, '/auv0/reference', dds_got.append, LOCKSTEP_QOS,
                                  raw=True)
        # the controller's only DDS reader of the topic is the latched one
        _spin_until(c, nodes, lambda: len(
            planner.get_subscriptions_info_by_topic('/auv0/reference')) >= 2)
        readers = {(i.node_name, i.qos_profile.durability.name) for i in
                   planner.get_subscriptions_info_by_topic('/auv0/reference')}
        assert readers == {('lq_controller', 'TRANSIENT_LOCAL'), ('probe', 'VOLATILE')}
        assert sub.get_publisher_count() == 1 and ctl.unmatched() == []
        # ready with the probe matched: the in-process reader counts as the consumer's
        _spin_until(c, nodes, lambda: pub.get_subscription_count() >= 1)
        assert planner.unmatched() == []
        data = encode_clock(50_000_000)     # any bytes: the bus does not look inside
        from rclpy.executors import SingleThreadedExecutor
        ex = SingleThreadedExecutor(context=c)
        for n in nodes:
            ex.add_node(n)
        try:
            for _ in range(3):
                pub.publish(data)
            assert got == []                # queued: delivered by a task of the executor
            deadline = time.monotonic() + 10.0
            while not (len(got) == 3 and len(dds_got) == 3):
                assert time.monotonic() < deadline, (len(got), len(dds_got))
                ex.spin_once(timeout_sec=0.02)
            assert got == [data] * 3 and dds_got == [data] * 3
            assert bus.delivered == 3
            ctl.halted = True               # a halted node takes nothing more
            pub.publish(data)
            while not (len(dds_got) == 4 and bus.delivered == 4):
                assert time.monotonic() < deadline, (bus.delivered, len(dds_got))
                ex.spin_once(timeout_sec=0.02)
            assert len(got) == 3
        finally:
            for n in nodes:
                ex.remove_node(n)
    finally:
        close_bus()


def test_local_bus_off_and_trusted_tools_keep_dds(ctx, monkeypatch):
    from nav_msgs.msg import Odometry
    from auv_common.ros.local_bus import close_bus, current_bus, open_bus
    from auv_common.ros.gid import GidSubscription
    c, nodes = ctx
    monkeypatch.setenv('AUV_LOCAL_DELIVERY', '0')
    assert open_bus(['/auv0/formation_planner', '/auv0/lq_controller']) is None
    assert current_bus() is None
    monkeypatch.delenv('AUV_LOCAL_DELIVERY')
    open_bus(['/auv0/formation_planner', '/auv0/lq_controller'])
    try:
        planner = _graph_node(c, 'formation_planner', '/auv0')
        nodes.append(planner)
        # the planner reading its own topic back: DDS (who else writes it must show)
        own = planner.subscribe_input(Odometry, 'reference', lambda m: None)
        assert isinstance(own, GidSubscription)
    finally:
        close_bus()
