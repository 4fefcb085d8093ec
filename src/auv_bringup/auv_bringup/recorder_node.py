"""Recorder node: every topic of the graph (or a filtered set) into a rosbag2/MCAP bag.

``recorder --ros-args -p output:=runs/s1 -p config_files:="['config/s1.yaml']" -p seed:=3``

Topics are discovered every ``discovery_period`` s and subscribed once a publisher exists, with a
QoS adapted to the offers (as rosbag2 does): reliable when every publisher is reliable, transient
local when every publisher is (so latched topics are received), history keep-all by default
(``qos_depth`` 0): DDS then buffers what the executor has not taken yet instead of dropping it.
Subscriptions are raw (CDR bytes go to the bag without deserialization) and each callback drains
its subscription's queue.  log_time is the DDS reception time (wall clock), or with
``use_sim_time`` the node's sim time when the message is taken (as rosbag2 does; a recorder
starved by the CPU stamps late); publish_time is the header stamp.  Timers run on the steady
clock, so discovery and flushing go on while sim time stands still.

Completeness (``dt`` > 0): every message of ``complete_topics`` (default ``ready_topics``, the
graph's lockstep topics) is noted in a :class:`~auv_bringup.step_ledger.StepLedger`; when the
clock's ``/sim/status`` says ``done: N steps`` and every such topic holds every step 0..N-1 the
recorder prints ``recorder: complete: ...`` (the launcher waits for that line before it stops the
publishers).  At the end it prints ``recorder: incomplete: ...`` naming what is missing, if
anything.

SIGINT and SIGTERM both end the recording: the subscriptions are drained (everything DDS delivered
before the signal is written), the bag is closed (summary, indexes, ``metadata.yaml``) and a
one-line summary is printed on stdout.  SIGKILL leaves at most ``flush_period`` s unflushed.
"""

import re
import signal
import subprocess
import sys
import time
from pathlib import Path

from rcl_interfaces.msg import ParameterDescriptor, ParameterType
import rclpy
from rclpy.clock import Clock, ClockType
from rclpy.exceptions import ParameterException
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from std_msgs.msg import String

from auv_bringup.bag import BagError, BagWriter, get_message_class, qos_to_dict
from auv_bringup.step_ledger import (StepLedger, down_steps, parse_done, raw_stamp_ns,
                                     raw_string)

READY_TOPIC = '/sim/ready'          # the lockstep start-up barrier of the graph (base_node)
STATUS_TOPIC = '/sim/status'        # the clock's state: waiting / running / done: N steps ...
ALIVE_TOPIC = '/sim/alive'          # the clock's live set (JSON events), transient local
READY_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                       durability=DurabilityPolicy.TRANSIENT_LOCAL,
                       history=HistoryPolicy.KEEP_LAST)

_MEDIA_TYPES = {'.yaml': 'application/yaml', '.yml': 'application/yaml',
                '.json': 'application/json', '.txt': 'text/plain', '.toml': 'application/toml'}
_DRAIN_MAX = 2000        # messages taken per callback before yielding to the executor


def _descriptor(description, kind=None, read_only=True):
    d = ParameterDescriptor(description=description, read_only=read_only)
    if kind is not None:
        d.type = kind
    return d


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
        return 'auv_bringup ' + version('auv_bringup')
    except Exception:  # noqa: BLE001
        return 'unknown'


def _compile(name, pattern):
    try:
        return re.compile(pattern) if pattern else None
    except re.error as exc:
        raise ValueError(f'parameter {name}: {pattern!r} is not a valid regex ({exc})') from None


def subscription_qos(endpoints, depth: int) -> QoSProfile:
    """rosbag2's ``adapt_request_to_offers`` with a deep (or keep-all) history."""
    reliable = all(e.qos_profile.reliability == ReliabilityPolicy.RELIABLE for e in endpoints)
    latched = all(e.qos_profile.durability == DurabilityPolicy.TRANSIENT_LOCAL for e in endpoints)
    return QoSProfile(
        history=HistoryPolicy.KEEP_LAST if depth > 0 else HistoryPolicy.KEEP_ALL,
        depth=depth if depth > 0 else 1000,
        reliability=ReliabilityPolicy.RELIABLE if reliable else ReliabilityPolicy.BEST_EFFORT,
        durability=DurabilityPolicy.TRANSIENT_LOCAL if latched else DurabilityPolicy.VOLATILE)


class Recorder(Node):
    """Subscribes to the graph's topics and writes them to a :class:`BagWriter`."""

    def __init__(self):
        super().__init__('recorder')
        self._subs = {}
        sa, s = ParameterType.PARAMETER_STRING_ARRAY, Parameter.Type.STRING_ARRAY
        p = self.declare_parameter
        output = p('output', '', _descriptor(
            'bag folder to create; refused when it exists and is not empty '
            "('' = rosbag2_YYYY_MM_DD-HH_MM_SS in the working directory)")).value
        self._topics = set(p('topics', s, _descriptor(
            'exact topic names to record; empty = every topic', sa)).value or [])
        include = p('topic_regex', '', _descriptor(
            "record only topics matching this regex ('' = no restriction)")).value
        exclude = p('exclude_regex', r'^/(rosout|parameter_events)$', _descriptor(
            "never record topics matching this regex ('' = exclude nothing)")).value
        self._include = _compile('topic_regex', include)
        self._exclude = _compile('exclude_regex', exclude)
        period = p('discovery_period', 0.25, _descriptor('topic discovery period, s')).value
        config_files = p('config_files', s, _descriptor(
            'files stored in the bag as MCAP attachments (scenario, vehicle parameters)',
            sa)).value or []
        seed = p('seed', -1, _descriptor('run seed stored in the bag metadata (-1 = none)')).value
        self._depth = int(p('qos_depth', 0, _descriptor(
            'subscription history depth; 0 = keep all (lossless while memory lasts)')).value)
        compression = p('compression', 'zstd', _descriptor(
            'MCAP chunk compression: zstd, lz4 or none')).value
        flush_period = p('flush_period', 1.0, _descriptor(
            'seconds between flushes of the open chunk: at most this much is lost on SIGKILL'
        )).value
        self._ready_topics = set(p('ready_topics', s, _descriptor(
            'topics that must be subscribed, each with a matched publisher, before the '
            "recorder reports its name on /sim/ready (the lockstep clock waits for it)",
            sa)).value or [])
        self._ready_pub = None
        self._sim_time = bool(self.get_parameter('use_sim_time').value)
        dt = float(p('dt', 0.0, _descriptor(
            'lockstep step (s): > 0 checks that the bag holds every step of complete_topics '
            'once the clock is done (0 = no check)')).value)
        complete = list(p('complete_topics', s, _descriptor(
            'topics with one message per step whose completeness is checked (empty = '
            'ready_topics)', sa)).value or []) or sorted(self._ready_topics)
        self.ledger = StepLedger(complete, round(dt * 1e9)) if dt > 0.0 and complete else None
        self.n_steps: int | None = None
        self.completed = False

        if not output:
            output = time.strftime('rosbag2_%Y_%m_%d-%H_%M_%S')
        files = []
        for name in config_files:               # read them all before creating anything
            path = Path(name)
            try:
                files.append((path, path.read_bytes(), int(path.stat().st_mtime * 1e9)))
            except OSError as exc:
                raise BagError(f'{path}: cannot attach config file ({exc.strerror})') from None
        self.bag = BagWriter(output, compression=compression)   # BagError: refused / invalid
        self._store_configuration(files, seed)
        self._subs = {}
        self._skipped = set()
        self._discover()
        steady = Clock(clock_type=ClockType.STEADY_TIME)      # sim time may stand still
        self.create_timer(float(period), self._discover, clock=steady)
        self.create_timer(float(flush_period), self.bag.flush, clock=steady)
        print(f'recorder: recording to {self.bag.path} (discovery every {period} s)', flush=True)

    def _store_configuration(self, files, seed) -> None:
        version = project_version(Path(__file__).resolve().parent)
        info = {'project_version': version, 'seed': str(seed),
                'use_sim_time': str(self._sim_time), 'command_line': ' '.join(sys.argv),
                'started_unix_ns': str(time.time_ns()),
                'config_files': ' '.join(str(p) for p, _, _ in files)}
        for path, data, mtime_ns in files:
            self.bag.add_attachment(path.name, data,
                                    _MEDIA_TYPES.get(path.suffix, 'application/octet-stream'),
                                    mtime_ns)
        self.bag.add_metadata('auv_bringup.run', info)
        for key in ('project_version', 'seed'):
            self.bag.set_custom_data(f'auv_bringup.{key}', info[key])

    def _wanted(self, name: str) -> bool:
        if self._topics and name not in self._topics:
            return False
        if self._include is not None and not self._include.search(name):
            return False
        return not (self._exclude is not None and self._exclude.search(name))

    def _discover(self) -> None:
        for name, types in self.get_topic_names_and_types():
            if name in self._subs or name in self._skipped or not self._wanted(name):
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
        if not self._ready_topics or self._ready_pub is not None:
            return
        for name in self._ready_topics:
            entry = self._subs.get(name)
            if entry is None or entry['sub'].get_publisher_count() < 1:
                return
        self._ready_pub = self.create_publisher(String, READY_TOPIC, READY_QOS)
        self._ready_pub.publish(String(data=self.get_fully_qualified_name()))
        self.get_logger().info(f'ready: {len(self._ready_topics)} topics matched')

    def _subscribe(self, name, msgtype, msg_class, endpoints) -> None:
        type_hash = str(endpoints[0].topic_type_hash)
        channel = self.bag.add_topic(name, msgtype, [qos_to_dict(e.qos_profile)
                                                     for e in endpoints], type_hash)
        qos = subscription_qos(endpoints, self._depth)
        write = self.bag.write_channel
        clock = self.get_clock()
        sim_time = self._sim_time
        entry = {}

        def drain(limit):
            """Take what else is queued on this subscription, without the executor."""
            handle = entry['sub'].handle
            for _ in range(limit):
                with handle:
                    taken = handle.take_message(msg_class, True)
                if taken is None:
                    return
                stamp = clock.now().nanoseconds if sim_time else taken[1]['received_timestamp']
                write(channel, taken[0], stamp)
                if note is not None:
                    note(taken[0])

        note = self._note_hook(name)

        def on_message(data, info):
            write(channel, data, clock.now().nanoseconds if sim_time
                  else info['received_timestamp'])
            if note is not None:
                note(data)
            drain(_DRAIN_MAX)

        entry['sub'] = self.create_subscription(msg_class, name, on_message, qos, raw=True)
        entry['drain'] = drain
        self._subs[name] = entry
        self.get_logger().info(
            f'subscribed to {name} [{msgtype}] {qos.reliability.name.lower()}/'
            f'{qos.durability.name.lower()}')

    def _note_hook(self, name: str):
        """What to do with each message of ``name`` for the completeness check (or None)."""
        ledger = self.ledger
        if ledger is None:
            return None
        if name == STATUS_TOPIC:
            def on_status(data):
                n = parse_done(raw_string(data))
                if n is not None and self.n_steps is None:
                    self.n_steps = n
                    ledger.expect(n)
                    self._check_complete()
            return on_status
        if name == ALIVE_TOPIC:
            def on_alive(data):
                try:
                    ledger.excuse_down(down_steps(raw_string(data)))
                except (ValueError, KeyError, TypeError):
                    self.get_logger().warning(f'{ALIVE_TOPIC}: unreadable live set')
                    return
                if self.n_steps is not None:
                    self._check_complete()
            return on_alive
        if name not in ledger.topics:
            return None

        def on_step(data):
            ledger.add(name, raw_stamp_ns(data))
            if self.n_steps is not None and not self.completed:
                self._check_complete()
        return on_step

    def _check_complete(self) -> None:
        if not self.completed and self.ledger.complete():
            self.completed = True
            self.bag.flush()
            print(f'recorder: complete: every step 0..{self.n_steps - 1} on '
                  f'{len(self.ledger.topics)} lockstep topics', flush=True)

    def completeness_line(self) -> str | None:
        """``recorder: incomplete: ...`` when the check is on and the bag lacks steps."""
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


def main(args=None) -> int:
    """Record until SIGINT or SIGTERM, then drain the queues and close the bag."""
    stop = []
    # rclpy's signal handlers would shut the context down at once, losing what DDS has already
    # delivered but the executor not yet taken.  Ours only note the signal: the loop below ends,
    # the subscriptions are drained and the bag is closed, and no exception ever interrupts a
    # write half-way.  The 0.1 s spin timeout bounds how late the handler runs.
    signal.signal(signal.SIGINT, lambda signum, _: stop.append('SIGINT'))
    signal.signal(signal.SIGTERM, lambda signum, _: stop.append('SIGTERM'))
    rclpy.init(args=args, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = 0
    try:
        try:
            node = Recorder()
        except (ValueError, ParameterException) as exc:   # BagError (output refused), bad param
            print(f'recorder: error: {exc}', file=sys.stderr, flush=True)
            code = 2
        else:
            executor = SingleThreadedExecutor()
            executor.add_node(node)
            while not stop and rclpy.ok():
                executor.spin_once(timeout_sec=0.1)
            node.drain()
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            try:
                line = node.completeness_line()
                if line is not None:
                    print(line, flush=True)
                summary = node.close()
                print(f'recorder: wrote {summary["messages"]} messages on {summary["topics"]} '
                      f'topics to {summary["path"]} ({summary["size_bytes"] / 1e6:.2f} MB, '
                      f'{summary["duration_s"]:.2f} s'
                      + (f', stopped by {stop[0]}' if stop else '') + ')', flush=True)
            finally:
                node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
