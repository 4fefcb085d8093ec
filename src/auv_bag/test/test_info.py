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

"""``info`` (auv_bag.info): a ``ros2 bag info``-like summary of a bag, and its errors."""

import os
import shutil
import subprocess
import sys

from auv_bag import info
from auv_bag.qos import qos_to_dict
from auv_bag.reader import BagReader
from auv_bag.writer import BagWriter
from builtin_interfaces.msg import Time
from nav_msgs.msg import Odometry
import pytest
from std_msgs.msg import String

T0 = 1_700_000_000_000_000_000


def _odom(k):
    m = Odometry()
    m.header.stamp = Time(sec=k)
    return m


@pytest.fixture(scope='module')
def bag(tmp_path_factory):
    from rclpy.qos import QoSProfile
    path = tmp_path_factory.mktemp('info') / 'run'
    with BagWriter(path, compression='zstd') as w:
        w.add_topic('/auv0/odom', 'nav_msgs/msg/Odometry', [qos_to_dict(QoSProfile(depth=10))])
        for k in range(20):
            w.write('/auv0/odom', _odom(k), T0 + k * 50_000_000)
        w.write('/auv0/mode', String(data='track'), T0 + 500_000_000)
        w.add_attachment('run.json', '{"dt": 0.05}', 'application/json')
        w.add_metadata('auv_bringup.run', {'seed': '3', 'command_line': 'x ' * 100})
    return path


def test_summary_has_what_ros2_bag_info_shows(bag):
    text = info.format_summary(info.bag_summary(BagReader(bag)))
    lines = text.splitlines()
    labels = [line[:19].rstrip() for line in lines if not line.startswith(' ')]
    assert labels == ['Files:', 'Bag size:', 'Storage id:', 'ROS Distro:', 'Duration:',
                      'Start:', 'End:', 'Messages:', 'Topic information:', 'Service:',
                      'Compression:', 'Attachments:', 'Metadata:', 'Chunks:']
    assert lines[0] == 'Files:             run_0.mcap'
    assert 'Storage id:        mcap' in lines and 'ROS Distro:        jazzy' in lines
    assert 'Duration:          0.950000000s' in lines
    assert 'Messages:          21' in lines
    assert ('Topic information: Topic: /auv0/mode | Type: std_msgs/msg/String | Count: 1 | '
            'Serialization Format: cdr') in lines
    assert ('                   Topic: /auv0/odom | Type: nav_msgs/msg/Odometry | Count: 20 | '
            'Serialization Format: cdr') in lines
    assert 'Compression:       zstd (MCAP chunks)' in lines
    assert lines[-1] == 'Chunks:            1, CRC checked'
    assert any(line.startswith('Attachments:       run.json (application/json, 12 B)')
               for line in lines)
    meta = next(line for line in lines if line.startswith('Metadata:'))
    assert 'auv_bringup.run: seed=3, command_line=x x' in meta and meta.endswith('...')
    start = next(line for line in lines if line.startswith('Start:'))
    assert start.endswith('(1700000000.000000000)')


def test_sizes_and_times_are_formatted_like_ros2():
    assert info.format_size(512) == '512 B'
    assert info.format_size(28058) == '27.4 KiB'
    assert info.format_size(2850694) == '2.7 MiB'
    assert info.format_time(1_700_000_000_123_456_789).endswith('(1700000000.123456789)')


def _cli(*args):
    return subprocess.run([sys.executable, '-m', 'auv_bag.info', *map(str, args)],
                          capture_output=True, text=True, timeout=60,
                          env=dict(os.environ, PYTHONWARNINGS='ignore'))


def test_cli_on_a_folder_an_mcap_file_and_a_killed_bag(bag, tmp_path):
    p = _cli(bag)
    assert p.returncode == 0 and p.stdout.startswith('Files:             run_0.mcap'), p.stderr
    p = _cli(bag / 'run_0.mcap')
    assert p.returncode == 0 and 'Messages:          21' in p.stdout, p.stderr
    killed = tmp_path / 'killed'
    shutil.copytree(bag, killed)
    (killed / 'metadata.yaml').unlink()
    data = (killed / 'run_0.mcap').read_bytes()
    (killed / 'run_0.mcap').write_bytes(data[:len(data) - 300])
    p = _cli(killed)
    assert p.returncode == 2 and p.stdout == ''
    (line,) = p.stderr.strip().splitlines()
    assert line.startswith(f'info: error: {killed}: no metadata.yaml') and '--recover' in line
    p = _cli(killed, '--recover')
    assert p.returncode == 0, p.stderr
    assert 'Recovered:         yes' in p.stdout
    assert all(s.startswith('info: warning: ') for s in p.stderr.strip().splitlines())


def test_cli_errors_are_one_line(tmp_path):
    p = _cli(tmp_path / 'nope')
    assert p.returncode == 2
    assert p.stderr.strip() == f'info: error: {tmp_path / "nope"}: no such bag (path not found)'
