"""Player node: replay a bag like ``ros2 bag play``.

``player BAG [--rate R] [--topics T ...] [--start-offset S] [--loop] [--clock [HZ]] [--fast]
[--wait-for-subscribers N] [--remap-prefix /replay] [--recover] [--ros-args ...]``

Every option is also a node parameter of the same name (``--ros-args -p rate:=2.0``); an option
given on the command line wins.  Messages are published as the recorded CDR bytes (no
deserialization) at their recorded log-time spacing divided by ``rate``, or, with ``--fast``
(``burst``), back to back.  Publishers are keep-all and reliable (unless recorded best effort),
so DDS holds every message until each matched subscriber has acknowledged it, and the player
waits for those acknowledgements (``ack_timeout``) before it exits: a burst is lossless.  Each
topic is offered with its recorded QoS: reliable unless every original publisher was best
effort, transient local when one was (latched topics stay latched, history ``latched_depth``).
``--remap-prefix /replay`` publishes ``/auv0/odom`` as ``/replay/auv0/odom`` (``/clock``
included), so a recorded run can play beside a live graph.  ``--clock`` republishes the bag's
``/clock`` when it has one, else publishes ``/clock`` from the bag's log time at ``HZ``.

Errors (no such bag, truncated or corrupt bag, not a bag, no matching topic, bad option) print
one line ``player: error: ...`` on stderr and exit with code 2.
"""

import argparse
import signal
import sys
import time

from rcl_interfaces.msg import ParameterDescriptor, ParameterType
import rclpy
from rclpy.duration import Duration
from rclpy.exceptions import ParameterException, ParameterUninitializedException
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

from auv_bringup.bag import BagError, BagReader, get_message_class, is_latched, qos_from_dicts

# name: (default, description); the CLI mirrors these
_PARAMS = {
    'bag': ('', 'bag folder, its metadata.yaml or an .mcap file'),
    'rate': (1.0, 'playback rate factor (2.0 = twice as fast as recorded)'),
    'topics': (None, 'topics to play (exact names); empty = all'),
    'start_offset': (0.0, 'seconds into the bag to start from'),
    'loop': (False, 'play again from the start when done, until stopped'),
    'clock': (False, "publish /clock (the bag's own /clock if recorded, else synthesized)"),
    'clock_rate': (100.0, 'Hz of the synthesized /clock'),
    'fast': (False, 'burst: publish as fast as subscribers take it (keep-all reliable)'),
    'wait_for_subscribers': (0, 'before starting, wait until every topic has this many '
                                'matched subscribers'),
    'wait_timeout': (10.0, 'seconds to wait for subscribers before playing anyway'),
    'remap_prefix': ('', "publish every topic under this prefix, e.g. '/replay'"),
    'recover': (False, 'play a bag whose recorder was killed (linear read of complete chunks)'),
    'qos_depth': (0, 'history depth of the (non-latched) publishers; 0 = keep all, so DDS '
                     'keeps every message until each reliable subscriber has acknowledged it'),
    'latched_depth': (1, 'history depth of transient-local publishers (late joiners get these)'),
    'ack_timeout': (30.0, 'at the end, seconds to wait for reliable subscribers to acknowledge '
                          'the keep-all topics (returns as soon as they have)'),
    'linger': (1.0, 'at the end, seconds to wait for acknowledgements on keep-last topics'),
}


class PlayerError(ValueError):
    """A bad option: reported like a BagError."""


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog='player', description=__doc__.split('\n')[0])
    parser.add_argument('bag', nargs='?', help=_PARAMS['bag'][1])
    parser.add_argument('--rate', '-r', type=float, help=_PARAMS['rate'][1])
    parser.add_argument('--topics', nargs='+', metavar='TOPIC', help=_PARAMS['topics'][1])
    parser.add_argument('--start-offset', type=float, dest='start_offset', metavar='S',
                        help=_PARAMS['start_offset'][1])
    parser.add_argument('--loop', '-l', action='store_true', default=None,
                        help=_PARAMS['loop'][1])
    parser.add_argument('--clock', nargs='?', type=float, const=-1.0, metavar='HZ',
                        help=_PARAMS['clock'][1] + ' (HZ: ' + _PARAMS['clock_rate'][1] + ')')
    parser.add_argument('--fast', '--burst', action='store_true', default=None,
                        help=_PARAMS['fast'][1])
    parser.add_argument('--wait-for-subscribers', type=int, dest='wait_for_subscribers',
                        metavar='N', help=_PARAMS['wait_for_subscribers'][1])
    parser.add_argument('--wait-timeout', type=float, dest='wait_timeout', metavar='S',
                        help=_PARAMS['wait_timeout'][1])
    parser.add_argument('--remap-prefix', dest='remap_prefix', metavar='PREFIX',
                        help=_PARAMS['remap_prefix'][1])
    parser.add_argument('--recover', action='store_true', default=None,
                        help=_PARAMS['recover'][1])
    parser.add_argument('--qos-depth', type=int, dest='qos_depth', metavar='N',
                        help=_PARAMS['qos_depth'][1])
    parser.add_argument('--ack-timeout', type=float, dest='ack_timeout', metavar='S',
                        help=_PARAMS['ack_timeout'][1])
    parser.add_argument('--linger', type=float, metavar='S', help=_PARAMS['linger'][1])
    return parser


def overrides_from_args(ns: argparse.Namespace) -> list:
    """Parameters for the options given on the command line."""
    out = []
    for name in _PARAMS:
        value = getattr(ns, name, None)
        if name == 'clock' and value is not None:
            out.append(Parameter('clock', value=True))
            if value > 0:
                out.append(Parameter('clock_rate', value=float(value)))
            continue
        if value is not None:
            out.append(Parameter(name, value=list(value) if name == 'topics' else value))
    return out


class Player(Node):
    """Publishes a bag's messages; :meth:`play` blocks until done or stopped."""

    def __init__(self, overrides=(), stop=None):
        super().__init__('player', parameter_overrides=list(overrides))
        for name, (default, text) in _PARAMS.items():
            if name == 'topics':
                self.declare_parameter(name, Parameter.Type.STRING_ARRAY, ParameterDescriptor(
                    description=text, read_only=True,
                    type=ParameterType.PARAMETER_STRING_ARRAY))
            else:
                self.declare_parameter(name, default, ParameterDescriptor(
                    description=text, read_only=True))

        def get(name):
            try:
                return self.get_parameter(name).value
            except ParameterUninitializedException:      # a STRING_ARRAY never set
                return None

        self._stop = stop if stop is not None else []
        self.rate = float(get('rate'))
        self.fast = bool(get('fast'))
        self.loop = bool(get('loop'))
        self.offset_ns = int(float(get('start_offset')) * 1e9)
        self.linger = float(get('linger'))
        self.ack_timeout = float(get('ack_timeout'))
        prefix = get('remap_prefix') or ''
        if not self.fast and not self.rate > 0.0:
            raise PlayerError(f'rate must be > 0, found {self.rate}')
        if prefix and (not prefix.startswith('/') or prefix.endswith('/') and prefix != '/'):
            raise PlayerError(f"remap_prefix must look like '/replay', found {prefix!r}")
        self.prefix = prefix.rstrip('/')
        if not get('bag'):
            raise PlayerError('no bag given (player BAG or -p bag:=PATH)')
        self.reader = BagReader(get('bag'), recover=bool(get('recover')))
        for warning in self.reader.warnings:
            print(f'player: warning: {warning}', file=sys.stderr, flush=True)
        available = self.reader.topics()
        wanted = list(get('topics') or []) or sorted(available)
        unknown = [t for t in wanted if t not in available]
        if unknown:
            raise BagError(f'{self.reader.path}: no topic {unknown[0]} in the bag (expected one '
                           f'of: {", ".join(sorted(available)) or "none"})')
        self.synth_clock = False
        self.clock_period_ns = int(1e9 / max(1e-3, float(get('clock_rate'))))
        if get('clock'):
            if '/clock' in available:
                if '/clock' not in wanted:
                    wanted.append('/clock')
            else:
                self.synth_clock = True
        self.topics = [t for t in wanted if available[t].count > 0 or is_latched(available[t].qos)]
        if not self.topics or sum(available[t].count for t in self.topics) == 0:
            raise BagError(f'{self.reader.path}: no messages to play on '
                           f'{", ".join(wanted) or "any topic"} (found '
                           f'{self.reader.message_count} messages in the bag)')
        self.start_ns = self.reader.start_time_ns + self.offset_ns
        if self.offset_ns < 0 or self.start_ns > self.reader.end_time_ns:
            raise PlayerError(f'start_offset {self.offset_ns / 1e9} s is outside the bag '
                              f'(duration {self.reader.duration_ns / 1e9:.3f} s)')
        self._pubs = {}
        self._latched = set()
        self._keep_all = set()
        for name in self.topics:
            info = available[name]
            try:
                cls = get_message_class(info.type)
            except BagError as exc:
                self.get_logger().warning(f'{name}: {exc}; not played')
                continue
            latched = is_latched(info.qos)
            depth = int(get('latched_depth')) if latched else int(get('qos_depth'))
            qos = qos_from_dicts(info.qos, depth=depth, keep_all=self.fast or depth <= 0)
            if latched:
                self._latched.add(name)
            self._pubs[name] = self.create_publisher(cls, self.prefix + name, qos)
            if qos.history == HistoryPolicy.KEEP_ALL:
                self._keep_all.add(name)
        if not self._pubs:
            raise BagError(f'{self.reader.path}: none of the topic types is installed')
        self._clock_pub = None
        if self.synth_clock:
            from rosgraph_msgs.msg import Clock
            self._clock_cls = Clock
            self._clock_pub = self.create_publisher(
                Clock, self.prefix + '/clock',
                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self._wait_n = int(get('wait_for_subscribers'))
        self._wait_timeout = float(get('wait_timeout'))
        self.published = 0

    # -- helpers
    def stopped(self) -> bool:
        return bool(self._stop) or not rclpy.ok(context=self.context)

    def _publish_clock(self, bag_ns: int) -> None:
        msg = self._clock_cls()
        msg.clock.sec, msg.clock.nanosec = divmod(int(bag_ns), 1_000_000_000)
        self._clock_pub.publish(msg)

    def wait_for_subscribers(self) -> None:
        if self._wait_n <= 0:
            return
        pubs = list(self._pubs.values()) + ([self._clock_pub] if self._clock_pub else [])
        deadline = time.monotonic() + self._wait_timeout
        while not self.stopped():
            missing = [p.topic_name for p in pubs if p.get_subscription_count() < self._wait_n]
            if not missing:
                return
            if time.monotonic() > deadline:
                self.get_logger().warning(
                    f'after {self._wait_timeout} s still fewer than {self._wait_n} subscribers '
                    f'on {", ".join(missing)}; playing anyway')
                return
            time.sleep(0.02)

    def _sleep_until(self, target_ns: int, wall0: int) -> None:
        """Sleep until monotonic ``target_ns``, publishing the synthesized clock meanwhile."""
        while not self.stopped():
            now = time.monotonic_ns()
            if self._clock_pub is not None and now >= self._next_tick:
                self._publish_clock(self.start_ns + int((now - wall0) * self.rate))
                self._next_tick = now + self.clock_period_ns
            if now >= target_ns:
                return
            wake = target_ns if self._clock_pub is None else min(target_ns, self._next_tick)
            time.sleep(min(0.05, max(0.0, (wake - now) / 1e9)))

    def _republish_latched_before(self, start_ns: int) -> None:
        """With a start offset, latched topics still get their last value from before it."""
        last = {}
        latched = sorted(self._latched)
        if not latched or start_ns <= self.reader.start_time_ns:
            return
        for m in self.reader.raw_messages(latched, end_ns=start_ns):
            last[m.topic] = m
        for m in last.values():
            self._pubs[m.topic].publish(m.data)
            self.published += 1

    def play(self) -> int:
        """Play (and loop) until done or stopped; returns the number of messages published."""
        selection = sorted(self._pubs)
        while not self.stopped():
            wall0 = time.monotonic_ns()
            self._next_tick = wall0
            self._last_clock_bag = None
            self._republish_latched_before(self.start_ns)
            for m in self.reader.raw_messages(selection, start_ns=self.start_ns):
                if self.stopped():
                    break
                if self.fast:
                    if self._clock_pub is not None and (
                            self._last_clock_bag is None
                            or m.log_time_ns - self._last_clock_bag >= self.clock_period_ns):
                        self._publish_clock(m.log_time_ns)
                        self._last_clock_bag = m.log_time_ns
                else:
                    self._sleep_until(wall0 + int((m.log_time_ns - self.start_ns) / self.rate),
                                      wall0)
                    if self.stopped():
                        break
                self._pubs[m.topic].publish(m.data)
                self.published += 1
            if not self.loop:
                break
        return self.published

    def wait_for_acks(self) -> None:
        """Before the publishers go away, let reliable subscribers acknowledge what they got.

        Keep-all topics: up to ``ack_timeout`` s (DDS retransmits until acknowledged, so this is
        what makes a burst lossless; it returns within milliseconds once everything arrived).
        Keep-last topics (latched ones): up to ``linger`` s.
        """
        for names, timeout in ((self._keep_all, self.ack_timeout),
                               (set(self._pubs) - self._keep_all, self.linger)):
            deadline = time.monotonic() + timeout
            for name in sorted(names):
                remaining = deadline - time.monotonic()
                if remaining <= 0 or self._stop:
                    break
                try:
                    self._pubs[name].wait_for_all_acked(
                        Duration(nanoseconds=int(remaining * 1e9)))
                except Exception:  # noqa: BLE001 - context gone: nothing left to wait for
                    return


def _note_signal(holder):
    def handler(signum, _frame):
        holder.append(signal.Signals(signum).name)
    return handler


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    ns = build_parser().parse_args(remove_ros_args(argv)[1:])   # exits 2 on a bad option
    stop = []
    # our handlers only note the signal; the play loop checks it between messages and sleeps in
    # slices of at most 50 ms (rclpy's own handlers would shut the context down under it)
    signal.signal(signal.SIGINT, _note_signal(stop))
    signal.signal(signal.SIGTERM, _note_signal(stop))
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node = None
    code = 0
    try:
        node = Player(overrides_from_args(ns), stop)
        print(f'player: playing {sum(node.reader.topics()[t].count for t in node._pubs)} '
              f'messages on {len(node._pubs)} topics from {node.reader.path} '
              + ('(fast)' if node.fast else f'(rate {node.rate:g})')
              + (f' as {node.prefix}/...' if node.prefix else ''), flush=True)
        t0 = time.monotonic()
        node.wait_for_subscribers()
        t1 = time.monotonic()
        count = node.play()
        t2 = time.monotonic()
        if not stop:
            node.wait_for_acks()
        print(f'player: published {count} messages in {t2 - t1:.2f} s'
              + (f' (waited {t1 - t0:.2f} s for subscribers)' if node._wait_n > 0 else '')
              + (f', stopped by {stop[0]}' if stop else ''), flush=True)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except (BagError, PlayerError, ParameterException) as exc:
        print(f'player: error: {str(exc).splitlines()[0]}', file=sys.stderr, flush=True)
        code = 2
    except Exception:  # noqa: BLE001 - publishing races the context shutdown of a signal
        if not stop:
            raise
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(main())
