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
The base of every node of the graph: parameters, start-up, time, diagnostics, inputs.

* Parameters: :class:`GraphNode` declares the package's ``SPECS`` with
  :func:`auv_common.ros.params.declare_specs` (validated, with descriptors) and calls the
  package's ``build(flat, source)``, which returns the node's frozen config.  A
  ``ValueError`` becomes :class:`~auv_common.ros.params.ParamError`;
  :func:`auv_common.ros.main.main_for` prints ONE line ``FATAL <node fqn>: <message>``
  and exits 2 (no traceback).
* Start-up (lockstep needs every message delivered, and DDS drops what a writer publishes
  before it has matched a reader): a node lists the endpoints it needs matched with
  :meth:`GraphNode.expect` (the consumers come from :mod:`auv_common.core.topics`); a
  wall-clock timer polls the matches and, once complete, publishes the node's fully
  qualified name on the transient-local ``/sim/ready``.  The sim clock starts ``t_0``
  when every expected name is there.
* Time: every node runs with ``use_sim_time`` true; lockstep nodes are driven by the
  arrival of their inputs (matched by stamp, buffered in a
  :class:`~auv_common.core.lockstep.StepInbox`), realtime nodes by ``/clock`` ticks
  (:meth:`GraphNode.on_tick`).  A watchdog logs ONE warning when a step waits longer than
  ``INPUT_WARN_S`` wall seconds, naming the missing topics and stamp.
* Inputs: :meth:`GraphNode.screen` runs :func:`~auv_common.core.lockstep.screen_message`
  and counts what it drops or rejects (``rejected_<reason>:<topic>`` on /diagnostics).
* Who publishes the inputs: :meth:`GraphNode.subscribe_input` makes a raw subscription
  (:class:`~auv_common.ros.gid.GidSubscription`) whose every message is checked, by its
  publisher's GID, against the node the topic table names as the topic's producer
  (:func:`auv_common.core.topics.producers`, decided once per GID by
  :class:`~auv_common.core.trust.PublisherCheck`; the parameter ``trusted_publishers``
  adds names).  A message of any other publisher never reaches the node: it is counted
  (``rejected_foreign:<topic>``, ``rejected_duplicate:<topic>``); in lockstep the node
  then stops (:meth:`GraphNode.halt`): one line ``FATAL <fqn>: <topic>: foreign publisher:
  node <name> (gid ...)`` on stderr, /diagnostics once more, exit :data:`EXIT_UNTRUSTED`.
* ``/diagnostics`` every :data:`DIAG_EVERY` steps (:meth:`GraphNode.step_done`).
"""

from __future__ import annotations

import time
from typing import Callable, Sequence

from auv_common.core import topics as T
from auv_common.core.codecs import dt_to_ns, raw_step
from auv_common.core.lockstep import (alive_at, FUTURE_STEPS, parse_alive,  # noqa: F401
                                      REJECTED, RejectInput, screen_message, StepInbox)

from auv_common.core.params_spec import ParamSpec
from auv_common.core.trust import FOREIGN, PENDING, PublisherCheck, TRUSTED
from auv_common.ros.gid import endpoint_gid, GidSubscription
from auv_common.ros.local_bus import current_bus, LocalPublisher, LocalSubscription
from auv_common.ros.params import declare_specs, fatal_line, ParamError, source_of
from auv_common.ros.qos import (DIAG_QOS, LATCHED_QOS, LOCKSTEP_PUB_QOS,  # noqa: F401
                                LOCKSTEP_QOS, READY_READER_QOS)
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rclpy.clock import Clock, ClockType
from rclpy.duration import Duration
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy
from rclpy.serialization import deserialize_message
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import String

READY_TOPIC = T.topic('ready')
STATUS_TOPIC = T.topic('status')
ALIVE_TOPIC = T.topic('alive')
LATE_REPUBLISH_S = 0.5          # wall s without output before a late subscriber gets it
DIAG_EVERY = 50                 # steps between /diagnostics messages
INPUT_WARN_S = 10.0             # wall s a step may wait for its inputs before a warning
READY_POLL_S = 0.02             # wall s between endpoint-match checks at start-up
PENDING_POLL_S = 0.05           # wall s between graph look-ups of a publisher not named yet
EXIT_UNTRUSTED = 3              # exit code of a lockstep node that saw a foreign publisher
HALT_LINGER_S = 0.5             # wall s a halted node stays up so its last messages get out
HALT_ACK_S = 3.0                # ... and at most this long for their acknowledgements
_UNKNOWN_NAMES = ('', '_NODE_NAME_UNKNOWN_')


def steady_clock() -> Clock:
    return Clock(clock_type=ClockType.STEADY_TIME)


def _fqn(namespace: str, name: str) -> str:
    return f'{namespace.rstrip("/")}/{name}'


class GraphNode(Node):
    """
    Base of every node of the graph (see the module docstring).

    Subclasses call ``super().__init__(name, specs, build, namespace=...)`` and get
    ``self.flat`` (validated parameters), ``self.config`` (= ``build(flat, source)``),
    ``self.dt``, ``self.dt_ns``, ``self.realtime``, ``self.inbox`` (a
    :class:`~auv_common.core.lockstep.StepInbox` for their lockstep inputs); then create
    their endpoints, call :meth:`expect` for each that must be matched before the run, and
    finally :meth:`announce_when_ready`.
    """

    wants_ticks = True      # realtime mode: subscribe to /clock, get on_tick() calls

    def __init__(self, node_name: str, specs: Sequence[ParamSpec],
                 build: Callable[[dict, str], object] | None, *,
                 namespace: str | None = None, use_sim_time: bool = True, context=None):
        overrides = [Parameter('use_sim_time', value=use_sim_time)]
        super().__init__(node_name, namespace=namespace, parameter_overrides=overrides,
                         context=context,
                         automatically_declare_parameters_from_overrides=True)
        self.fqn = self.get_fully_qualified_name()
        source = source_of(self.fqn)
        try:
            self.flat = declare_specs(self, specs, source)
            self.config = build(self.flat, source) if build is not None else None
        except ValueError as exc:
            raise ParamError(self, self.fqn, ' '.join(str(exc).split())) from None
        self._check_index_namespace(source)
        self.dt = float(self.flat.get('dt', 0.1))
        self.dt_ns = dt_to_ns(self.dt)
        self.realtime = self.flat.get('mode', 'lockstep') == 'realtime'
        self.done = Future()            # set when the node wants its process to end
        self.exit_code = 0
        self._steady = steady_clock()
        self._expect: list[tuple[object, int, str, tuple]] = []
        self._ready_pub = self.create_publisher(String, READY_TOPIC, LATCHED_QOS)
        self._diag_pub = self.create_publisher(DiagnosticArray, '/diagnostics', DIAG_QOS)
        self._diag = DiagnosticArray()
        self._diag_status = DiagnosticStatus(name=self.fqn, hardware_id=self.fqn)
        self._diag.status = [self._diag_status]
        self.is_ready = False
        self.n_steps_done = 0
        self.n_stale = 0
        self.inbox = StepInbox()
        self.n_held_realtime = 0        # realtime: ticks computed without a fresh input
        self._t_wait = None             # wall time the current step started waiting
        self._wait_sum = 0.0
        self._wait_max = 0.0
        self._warned_step = -1
        self._t_created = time.monotonic()
        self._ready_warned = 0.0
        self._ready_timer = None
        self._watchdog = None
        self._tick_sub = None
        self.tick_k = -1                # realtime: latest /clock step
        self.rejects: dict[str, int] = {}   # 'rejected_<reason>:<topic>' -> count
        self.core_errors = 0
        self.alive_hist: dict[int, list] = {}   # vehicle -> [(from step, alive bool)]
        self._alive_sub = None
        self._republish: list = []      # [publisher, last bytes, subscription count]
        self._republish_timer = None
        self._checked: list = []        # [(GidSubscription, PublisherCheck)]
        self._local_subs: list = []     # inputs served in-process (a container's LocalBus)
        self._pending: dict = {}        # (topic, gid) -> (check, callback, [bytes])
        self._pending_timer = None
        self._warned_gids: set = set()
        self.halted = False             # a foreign publisher stopped the node (lockstep)

    def _check_index_namespace(self, source: str) -> None:
        """Check that a per-vehicle node in ``/auvN`` has ``index`` N."""
        ns = self.get_namespace()
        if 'index' not in self.flat or not (ns.startswith('/auv') and ns[4:].isdigit()):
            return
        if int(ns[4:]) != self.flat['index']:
            raise ParamError(self, self.fqn, f'{source}: parameter index: expected '
                             f'{int(ns[4:])} (namespace {ns}), found {self.flat["index"]}')

    # ---- time helpers ------------------------------------------------------------------
    def t_of(self, k: int) -> float:
        """Float sim time of step k, exactly as the runner computes it (``k * dt``)."""
        return k * self.dt

    def ns_of(self, k: int) -> int:
        return k * self.dt_ns

    # ---- start-up ----------------------------------------------------------------------
    def expect(self, endpoint, count: int = 0, label: str | None = None,
               consumers: Sequence[str] = ()) -> None:
        """
        Require ``count`` matched peers on a publisher/subscription before ready.

        ``consumers`` (publishers): the fully qualified names of the graph nodes that read
        the topic.  A bare count of matched subscribers can be met by a reader outside the
        graph (the recorder, a test probe, ``ros2 topic echo``) while a consumer is not yet
        matched, and the first message would not reach it; so a publisher with consumers
        is ready only when each of them has a subscription on the topic in the ROS graph
        and the matched count covers ``count`` plus every reader of another node that the
        graph knows on the topic (that can match).  A dead consumer's subscription left in
        the graph (SIGKILL, until its lease ends) neither blocks nor counts.
        With the parameter ``wait_for_consumers`` false, one matched reader of any name
        (observers are not waited for either).

        The parameter ``observers`` (fqns: the recorder, a test probe) names readers outside
        the graph that read every per-step topic (:func:`auv_common.core.topics.is_per_step`):
        a publisher of such a topic also waits for each of them, as for a consumer.  Without
        that, an observer could see the writer (and report ready) before the writer had
        matched it, and the writer would publish ``t_0`` to nobody there.
        """
        name = endpoint.topic_name if isinstance(endpoint, Publisher) else ''  # '': not per-step
        want, consumers = T.readers_to_wait_for(name, count, consumers,
                                                self.flat.get('observers'),
                                                self.flat.get('wait_for_consumers', True))
        if want > 0:
            self._expect.append((endpoint, want, label or endpoint.topic_name,
                                 tuple(consumers)))

    def unmatched(self) -> list[str]:
        out = []
        for ep, want, label, consumers in self._expect:
            if not isinstance(ep, Publisher):
                have = ep.get_publisher_count()
                if have < want:
                    out.append(f'{label} ({have}/{want} publishers)')
                continue
            have = ep.get_subscription_count()
            unseen, foreign = [], 0
            local = ep.local_readers() if isinstance(ep, LocalPublisher) else ()
            if local:                   # readers in this process take it without DDS
                want = max(want - len(local), 0)
                if want == 0:
                    continue
            if consumers:
                info = self.get_subscriptions_info_by_topic(ep.topic_name)
                names = [_fqn(i.node_namespace, i.node_name) for i in info]
                unseen = [c for c in consumers if c not in names and c not in local]
                # readers outside the graph are matched on top of the consumers' (a
                # transient-local one cannot match a volatile writer: not waited for)
                foreign = sum(1 for i, n in zip(info, names) if n not in consumers and
                              i.qos_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL)
            if have < want + foreign or unseen:
                text = f'{label} ({have}/{want + foreign} subscribers'
                out.append(text + (f'; not yet seen: {", ".join(unseen)})' if unseen else ')'))
        return out

    def create_publisher(self, msg_type, topic, qos_profile, **kwargs):
        """
        ``Node.create_publisher``; in a container, a :class:`LocalPublisher`.

        Its messages also go to the inputs of this process's nodes that are served
        in-process (:mod:`auv_common.ros.local_bus`).
        """
        bus = current_bus()
        if bus is None or 'publisher_class' in kwargs:
            return super().create_publisher(msg_type, topic, qos_profile, **kwargs)
        pub = super().create_publisher(msg_type, topic, qos_profile,
                                       publisher_class=LocalPublisher, **kwargs)
        pub.attach(bus, self)
        return pub

    def announce_when_ready(self) -> None:
        """Start polling the endpoint matches; publish on /sim/ready when complete."""
        if self.realtime and self.wants_ticks:
            self._tick_sub = self.subscribe_input(ClockMsg, '/clock', self._on_tick_msg)
        self._ready_timer = self.create_timer(READY_POLL_S, self._check_ready,
                                              clock=self._steady)
        self._watchdog = self.create_timer(1.0, self._watch, clock=self._steady)

    def _check_ready(self) -> None:
        missing = self.unmatched()
        if missing:
            now = time.monotonic()
            if now - self._t_created > 10.0 and now - self._ready_warned > 10.0:
                self._ready_warned = now
                self.get_logger().warning('not ready after %.0f s: waiting for %s' % (
                    now - self._t_created, ', '.join(missing)))
            return
        self._ready_timer.cancel()
        self.destroy_timer(self._ready_timer)
        self._ready_timer = None
        self.is_ready = True
        self._ready_pub.publish(String(data=self.fqn))
        self._t_wait = time.monotonic()
        self.on_ready()

    def on_ready(self) -> None:
        """Run when every expected endpoint is matched and the name is on /sim/ready (hook)."""

    # ---- realtime ----------------------------------------------------------------------
    def _on_tick_msg(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        if k > self.tick_k:
            self.tick_k = k
        self.on_tick(k)

    def on_tick(self, k: int) -> None:
        """Run when /clock says t_k (hook, realtime mode)."""

    # ---- watchdog and diagnostics ------------------------------------------------------
    def missing_inputs(self) -> list[str]:
        """Return the inputs (topic @ stamp) the current lockstep step still waits for (hook)."""
        return []

    def _watch(self) -> None:
        if self.realtime or not self.is_ready or self._t_wait is None:
            return
        waited = time.monotonic() - self._t_wait
        if waited > INPUT_WARN_S and self._warned_step != self.n_steps_done:
            missing = self.missing_inputs()
            if missing:
                self._warned_step = self.n_steps_done
                self.get_logger().warning(
                    'step %d (t = %.3f s) waited %.1f s (wall) for %s' % (
                        self.n_steps_done, self.t_of(self.n_steps_done), waited,
                        ', '.join(missing)))

    def step_done(self, k: int) -> None:
        """Call after step k is computed and published (diagnostics, watchdog)."""
        self.n_steps_done = k + 1
        now = time.monotonic()
        if self._t_wait is not None:
            w = now - self._t_wait       # wall time this step waited for its inputs
            self._wait_sum += w
            if w > self._wait_max:
                self._wait_max = w
        self._t_wait = now
        if k % DIAG_EVERY == 0:
            self.publish_diagnostics(k)

    def diag_values(self) -> list[tuple[str, str]]:
        """Return extra (key, value) pairs for /diagnostics (hook)."""
        return []

    # ---- bad input -----------------------------------------------------------------------
    def reject(self, reason: str, topic: str) -> None:
        """Count a rejected input (``rejected_<reason>:<topic>`` on /diagnostics)."""
        key = f'rejected_{reason}:{topic}'
        n = self.rejects.get(key, 0)
        self.rejects[key] = n + 1
        if n == 0:                      # one warning per topic and reason
            self.get_logger().warning(f'rejected input on {topic}: {reason} (held the last '
                                      f'good value; counted on /diagnostics as {key})')

    def screen(self, topic: str, buf: bytes, decode: Callable, k_min: int,
               frame: str | None = None, numbers: Callable | None = None,
               k_max: int | None = None):
        """
        Check a serialized input (:func:`~auv_common.core.lockstep.screen_message`).

        Returns ``(k, value)`` and counts what is dropped or rejected.

        ``k`` None: dropped (malformed stamp, stamped before ``k_min`` = 'past', or more
        than FUTURE_STEPS (lockstep) / 2 steps (realtime) after it = 'future').
        ``value`` :data:`REJECTED`: the stamp is usable but the content is not (wrong
        frame id, malformed, NaN, Inf or absurd): lockstep holds the last good value for
        step k.  ``k_max`` overrides the 'future' horizon (a node that joins a running
        graph).
        """
        if k_max is None:
            k_max = (max(self.tick_k, k_min) + 2) if self.realtime else k_min + FUTURE_STEPS
        r = screen_message(buf, decode, self.dt_ns, k_min, k_max, frame, numbers)
        if r.reason is not None:
            self.reject(r.reason, topic)
        return r.k, r.value

    # ---- live set (lockstep, published by the sim clock) ----------------------------------
    def follow_alive(self) -> None:
        """Subscribe to the clock's live set (:data:`ALIVE_TOPIC`)."""
        self._alive_sub = self.subscribe_input(String, ALIVE_TOPIC, self._on_alive_msg,
                                               LATCHED_QOS)

    def _on_alive_msg(self, data: bytes) -> None:
        try:
            self.alive_hist = parse_alive(deserialize_message(data, String).data)
        except Exception:               # noqa: BLE001
            self.reject('malformed', ALIVE_TOPIC)
            return
        self.on_alive()

    def on_alive(self) -> None:
        """Run when the live set changed (hook)."""

    def alive_at(self, j: int, k: int) -> bool:
        """Tell whether vehicle j is part of the run at step k (its step-k outputs count)."""
        hist = self.alive_hist
        return alive_at(hist, j, k) if hist else True

    # ---- who publishes the inputs ------------------------------------------------------------
    def subscribe_input(self, msg_type, topic: str, callback: Callable[[bytes], None],
                        qos=LOCKSTEP_QOS) -> GidSubscription | LocalSubscription:
        """
        Subscribe ``callback`` to the messages of ``topic``'s producer only (raw CDR).

        A message reaches ``callback`` only when its publisher is the topic's producer (or a
        ``trusted_publishers`` name).  See the module docstring; ``topic`` may be relative
        (resolved in the namespace) and must be in the topic table with one producer.
        """
        name = self.resolve_topic_name(topic)
        producers = T.producers(name)
        if not producers:
            raise ValueError(f'{self.fqn}: subscribe_input({name!r}): the topic table names '
                             f'no producer for it (auv_common.core.topics)')
        bus = current_bus()
        if (bus is not None and qos is LOCKSTEP_QOS and bus.serves(producers, self.fqn)
                and not self.flat.get('trusted_publishers')):   # a tool may write it: DDS
            def on_local(data: bytes) -> None:
                if not self.halted:
                    callback(data)

            sub = bus.subscribe(name, self.fqn, on_local)
            self._local_subs.append(sub)
            return sub
        check = PublisherCheck(name, producers, self.flat.get('trusted_publishers') or (),
                               restartable=not set(producers) & set(T.SINGLETON_PRODUCERS))
        fast = check.fast
        slow = self._from_new_publisher

        def on_message(data: bytes, gid: bytes) -> None:
            if gid in fast:             # the per-message cost: one dict look-up
                callback(data)
            else:
                slow(check, callback, data, gid)

        sub = GidSubscription(self, msg_type, name, on_message, qos)
        self._checked.append((sub, check))
        return sub

    def publisher_node(self, topic: str, gid: bytes) -> str | None:
        """Name the node (fqn) of publisher ``gid`` on ``topic`` (None: not known)."""
        for e in self.get_publishers_info_by_topic(topic):
            if endpoint_gid(e) == gid:
                if e.node_name in _UNKNOWN_NAMES:
                    return None
                return _fqn(e.node_namespace, e.node_name)
        return None

    def _from_new_publisher(self, check: PublisherCheck, callback, data: bytes,
                            gid: bytes) -> None:
        if self.halted:
            return
        key = (check.topic, gid)
        held = self._pending.get(key)
        if held is not None:            # not named yet: keep the order of its messages
            held[2].append(data)
            return
        verdict = check.decide(gid, self.publisher_node(check.topic, gid), time.monotonic())
        self._apply_verdict(check, callback, gid, verdict, [data])

    def _apply_verdict(self, check: PublisherCheck, callback, gid: bytes, verdict,
                       datas: list) -> None:
        if verdict.kind == TRUSTED:
            for data in datas:
                if self.halted:
                    return
                callback(data)
            return
        if verdict.kind == PENDING:
            self._pending[(check.topic, gid)] = (check, callback, datas)
            if self._pending_timer is None:
                self._pending_timer = self.create_timer(PENDING_POLL_S, self._poll_pending,
                                                        clock=self._steady)
            elif self._pending_timer.is_canceled():
                self._pending_timer.reset()
            return
        key = f'rejected_{verdict.kind}:{check.topic}'
        self.rejects[key] = self.rejects.get(key, 0) + len(datas)
        if not self.realtime:
            hint = (f'; a tool on purpose: -p trusted_publishers:="[\'{verdict.name or "NODE"}'
                    f'\']"' if verdict.kind == FOREIGN else '')
            self.halt(f"{verdict.text} -- lockstep: only the graph may publish this node's "
                      f'inputs; stopping (exit {EXIT_UNTRUSTED}{hint})')
        elif gid not in self._warned_gids:
            self._warned_gids.add(gid)
            self.get_logger().warning(f'rejected: {verdict.text} (realtime: its messages are '
                                      f'dropped and counted on /diagnostics as {key})')

    def _poll_pending(self) -> None:
        now = time.monotonic()
        for key, (check, callback, datas) in list(self._pending.items()):
            if self.halted:
                break
            verdict = check.decide(key[1], self.publisher_node(check.topic, key[1]), now)
            if verdict.kind != PENDING:
                del self._pending[key]
                self._apply_verdict(check, callback, key[1], verdict, datas)
        if (not self._pending or self.halted) and self._pending_timer is not None:
            self._pending.clear()
            self._pending_timer.cancel()    # not destroyed: this is its own callback

    def halt(self, text: str, code: int = EXIT_UNTRUSTED) -> None:
        """Stop the node for good: take no more input, say why in one line, exit ``code``."""
        if self.halted:
            return
        self.halted = True
        for _sub, check in self._checked:
            check.halt()
        fatal_line(self.fqn, text)
        self.on_halt(text)
        try:
            self.publish_diagnostics(max(self.n_steps_done - 1, 0))
        except Exception:               # noqa: BLE001 - shutting down
            pass
        # exit a little later: the last /diagnostics (and the clock's status) get delivered
        self.create_timer(HALT_LINGER_S, lambda: self._finish_halted(code), clock=self._steady)

    def _finish_halted(self, code: int) -> None:
        # a reliable sample lost on a loaded machine is only repaired at the next heartbeat:
        # wait (bounded) until every reader has acknowledged the last /diagnostics
        try:
            self._diag_pub.wait_for_all_acked(Duration(seconds=HALT_ACK_S))
        except Exception:               # noqa: BLE001 - shutting down
            pass
        self.finish(code)

    def on_halt(self, text: str) -> None:
        """Run when the node stops (hook, :meth:`halt`)."""

    def destroy_node(self) -> None:
        """Destroy the checked subscriptions, then the node (also after a failed start)."""
        for sub, _check in getattr(self, '_checked', ()):  # none: a bad parameter stopped it
            sub.destroy()
        self._checked = []
        for sub in getattr(self, '_local_subs', ()):
            sub.destroy()
        self._local_subs = []
        super().destroy_node()

    # ---- late subscribers (a restarted node) -----------------------------------------------
    def republish_to_late(self, pub: Publisher) -> list:
        """
        Re-send ``pub``'s last message to a subscriber that matched late (restarted node).

        Returns the slot ``[pub, last bytes, subscription count when it was published,
        wall time]``; the caller publishes through :meth:`publish_kept`.  The last
        message is sent again only when the node has published nothing for
        ``LATE_REPUBLISH_S`` (it waits: a consumer died or matched late) and a subscriber
        has appeared since, so a healthy run never sees a duplicate.
        """
        slot = [pub, None, 0, 0.0]
        self._republish.append(slot)
        if self._republish_timer is None:
            self._republish_timer = self.create_timer(0.25, self._check_late,
                                                      clock=self._steady)
        return slot

    @staticmethod
    def publish_kept(slot: list, msg: bytes) -> None:
        """
        Publish ``msg`` on the slot's publisher and keep it for a late subscriber.

        The subscription count is read before the write: a reader that matches after it
        (it may have missed the message) raises the count and gets the message again.
        """
        pub = slot[0]
        slot[2] = pub.get_subscription_count()
        pub.publish(msg)
        slot[1] = msg
        slot[3] = time.monotonic()

    def _check_late(self) -> None:
        now = time.monotonic()
        for slot in self._republish:
            n = slot[0].get_subscription_count()
            if n < slot[2]:
                slot[2] = n
            elif n > slot[2] and slot[1] is not None and now - slot[3] > LATE_REPUBLISH_S:
                slot[0].publish(slot[1])
                slot[2] = n
                self.get_logger().info(f'{slot[0].topic_name}: a new subscriber while '
                                       f'waiting: last message sent again')

    def publish_diagnostics(self, k: int) -> None:
        st = self._diag_status
        stale = self.n_stale > 0
        st.level = DiagnosticStatus.WARN if stale else DiagnosticStatus.OK
        st.message = ('stale inputs held' if stale else 'ok') + (
            ' (realtime)' if self.realtime else ' (lockstep)')
        values = [('step', str(k)), ('t', f'{self.t_of(k):.3f}'),
                  ('steps_done', str(self.n_steps_done)),
                  ('stale_inputs', str(self.n_stale)), ('held_inputs', str(self.n_held)),
                  ('step_wait_mean_ms', f'{1e3 * self._wait_sum / max(k, 1):.3f}'),
                  ('step_wait_max_ms', f'{1e3 * self._wait_max:.3f}')]
        values += self.diag_values()
        values += sorted(self.rejects.items())
        if self.core_errors:
            values.append(('core_errors', str(self.core_errors)))
        if self.rejects or self.core_errors:
            st.level = max(st.level, DiagnosticStatus.WARN)
            st.message += f'; {sum(self.rejects.values())} inputs rejected'
        values = [(a, str(b)) for a, b in values]
        st.values = [KeyValue(key=a, value=b) for a, b in values]
        self._diag.header.stamp.sec, self._diag.header.stamp.nanosec = divmod(
            self.ns_of(k), 1_000_000_000)
        self._diag_pub.publish(self._diag)

    @property
    def n_held(self) -> int:
        """Count inputs replaced by the last good value: lockstep (inbox) + realtime (node)."""
        return self.inbox.held + self.n_held_realtime

    def finish(self, code: int = 0) -> None:
        """Ask the process to end with ``code`` (the main loop returns it)."""
        self.exit_code = code
        if not self.done.done():
            self.done.set_result(code)
