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
Recorder node: every topic of the graph (or a filtered set) into a rosbag2/MCAP bag.

``ros2 run auv_bag record --ros-args -p output:=runs/s1/bag -p config_files:="['run.json']"``
(``auv bag record ...`` in this workspace).  Parameters: :data:`auv_bag.params.RECORDER_SPECS`.

Topics are discovered every ``discovery_period`` s and subscribed once a publisher exists, with a
QoS adapted to the offers (as rosbag2 does): reliable when every publisher is reliable, transient
local when every publisher is (so latched topics are received), history keep-all by default
(``qos_depth`` 0): DDS then buffers what the executor has not taken yet instead of dropping it.
Subscriptions are raw (CDR bytes go to the bag without deserialization) and each callback drains
its subscription's queue.  As in rosbag2, log_time is the reception time (the DDS reception
timestamp, or with ``use_sim_time`` the node's sim time when the message is taken; a recorder
starved by the CPU stamps late) and publish_time the DDS source timestamp (when the publisher
wrote it).  Timers run on the steady clock, so discovery and flushing go on while sim time
stands still.  Chunk compression is off unless ``compression:=zstd`` (``compression_preset``).

Completeness (``dt`` > 0): every message of ``complete_topics`` (default ``ready_topics``, the
graph's lockstep topics) is noted in a :class:`~auv_bag.step_ledger.StepLedger`; when the
clock's ``/sim/status`` says ``done: N steps`` and every such topic holds every step 0..N-1 the
recorder prints ``recorder: complete: ...`` (the launcher waits for that line before it stops the
publishers).  At the end it prints ``recorder: incomplete: ...`` naming what is missing, if
anything.

SIGINT, SIGTERM and SIGHUP (a closed terminal; a stopped process in a process group that its
``ros2 run`` wrapper left behind is sent SIGHUP by the kernel) all end the recording: the
subscriptions are drained (everything DDS delivered before the signal is written), the bag is
closed (summary, indexes, ``metadata.yaml``) and a one-line summary is printed on stdout.
SIGKILL leaves at most ``flush_period`` s unflushed.
A bad parameter: ``FATAL /recorder: ...`` on stderr, exit 2; an output that cannot be created or
a config file that cannot be read: ``recorder: error: ...``, exit 2.
"""

from pathlib import Path
import signal
import subprocess
import sys
import time

from auv_bag._compat import (
    bounded_teardown, declare_specs, fatal_line, params_file_from_argv, shutdown_rclpy)
from auv_bag.base import BagError
from auv_bag.params import build_recorder, RECORDER_SPECS
from auv_bag.qos import qos_to_dict, subscription_qos
from auv_bag.schema import get_message_class
from auv_bag.step_ledger import down_steps, parse_done, raw_stamp_ns, raw_string, StepLedger
from auv_bag.writer import BagWriter
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

READY_TOPIC = '/sim/ready'          # the lockstep start-up barrier of the graph (base_node)
STATUS_TOPIC = '/sim/status'        # the clock's state: waiting / running / done: N steps ...
ALIVE_TOPIC = '/sim/alive'          # the clock's live set (JSON events), transient local
READY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL,
                       history=HistoryPolicy.KEEP_LAST)

_MEDIA_TYPES = {'.yaml': 'application/yaml', '.yml': 'application/yaml',
                '.json': 'application/json', '.txt': 'text/plain', '.toml': 'application/toml'}
_DRAIN_MAX = 2000        # messages taken per callback before yielding to the executor


class ParamError(ValueError):
    """A bad recorder parameter (reported as a FATAL line); carries the node to destroy."""

    def __init__(self, node, message: str):
        super().__init__(message)
        self.node = node


def project_version(start: Path) -> str:
    """``git describe --always --dirty`` of the checkout holding ``start``, else the package's."""
    try:
        out = subprocess.run(['git', 'describe', '--always', '--dirty', '--tags'],
                             cwd=str(start), capture_output=True, text=True, timeout=5)
        if out.returncode == 0 and out.stdout.strip():
            return out.stdout.strip()
    except (OSError, subprocess.SubprocessError):
        pass
    try:
        from importlib.metadata import version
        return 'auv_bag ' + version('auv_bag')
    except Exception:  # noqa: BLE001
        return 'unknown'


def read_config_files(names) -> list:
    """``[(path, bytes, mtime_ns)]`` of the files to attach, all read before anything is made."""
    files = []
    for name in names:
        path = Path(name)
        try:
            files.append((path, path.read_bytes(), int(path.stat().st_mtime * 1e9)))
        except OSError as exc:
            raise BagError(f'{path}: cannot attach config file ({exc.strerror})') from None
    return files


class Recorder(Node):
    """Subscribes to the graph's topics and writes them to a :class:`BagWriter`."""

    def __init__(self):
        super().__init__('recorder', automatically_declare_parameters_from_overrides=True)
        fqn = self.get_fully_qualified_name()
        pfile = params_file_from_argv()
        source = f'{pfile} [{fqn}]' if pfile else fqn
        try:
            self.cfg = cfg = build_recorder(declare_specs(self, RECORDER_SPECS, source), source)
        except ValueError as exc:
            raise ParamError(self, ' '.join(str(exc).split())) from None
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        self._subs = {}
        self._skipped = set()
        self._ready_pub = None
        self.ledger = (StepLedger(cfg.complete_topics, round(cfg.dt * 1e9))
                       if cfg.dt > 0.0 and cfg.complete_topics else None)
        self.n_steps: int | None = None
        self.completed = False
        files = read_config_files(cfg.config_files)
        self.bag = BagWriter(cfg.output or time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S'),
                             compression=cfg.compression,
                             compression_preset=cfg.compression_preset)
        self._store_configuration(files)
        self._discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)      # sim time may stand still
        self.create_timer(cfg.discovery_period, self._discover, clock=steady)
        self.create_timer(cfg.flush_period, self.bag.flush, clock=steady)
        print(f'recorder: recording to {self.bag.path} (discovery every '
              f'{cfg.discovery_period} s)', flush=True)

    def _store_configuration(self, files) -> None:
        version = project_version(Path(__file__).resolve().parent)
        info = {'project_version': version, 'seed': str(self.cfg.seed),
                'use_sim_time': str(self._sim_time), 'command_line': ' '.join(sys.argv),
                'started_unix_ns': str(time.time_ns()),
                'config_files': ' '.join(str(p) for p, _, _ in files)}
        for path, data, mtime_ns in files:
            self.bag.add_attachment(path.name, data,
                                    _MEDIA_TYPES.get(path.suffix, 'application/octet-stream'),
                                    mtime_ns)
        # record and key names as before the bag code left auv_bringup: bags keep their format
        self.bag.add_metadata('auv_bringup.run', info)
        for key in ('project_version', 'seed'):
            self.bag.set_custom_data(f'auv_bringup.{key}', info[key])

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in self._skipped or not self.cfg.wanted(name):
                continue
            endpoints = self.get_publishers_info_by_topic(name)
            if not endpoints:
                continue        # subscribers only: wait for a publisher to learn its QoS
            if len(types) > 1:
                self.get_logger().warning(f'{name} has several types {types}; recording '
                                          f'{types[0]}')
            try:
                msg_class = get_message_class(types[0])
            except BagError:
                self.get_logger().error(f'{name}: type {types[0]} is not installed; not recorded')
                self._skipped.add(name)
                continue
            self._subscribe(name, types[0], msg_class, endpoints)
        self._report_ready()

    def _report_ready(self) -> None:
        """Publish the node's name on /sim/ready once every ``ready_topics`` is matched."""
        if not self.cfg.ready_topics or self._ready_pub is not None:
            return
        for name in self.cfg.ready_topics:
            entry = self._subs.get(name)
            if entry is None or entry['sub'].get_publisher_count() < 1:
                return
        self._ready_pub = self.create_publisher(String, READY_TOPIC, READY_QOS)
        self._ready_pub.publish(String(data=self.get_fully_qualified_name()))
        self.get_logger().info(f'ready: {len(self.cfg.ready_topics)} topics matched')

    def _subscribe(self, name, msgtype, msg_class, endpoints) -> None:
        channel = self.bag.add_topic(name, msgtype, [qos_to_dict(e.qos_profile)
                                                     for e in endpoints],
                                     str(endpoints[0].topic_type_hash))
        qos = subscription_qos(endpoints, self.cfg.qos_depth)
        entry = {}
        on_message, drain = self._callbacks(channel, msg_class, self._note_hook(name), entry)
        entry['sub'] = self.create_subscription(msg_class, name, on_message, qos, raw=True)
        entry['drain'] = drain
        self._subs[name] = entry
        self.get_logger().info(
            f'subscribed to {name} [{msgtype}] {qos.reliability.name.lower()}/'
            f'{qos.durability.name.lower()}')

    def _callbacks(self, channel, msg_class, note, entry):
        """Return the subscription callback and drain of one topic (the recorder's fast path)."""
        write = self.bag.write_channel
        clock = self.get_clock()
        sim_time = self._sim_time

        def store(data, info):
            log_time = clock.now().nanoseconds if sim_time else info['received_timestamp']
            write(channel, data, log_time, info['source_timestamp'])
            if note is not None:
                note(data)

        def drain(limit):
            """Take what else is queued on this subscription, without the executor."""
            handle = entry['sub'].handle
            for _ in range(limit):
                with handle:
                    taken = handle.take_message(msg_class, True)
                if taken is None:
                    return
                store(taken[0], taken[1])

        def on_message(data, info):
            store(data, info)
            drain(_DRAIN_MAX)

        return on_message, drain

    def _note_hook(self, name: str):
        """Return what to do with each message of ``name`` for the completeness check (or None)."""
        if self.ledger is None:
            return None
        if name == STATUS_TOPIC:
            return self._on_status
        if name == ALIVE_TOPIC:
            return self._on_alive
        if name not in self.ledger.topics:
            return None

        def on_step(data):
            self.ledger.add(name, raw_stamp_ns(data))
            if self.n_steps is not None and not self.completed:
                self._check_complete()
        return on_step

    def _on_status(self, data) -> None:
        n = parse_done(raw_string(data))
        if n is not None and self.n_steps is None:
            self.n_steps = n
            self.ledger.expect(n)
            self._check_complete()

    def _on_alive(self, data) -> None:
        try:
            self.ledger.excuse_down(down_steps(raw_string(data)))
        except (ValueError, KeyError, TypeError):
            self.get_logger().warning(f'{ALIVE_TOPIC}: unreadable live set')
            return
        if self.n_steps is not None:
            self._check_complete()

    def _check_complete(self) -> None:
        if not self.completed and self.ledger.complete():
            self.completed = True
            self.bag.flush()
            print(f'recorder: complete: every step 0..{self.n_steps - 1} on '
                  f'{len(self.ledger.topics)} lockstep topics', flush=True)

    def completeness_line(self) -> str | None:
        """Return ``recorder: incomplete: ...`` when the check is on and the bag lacks steps."""
        if self.ledger is None or self.completed:
            return None
        if self.n_steps is None:
            return 'recorder: incomplete: the clock never reported done (run not finished)'
        return f'recorder: incomplete: {self.ledger.describe_missing(self.n_steps)}'

    def drain(self) -> None:
        """Write everything DDS has delivered but the executor has not taken yet."""
        for entry in self._subs.values():
            try:
                entry['drain'](10**9)
            except Exception:  # noqa: BLE001 - context already gone: nothing more to take
                return

    def close(self) -> dict:
        return self.bag.close()


def _finish(node: Recorder, stop: list) -> None:
    """Return the completeness line, the closed bag and its one-line summary."""
    line = node.completeness_line()
    if line is not None:
        print(line, flush=True)
    summary = node.close()
    print(f'recorder: wrote {summary["messages"]} messages on {summary["topics"]} '
          f'topics to {summary["path"]} ({summary["size_bytes"] / 1e6:.2f} MB, '
          f'{summary["duration_s"]:.2f} s'
          + (f', stopped by {stop[0]}' if stop else '') + ')', flush=True)


def main(args=None) -> int:
    """Record until SIGINT, SIGTERM or SIGHUP, then drain the queues and close the bag."""
    stop = []
    # rclpy's signal handlers would shut the context down at once, losing what DDS has already
    # delivered but the executor not yet taken.  Ours only note the signal: the loop below ends,
    # the subscriptions are drained and the bag is closed, and no exception ever interrupts a
    # write half-way.  The 0.1 s spin timeout bounds how late the handler runs.
    signal.signal(signal.SIGINT, lambda signum, _: stop.append('SIGINT'))
    signal.signal(signal.SIGTERM, lambda signum, _: stop.append('SIGTERM'))
    signal.signal(signal.SIGHUP, lambda signum, _: stop.append('SIGHUP'))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node, code = None, 0
    try:
        node = Recorder()
        executor = SingleThreadedExecutor()
        executor.add_node(node)
        while not stop and rclpy.ok():
            executor.spin_once(timeout_sec=0.1)
        node.drain()
    except ParamError as exc:
        fatal_line(exc.node.get_fully_qualified_name(), str(exc))
        exc.node.destroy_node()
        code = 2
    except BagError as exc:                         # output refused, config file unreadable
        print(f'recorder: error: {exc}', file=sys.stderr, flush=True)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        try:
            if node is not None:
                _finish(node, stop)
        finally:
            with bounded_teardown():           # the bag is closed: only DDS is left
                if node is not None:
                    node.destroy_node()
                shutdown_rclpy()
    return code


if __name__ == '__main__':
    sys.exit(main())
