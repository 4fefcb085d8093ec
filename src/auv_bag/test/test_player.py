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
The player node as a real process: replay a bag, record the replay, compare.

Source bags are written with BagWriter (known log times); the player publishes them under
``/replay`` and the recorder process records that.  Content must be byte-identical; in paced mode
the inter-message gaps must be the recorded ones divided by the rate, within a ratio tolerance.
"""

import os
import signal
import statistics
import subprocess

from auv_common.testing.proc import (ros_env, stop_process, unique_domain_id,
                                     wait_for_output, ws_executable)
import pytest


pytestmark = pytest.mark.graph

T0 = 1_000_000_000_000            # source bag log times start at 1000 s (a sim-time bag)
MS = 1_000_000


def _qos(latched=False):
    from rclpy.qos import DurabilityPolicy, QoSProfile
    from auv_bag.qos import qos_to_dict
    return [qos_to_dict(QoSProfile(depth=1 if latched else 10, durability=(
        DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)))]


def _odom(k):
    from nav_msgs.msg import Odometry
    msg = Odometry()
    msg.header.stamp.sec, msg.header.frame_id = k, 'map'
    msg.pose.pose.position.x = 0.5 * k
    return msg


@pytest.fixture(scope='module')
def source_bags(tmp_path_factory):
    """paced: 20 Hz odom + cmd for 1 s, latched mode; burst: 500 odom + the bag's own /clock."""
    from builtin_interfaces.msg import Time
    from rosgraph_msgs.msg import Clock
    from sensor_msgs.msg import JointState
    from std_msgs.msg import String

    from auv_bag.writer import BagWriter
    root = tmp_path_factory.mktemp('sources')
    with BagWriter(root / 'paced') as w:
        w.add_topic('/src/odom', 'nav_msgs/msg/Odometry', _qos())
        w.add_topic('/src/cmd', 'sensor_msgs/msg/JointState', _qos())
        w.add_topic('/src/mode', 'std_msgs/msg/String', _qos(latched=True))
        w.write_message('/src/mode', String(data='search'), T0)
        for k in range(20):
            w.write_message('/src/odom', _odom(k), T0 + k * 50 * MS)
            w.write_message('/src/cmd', JointState(name=['propeller'], effort=[float(k)]),
                            T0 + k * 50 * MS + 10 * MS)
        w.write_message('/src/mode', String(data='track'), T0 + 500 * MS)
    with BagWriter(root / 'burst') as w:
        w.add_topic('/src/odom', 'nav_msgs/msg/Odometry', _qos())
        w.add_topic('/clock', 'rosgraph_msgs/msg/Clock', _qos())
        w.add_topic('/src/mode', 'std_msgs/msg/String', _qos(latched=True))
        w.write_message('/src/mode', String(data='search'), T0)
        for k in range(500):
            w.write_message('/clock', Clock(clock=Time(sec=1000 + k // 10,
                                                       nanosec=k % 10 * 100 * MS)), T0 + k * MS)
            w.write_message('/src/odom', _odom(k), T0 + k * MS)
    return root


def _raw(bag, prefix=''):
    """{topic without prefix: [data, ...]} and {topic: [log_time, ...]}."""
    from auv_bag.reader import BagReader
    reader = BagReader(bag)
    data, times = {}, {}
    for m in reader.raw_messages():
        topic = m.topic[len(prefix):] if m.topic.startswith(prefix) else m.topic
        data.setdefault(topic, []).append(m.data)
        times.setdefault(topic, []).append(m.log_time_ns)
    return reader, data, times


def _play_and_record(process_manager, tmp_path, source, *player_args):  # noqa: F811
    env = ros_env(unique_domain_id())
    out = tmp_path / 'replay'
    rec = process_manager.start(
        [ws_executable('auv_bag', 'record'), '--ros-args', '-p', f'output:={out}',
         '-p', 'topic_regex:=^/replay/', '-p', 'discovery_period:=0.1'], env, name='recorder')
    wait_for_output(rec, 'recorder: recording to', timeout=20)
    player = process_manager.start(
        [ws_executable('auv_bag', 'play'), source, '--remap-prefix', '/replay',
         '--wait-for-subscribers', '1', '--wait-timeout', '20'] + list(player_args), env,
        name='player')
    assert player.wait(60) == 0, player.describe()
    assert 'Traceback' not in player.stderr_text() and 'warning' not in player.stderr_text(), \
        player.describe()
    assert stop_process(rec) == 0, rec.describe()
    return out, player, rec


def test_paced_replay_keeps_content_and_gaps_scaled_by_rate(source_bags, tmp_path,
                                                            process_manager):  # noqa: F811
    source = source_bags / 'paced'
    out, player, _ = _play_and_record(process_manager, tmp_path, source, '--rate', '2',
                                      '--start-offset', '0.25', '--topics', '/src/odom',
                                      '/src/mode', '--clock', '50')
    _, src, src_times = _raw(source)
    reader, got, times = _raw(out, '/replay')
    # content: byte-identical from the offset on; the latched mode from before it is republished
    assert got['/src/odom'] == src['/src/odom'][5:]
    assert got['/src/mode'] == src['/src/mode']
    assert '/src/cmd' not in got                                  # not selected
    qos = reader.topics()['/replay/src/mode'].qos
    assert qos and all(q['durability'] == 'transient_local' for q in qos)
    # timing: recorded (reception) gaps = source gaps / rate, as ratios
    want = [b - a for a, b in zip(src_times['/src/odom'][5:], src_times['/src/odom'][6:])]
    have = [b - a for a, b in zip(times['/src/odom'], times['/src/odom'][1:])]
    span_ratio = (times['/src/odom'][-1] - times['/src/odom'][0]) / (sum(want) / 2.0)
    median_ratio = statistics.median(h / (w / 2.0) for h, w in zip(have, want))
    print(f'replay at rate 2: span ratio {span_ratio:.3f}, median gap ratio {median_ratio:.3f}')
    assert 0.85 < span_ratio < 1.2, (span_ratio, have)
    assert 0.7 < median_ratio < 1.4, (median_ratio, have)
    # the synthesized /clock: bag time from the offset, non-decreasing, ~50 Hz of wall time
    from rclpy.serialization import deserialize_message
    from rosgraph_msgs.msg import Clock
    clock = [deserialize_message(d, Clock).clock for d in got['/clock']]
    ns = [c.sec * 10**9 + c.nanosec for c in clock]
    assert ns == sorted(ns) and T0 + 250 * MS <= ns[0] and ns[-1] <= T0 + 1000 * MS
    assert len(ns) >= 10, ns
    assert 'published 17 messages' in player.stdout_text(), player.describe()


def test_fast_replay_is_lossless_and_republishes_the_bags_clock(source_bags, tmp_path,
                                                                process_manager):  # noqa: F811
    source = source_bags / 'burst'
    out, player, _ = _play_and_record(process_manager, tmp_path, source, '--fast', '--clock')
    _, src, _ = _raw(source)
    reader, got, _ = _raw(out, '/replay')
    assert {t: len(v) for t, v in got.items()} == {t: len(v) for t, v in src.items()}
    assert got == src                        # every message, byte-identical, per-topic order
    topics = reader.topics()
    assert topics['/replay/src/mode'].qos[0]['durability'] == 'transient_local'
    assert topics['/replay/src/odom'].qos[0]['durability'] == 'volatile'
    assert topics['/replay/clock'].type == 'rosgraph_msgs/msg/Clock'
    assert '(fast)' in player.stdout_text()


def _truncated(tmp_path, source):
    import shutil
    bad = tmp_path / 'truncated'
    shutil.copytree(source, bad)
    mcap = next(bad.glob('*.mcap'))
    mcap.write_bytes(mcap.read_bytes()[:-200])
    return bad


def _code(proc, timeout):
    """Exit code of ``proc``; a process still running after ``timeout`` s fails the test."""
    try:
        return proc.wait(timeout)
    except subprocess.TimeoutExpired:
        pytest.fail(f'still running after {timeout} s: {proc.describe()}')


def test_errors_exit_2_with_one_line_and_sigint_stops_a_loop(source_bags, tmp_path,
                                                             process_manager):  # noqa: F811
    (tmp_path / 'notes.txt').write_text('not a bag\n')
    paced = source_bags / 'paced'
    cases = {
        'wrong path': ([tmp_path / 'nope'], f'{tmp_path / "nope"}: no such bag'),
        'truncated': ([_truncated(tmp_path, paced)], 'truncated or corrupt MCAP'),
        'not a bag': ([tmp_path / 'notes.txt'], 'not a bag: expected an MCAP file'),
        'no topic': ([paced, '--topics', '/auv9/odom'],
                     f'{paced}: no topic /auv9/odom in the bag (expected one of: /src/cmd, '
                     '/src/mode, /src/odom)'),
        'offset': ([paced, '--start-offset', '5'], 'start_offset 5.0 s is outside the bag'),
    }
    # a bad parameter or option value: the graph nodes' one FATAL line
    fatal = {
        'bad rate': ([paced, '--rate', '-1'],
                     'parameter rate: expected > 0 (or fast), found -1.0'),
        'bad prefix': ([paced, '--remap-prefix', 'replay'],
                       "parameter remap_prefix: expected a prefix like '/replay', found 'replay'"),
        'no bag': ([], 'parameter bag: expected a string'),
        'bad type': ([paced, '--ros-args', '-p', 'loop:=3'],
                     'parameter loop: expected a bool (true/false), found integer 3'),
    }
    env = ros_env(unique_domain_id())
    exe = ws_executable('auv_bag', 'play')
    procs = {name: process_manager.start([exe] + args, env, name=name.replace(' ', '_'))
             for name, (args, _) in {**cases, **fatal}.items()}
    looping = process_manager.start([exe, paced, '--loop', '--remap-prefix', '/loop'], env,
                                    name='looping')
    for name, (_, expected) in cases.items():
        proc = procs[name]
        assert _code(proc, 30) == 2, proc.describe()
        err = proc.stderr_text().strip()
        assert err.startswith('player: error: ') and '\n' not in err, proc.describe()
        assert expected in err, proc.describe()
        assert 'Traceback' not in err
    for name, (_, expected) in fatal.items():
        proc = procs[name]
        assert _code(proc, 30) == 2, proc.describe()
        err = proc.stderr_text().strip()
        assert err.startswith('FATAL /player: ') and '\n' not in err, proc.describe()
        assert expected in err, proc.describe()
    wait_for_output(looping, 'player: playing', timeout=20)
    os.kill(looping.pid, signal.SIGINT)
    assert looping.wait(10) == 0, looping.describe()
    assert 'stopped by SIGINT' in looping.stdout_text(), looping.describe()
