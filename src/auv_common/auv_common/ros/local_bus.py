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
In-process delivery between the graph nodes of one process (the container layouts).

rclpy has no intra-process communication (rclcpp's ``use_intra_process_comms``): between
two nodes of one process a message still goes through DDS, a reader per subscription and
the executor's whole receive path on the way back in.  In a container (``graph_container``:
the ``vehicle`` and ``single`` layouts) :func:`auv_common.ros.main.container_main` opens a
:class:`LocalBus` naming the nodes it holds.  Then a lockstep input whose producer (the
topic table's, :func:`auv_common.core.topics.producers`) is a node of this process is a
:class:`LocalSubscription`: no DDS reader; the producer's publisher
(:class:`LocalPublisher`) hands it the very CDR bytes it writes to DDS.  The bytes still
go to DDS for every other reader (other processes, the recorder), so bags and the other
processes see exactly what they saw before; the consumer's callback gets the same bytes
it would have read from DDS and screens them the same way.

Order and re-entry: a publish only queues ``(callback, bytes)``; the queue is drained by
a task of the node's executor (``executor.create_task``), one generation at a time (what
was queued when the task started), so a lockstep chain (a publish whose callback
publishes ...) never recurses and timers and DDS events run between generations.  The
lockstep nodes match inputs by stamp, so their order does not change a result.

What does not go local: latched topics (their late-joiner semantics are DDS's), a node's
own topics read back (the sim clock's check for a second ``/clock`` writer), and every
topic whose producer is in another process.  A foreign DDS writer on a topic that goes
local never reaches the local consumer (it is not counted there either; a consumer in
another process still sees it).  ``AUV_LOCAL_DELIVERY=0`` turns the bus off (every input
through DDS, as in the process layout).
"""

from __future__ import annotations

from collections import deque
import os
from typing import Callable, Iterable

from rclpy.publisher import Publisher
from rclpy.serialization import serialize_message

__all__ = ['LocalBus', 'LocalPublisher', 'LocalSubscription', 'open_bus', 'close_bus',
           'current_bus']

_BUS: list = []


def open_bus(node_names: Iterable[str]) -> LocalBus | None:
    """Open the process's bus for the nodes ``node_names`` (fqns); None if turned off."""
    close_bus()
    if os.environ.get('AUV_LOCAL_DELIVERY', '1').strip() in ('0', 'false', 'no', 'off'):
        return None
    bus = LocalBus(node_names)
    _BUS.append(bus)
    return bus


def close_bus() -> None:
    _BUS.clear()


def current_bus() -> LocalBus | None:
    """Return the process's bus (None outside a container, or turned off)."""
    return _BUS[0] if _BUS else None


class LocalSubscription:
    """A lockstep input served in-process (the ``GidSubscription`` surface the graph uses)."""

    def __init__(self, bus: LocalBus, topic: str, node_fqn: str, callback: Callable):
        self.bus, self.topic_name, self.node_fqn, self.callback = bus, topic, node_fqn, callback

    def get_publisher_count(self) -> int:
        return self.bus.publishers.get(self.topic_name, 0)

    def destroy(self) -> None:
        self.bus.unsubscribe(self)


class LocalPublisher(Publisher):
    """A publisher that also hands its messages to the in-process subscribers of its topic."""

    _bus = None
    _topic = ''
    _node = None

    def attach(self, bus: LocalBus, node) -> None:
        self._bus, self._topic, self._node = bus, self.topic_name, node
        bus.publishers[self._topic] = bus.publishers.get(self._topic, 0) + 1

    def local_readers(self) -> list[str]:
        """Return the nodes (fqns, one per subscription) that read this topic in-process."""
        bus = self._bus
        return [] if bus is None else [s.node_fqn for s in bus.subs.get(self._topic, ())]

    def publish(self, msg) -> None:
        super().publish(msg)
        bus = self._bus
        if bus is not None and self._topic in bus.subs:
            data = msg if isinstance(msg, (bytes, bytearray)) else serialize_message(msg)
            bus.post(self._topic, bytes(data), self._node)

    def destroy(self) -> None:
        bus, self._bus = self._bus, None
        if bus is not None:
            bus.publishers[self._topic] = max(bus.publishers.get(self._topic, 1) - 1, 0)
        super().destroy()


class LocalBus:
    """The in-process routes of one container (see the module docstring)."""

    def __init__(self, node_names: Iterable[str]):
        self.nodes = frozenset(node_names)
        self.subs: dict[str, list[LocalSubscription]] = {}
        self.publishers: dict[str, int] = {}
        self.queue: deque = deque()
        self.scheduled = False
        self.executor = None            # the publishing node's (a container has one)
        self.delivered = 0

    def serves(self, topic_producers: Iterable[str], consumer: str) -> bool:
        """Tell whether a consumer's input from ``topic_producers`` can go in-process."""
        names = set(topic_producers)
        return bool(names) and names <= self.nodes and consumer not in names

    def subscribe(self, topic: str, node_fqn: str, callback: Callable) -> LocalSubscription:
        sub = LocalSubscription(self, topic, node_fqn, callback)
        self.subs.setdefault(topic, []).append(sub)
        return sub

    def unsubscribe(self, sub: LocalSubscription) -> None:
        subs = self.subs.get(sub.topic_name, [])
        if sub in subs:
            subs.remove(sub)
        if not subs:
            self.subs.pop(sub.topic_name, None)

    def post(self, topic: str, data: bytes, node) -> None:
        """Queue ``data`` for every in-process subscriber of ``topic``; drain from the executor."""
        for sub in self.subs.get(topic, ()):
            self.queue.append((sub.callback, data))
        if self.queue and not self.scheduled:
            self.executor = node.executor
            self._schedule()

    def _schedule(self) -> None:
        self.scheduled = True
        if self.executor is None:       # not on an executor (start-up): deliver at once
            try:
                while self.queue:
                    self._generation()
            finally:
                self.scheduled = False
            return
        self.executor.create_task(self.drain)

    def drain(self) -> None:
        """Deliver what is queued now (one generation); what it queues goes in the next one."""
        try:
            self._generation()
        finally:
            self.scheduled = False
        if self.queue:
            self._schedule()

    def _generation(self) -> None:
        queue = self.queue
        for _ in range(len(queue)):
            callback, data = queue.popleft()
            self.delivered += 1
            callback(data)
