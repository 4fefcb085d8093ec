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
Who may publish a node's inputs: the per-publisher verdict of every checked input (pure).

Every lockstep input of a graph node (and ``/clock``, ``/sim/alive``) is published by one
node of the graph, named in the topic table (:func:`auv_common.core.topics.producers`).
A node's subscription learns the GID of each message's publisher
(:mod:`auv_common.ros.gid`); the ROS graph says which node owns that GID.  This module
holds the decision, once per GID, as plain Python that tests drive without DDS:

* :class:`PublisherCheck` for one topic: ``deliver(gid)`` is the per-message fast path (a
  dict lookup); a GID seen for the first time goes through :meth:`PublisherCheck.decide`
  with the node name the graph gives for it (None while the graph does not know it yet:
  DDS can deliver a message before the node's name has been discovered).
* Verdicts: ``trusted`` (the expected producer, or a name in ``trusted``), ``pending``
  (name not known yet; the caller holds the messages, for at most ``unknown_timeout``),
  ``foreign`` (another node, or a name still unknown after ``unknown_timeout``) and
  ``duplicate`` (a second live publisher with the producer's own name: another graph on
  the domain, or a node started twice).
* Restarts: a producer that may restart (every node but the sim clock) comes back with a
  new GID under the same name; the new GID takes over and the old one is retired.  A
  retired GID that sends again means two live publishers of that name: ``duplicate``.  For
  a producer that is never restarted (:data:`auv_common.core.topics.SINGLETON_PRODUCERS`)
  any second GID is a duplicate at once.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ['Verdict', 'PublisherCheck', 'TRUSTED', 'PENDING', 'FOREIGN', 'DUPLICATE',
           'UNKNOWN_TIMEOUT_S', 'describe_gid']

TRUSTED, PENDING, FOREIGN, DUPLICATE = 'trusted', 'pending', 'foreign', 'duplicate'
UNKNOWN_TIMEOUT_S = 5.0         # wall s a publisher may stay nameless before it is foreign


def describe_gid(gid: bytes) -> str:
    """Format a GID as dotted hex (``01.0f.a3...``), as ``ros2 topic info -v`` prints it."""
    return '.'.join(f'{b:02x}' for b in gid)


@dataclass(frozen=True)
class Verdict:
    """What to do with the messages of one publisher GID (see the module docstring)."""

    kind: str                   # TRUSTED | PENDING | FOREIGN | DUPLICATE
    name: str | None = None     # the publishing node (fqn), if the graph knows it
    text: str = ''              # one line for FOREIGN / DUPLICATE


class PublisherCheck:
    """
    The publishers of one input topic and the verdict on each (decided once per GID).

    Parameters
    ----------
    topic : str
        The topic (named in the verdict lines).
    producers : sequence of str
        The graph nodes (fqn) that publish it (the topic table).
    trusted : sequence of str
        Further node names whose messages are accepted (a player replaying a bag, a test
        fuzzer): the parameter ``trusted_publishers``.
    restartable : bool
        False for a producer that is never restarted (any second GID is a duplicate).
    unknown_timeout : float
        Wall seconds a GID may stay without a node name before it counts as foreign.

    """

    def __init__(self, topic: str, producers, trusted=(), restartable: bool = True,
                 unknown_timeout: float = UNKNOWN_TIMEOUT_S):
        self.topic = topic
        self.producers = tuple(producers)
        self.trusted = tuple(t for t in trusted if t)
        self.restartable = restartable
        self.unknown_timeout = float(unknown_timeout)
        self.fast: dict[bytes, bool] = {}       # gid -> True: deliver without asking
        self._current: dict[str, bytes] = {}    # producer name -> its current gid
        self._retired: dict[bytes, str] = {}    # gid -> producer name it was retired from
        self._first_seen: dict[bytes, float] = {}
        self.verdicts: dict[bytes, Verdict] = {}    # every final verdict, by gid

    def deliver(self, gid: bytes) -> bool:
        """Tell whether ``gid`` is already trusted (the fast path)."""
        return gid in self.fast

    def expected(self) -> str:
        names = ' or '.join(self.producers) or '(no producer)'
        return names + (f' (or trusted {", ".join(self.trusted)})' if self.trusted else '')

    def decide(self, gid: bytes, name: str | None, now: float) -> Verdict:
        """Decide on ``gid``, whose node the graph names ``name`` (None: not known)."""
        done = self.verdicts.get(gid)
        if done is not None and done.kind != TRUSTED:
            return done                         # foreign / duplicate stay so
        who = describe_gid(gid)
        if gid in self._retired:
            return self._final(gid, Verdict(DUPLICATE, self._retired[gid], (
                f'{self.topic}: two live publishers named {self._retired[gid]} (gid {who} '
                f'sent again after gid {describe_gid(self._current[self._retired[gid]])} '
                f'took over): another graph on this ROS domain, or a node started twice')))
        if name is None:
            t0 = self._first_seen.setdefault(gid, now)
            if now - t0 < self.unknown_timeout:
                return Verdict(PENDING)
            return self._final(gid, Verdict(FOREIGN, None, (
                f'{self.topic}: foreign publisher: gid {who} of no known ROS node after '
                f'{self.unknown_timeout:g} s; expected {self.expected()}')))
        if name in self.producers:
            old = self._current.get(name)
            if old is not None and old != gid:
                if not self.restartable:
                    return self._final(gid, Verdict(DUPLICATE, name, (
                        f"{self.topic}: a second publisher named {name} (gid {who}, the run's "
                        f'is {describe_gid(old)}): another graph on this ROS domain')))
                self._retired[old] = name       # a restarted producer takes over
                self.fast.pop(old, None)
            self._current[name] = gid
        elif name not in self.trusted:
            return self._final(gid, Verdict(FOREIGN, name, (
                f'{self.topic}: foreign publisher: node {name} (gid {who}); expected '
                f'{self.expected()}')))
        self.fast[gid] = True
        verdict = Verdict(TRUSTED, name)
        self.verdicts[gid] = verdict
        return verdict

    def _final(self, gid: bytes, verdict: Verdict) -> Verdict:
        self.fast.pop(gid, None)
        self.verdicts[gid] = verdict
        return verdict

    def halt(self) -> None:
        """Deliver nothing any more (the node is stopping): every GID takes the slow path."""
        self.fast.clear()
