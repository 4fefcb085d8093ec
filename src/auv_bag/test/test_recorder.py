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
The recorder node as a real process on real DDS, checked against independent bag readers.

A publisher node in the test process (own rclpy Context on the test's own domain) publishes
known Odometry, JointState, PoseArray, a transient-local String, Clock and DiagnosticArray
messages; the recorder process records them; the bag is read back with ``mcap_ros2`` (decoding
from the schema stored in the file), with ``rosbags`` (reading the folder as rosbag2) and with
our BagReader, and compared field by field with what was published.
"""

import os
import signal
import threading
import time
import types

from auv_common.testing.proc import (ros_context, ros_env, stop_process, to_plain,
                                     unique_domain_id, wait_for_output, wait_until,
                                     ws_executable)
import pytest
import yaml


pytestmark = pytest.mark.graph

N = 200                      # messages per stream in the round trip
RELIABLE = {'depth': 50}


class Graph(types.SimpleNamespace):
    """What a test gets: its domain, env, in-process node and the process manager."""

    def recorder(self, output, *params, name='recorder'):
        cmd = [ws_executable('auv_bag', 'record'), '--ros-args', '-p', f'output:={output}']
        for p in params:
            cmd += ['-p', p]
        proc = self.pm.start(cmd, self.env, name=name)
        wait_for_output(proc, 'recorder: recording to', timeout=20)
        return proc

    def publisher(self, msg_type, topic, latched=False, depth=50):
        from rclpy.qos import DurabilityPolicy, QoSProfile, ReliabilityPolicy
        qos = QoSProfile(depth=1 if latched else depth, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL if latched
                         else DurabilityPolicy.VOLATILE)
        pub = self.node.create_publisher(msg_type, topic, qos)
        self.pubs.append(pub)
        return pub

    def wait_matched(self, pubs=None, timeout=20.0):
        pubs = pubs or self.pubs
        wait_until(lambda: all(p.get_subscription_count() >= 1 for p in pubs), timeout,
                   what=f'recorder subscribed to {[p.topic_name for p in pubs]}')


@pytest.fixture
def graph(tmp_path, process_manager):  # noqa: F811 - the fixture imported above
    import rclpy
    domain = unique_domain_id()
    with ros_context(domain) as ctx:
        node = rclpy.create_node('test_publisher', context=ctx)
        try:
            yield Graph(domain=domain, env=ros_env(domain), ctx=ctx, node=node,
                        pm=process_manager, tmp=tmp_path, pubs=[],
                        ns=f'/rt{domain}_{os.getpid()}')
        finally:
            node.destroy_node()


def _messages(k, ns):
    from builtin_interfaces.msg import Time
    from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
    from geometry_msgs.msg import Pose, PoseArray
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    stamp = Time(sec=k // 10, nanosec=(k % 10) * 100_000_000)
    odom = Odometry()
    odom.header.stamp, odom.header.frame_id, odom.child_frame_id = stamp, 'map', 'auv0/base_link'
    odom.pose.pose.position.x, odom.pose.pose.position.y = 0.5 * k, -1.25 * k
    odom.pose.pose.orientation.z, odom.pose.pose.orientation.w = 0.28, 0.96
    odom.twist.twist.linear.x, odom.twist.twist.angular.z = 2.4845, 1e-3 * k
    odom.pose.covariance[35] = 1e-6 * k
    cmd = JointState(name=['propeller', 'rudder'], position=[0.0, -0.26 + 1e-3 * k],
                     velocity=[], effort=[10.0 + k / 7, 0.0])
    cmd.header.stamp = stamp
    pose = Pose()
    pose.position.x = 100.0 - k
    contacts = PoseArray(poses=[pose] * (k % 3))
    contacts.header.stamp, contacts.header.frame_id = stamp, 'auv0/base_link'
    diag = DiagnosticArray(status=[DiagnosticStatus(
        level=DiagnosticStatus.WARN if k % 2 else DiagnosticStatus.OK, name='acomms',
        message=f'step {k}', values=[KeyValue(key='lost', value=str(k % 5))])])
    diag.header.stamp = stamp
    return {f'{ns}/odom': odom, f'{ns}/cmd': cmd, f'{ns}/sonar/contacts': contacts,
            '/clock': Clock(clock=stamp), '/diagnostics': diag}


def _read_all_three(bag_dir):
    """Per topic: messages as plain dicts from mcap_ros2, rosbags and BagReader."""
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore

    from auv_bag.reader import BagReader
    mcap_path = next(bag_dir.glob('*.mcap'))
    by_mcap, by_rosbags, by_ours = {}, {}, {}
    with open(mcap_path, 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            by_mcap.setdefault(channel.topic, []).append(to_plain(msg))
    store = get_typestore(Stores.EMPTY)          # only the definitions stored in the bag
    with Reader(bag_dir) as reader:
        for conn in reader.connections:
            store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        for conn, _, data in reader.messages():
            by_rosbags.setdefault(conn.topic, []).append(
                to_plain(store.deserialize_cdr(data, conn.msgtype)))
    for topic, _, _, msg in BagReader(bag_dir).messages():
        by_ours.setdefault(topic, []).append(msg)
    return by_mcap, by_rosbags, by_ours


def test_round_trip_is_lossless_and_readable_by_mcap_ros2_and_rosbags(graph):
    from std_msgs.msg import String
    ns = graph.ns
    samples = _messages(0, ns)
    pubs = {topic: graph.publisher(type(msg), topic) for topic, msg in samples.items()}
    mode = graph.publisher(String, f'{ns}/mode', latched=True)
    mode.publish(String(data='search'))              # before the recorder exists: latched
    config = graph.tmp / 'scenario1.yaml'
    config.write_text('time: {dt: 0.1, n_steps: 200}\n')
    out = graph.tmp / 'run'
    rec = graph.recorder(out, f'topic_regex:=^(/clock|/diagnostics|{ns}/.*)$',
                         f"config_files:=['{config}']", 'seed:=42', 'compression:=zstd',
                         'compression_preset:=fastest')
    graph.wait_matched()
    sent = {topic: [] for topic in list(samples) + [f'{ns}/mode']}
    sent[f'{ns}/mode'].append(String(data='search'))
    t0 = time.perf_counter()
    for k in range(N):
        for topic, msg in _messages(k, ns).items():
            pubs[topic].publish(msg)
            sent[topic].append(msg)
        if k == N // 2:
            mode.publish(String(data='track'))
            sent[f'{ns}/mode'].append(String(data='track'))
        if k % 10 == 9:
            time.sleep(0.002)                        # ~lockstep pace, 10 steps per burst
    rate = N * len(samples) / (time.perf_counter() - t0)
    time.sleep(0.3)
    assert stop_process(rec) == 0, rec.describe()
    assert f'wrote {N * len(samples) + 2} messages on 6 topics' in rec.stdout_text(), \
        rec.describe()
    assert 'Traceback' not in rec.stderr_text()
    print(f'published {rate:.0f} msgs/s; bag {(out / "run_0.mcap").stat().st_size} bytes')

    by_mcap, by_rosbags, by_ours = _read_all_three(out)
    expected = {t: [to_plain(m) for m in msgs] for t, msgs in sent.items()}
    assert {t: len(v) for t, v in by_ours.items()} == {t: len(v) for t, v in sent.items()}
    assert by_ours == sent                           # rclpy messages, field by field (==)
    assert by_mcap == expected
    assert by_rosbags == expected

    info = yaml.safe_load((out / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert {'version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
            'topics_with_message_count', 'compression_format', 'compression_mode',
            'relative_file_paths', 'files', 'custom_data', 'ros_distro'} <= set(info)
    assert (info['version'], info['storage_identifier'], info['ros_distro']) == (
        9, 'mcap', 'jazzy')
    assert info['relative_file_paths'] == ['run_0.mcap']
    assert info['custom_data']['auv_bringup.seed'] == '42'
    topics = {e['topic_metadata']['name']: e for e in info['topics_with_message_count']}
    assert topics[f'{ns}/mode']['topic_metadata']['offered_qos_profiles'][0]['durability'] \
        == 'transient_local'
    assert topics[f'{ns}/odom']['topic_metadata']['offered_qos_profiles'][0]['reliability'] \
        == 'reliable'
    assert topics[f'{ns}/odom']['topic_metadata']['type_description_hash'].startswith('RIHS01_')

    from mcap.reader import make_reader
    from auv_bag.qos import parse_qos_profiles
    from auv_bag.reader import BagReader
    with open(out / 'run_0.mcap', 'rb') as f:
        reader = make_reader(f)
        assert reader.get_header().profile == 'ros2'
        summary = reader.get_summary()
        assert {c.compression for c in summary.chunk_indexes} == {'zstd'}
        for channel in summary.channels.values():
            schema = summary.schemas[channel.schema_id]
            assert channel.message_encoding == 'cdr' and schema.encoding == 'ros2msg'
            assert schema.name == topics[channel.topic]['topic_metadata']['type']
            assert parse_qos_profiles(channel.metadata['offered_qos_profiles'])
    bag = BagReader(out)
    assert bag.topics()['/clock'].type == 'rosgraph_msgs/msg/Clock'
    run = bag.metadata()['auv_bringup.run']
    assert run['seed'] == '42' and run['project_version']
    assert [(a.name, a.data) for a in bag.attachments()] == [('scenario1.yaml',
                                                             config.read_bytes())]
    # log_time is the reception time, publish_time the DDS source timestamp (both wall clock
    # here, as rosbag2 stamps them), not the header stamp
    raw = list(bag.raw_messages([f'{ns}/odom']))
    sent_ns = [m.publish_time_ns for m in raw]
    assert sent_ns == sorted(sent_ns) and sent_ns[0] != 0
    assert all(0 <= m.log_time_ns - m.publish_time_ns < 10e9 for m in raw)
    assert abs(raw[0].log_time_ns - time.time_ns()) < 120e9


def _stream(graph, topic, stop_event, counter):
    """Publish Odometry with pose.x = 0, 1, 2, ... at about 1 kHz until stopped."""
    from nav_msgs.msg import Odometry
    pub = graph.publisher(Odometry, topic)
    graph.wait_matched([pub])

    def run():
        msg = Odometry()
        while not stop_event.is_set():
            msg.pose.pose.position.x = float(counter[0])
            pub.publish(msg)
            counter[0] += 1
            time.sleep(0.001)

    thread = threading.Thread(target=run, daemon=True)
    thread.start()
    return thread


def _xs(reader, topic):
    return [m.message.pose.pose.position.x for m in reader.messages([topic])]


@pytest.mark.parametrize('sig', [signal.SIGTERM, signal.SIGINT, signal.SIGHUP],
                         ids=['SIGTERM', 'SIGINT', 'SIGHUP'])
def test_signal_midway_through_a_stream_leaves_a_valid_bag(graph, sig):
    from auv_bag.reader import BagReader
    topic = f'{graph.ns}/odom'
    out = graph.tmp / 'bag'
    rec = graph.recorder(out, f'topics:=["{topic}"]')
    stop_event, counter = threading.Event(), [0]
    thread = _stream(graph, topic, stop_event, counter)
    try:
        wait_until(lambda: counter[0] > 300, 20, what='300 messages published')
        os.kill(rec.pid, sig)                # to the recorder only; stop_process reaps below
        rec.wait(10)
        assert rec.returncode == 0, rec.describe()
    finally:
        stop_event.set()
        thread.join(5)
    assert f'stopped by {sig.name}' in rec.stdout_text(), rec.describe()
    reader = BagReader(out)                  # complete: no recover needed
    assert list(reader.topics()) == [topic]  # only the listed topic
    xs = _xs(reader, topic)
    assert len(xs) >= 250 and xs == [float(i) for i in range(len(xs))], 'a gap-free prefix'
    assert reader.topics()[topic].count == len(xs)
    from rosbags.rosbag2 import Reader
    with Reader(out) as rb:
        assert rb.message_count == len(xs)


def test_sigkill_leaves_a_truncated_bag_that_is_refused_then_recovered(graph):
    from auv_bag.base import BagError
    from auv_bag.reader import BagReader
    from auv_bag.rewrite import rewrite_bag
    topic = f'{graph.ns}/odom'
    out = graph.tmp / 'bag'
    rec = graph.recorder(out, f'topics:=["{topic}"]', 'flush_period:=0.2',
                         'compression:=lz4')
    stop_event, counter = threading.Event(), [0]
    thread = _stream(graph, topic, stop_event, counter)
    try:
        wait_until(lambda: counter[0] > 600, 20, what='600 messages published')
        rec.send_signal(signal.SIGKILL)
        rec.wait(10)
    finally:
        stop_event.set()
        thread.join(5)
    assert rec.returncode == -signal.SIGKILL
    assert not (out / 'metadata.yaml').exists()
    with pytest.raises(BagError, match=r'no metadata.yaml .*truncated.*recover=True'):
        BagReader(out)
    reader = BagReader(out, recover=True)
    assert reader.recovered and reader.warnings
    xs = _xs(reader, topic)
    # flushed every 0.2 s while ~1000 msgs/s arrive: most of it survives, as a gap-free prefix
    assert len(xs) >= 200 and xs == [float(i) for i in range(len(xs))]
    assert reader.metadata()['auv_bringup.run']['seed'] == '-1'
    fixed = rewrite_bag(out, graph.tmp / 'fixed')
    assert fixed['messages'] == len(xs)
    from rosbags.rosbag2 import Reader
    with Reader(graph.tmp / 'fixed') as rb:
        assert rb.message_count == len(xs)


def test_refuses_to_overwrite_and_reports_bad_parameters(graph):
    busy = graph.tmp / 'busy'
    busy.mkdir()
    (busy / 'keep.txt').write_text('precious')
    exe = ws_executable('auv_bag', 'record')
    cases = {
        'busy': ([f'output:={busy}'], f'{busy}: folder exists and is not empty'),
        'config': ([f'output:={graph.tmp / "new2"}', 'config_files:=["/no/such.yaml"]'],
                   '/no/such.yaml: cannot attach config file'),
    }
    # a bad parameter: the graph nodes' one FATAL line
    fatal = {
        'regex': ([f'output:={graph.tmp / "new"}', 'topic_regex:=(['],
                  "parameter topic_regex: expected a valid regex, found '(['"),
        'type': ([f'output:={graph.tmp / "new3"}', 'seed:=abc'],
                 "parameter seed: expected an integer, found string 'abc'"),
        'preset': ([f'output:={graph.tmp / "new4"}', 'compression_preset:=slowest'],
                   'parameter compression_preset: expected default unless compression is zstd'),
        'choice': ([f'output:={graph.tmp / "new5"}', 'compression:=bz2'],
                   "parameter compression: expected one of 'none', 'zstd', 'lz4', found 'bz2'"),
    }
    procs = {}
    for name, (params, _) in {**cases, **fatal}.items():   # in parallel: they only start, fail
        cmd = [exe, '--ros-args'] + [x for p in params for x in ('-p', p)]
        procs[name] = graph.pm.start(cmd, graph.env, name=name)
    for name, (_, expected) in cases.items():
        proc = procs[name]
        assert proc.wait(30) == 2, proc.describe()
        err = proc.stderr_text()
        assert expected in err and 'Traceback' not in err, proc.describe()
        assert [line for line in err.splitlines() if 'error' in line] == [
            line for line in err.splitlines() if line.startswith('recorder: error: ')]
    for name, (_, expected) in fatal.items():
        proc = procs[name]
        assert proc.wait(30) == 2, proc.describe()
        lines = proc.stderr_text().strip().splitlines()
        assert len(lines) == 1 and lines[0].startswith('FATAL /recorder: '), proc.describe()
        assert expected in lines[0], proc.describe()
    assert not any((graph.tmp / f'new{i}').exists() for i in ('', '3', '4', '5'))
    assert (busy / 'keep.txt').read_text() == 'precious'
    assert sorted(p.name for p in busy.iterdir()) == ['keep.txt']


def test_use_sim_time_stamps_log_time_from_clock(graph):
    from nav_msgs.msg import Odometry
    from rosgraph_msgs.msg import Clock

    from auv_bag.reader import BagReader
    topic = f'{graph.ns}/odom'
    out = graph.tmp / 'sim'
    rec = graph.recorder(out, 'use_sim_time:=true', f'topic_regex:=^(/clock|{topic})$')
    clock = graph.publisher(Clock, '/clock')
    odom = graph.publisher(Odometry, topic)
    graph.wait_matched()
    # the recorder's time source and its recording subscription are two subscribers of /clock
    wait_until(lambda: clock.get_subscription_count() >= 2, 20, what='/clock time source')
    for sec in (5, 6):
        msg = Clock()
        msg.clock.sec = sec
        clock.publish(msg)
        time.sleep(0.5)                     # the recorder's time source takes it
        for k in range(3):
            odom.publish(Odometry())
    time.sleep(0.3)
    assert stop_process(rec) == 0, rec.describe()
    reader = BagReader(out)
    assert reader.metadata()['auv_bringup.run']['use_sim_time'] == 'True'
    stamps = [m.log_time_ns for m in reader.raw_messages([topic])]
    # the sim time at which the recorder took each message: normally 5 s then 6 s; a recorder
    # starved for over 0.5 s may take the first batch after the 6 s clock (never before 5 s)
    assert stamps == sorted(stamps) and len(stamps) == 6, stamps
    assert set(stamps[:3]) <= {5 * 10**9, 6 * 10**9} and stamps[3:] == [6 * 10**9] * 3, stamps
