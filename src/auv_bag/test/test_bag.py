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
auv_bag: the rosbag2/MCAP writer and reader, checked against independent readers.

No DDS here: messages are serialized with rclpy and written with BagWriter, then read back with
our BagReader, with ``mcap_ros2`` (decoding from the schema stored in the file) and with
``rosbags`` (reading the folder as rosbag2 does), and compared field by field.
"""

import shutil
import struct

from auv_bag import schema
from auv_bag.base import BagError
from auv_bag.qos import dump_qos_profiles, parse_qos_profiles, qos_from_dicts, qos_to_dict
from auv_bag.reader import BagReader
from auv_bag.rewrite import rewrite_bag
from auv_bag.serialize import raw_string, serialize
from auv_bag.writer import BagWriter, ZSTD_LEVELS
from auv_common.testing.proc import to_plain
from builtin_interfaces.msg import Time
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from geometry_msgs.msg import Pose, PoseArray
from nav_msgs.msg import Odometry
import pytest
from rclpy.duration import Duration
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from std_msgs.msg import String
import yaml


T0 = 1_700_000_000_000_000_000          # log times, ns
LATCHED = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                     durability=DurabilityPolicy.TRANSIENT_LOCAL)
VOLATILE = QoSProfile(depth=10)

# every key rosbag2 Jazzy's yaml.hpp decodes for version 9
BAG_KEYS = {'version', 'storage_identifier', 'duration', 'starting_time', 'message_count',
            'topics_with_message_count', 'compression_format', 'compression_mode',
            'relative_file_paths', 'files', 'custom_data', 'ros_distro'}
TOPIC_KEYS = {'name', 'type', 'serialization_format', 'offered_qos_profiles',
              'type_description_hash'}
QOS_KEYS = {'history', 'depth', 'reliability', 'durability', 'deadline', 'lifespan',
            'liveliness', 'liveliness_lease_duration', 'avoid_ros_namespace_conventions'}


def odom(k):
    m = Odometry()
    m.header.stamp = Time(sec=10 + k, nanosec=500_000_000)
    m.header.frame_id = 'map'
    m.child_frame_id = 'auv0/base_link'
    m.pose.pose.position.x = 1.5 * k
    m.pose.pose.position.y = -0.25 * k
    m.pose.pose.orientation.z, m.pose.pose.orientation.w = 0.6, 0.8
    m.pose.covariance[0] = 0.01 * k
    m.twist.twist.linear.x = 2.4845
    m.twist.twist.angular.z = -0.001 * k
    return m


def joints(k):
    return JointState(header=odom(k).header, name=['propeller', 'rudder'],
                      position=[0.0, 0.01 * k], velocity=[], effort=[10.0 + k, 0.0])


def contacts(k):
    return PoseArray(header=odom(k).header, poses=[Pose()] * (k % 3))


def clock(k):
    return Clock(clock=Time(sec=k // 10, nanosec=(k % 10) * 100_000_000))


def diagnostics(k):
    status = DiagnosticStatus(level=DiagnosticStatus.WARN, name='link', message=f'k={k}',
                              hardware_id='auv0', values=[KeyValue(key='lost', value=str(k))])
    return DiagnosticArray(header=odom(k).header, status=[status])


STREAMS = {
    '/auv0/odom': (odom, 'nav_msgs/msg/Odometry', VOLATILE),
    '/auv0/cmd': (joints, 'sensor_msgs/msg/JointState', VOLATILE),
    '/auv0/sonar/contacts': (contacts, 'geometry_msgs/msg/PoseArray', VOLATILE),
    '/clock': (clock, 'rosgraph_msgs/msg/Clock', VOLATILE),
    '/diagnostics': (diagnostics, 'diagnostic_msgs/msg/DiagnosticArray', VOLATILE),
}
N = 30
SENT = 250_000                          # ns from the (given) publish time to the log time


@pytest.fixture(scope='module')
def written(tmp_path_factory):
    """Return a bag with five streams of N messages, a latched String, attachments and metadata."""
    path = tmp_path_factory.mktemp('bags') / 'run1'
    sent = {topic: [] for topic in STREAMS}
    with BagWriter(path) as writer:
        for topic, (_, msgtype, qos) in STREAMS.items():
            writer.add_topic(topic, msgtype, [qos_to_dict(qos)])
        writer.write_message('/auv0/mode', String(data='search'), T0,
                             qos_profiles=[qos_to_dict(LATCHED)])
        for k in range(N):
            for i, (topic, (make, _, _)) in enumerate(STREAMS.items()):
                msg = make(k)
                sent[topic].append(msg)
                log_time = T0 + k * 100_000_000 + i
                writer.write(topic, serialize(msg), log_time, publish_time_ns=log_time - SENT)
        writer.write_message('/auv0/mode', String(data='track'), T0 + N * 100_000_000)
        writer.add_attachment('scenario1.yaml', 'time: {dt: 0.1}\n', 'application/yaml')
        writer.add_metadata('auv_bringup.run', {'seed': 7, 'project_version': 'v0.1-3-gabc'})
        writer.set_custom_data('auv_bringup.seed', '7')
        summary = writer.close()
    sent['/auv0/mode'] = [String(data='search'), String(data='track')]
    return path, sent, summary


def test_folder_layout_and_metadata_yaml_keys(written):
    path, sent, summary = written
    assert sorted(p.name for p in path.iterdir()) == ['metadata.yaml', 'run1_0.mcap']
    assert summary['messages'] == 5 * N + 2 and summary['topics'] == 6
    info = yaml.safe_load((path / 'metadata.yaml').read_text())['rosbag2_bagfile_information']
    assert set(info) == BAG_KEYS
    assert info['version'] == 9 and info['storage_identifier'] == 'mcap'
    assert info['ros_distro'] == 'jazzy'
    assert info['relative_file_paths'] == ['run1_0.mcap']
    assert info['message_count'] == 5 * N + 2
    assert info['starting_time'] == {'nanoseconds_since_epoch': T0}
    assert info['duration'] == {'nanoseconds': N * 100_000_000}
    assert info['files'][0]['path'] == 'run1_0.mcap'
    assert info['files'][0]['message_count'] == 5 * N + 2
    assert info['custom_data'] == {'auv_bringup.seed': '7'}
    counts = {}
    for entry in info['topics_with_message_count']:
        meta = entry['topic_metadata']
        assert set(meta) == TOPIC_KEYS
        assert meta['serialization_format'] == 'cdr'
        assert meta['type_description_hash'].startswith('RIHS01_')
        assert isinstance(meta['offered_qos_profiles'], list)      # v9: a sequence
        assert set(meta['offered_qos_profiles'][0]) == QOS_KEYS
        counts[meta['name']] = (meta['type'], entry['message_count'],
                                meta['offered_qos_profiles'][0]['durability'])
    assert counts['/auv0/mode'] == ('std_msgs/msg/String', 2, 'transient_local')
    assert counts['/auv0/odom'] == ('nav_msgs/msg/Odometry', N, 'volatile')


def test_mcap_records_follow_the_ros2_profile(written):
    from mcap.reader import make_reader
    path, _, _ = written
    with open(path / 'run1_0.mcap', 'rb') as f:
        reader = make_reader(f)
        header = reader.get_header()
        summary = reader.get_summary()
        metadata = {m.name: m.metadata for m in reader.iter_metadata()}
        attachments = list(reader.iter_attachments())
    assert header.profile == 'ros2' and 'mcap' in header.library
    assert summary.chunk_indexes, 'chunked and indexed'
    assert all(c.message_index_offsets for c in summary.chunk_indexes)
    assert summary.statistics.message_count == 5 * N + 2
    for channel in summary.channels.values():
        schema = summary.schemas[channel.schema_id]
        assert channel.message_encoding == 'cdr'
        assert schema.encoding == 'ros2msg'
        assert schema.name.count('/msg/') == 1
        qos = parse_qos_profiles(channel.metadata['offered_qos_profiles'])
        assert qos and isinstance(channel.metadata['offered_qos_profiles'], str)
        assert channel.metadata['topic_type_hash'].startswith('RIHS01_')
        if channel.topic == '/auv0/mode':
            assert qos[0]['durability'] == 'transient_local'
    assert 'serialized_metadata' in metadata['rosbag2']
    assert metadata['auv_bringup.run'] == {'seed': '7', 'project_version': 'v0.1-3-gabc'}
    assert [(a.name, a.media_type, a.data) for a in attachments] == [
        ('scenario1.yaml', 'application/yaml', b'time: {dt: 0.1}\n')]


def test_schema_is_the_rosbag2_concatenated_definition():
    encoding, text = schema.message_definition('nav_msgs/msg/Odometry')
    assert encoding == 'ros2msg'
    share = schema.share_dir('nav_msgs')
    sections = text.split('\n' + '=' * 80 + '\n')
    assert sections[0] == (share / 'msg' / 'Odometry.msg').read_text()
    names = [s.split('\n', 1)[0] for s in sections[1:]]
    # sorted dependencies, depth first, each once (rosbag2_storage_mcap's message_definition_cache)
    assert names == ['MSG: geometry_msgs/PoseWithCovariance', 'MSG: geometry_msgs/Pose',
                     'MSG: geometry_msgs/Point', 'MSG: geometry_msgs/Quaternion',
                     'MSG: geometry_msgs/TwistWithCovariance', 'MSG: geometry_msgs/Twist',
                     'MSG: geometry_msgs/Vector3', 'MSG: std_msgs/Header',
                     'MSG: builtin_interfaces/Time']
    for section in sections[1:]:
        head, body = section.split('\n', 1)
        pkg, name = head[len('MSG: '):].split('/')
        assert body == (schema.share_dir(pkg) / 'msg' / f'{name}.msg').read_text()


def test_our_reader_gives_back_what_was_written(written):
    path, sent, _ = written
    reader = BagReader(path)
    topics = reader.topics()
    assert {t: (i.type, i.count) for t, i in topics.items()} == {
        **{t: (s[1], N) for t, s in STREAMS.items()}, '/auv0/mode': ('std_msgs/msg/String', 2)}
    assert topics['/auv0/mode'].qos[0]['durability'] == 'transient_local'
    got = {t: [] for t in topics}
    last = 0
    for topic, msgtype, log_time, msg in reader.messages():
        assert log_time >= last and msgtype == topics[topic].type
        last = log_time
        got[topic].append(msg)
    assert got == sent
    assert reader.metadata() == {'auv_bringup.run': {'seed': '7',
                                                     'project_version': 'v0.1-3-gabc'}}
    assert [a.name for a in reader.attachments()] == ['scenario1.yaml']
    # publish_time as given (the recorder's DDS source timestamp), else the log time
    raw = list(reader.raw_messages(['/auv0/odom', '/clock', '/auv0/mode']))
    odom0 = next(m for m in raw if m.topic == '/auv0/odom')
    assert (odom0.log_time_ns, odom0.publish_time_ns) == (T0, T0 - SENT)
    clock3 = [m for m in raw if m.topic == '/clock'][3]
    assert clock3.publish_time_ns == clock3.log_time_ns - SENT
    mode = [m for m in raw if m.topic == '/auv0/mode']
    assert [m.publish_time_ns for m in mode] == [m.log_time_ns for m in mode]
    # the .mcap file alone is readable too (metadata from the rosbag2 record)
    alone = BagReader(path / 'run1_0.mcap')
    assert alone.message_count == 5 * N + 2
    assert alone.bag_metadata()['ros_distro'] == 'jazzy'


def test_mcap_ros2_decodes_from_the_stored_schema(written):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    path, sent, _ = written
    got = {t: [] for t in sent}
    with open(path / 'run1_0.mcap', 'rb') as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _, channel, _, msg in reader.iter_decoded_messages():
            got[channel.topic].append(to_plain(msg))
    assert got == {t: [to_plain(x) for x in msgs] for t, msgs in sent.items()}


def test_rosbags_reads_the_folder_as_rosbag2(written):
    from rosbags.rosbag2 import Reader
    from rosbags.typesys import Stores, get_types_from_msg, get_typestore
    path, sent, _ = written
    store = get_typestore(Stores.EMPTY)        # types only from the definitions in the bag
    with Reader(path) as reader:
        assert reader.message_count == 5 * N + 2
        for conn in reader.connections:
            assert conn.msgdef.format.name == 'MSG'
            store.register(get_types_from_msg(conn.msgdef.data, conn.msgtype))
        mode = next(c for c in reader.connections if c.topic == '/auv0/mode')
        assert mode.ext.offered_qos_profiles[0].durability.name == 'TRANSIENT_LOCAL'
        got = {t: [] for t in sent}
        for conn, _, data in reader.messages():
            got[conn.topic].append(to_plain(store.deserialize_cdr(data, conn.msgtype)))
    assert got == {t: [to_plain(x) for x in msgs] for t, msgs in sent.items()}


def test_truncated_bag_is_refused_then_recovered(written, tmp_path):
    path, sent, _ = written
    # a writer killed after a flush: the flushed chunks survive, nothing after them
    src = tmp_path / 'killed'
    writer = BagWriter(src, chunk_size=1 << 30)
    writer.add_topic('/auv0/odom', 'nav_msgs/msg/Odometry', [qos_to_dict(VOLATILE)])
    for k in range(10):
        writer.write('/auv0/odom', serialize(odom(k)), T0 + k)
    writer.flush()
    flushed = writer.mcap_path.stat().st_size
    for k in range(10, 20):
        writer.write('/auv0/odom', serialize(odom(k)), T0 + k)
    shutil.copy(writer.mcap_path, tmp_path / 'copy.mcap')  # what a SIGKILL leaves on disk
    writer.close()
    (src / 'metadata.yaml').unlink()
    shutil.copy(tmp_path / 'copy.mcap', writer.mcap_path)
    assert writer.mcap_path.stat().st_size == flushed

    with pytest.raises(BagError, match=r'killed.*recover=True') as err:
        BagReader(src)
    assert str(src) in str(err.value) and '\n' not in str(err.value)
    with pytest.raises(BagError, match='truncated or corrupt'):
        BagReader(writer.mcap_path)
    reader = BagReader(src, recover=True)
    assert reader.recovered and any('recovered 10 messages' in w for w in reader.warnings)
    assert [m.message for m in reader.messages()] == [odom(k) for k in range(10)]
    fixed = rewrite_bag(src, tmp_path / 'fixed')
    assert fixed['messages'] == 10
    again = BagReader(tmp_path / 'fixed')
    assert not again.recovered and again.topics()['/auv0/odom'].count == 10


def _corrupt_cases(tmp_path, good):
    (tmp_path / 'text.txt').write_text('hello\n')
    (tmp_path / 'empty').mkdir()
    half = tmp_path / 'half'
    shutil.copytree(good, half)
    data = (half / 'run1_0.mcap').read_bytes()
    (half / 'run1_0.mcap').write_bytes(data[:len(data) // 2])
    sqlite = tmp_path / 'sqlite'
    shutil.copytree(good, sqlite)
    meta = (sqlite / 'metadata.yaml').read_text().replace('storage_identifier: mcap',
                                                          'storage_identifier: sqlite3')
    (sqlite / 'metadata.yaml').write_text(meta)
    missing = tmp_path / 'missing'
    shutil.copytree(good, missing)
    (missing / 'run1_0.mcap').unlink()
    return {
        'not found': (tmp_path / 'nope', 'no such bag'),
        'text file': (tmp_path / 'text.txt', 'not a bag: expected an MCAP file'),
        'empty folder': (tmp_path / 'empty', r'not a bag \(no metadata.yaml'),
        'truncated': (half, 'truncated or corrupt MCAP'),
        'sqlite3': (sqlite, "storage_identifier 'sqlite3' is not supported"),
        'missing file': (missing, 'lists run1_0.mcap, which does not exist'),
    }


@pytest.mark.parametrize('case', ['not found', 'text file', 'empty folder', 'truncated',
                                  'sqlite3', 'missing file'])
def test_reader_errors_name_the_path_and_the_problem(written, tmp_path, case):
    path, expected = _corrupt_cases(tmp_path, written[0])[case]
    with pytest.raises(BagError, match=expected) as err:
        BagReader(path)
    message = str(err.value)
    assert '\n' not in message and message.startswith(str(path))
    assert isinstance(err.value, ValueError)


def test_no_such_topic(written):
    reader = BagReader(written[0])
    with pytest.raises(BagError, match=r"no such topic '/nope'.*topics: /auv0/cmd"):
        list(reader.messages(['/nope']))


def test_writer_refuses_to_overwrite(tmp_path, written):
    (tmp_path / 'busy').mkdir()
    (tmp_path / 'busy' / 'keep.txt').write_text('x')
    with pytest.raises(BagError, match='not empty; refusing to overwrite'):
        BagWriter(tmp_path / 'busy')
    with pytest.raises(BagError, match='not a folder'):
        BagWriter(tmp_path / 'busy' / 'keep.txt')
    with pytest.raises(BagError, match='compression must be'):
        BagWriter(tmp_path / 'new', compression='bz2')
    assert (tmp_path / 'busy' / 'keep.txt').read_text() == 'x'
    (tmp_path / 'empty').mkdir()
    with BagWriter(tmp_path / 'empty') as writer:        # an empty folder is fine
        with pytest.raises(BagError, match='already recorded as nav_msgs/msg/Odometry'):
            writer.add_topic('/a', 'nav_msgs/Odometry')
            writer.add_topic('/a', 'std_msgs/msg/String')
        with pytest.raises(BagError, match='not registered'):
            writer.write('/b', b'', 0)
        with pytest.raises(BagError, match='expected CDR bytes or a ROS message, found dict'):
            writer.write('/b', {'data': 1}, 0)
        writer.write('/c', String(data='as object'), 5)      # a message object registers /c
    with BagReader(tmp_path / 'empty') as reader:
        assert reader.topics()['/a'].count == 0
        assert [m.message.data for m in reader.messages(['/c'])] == ['as object']


def test_qos_dict_matches_rosbag2_v9():
    profile = QoSProfile(history=HistoryPolicy.KEEP_LAST, depth=5,
                         reliability=ReliabilityPolicy.BEST_EFFORT,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         deadline=Duration(seconds=1, nanoseconds=5),
                         lifespan=Duration(nanoseconds=2**63 - 1))     # what DDS reports
    d = qos_to_dict(profile)
    assert d == {'history': 'keep_last', 'depth': 5, 'reliability': 'best_effort',
                 'durability': 'transient_local', 'deadline': {'sec': 1, 'nsec': 5},
                 'lifespan': {'sec': 9223372036, 'nsec': 854775807},
                 'liveliness': 'system_default',
                 'liveliness_lease_duration': {'sec': 0, 'nsec': 0},
                 'avoid_ros_namespace_conventions': False}
    assert parse_qos_profiles(dump_qos_profiles([d])) == [d]
    # the integer form of metadata version <= 8, with Foxy's Fast-RTPS "infinite"
    v8 = ('- history: 3\n  depth: 0\n  reliability: 1\n  durability: 1\n'
          '  deadline: {sec: 2147483647, nsec: 4294967295}\n  lifespan: {sec: 0, nsec: 0}\n'
          '  liveliness: 1\n  liveliness_lease_duration: {sec: 0, nsec: 0}\n'
          '  avoid_ros_namespace_conventions: false\n')
    parsed = parse_qos_profiles(v8)[0]
    assert (parsed['history'], parsed['reliability'], parsed['durability'],
            parsed['liveliness']) == ('unknown', 'reliable', 'transient_local', 'automatic')
    assert parsed['deadline'] == {'sec': 9223372036, 'nsec': 854775807}
    with pytest.raises(BagError, match='expected a sequence'):
        parse_qos_profiles('a: 1')


@pytest.mark.parametrize('offers, reliability, durability', [
    ([], ReliabilityPolicy.RELIABLE, DurabilityPolicy.VOLATILE),
    (['best_effort/volatile'], ReliabilityPolicy.BEST_EFFORT, DurabilityPolicy.VOLATILE),
    (['reliable/transient_local'], ReliabilityPolicy.RELIABLE, DurabilityPolicy.TRANSIENT_LOCAL),
    (['best_effort/volatile', 'reliable/transient_local'], ReliabilityPolicy.RELIABLE,
     DurabilityPolicy.TRANSIENT_LOCAL),
])
def test_replay_qos_from_recorded_offers(offers, reliability, durability):
    dicts = [dict(zip(('reliability', 'durability'), o.split('/'))) for o in offers]
    qos = qos_from_dicts(dicts, depth=7)
    assert (qos.reliability, qos.durability, qos.depth) == (reliability, durability, 7)
    assert qos_from_dicts(dicts, keep_all=True).history == HistoryPolicy.KEEP_ALL


def test_type_helpers():
    assert schema.normalize_type('nav_msgs/Odometry') == 'nav_msgs/msg/Odometry'
    assert schema.type_description_hash('nav_msgs/msg/Odometry').startswith('RIHS01_')
    assert schema.message_definition('no_such_msgs/msg/Thing') == ('', '')
    with pytest.raises(BagError, match='expected pkg/msg/Type'):
        schema.normalize_type('Odometry')
    with pytest.raises(BagError, match='not installed'):
        schema.get_message_class('no_such_msgs/msg/Thing')


def test_raw_string_reads_std_msgs_string():
    assert raw_string(serialize(String(data='track'))) == 'track'
    assert raw_string(serialize(String(data=''))) == ''
    assert raw_string(b'\x00\x01\x00\x00' + struct.pack('<I', 4) + b'abc\x00') == 'abc'


def test_empty_qos_list_is_written_as_a_yaml_sequence(tmp_path):
    from mcap.reader import make_reader
    from rosbags.rosbag2 import Reader
    path = tmp_path / 'noqos'
    with BagWriter(path) as writer:
        writer.write_message('/plain', String(data='x'), T0)       # no QoS given
    assert dump_qos_profiles([]) == '[]\n'
    with open(path / 'noqos_0.mcap', 'rb') as f:
        (channel,) = make_reader(f).get_summary().channels.values()
    assert channel.metadata['offered_qos_profiles'] == '[]\n'
    text = (path / 'metadata.yaml').read_text()
    assert 'offered_qos_profiles: []' in text
    assert BagReader(path).topics()['/plain'].qos == []
    with Reader(path) as reader:
        assert [c.ext.offered_qos_profiles for c in reader.connections] == [[]]
        assert reader.message_count == 1


def _compressed(tmp_path, name, **kw):
    path = tmp_path / name
    with BagWriter(path, chunk_size=1 << 16, **kw) as writer:
        for k in range(400):
            writer.write('/auv0/odom', odom(k), T0 + k)
    from mcap.reader import make_reader
    with open(path / f'{name}_0.mcap', 'rb') as f:
        kinds = {c.compression for c in make_reader(f).get_summary().chunk_indexes}
    return path, kinds, (path / f'{name}_0.mcap').stat().st_size


def test_compression_off_by_default_zstd_presets_and_lz4(tmp_path):
    from mcap.reader import make_reader
    from mcap_ros2.decoder import DecoderFactory
    from rosbags.rosbag2 import Reader
    _, kinds, plain = _compressed(tmp_path, 'plain')
    assert kinds == {''}, 'rosbag2 default: no compression'
    sizes = {}
    for preset in ZSTD_LEVELS:
        path, kinds, sizes[preset] = _compressed(tmp_path, f'z_{preset}', compression='zstd',
                                                 compression_preset=preset)
        assert kinds == {'zstd'}
        assert [m.message for m in BagReader(path).messages()] == [odom(k) for k in range(400)]
    assert sizes['slowest'] <= sizes['default'] <= sizes['fastest'] < plain
    path, kinds, _ = _compressed(tmp_path, 'lz4', compression='lz4')
    assert kinds == {'lz4'}
    for name in ('z_fastest', 'z_slowest', 'lz4'):
        with open(tmp_path / name / f'{name}_0.mcap', 'rb') as f:
            decoded = [m.pose.pose.position.x for _, _, _, m in make_reader(
                f, decoder_factories=[DecoderFactory()]).iter_decoded_messages()]
        assert decoded == [1.5 * k for k in range(400)]
        with Reader(tmp_path / name) as reader:
            assert reader.message_count == 400
    with pytest.raises(BagError, match="compression_preset 'slowest' needs compression zstd"):
        BagWriter(tmp_path / 'bad', compression_preset='slowest')
    with pytest.raises(BagError, match='compression_preset must be one of fastest'):
        BagWriter(tmp_path / 'bad2', compression='zstd', compression_preset='max')
    assert not (tmp_path / 'bad').exists() and not (tmp_path / 'bad2').exists()


def test_zstd_level_is_per_writer(tmp_path):
    """Two writers in one process keep their own levels; other mcap writers keep level 3."""
    import zstandard
    fast = BagWriter(tmp_path / 'fast', compression='zstd', compression_preset='fastest')
    slow = BagWriter(tmp_path / 'slow', compression='zstd', compression_preset='slowest')
    for k in range(300):
        fast.write('/auv0/odom', odom(k), T0 + k)
        slow.write('/auv0/odom', odom(k), T0 + k)
    fast.close()
    slow.close()
    assert (tmp_path / 'slow' / 'slow_0.mcap').stat().st_size < \
        (tmp_path / 'fast' / 'fast_0.mcap').stat().st_size
    import mcap.writer
    data = bytes(range(256)) * 64
    assert mcap.writer.zstandard.compress(data) == zstandard.compress(data, 3)
