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
Player node: replay a bag like ``ros2 bag play``.

``play BAG [--rate R] [--topics T ...] [--start-offset S] [--loop] [--clock [HZ]] [--fast]
[--wait-for-subscribers N] [--remap-prefix /replay] [--recover] [--ros-args ...]``
(``ros2 run auv_bag play``, ``auv bag play`` in this workspace).

Every option is also a node parameter of the same name (:data:`auv_bag.params.PLAYER_SPECS`,
``--ros-args -p rate:=2.0``); an option given on the command line wins.  Messages are published
as the recorded CDR bytes (no deserialization) at their recorded log-time spacing divided by
``rate``, or, with ``--fast`` (``burst``), back to back (:mod:`auv_bag.schedule`).  Publishers
are keep-all and reliable (unless recorded best effort), so DDS holds every message until each
matched subscriber has acknowledged it, and the player waits for those acknowledgements
(``ack_timeout``) before it exits: a burst is lossless.  Each topic is offered with its recorded
QoS: reliable unless every original publisher was best effort, transient local when one was
(latched topics stay latched, history ``latched_depth``).  ``--remap-prefix /replay`` publishes
``/auv0/odom`` as ``/replay/auv0/odom`` (``/clock`` included), so a recorded run can play beside
a live graph.  ``--clock`` republishes the bag's ``/clock`` when it has one, else publishes
``/clock`` from the bag's log time at ``HZ``.

Errors: a bad parameter or option value prints ``FATAL /player: ...`` (as every graph node),
a bag problem (no such bag, truncated or corrupt bag, not a bag, no matching topic) one line
``player: error: ...`` on stderr; both exit with code 2 (argparse too, for a malformed option).
"""

import argparse
import signal
import sys
import time

from auv_bag import schedule
from auv_bag._compat import bounded_teardown, declare_specs, fatal_line, shutdown_rclpy
from auv_bag.base import BagError
from auv_bag.params import build_player, cli_overrides, PLAYER_OPTIONS, PLAYER_SPECS
from auv_bag.qos import is_latched, qos_from_dicts
from auv_bag.reader import BagReader
from auv_bag.schema import get_message_class
import rclpy
from rclpy.duration import Duration
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.qos import HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.signals import SignalHandlerOptions
from rclpy.utilities import remove_ros_args

_SPEC = {s.name: s for s in PLAYER_SPECS}


class PlayerError(ValueError):
    """The options do not fit the bag (e.g. a start offset past its end): like a BagError."""


class ParamError(ValueError):
    """A bad player parameter (reported as a FATAL line); carries the node to destroy."""

    def __init__(self, node, message: str):
        super().__init__(message)
        self.node = node


def build_parser(prog: str = 'play') -> argparse.ArgumentParser:
    """Return the command line: ``BAG`` and one option per parameter of :data:`PLAYER_OPTIONS`."""
    parser = argparse.ArgumentParser(prog=prog, description=__doc__.split('\n')[0])
    parser.add_argument('bag', nargs='?', help=_SPEC['bag'].full_description())
    for flags, (name, kwargs) in PLAYER_OPTIONS.items():
        text = _SPEC[name].full_description()
        if name == 'clock':
            text += ' (HZ: ' + _SPEC['clock_rate'].full_description() + ')'
        parser.add_argument(*flags, dest=name, help=text, **kwargs)
    return parser


def overrides_from_args(ns: argparse.Namespace) -> list:
    """Return the rclpy Parameters for the options given on the command line."""
    return [Parameter(name, value=value) for name, value in cli_overrides(ns).items()]


class Player(Node):
    """Publishes a bag's messages; :meth:`play` blocks until done or stopped."""

    def __init__(self, overrides=(), stop=None):
        super().__init__('player', parameter_overrides=list(overrides),
                         automatically_declare_parameters_from_overrides=True)
        fqn = self.get_fully_qualified_name()
        try:
            self.cfg = build_player(declare_specs(self, PLAYER_SPECS, fqn), fqn)
        except ValueError as exc:
            raise ParamError(self, ' '.join(str(exc).split())) from None
        self._stop = stop if stop is not None else []
        self.rate, self.fast, self.prefix = self.cfg.rate, self.cfg.fast, self.cfg.remap_prefix
        self.reader = BagReader(self.cfg.bag, recover=self.cfg.recover)
        for warning in self.reader.warnings:
            print(f'player: warning: {warning}', file=sys.stderr, flush=True)
        self.topics, self.synth_clock = self._select_topics()
        self.start_ns = self.reader.start_time_ns + self.cfg.start_offset_ns
        if self.cfg.start_offset_ns < 0 or self.start_ns > self.reader.end_time_ns:
            raise PlayerError(f'start_offset {self.cfg.start_offset_ns / 1e9} s is outside the '
                              f'bag (duration {self.reader.duration_ns / 1e9:.3f} s)')
        self._pubs, self._latched, self._keep_all = {}, set(), set()
        self._warned_lost = False                   # corrupt chunks skipped: said once
        self._make_publishers()
        self._clock_pub = None
        if self.synth_clock:
            from rosgraph_msgs.msg import Clock
            self._clock_cls = Clock
            self._clock_pub = self.create_publisher(
                Clock, self.prefix + '/clock',
                QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE))
        self.published = 0

    def _select_topics(self) -> tuple[list, bool]:
        """(topics to play, whether /clock is synthesized); BagError when nothing fits."""
        available = self.reader.topics()
        wanted = list(self.cfg.topics) or sorted(available)
        unknown = [t for t in wanted if t not in available]
        if unknown:
            raise BagError(f'{self.reader.path}: no topic {unknown[0]} in the bag (expected one '
                           f'of: {", ".join(sorted(available)) or "none"})')
        synth = False
        if self.cfg.clock:
            if '/clock' not in available:
                synth = True
            elif '/clock' not in wanted:
                wanted.append('/clock')
        topics = [t for t in wanted if available[t].count > 0 or is_latched(available[t].qos)]
        if not topics or sum(available[t].count for t in topics) == 0:
            raise BagError(f'{self.reader.path}: no messages to play on '
                           f'{", ".join(wanted) or "any topic"} (found '
                           f'{self.reader.message_count} messages in the bag)')
        return topics, synth

    def _make_publishers(self) -> None:
        """One publisher per played topic with its recorded QoS (the installed types only)."""
        available = self.reader.topics()
        for name in self.topics:
            info = available[name]
            try:
                cls = get_message_class(info.type)
            except BagError as exc:
                self.get_logger().warning(f'{name}: {exc}; not played')
                continue
            latched = is_latched(info.qos)
            depth = self.cfg.latched_depth if latched else self.cfg.qos_depth
            qos = qos_from_dicts(info.qos, depth=depth, keep_all=self.fast or depth <= 0)
            if latched:
                self._latched.add(name)
            self._pubs[name] = self.create_publisher(cls, self.prefix + name, qos)
            if qos.history == HistoryPolicy.KEEP_ALL:
                self._keep_all.add(name)
        if not self._pubs:
            raise BagError(f'{self.reader.path}: none of the topic types is installed')

    # -- helpers
    def stopped(self) -> bool:
        return bool(self._stop) or not rclpy.ok(context=self.context)

    def _publish_clock(self, bag_ns: int) -> None:
        msg = self._clock_cls()
        msg.clock.sec, msg.clock.nanosec = divmod(int(bag_ns), 1_000_000_000)
        self._clock_pub.publish(msg)

    def wait_for_subscribers(self) -> None:
        n = self.cfg.wait_for_subscribers
        if n <= 0:
            return
        pubs = list(self._pubs.values()) + ([self._clock_pub] if self._clock_pub else [])
        deadline = time.monotonic() + self.cfg.wait_timeout
        while not self.stopped():
            missing = [p.topic_name for p in pubs if p.get_subscription_count() < n]
            if not missing:
                return
            if time.monotonic() > deadline:
                self.get_logger().warning(
                    f'after {self.cfg.wait_timeout} s still fewer than {n} subscribers '
                    f'on {", ".join(missing)}; playing anyway')
                return
            time.sleep(0.02)

    def _sleep_until(self, target_ns: int) -> None:
        """Sleep until monotonic ``target_ns`` in slices of 50 ms (a signal ends it)."""
        while not self.stopped():
            now = time.monotonic_ns()
            if now >= target_ns:
                return
            time.sleep(min(0.05, (target_ns - now) / 1e9))

    def _republish_latched_before(self, start_ns: int) -> None:
        """With a start offset, latched topics still get their last value from before it."""
        latched = sorted(self._latched)
        if not latched or start_ns <= self.reader.start_time_ns:
            return
        before = self.reader.raw_messages(latched, end_ns=start_ns)
        for m in schedule.last_per_topic(before).values():
            self._pubs[m.topic].publish(m.data)
            self.published += 1

    def _play_once(self) -> None:
        period = self.cfg.clock_period_ns if self._clock_pub is not None else None
        wall0 = time.monotonic_ns()
        self._republish_latched_before(self.start_ns)
        messages = self.reader.raw_messages(sorted(self._pubs), start_ns=self.start_ns)
        for event in schedule.timeline(messages, self.start_ns, self.rate, self.fast, period):
            if self.stopped():
                return
            if not self.fast:
                if schedule.superseded(event, time.monotonic_ns() - wall0, period):
                    continue
                self._sleep_until(wall0 + event.due_ns)
                if self.stopped():
                    return
            if isinstance(event, schedule.Tick):
                self._publish_clock(event.bag_ns)
            else:
                self._pubs[event.message.topic].publish(event.message.data)
                self.published += 1
        lost = self.reader.integrity_line()
        if lost is not None and not self._warned_lost:
            self._warned_lost = True
            print(f'player: warning: {self.cfg.bag}: {lost}', file=sys.stderr, flush=True)

    def play(self) -> int:
        """Play (and loop) until done or stopped; returns the number of messages published."""
        while not self.stopped():
            self._play_once()
            if not self.cfg.loop:
                break
        return self.published

    def wait_for_acks(self) -> None:
        """
        Before the publishers go away, let reliable subscribers acknowledge what they got.

        Keep-all topics: up to ``ack_timeout`` s (DDS retransmits until acknowledged, so this is
        what makes a burst lossless; it returns within milliseconds once everything arrived).
        Keep-last topics (latched ones): up to ``linger`` s.
        """
        for names, timeout in ((self._keep_all, self.cfg.ack_timeout),
                               (set(self._pubs) - self._keep_all, self.cfg.linger)):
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


def _run(node: Player, stop: list) -> None:
    """Announce, wait for subscribers, play, wait for acknowledgements, report."""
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
          + (f' (waited {t1 - t0:.2f} s for subscribers)'
             if node.cfg.wait_for_subscribers > 0 else '')
          + (f', stopped by {stop[0]}' if stop else ''), flush=True)


def main(args=None) -> int:
    argv = list(sys.argv if args is None else args)
    ns = build_parser().parse_args(remove_ros_args(argv)[1:])   # exits 2 on a bad option
    stop = []
    # our handlers only note the signal; the play loop checks it between messages and sleeps in
    # slices of at most 50 ms (rclpy's own handlers would shut the context down under it)
    signal.signal(signal.SIGINT, _note_signal(stop))
    signal.signal(signal.SIGTERM, _note_signal(stop))
    rclpy.init(args=argv, signal_handler_options=SignalHandlerOptions.NO)
    node, code = None, 0
    try:
        node = Player(overrides_from_args(ns), stop)
        _run(node, stop)
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    except ParamError as exc:
        fatal_line(exc.node.get_fully_qualified_name(), str(exc))
        exc.node.destroy_node()
        code = 2
    except (BagError, PlayerError) as exc:
        print(f'player: error: {str(exc).splitlines()[0]}', file=sys.stderr, flush=True)
        code = 2
    except Exception:  # noqa: BLE001 - publishing races the context shutdown of a signal
        if not stop:
            raise
    finally:
        with bounded_teardown():
            if node is not None:
                node.destroy_node()
            shutdown_rclpy()
    return code


if __name__ == '__main__':
    sys.exit(main())
