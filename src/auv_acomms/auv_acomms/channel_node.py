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
The acoustic channel node (``/acoustic_channel``): what every vehicle hears, per step.

Every planner publishes its packet once, on ``/acomms/auvN/state`` (an
``auv_interfaces/msg/AcousticPacket`` stamped ``t_k``); this node alone decides who hears
what (:class:`auv_acomms.channel.AcousticChannel`, one per receiver: delay, range, loss,
modem rate and size, half-duplex medium, TDMA) and publishes to every receiver, every
step, ONE ``auv_interfaces/msg/AcousticDelivery`` on ``/acomms/auvN/delivery`` stamped
``t_k``: the packets N hears at ``t_k`` (each with its own, earlier, stamp; possibly
none), so the receiver's lockstep knows that nothing more is coming for that step.  A
step of the graph carries N packets and N deliveries instead of the N (N - 1) packets of
every planner reading every other planner (the arbiter of MOOS-IvP's ``uFldNodeComms``).

Lockstep (docs/INTERFACES.md "Step semantics", step 3): every receiver I advances on its
own.  Its step k needs ``/auvI/odom`` @ ``t_k`` (its position at ``t_k``, the range of
what it hears now) and, for ``k >= 1``, ``/acomms/auvJ/state`` @ ``t_{k-1}`` of every
sender J alive at step k-1; then ``AcousticChannel.deliver(k, t_k, (X, Y), packets)`` and
its delivery is published.  The node follows the sim clock's live set (``/sim/alive``):
it waits for a sender's packet only while the sender is alive and ignores packets stamped
in a sender's down interval.  A receiver whose vehicle is down gets nothing (its odometry
stops); when it catches up (a restarted controller) it gets the deliveries of the steps
it missed from the buffered packets (kept :data:`RETAIN_STEPS` steps; older ones count as
not sent), so the others never wait for it.  Realtime: on each ``/clock`` tick, with the
latest position of every receiver and the latest packet of every sender.

Bad input (malformed, wrong sender or frame, NaN / Inf / absurd values, a covariance that
is not symmetric positive semi-definite, past stamps) is rejected and counted on
``/diagnostics``; a rejected packet counts as not sent, a rejected position holds the
receiver's last good one.  The deliveries are spliced from the
packets' own bytes (:func:`auv_common.core.acoustic.splice_delivery`): a packet is decoded
once, by its screen, never encoded again unless truncated.  Link counters go to
``/diagnostics`` every 50 steps: per link ``j->i`` up to 10 vehicles, per receiver
(``link *->i``) beyond.
"""

from __future__ import annotations

from auv_acomms import params as P
from auv_acomms.channel import AcousticChannel, total_counters
from auv_common.core import acoustic as A
from auv_common.core import topics as T
from auv_common.core.codecs import odom_fields, raw_odom_state
from auv_common.core.lockstep import bad_numbers, covariance_defect, REJECTED, RejectInput
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.qos import LOCKSTEP_PUB_QOS
from auv_interfaces.msg import AcousticDelivery, AcousticPacket
from nav_msgs.msg import Odometry
import numpy as np

PER_LINK_DIAG_MAX = 10          # vehicles up to which /diagnostics lists every link
_PRUNE_EVERY = 50               # steps between prunes of the packet-bytes cache
RETAIN_STEPS = 1200             # packets kept for a receiver that falls behind (steps)


def _odom(i: int) -> str:
    return f'odom{i}'


def packet_floats(p: A.Packet) -> list:
    """Every float an AcousticPacket carries (the NaN / Inf / absurd-value screen)."""
    out = list(p.state) + list(p.slot_offset)
    t = p.target
    if t is not None:
        out += [t.x, t.y, t.heading, t.speed] + list(t.covariance or ())
    return out


def _no_numbers(_buf) -> tuple:
    return ()


class AcousticChannelNode(GraphNode):
    """``acoustic_channel``: the packets of every vehicle -> one delivery per receiver."""

    def __init__(self, namespace: str | None = None, node_name: str = 'acoustic_channel'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        self.n_veh = n = int(self.flat['n_vehicles'])
        self.channels = [AcousticChannel(self.config, i) for i in range(n)]
        self.k_rx = [0] * n             # lockstep: next step of every receiver
        self._pk: dict[int, dict] = {}  # step m -> {sender: Packet or None (rejected)}
        self._complete: set = set()     # steps whose packets of every alive sender are in
        self._k_lo = 0                  # packets before this step are forgotten
        self._k_done = -1
        self._bodies: dict = {}         # (sender, stamp ns[, 1]) -> (packet, CDR body)
        self._rt_odom: dict[int, tuple] = {}        # realtime: i -> (k, (X, Y))
        self._rt_packets: dict[int, tuple] = {}     # realtime: j -> (k, packet)
        for j in range(n):
            self.inbox.add(_odom(j))                    # rejected: the last good position
        self.pubs, self.subs = [], []
        for i in range(n):
            pub = self.create_publisher(AcousticDelivery, T.topic('delivery', i),
                                        LOCKSTEP_PUB_QOS)
            self.expect(pub, consumers=T.consumers('delivery', i))
            self.pubs.append(pub)
            sub = self.subscribe_input(AcousticPacket, T.topic('packet', i),
                                       lambda m, j=i: self.on_packet(j, m))
            self.expect(sub, 1)         # /auvI/formation_planner
            self.subs.append(sub)
            sub = self.subscribe_input(Odometry, T.topic('odom', i),
                                       lambda m, i=i: self.on_odom(i, m))
            self.expect(sub, 1)         # /auvI/dynamics_sim
            self.subs.append(sub)
        self._decoders = [self._decoder(j) for j in range(n)]
        if not self.realtime:
            self.follow_alive()
        self.announce_when_ready()

    # ---- inputs --------------------------------------------------------------------------
    def _decoder(self, j: int):
        def decode(buf: bytes) -> A.Packet:
            p = A.decode_packet(buf)
            if p.sender != j:
                raise RejectInput('sender')
            if p.mode not in (A.MODE_SEARCH, A.MODE_TRACK):
                raise RejectInput('malformed')
            reason = bad_numbers(packet_floats(p))
            if reason:
                raise RejectInput(reason)
            cov = None if p.target is None else p.target.covariance
            reason = None if cov is None else covariance_defect(np.reshape(cov, (4, 4)))
            if reason:
                raise RejectInput(reason)
            return p
        return decode

    def on_packet(self, j: int, msg: bytes) -> None:
        topic = T.topic('packet', j)
        if self.realtime:
            kl = self._rt_packets.get(j, (-1,))[0]
            k, p = self.screen(topic, msg, self._decoders[j], max(kl, 0), frame='map',
                               numbers=_no_numbers)
            if k is not None and k > kl and p is not REJECTED:
                self._keep_body(p, msg)
                self._rt_packets[j] = (k, p)
            return
        k, p = self.screen(topic, msg, self._decoders[j], max(self._k_lo, min(self.k_rx) - 1),
                           frame='map', numbers=_no_numbers)
        if k is None:
            return
        got = self._pk.setdefault(k, {})
        if p is REJECTED:
            got.setdefault(j, None)                     # a good one later replaces it
        else:
            self._keep_body(p, msg)
            got[j] = p
        if k not in self._complete and self._packets_in(k):
            self._complete.add(k)
            self._advance_all()

    def on_odom(self, i: int, msg: bytes) -> None:
        topic = T.topic('odom', i)
        if self.realtime:
            kl = self._rt_odom.get(i, (-1,))[0]
            k, x = self.screen(topic, msg, raw_odom_state, max(kl, 0), frame='map',
                               numbers=odom_fields)
            if k is not None and k > kl and x is not REJECTED:
                self._rt_odom[i] = (k, (x[3], x[4]))
            return
        k, x = self.screen(topic, msg, raw_odom_state, self.k_rx[i], frame='map',
                           numbers=odom_fields)
        if k is None:
            return
        self.inbox.put(_odom(i), k, x if x is REJECTED else (x[3], x[4]))
        if k == self.k_rx[i]:
            self._advance(i)

    def _keep_body(self, p: A.Packet, msg: bytes) -> None:
        self._bodies[(p.sender, p.stamp_ns)] = (p, A.packet_body(msg))

    # ---- lockstep --------------------------------------------------------------------------
    def _packets_in(self, m: int) -> bool:
        """Tell whether the packets of step m of every sender alive at m are in (or gone)."""
        if m < self._k_lo:
            return True
        got = self._pk.get(m, {})
        return all(j in got for j in range(self.n_veh) if self.alive_at(j, m))

    def on_alive(self) -> None:
        if not self.realtime:
            self._complete = {m for m in self._pk if self._packets_in(m)}
            self._advance_all()

    def on_ready(self) -> None:
        if not self.realtime:
            self._advance_all()

    def _ready(self, i: int) -> bool:
        k = self.k_rx[i]
        return self.inbox.usable(_odom(i), k) and (
            k == 0 or k - 1 in self._complete or k - 1 < self._k_lo)

    def _advance_all(self) -> None:
        for i in range(self.n_veh):
            self._advance(i)

    def _advance(self, i: int) -> None:
        if not self.is_ready:
            return
        while self._ready(i):
            k = self.k_rx[i]
            raw = {}
            if k > 0:
                for j, p in self._pk.get(k - 1, {}).items():
                    if p is not None and self.alive_at(j, k - 1):
                        raw[j] = p
            xy = self.inbox.take(_odom(i), k)
            self.k_rx[i] = k + 1
            self._deliver_to(i, k, raw, xy)
            if k > self._k_done:
                self._k_done = k
                if k % _PRUNE_EVERY == 0:
                    self._prune(k)
                self.step_done(k)

    def _deliver_to(self, i: int, k: int, raw: dict, xy) -> None:
        new = self.channels[i].deliver(k, k * self.dt, xy, raw)
        self.pubs[i].publish(A.splice_delivery(k * self.dt_ns, i,
                                               [self._body(p) for p in new]))

    def _deliver(self, k: int, raw: dict, positions: dict) -> None:
        for i in range(self.n_veh):
            xy = positions.get(i)
            if xy is not None:              # no position yet: nothing to hear
                self._deliver_to(i, k, raw, xy)

    def _body(self, p: A.Packet) -> bytes:
        key = (p.sender, p.stamp_ns)
        got = self._bodies.get(key)
        if got is not None and got[0] is p:
            return got[1]
        key = key + (1,)                    # a truncated copy (no target estimate)
        got = self._bodies.get(key)
        if got is not None and got[0] is p:
            return got[1]
        body = A.packet_body(A.encode_packet(p))
        self._bodies[key] = (p, body)
        return body

    def _prune(self, k: int) -> None:
        """Forget the packets and bytes no receiver can still be given."""
        if not self.realtime:
            k_lo = max(min(self.k_rx) - 1, k - RETAIN_STEPS, 0)
            for m in [m for m in self._pk if m < k_lo]:
                del self._pk[m]
            self._complete = {m for m in self._complete if m >= k_lo}
            self._k_lo = k_lo
            for i in range(self.n_veh):
                self.inbox.discard_before(_odom(i), self.k_rx[i])
        lo = ((k - 1) if self.realtime else self._k_lo) * self.dt_ns
        for ch in self.channels:
            old = ch.oldest_in_flight_ns()
            if old is not None and old < lo:
                lo = old
        for key in [key for key in self._bodies if key[1] < lo]:
            del self._bodies[key]

    def missing_inputs(self) -> list[str]:
        alive = [i for i in range(self.n_veh) if self.alive_at(i, self.k_rx[i])]
        if not alive:
            return []
        k = min(self.k_rx[i] for i in alive)
        out = [f'{T.topic("odom", i)} @ {self.t_of(k):.3f} s' for i in alive
               if self.k_rx[i] == k and not self.inbox.usable(_odom(i), k)]
        if k > 0 and not self._packets_in(k - 1):
            got = self._pk.get(k - 1, {})
            out += [f'{T.topic("packet", j)} @ {self.t_of(k - 1):.3f} s'
                    for j in range(self.n_veh) if self.alive_at(j, k - 1) and j not in got]
        return out

    # ---- realtime ------------------------------------------------------------------------
    def on_tick(self, k: int) -> None:
        raw = {}
        for j, (kj, p) in self._rt_packets.items():
            if kj < k:
                raw[j] = p
        positions = {}
        for i in range(self.n_veh):
            got = self._rt_odom.get(i)
            if got is None:
                self.n_held_realtime += 1
                continue
            if got[0] < k - 1:
                self.n_stale += 1
            positions[i] = got[1]
        self._deliver(k, raw, positions)
        if k % _PRUNE_EVERY == 0:
            self._prune(k)
        self.step_done(k)

    # ---- diagnostics ---------------------------------------------------------------------
    def counters(self) -> dict:
        """``{'j->i': counters}`` of every link (see :mod:`auv_acomms.channel`)."""
        links = {}
        for ch in self.channels:
            links.update(ch.counters())
        return links

    def diag_values(self) -> list[tuple[str, str]]:
        links = self.counters()
        tot = total_counters(links)
        values = [('acomms_enabled', str(self.config.enabled).lower()),
                  ('acomms_offered', str(tot['offered'])),
                  ('acomms_sent', str(tot['sent'])),
                  ('acomms_delivered', str(tot['delivered'])),
                  ('acomms_dropped', str(tot['dropped_total']))]
        values += [(f'acomms_dropped_{cause}', str(v)) for cause, v in tot['dropped'].items()]
        values.append(('buffered_inputs', str(self.inbox.buffered())))
        if self.n_veh <= PER_LINK_DIAG_MAX:
            groups = links.items()
        else:
            groups = [(f'*->{ch.index}', total_counters(ch.counters())) for ch in self.channels]
        for name, c in groups:
            age = c.get('mean_age_s')
            values += [(f'link {name} sent', str(c['sent'])),
                       (f'link {name} delivered', str(c['delivered'])),
                       (f'link {name} dropped', str(c['dropped_total'])),
                       (f'link {name} mean_age_s', 'nan' if age is None else f'{age:.3f}')]
        return values


def main(args=None) -> int:
    return main_for(AcousticChannelNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
