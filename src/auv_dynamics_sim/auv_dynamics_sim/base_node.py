"""The ROS side shared by every node of the graph (parameters, start-up, time, main).

* Parameters: :meth:`GraphNode.load_params` validates the parameter overrides of the
  node (from ``--params-file`` / ``-p``) against the package's ``SPECS`` with
  :func:`~auv_dynamics_sim.params_spec.validate_flat`, declares every spec with a
  ParameterDescriptor (description with unit, range, ``read_only``), reads the values
  back into a flat dict and calls the package's ``build(flat)``.  A ``ValueError`` becomes
  :class:`ParamError`; :func:`main_for` prints ONE line ``FATAL <node fqn>: <message>`` to
  stderr and returns exit code 2 (no traceback).
* Start-up (lockstep needs every message delivered, and DDS drops what a writer publishes
  before it has matched a reader): a node lists the endpoints it needs matched with
  :meth:`GraphNode.expect`; a wall-clock timer polls ``get_subscription_count()`` /
  ``get_publisher_count()`` and, once every count is reached, publishes the node's fully
  qualified name on the transient-local ``/sim/ready``.  The sim clock starts ``t_0`` when
  every expected name is there.
* Time: every node runs with ``use_sim_time`` true; lockstep nodes are driven by the
  arrival of their inputs (matched by stamp), realtime nodes by ``/clock`` ticks
  (:meth:`GraphNode.on_tick`).  A watchdog logs ONE warning when a step waits longer than
  ``INPUT_WARN_S`` wall seconds, naming the missing topics and stamp.
* ``/diagnostics`` every :data:`DIAG_EVERY` steps (:meth:`GraphNode.step_done`).
* Executor: the experimental C++ ``EventsExecutor`` of rclpy (about twice the message rate
  of the Python ``SingleThreadedExecutor`` here), single-threaded, spun with
  ``spin_once`` (its ``spin()`` does not serve timers in this Jazzy wheel).  Set
  ``AUV_EXECUTOR=single`` for the classic executor.
* All-in-one process (like a component container): :func:`container_main` creates every
  node of a ``nodes.txt`` in one process, one executor.
"""

from __future__ import annotations

import os
import sys
import time
from typing import Callable, Iterable, Sequence

import rclpy
from diagnostic_msgs.msg import DiagnosticArray, DiagnosticStatus, KeyValue
from rcl_interfaces.msg import (FloatingPointRange, IntegerRange, ParameterDescriptor,
                                ParameterType)
from rclpy.clock import Clock, ClockType
from rclpy.executors import ExternalShutdownException, SingleThreadedExecutor
from rclpy.node import Node
from rclpy.parameter import Parameter
from rclpy.publisher import Publisher
from rclpy.qos import DurabilityPolicy, HistoryPolicy, QoSProfile, ReliabilityPolicy
from rclpy.task import Future
from rosgraph_msgs.msg import Clock as ClockMsg
from std_msgs.msg import String

from auv_dynamics_sim.conversions import dt_to_ns, raw_step, step_of
from auv_dynamics_sim.params_spec import ParamSpec, check_value, validate_flat

# Lockstep topics, readers: reliable, volatile.  In the graph an input runs only a few steps
# ahead of its consumer; the depth is for a paced replay (player) into a node that a loaded
# machine starves for a while (100 lost a sample at 5x; 1000 costs < 1 MB per process).
LOCKSTEP_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                          durability=DurabilityPolicy.VOLATILE,
                          history=HistoryPolicy.KEEP_LAST)
# ... writers: KEEP_ALL, so that a reader outside the barrier (the recorder) that falls
# behind is never dropped from (a KEEP_LAST writer overwrites unacknowledged samples).
LOCKSTEP_PUB_QOS = QoSProfile(depth=100, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.VOLATILE,
                              history=HistoryPolicy.KEEP_ALL)
# Latched topics (mode, gain, ready, status): the last value for late subscribers.
LATCHED_QOS = QoSProfile(depth=1, reliability=ReliabilityPolicy.RELIABLE,
                         durability=DurabilityPolicy.TRANSIENT_LOCAL,
                         history=HistoryPolicy.KEEP_LAST)
# Reader of /sim/ready: one sample from each of many writers.
READY_READER_QOS = QoSProfile(depth=1000, reliability=ReliabilityPolicy.RELIABLE,
                              durability=DurabilityPolicy.TRANSIENT_LOCAL,
                              history=HistoryPolicy.KEEP_LAST)
DIAG_QOS = QoSProfile(depth=10, reliability=ReliabilityPolicy.RELIABLE)

READY_TOPIC = '/sim/ready'
STATUS_TOPIC = '/sim/status'
ALIVE_TOPIC = '/sim/alive'      # transient local: the clock's live-set history (JSON)
FUTURE_STEPS = 100_000          # lockstep: an input stamped further ahead is rejected
MAX_ABS = 1e7                   # |value| above this in an input field: rejected ('huge')
LATE_REPUBLISH_S = 0.5          # wall s without output before a late subscriber gets it
REJECTED = object()             # a lockstep slot filled by a rejected input (hold)
DIAG_EVERY = 50                 # steps between /diagnostics messages
INPUT_WARN_S = 10.0             # wall s a step may wait for its inputs before a warning
READY_POLL_S = 0.02             # wall s between endpoint-match checks at start-up
BUILTIN_PARAMS = ('use_sim_time', 'start_type_description_service')

_TYPE_IDS = {
    'double': ParameterType.PARAMETER_DOUBLE, 'integer': ParameterType.PARAMETER_INTEGER,
    'string': ParameterType.PARAMETER_STRING, 'bool': ParameterType.PARAMETER_BOOL,
    'double_array': ParameterType.PARAMETER_DOUBLE_ARRAY,
    'integer_array': ParameterType.PARAMETER_INTEGER_ARRAY,
    'string_array': ParameterType.PARAMETER_STRING_ARRAY,
}
_TYPE_ENUMS = {
    'double_array': Parameter.Type.DOUBLE_ARRAY, 'integer_array': Parameter.Type.INTEGER_ARRAY,
    'string_array': Parameter.Type.STRING_ARRAY,
}


class RejectInput(ValueError):
    """Raised by an input decoder: the message is rejected for ``reason``."""

    def __init__(self, reason: str):
        super().__init__(reason)
        self.reason = reason


class ParamError(Exception):
    """A node's parameters are invalid; carries the node for a clean shutdown."""

    def __init__(self, node: Node | None, fqn: str, message: str):
        super().__init__(message)
        self.node = node
        self.fqn = fqn


def steady_clock() -> Clock:
    return Clock(clock_type=ClockType.STEADY_TIME)


def params_file_from_argv(argv: Sequence[str] | None = None) -> str | None:
    """The ``--params-file`` arguments of the command line, comma separated (for errors)."""
    argv = list(sys.argv if argv is None else argv)
    found = [argv[i + 1] for i, a in enumerate(argv[:-1]) if a == '--params-file']
    return ', '.join(found) if found else None


def descriptor_for(spec: ParamSpec) -> ParameterDescriptor:
    """ParameterDescriptor of a spec: description with unit, range, read-only."""
    d = ParameterDescriptor(name=spec.name, type=_TYPE_IDS[spec.type],
                            description=spec.full_description(), read_only=True)
    if spec.choices is not None:
        d.additional_constraints = 'one of: ' + ', '.join(str(c) for c in spec.choices)
    if spec.min is not None or spec.max is not None:
        if spec.type == 'double':
            d.floating_point_range = [FloatingPointRange(
                from_value=float(spec.min if spec.min is not None else -sys.float_info.max),
                to_value=float(spec.max if spec.max is not None else sys.float_info.max),
                step=0.0)]
        elif spec.type == 'integer':
            d.integer_range = [IntegerRange(
                from_value=int(spec.min if spec.min is not None else -2 ** 63),
                to_value=int(spec.max if spec.max is not None else 2 ** 63 - 1), step=1)]
        else:
            d.additional_constraints += f' every element in [{spec.min}, {spec.max}]'
    return d


def declare_specs(node: Node, specs: Sequence[ParamSpec], source: str) -> dict:
    """Validate the node's overrides, declare every spec, read the values back.

    Returns the flat dict (arrays as tuples).  Raises ValueError (one line) for a wrong
    type, range, choice, a missing required or an unknown parameter.
    """
    given = {name: p.value for name, p in node._parameter_overrides.items()
             if name not in BUILTIN_PARAMS}
    flat = validate_flat(specs, given, source, allow_unknown=BUILTIN_PARAMS)
    out = {}
    for spec in specs:
        value = flat[spec.name]
        desc = descriptor_for(spec)
        if spec.is_array and len(value) == 0:
            node.declare_parameter(spec.name, _TYPE_ENUMS[spec.type], desc,
                                   ignore_override=True)
            out[spec.name] = ()
            continue
        declared = node.declare_parameter(
            spec.name, list(value) if spec.is_array else value, desc, ignore_override=True)
        out[spec.name] = check_value(spec, declared.value, source)
    return out


class GraphNode(Node):
    """Base of every node of the graph (see the module docstring).

    Subclasses call ``super().__init__(name, specs, build, namespace=...)`` and get
    ``self.flat`` (validated parameters), ``self.config`` (= ``build(flat, source)``),
    ``self.dt``, ``self.dt_ns``, ``self.realtime``; then create their endpoints, call
    :meth:`expect` for each that must be matched before the run, and finally
    :meth:`announce_when_ready`.
    """

    wants_ticks = True      # realtime mode: subscribe to /clock, get on_tick() calls

    def __init__(self, node_name: str, specs: Sequence[ParamSpec],
                 build: Callable[[dict, str], object] | None, *,
                 namespace: str | None = None, use_sim_time: bool = True, context=None):
        overrides = [Parameter('use_sim_time', value=use_sim_time)]
        super().__init__(node_name, namespace=namespace, parameter_overrides=overrides,
                         context=context)
        self.fqn = self.get_fully_qualified_name()
        pfile = params_file_from_argv()
        source = f'{pfile} [{self.fqn}]' if pfile else self.fqn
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
        self.n_held = 0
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

    def _check_index_namespace(self, source: str) -> None:
        """A per-vehicle node in ``/auvN`` must have ``index`` N."""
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

    def k_of(self, stamp) -> int:
        return step_of(stamp, self.dt_ns)

    # ---- start-up ----------------------------------------------------------------------
    def expect(self, endpoint, count: int = 0, label: str | None = None,
               consumers: Sequence[str] = ()) -> None:
        """Require ``count`` matched peers on a publisher/subscription before ready.

        ``consumers`` (publishers): the fully qualified names of the graph nodes that read
        the topic.  A bare count of matched subscribers can be met by a reader outside the
        graph (the recorder, a test probe, ``ros2 topic echo``) while a consumer is not yet
        matched, and the first message would not reach it; so a publisher with consumers
        is ready only when each of them has a subscription on the topic in the ROS graph
        and the matched count covers ``count`` plus every reader of another node that the
        graph knows on the topic (that can match).  A dead consumer's subscription left in
        the graph (SIGKILL, until its lease ends) neither blocks nor counts.
        With the parameter ``wait_for_consumers`` false, one matched reader of any name.
        """
        if consumers and not self.flat.get('wait_for_consumers', True):
            consumers, count = (), max(int(count), 1)
        want = max(int(count), len(consumers))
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
            if consumers:
                info = self.get_subscriptions_info_by_topic(ep.topic_name)
                names = [_fqn(i.node_namespace, i.node_name) for i in info]
                unseen = [c for c in consumers if c not in names]
                # readers outside the graph are matched on top of the consumers' (a
                # transient-local one cannot match a volatile writer: not waited for)
                foreign = sum(1 for i, n in zip(info, names) if n not in consumers and
                              i.qos_profile.durability != DurabilityPolicy.TRANSIENT_LOCAL)
            if have < want + foreign or unseen:
                text = f'{label} ({have}/{want + foreign} subscribers'
                out.append(text + (f'; not yet seen: {", ".join(unseen)})' if unseen else ')'))
        return out

    def announce_when_ready(self) -> None:
        """Start polling the endpoint matches; publish on /sim/ready when complete."""
        if self.realtime and self.wants_ticks:
            self._tick_sub = self.create_subscription(ClockMsg, '/clock', self._on_tick_msg,
                                                      LOCKSTEP_QOS, raw=True)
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
        """Hook: every expected endpoint is matched and the name is on /sim/ready."""

    # ---- realtime ----------------------------------------------------------------------
    def _on_tick_msg(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        if k > self.tick_k:
            self.tick_k = k
        self.on_tick(k)

    def on_tick(self, k: int) -> None:
        """Hook (realtime mode): /clock says t_k."""

    # ---- watchdog and diagnostics ------------------------------------------------------
    def missing_inputs(self) -> list[str]:
        """Hook: the inputs (topic @ stamp) the current lockstep step still waits for."""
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
        """Hook: extra (key, value) pairs for /diagnostics."""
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
        """Check a serialized input; returns ``(k, value)``.

        ``k`` None: dropped (malformed stamp, stamped before ``k_min`` = 'past', or more
        than FUTURE_STEPS (lockstep) / 2 steps (realtime) after it = 'future').
        ``value`` :data:`REJECTED`: the stamp is usable but the content is not (wrong
        frame id, malformed, NaN, Inf or > MAX_ABS): lockstep holds the last good value
        for step k.  ``numbers(buf)`` gives the floats to check (default: ``decode``);
        ``k_max`` overrides the 'future' horizon (a node that joins a running graph).
        """
        try:
            k = raw_step(buf, self.dt_ns)
        except Exception:               # noqa: BLE001 - any malformed buffer
            self.reject('malformed', topic)
            return None, None
        if k < k_min:
            self.reject('past', topic)
            return None, None
        horizon = (max(self.tick_k, k_min) + 2) if self.realtime else k_min + FUTURE_STEPS
        if k_max is not None:
            horizon = k_max
        if k > horizon:
            self.reject('future', topic)
            return None, None
        if frame is not None:
            try:
                f = raw_frame_id(buf)
            except Exception:           # noqa: BLE001
                f = None
            if f != frame:
                self.reject('frame', topic)
                return k, REJECTED
        try:
            value = decode(buf)
            nums = numbers(buf) if numbers is not None else value
            reason = bad_numbers(nums)
        except RejectInput as exc:
            reason = exc.reason
        except Exception:               # noqa: BLE001 - wrong lengths, bad codes ...
            self.reject('malformed', topic)
            return k, REJECTED
        if reason:
            self.reject(reason, topic)
            return k, REJECTED
        return k, value

    # ---- live set (lockstep, published by the sim clock) ----------------------------------
    def follow_alive(self) -> None:
        """Subscribe to the clock's live set (:data:`ALIVE_TOPIC`)."""
        self._alive_sub = self.create_subscription(String, ALIVE_TOPIC, self._on_alive_msg,
                                                   LATCHED_QOS)

    def _on_alive_msg(self, msg: String) -> None:
        try:
            self.alive_hist = parse_alive(msg.data)
        except Exception:               # noqa: BLE001
            self.reject('malformed', ALIVE_TOPIC)
            return
        self.on_alive()

    def on_alive(self) -> None:
        """Hook: the live set changed."""

    def alive_at(self, j: int, k: int) -> bool:
        """Is vehicle j part of the run at step k (its step-k outputs count)?"""
        return alive_at(self.alive_hist, j, k)

    # ---- late subscribers (a restarted node) -----------------------------------------------
    def republish_to_late(self, pub: Publisher) -> list:
        """Re-send ``pub``'s last message to a subscriber that matched late (restarted node).

        Returns the slot ``[pub, last bytes, subscription count when it was published,
        wall time]``; the caller publishes through :meth:`publish_kept`.  The last
        message is sent again only when the node has published nothing for
        ``LATE_REPUBLISH_S`` (it waits: a consumer died or matched late) and a subscriber has appeared
        since, so a healthy run never sees a duplicate.
        """
        slot = [pub, None, 0, 0.0]
        self._republish.append(slot)
        if self._republish_timer is None:
            self._republish_timer = self.create_timer(0.25, self._check_late,
                                                      clock=self._steady)
        return slot

    @staticmethod
    def publish_kept(slot: list, msg: bytes) -> None:
        """Publish ``msg`` on the slot's publisher and keep it for a late subscriber.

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

    def finish(self, code: int = 0) -> None:
        """Ask the process to end with ``code`` (the main loop returns it)."""
        self.exit_code = code
        if not self.done.done():
            self.done.set_result(code)


# ---------------------------------------------------------------------------------------
# input checks and the live set (pure helpers)

def raw_frame_id(buf: bytes) -> str:
    """``header.frame_id`` of a serialized message starting with a std_msgs/Header."""
    import struct
    (n,) = struct.unpack_from('<I', buf, 12)
    if n == 0 or 16 + n > len(buf):
        raise ValueError('bad string')
    return buf[16:16 + n - 1].decode()


def bad_numbers(values) -> str | None:
    """'nan', 'inf', 'huge' (|x| > MAX_ABS) for the first bad float of a (nested) sequence."""
    import math
    stack = [values]
    while stack:
        v = stack.pop()
        if isinstance(v, float) or isinstance(v, int):
            if v != v:
                return 'nan'
            if math.isinf(v):
                return 'inf'
            if abs(v) > MAX_ABS:
                return 'huge'
        elif v is None or isinstance(v, str):
            continue
        else:
            try:
                stack.extend(v)
            except TypeError:
                f = getattr(v, '__dict__', None)
                if f is not None:
                    stack.extend(f.values())
    return None


def parse_alive(text: str) -> dict[int, list]:
    """``/sim/alive`` JSON -> ``{vehicle: [(from step, alive), ...]}`` (sorted)."""
    import json
    doc = json.loads(text)
    out: dict[int, list] = {}
    for j, k, a in doc['events']:
        out.setdefault(int(j), []).append((int(k), bool(a)))
    for v in out.values():
        v.sort()
    return out


def alive_at(hist: dict[int, list], j: int, k: int) -> bool:
    alive = True
    for k_from, a in hist.get(j, ()):
        if k_from <= k:
            alive = a
        else:
            break
    return alive


# ---------------------------------------------------------------------------------------
# main

def _fqn(namespace: str, name: str) -> str:
    return f'{namespace.rstrip("/")}/{name}'


def fatal_line(fqn: str, message: str) -> None:
    """The one-line start-up error on stderr: ``FATAL <fqn>: <message>``."""
    print(f'FATAL {fqn}: {" ".join(message.split())}', file=sys.stderr, flush=True)


def make_executor():
    kind = os.environ.get('AUV_EXECUTOR', 'events')
    if kind == 'single':
        return SingleThreadedExecutor()
    from rclpy.experimental import EventsExecutor
    return EventsExecutor()


def spin_nodes(nodes: Sequence[GraphNode], until: Iterable[GraphNode] | None = None) -> int:
    """Spin ``nodes`` on one executor until a node in ``until`` (default all) finishes.

    Returns the exit code of the node that finished (0 if none did before shutdown).
    """
    ex = make_executor()
    for n in nodes:
        ex.add_node(n)
    watch = list(until) if until is not None else list(nodes)
    try:
        while rclpy.ok():
            for n in watch:
                if n.done.done():
                    return n.exit_code
            ex.spin_once(timeout_sec=0.25)
    finally:
        for n in nodes:
            ex.remove_node(n)
        shutdown = getattr(ex, 'shutdown', None)
        if shutdown is not None:
            try:
                shutdown(timeout_sec=0.5)
            except TypeError:
                shutdown()
    return 0


def main_for(factory: Callable[[], GraphNode], args=None) -> int:
    """Jazzy-style main of one node: init, spin, clean exit; FATAL line + 2 on bad params."""
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = factory()
        prof = os.environ.get('AUV_PROFILE_DIR')
        if prof:                        # developer aid: cProfile of the spin loop
            import cProfile
            pr = cProfile.Profile()
            try:
                code = pr.runcall(spin_nodes, [node])
            finally:
                pr.dump_stats(os.path.join(prof, node.fqn.strip('/').replace('/', '_')
                                           + '.prof'))
        else:
            code = spin_nodes([node])
    except ParamError as exc:
        fatal_line(exc.fqn, str(exc))
        node = exc.node
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code


# ---------------------------------------------------------------------------------------
# all nodes in one process (like a component container)

# exe name -> 'module:Class' (the classes take namespace= and node_name=)
COMPONENTS = {
    'dynamics_sim': 'auv_dynamics_sim.dynamics_node:DynamicsNode',
    'sim_clock': 'auv_dynamics_sim.sim_clock_node:SimClockNode',
    'lq_controller': 'auv_lq_controller.controller_node:ControllerNode',
    'formation_planner': 'formation_planner.planner_node:PlannerNode',
    'target_sim': 'target_sim.target_node:TargetNode',
}


def read_nodes_file(path: str) -> list[tuple[str, str, str, str]]:
    """``nodes.txt``: one node per line, ``<pkg> <exe> <namespace or /> <node_name>``."""
    rows = []
    with open(path, encoding='utf-8') as fh:
        for line in fh:
            line = line.split('#', 1)[0].strip()
            if line:
                pkg, exe, ns, name = line.split()[:4]
                rows.append((pkg, exe, ns, name))
    return rows


def _load_class(spec: str):
    import importlib
    mod, cls = spec.split(':')
    return getattr(importlib.import_module(mod), cls)


def container_main(argv: Sequence[str] | None = None) -> int:
    """All graph nodes of a ``nodes.txt`` in this process, on one executor.

    Usage: ``python -m auv_dynamics_sim.base_node NODES_TXT --ros-args --params-file P``.
    Nodes whose exe is not a known component (e.g. the recorder) are skipped (the
    launcher runs them as processes).  Ends when the sim clock finishes.
    """
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or argv[0].startswith('-'):
        print('usage: container NODES_TXT --ros-args --params-file PARAMS', file=sys.stderr)
        return 1
    rows = read_nodes_file(argv[0])
    rclpy.init(args=[sys.argv[0]] + argv[1:])
    nodes: list[GraphNode] = []
    code = 0
    try:
        for _pkg, exe, ns, name in rows:
            if exe not in COMPONENTS:
                continue
            cls = _load_class(COMPONENTS[exe])
            nodes.append(cls(namespace=None if ns == '/' else ns, node_name=name))
        clocks = [n for n in nodes if n.get_name() == 'sim_clock']
        code = spin_nodes(nodes, until=clocks or None)
    except ParamError as exc:
        fatal_line(exc.fqn, str(exc))
        nodes.append(exc.node)
        code = 2
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        for n in nodes:
            n.destroy_node()
        rclpy.try_shutdown()
    return code


if __name__ == '__main__':
    sys.exit(container_main())
