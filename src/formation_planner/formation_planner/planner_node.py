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
Formation planner node of one vehicle (namespace ``/auvN``, parameter ``index`` N).

Lockstep step k (INTERFACES.md "Step semantics", step 3) needs: own ``odom`` and
``sonar/contacts`` stamped ``t_k``, and ``/acomms/auvN/delivery`` stamped ``t_k``: what
this vehicle hears at ``t_k``, from the acoustic channel node (``auv_acomms``; one
``auv_interfaces/msg/AcousticDelivery`` per step, possibly empty: the packets of the
others that reach it now, each with its own stamp, ``t_{k-1}`` on perfect links).  The
planner keeps the newest packet it has heard of every vehicle (state, mode and target
estimate, see :mod:`formation_planner.conversions`) and calls
``FormationPlanner.step(t_k, x_k, contacts_k, peers)``; it publishes its own packet once,
on ``/acomms/auvN/state`` (an ``auv_interfaces/msg/AcousticPacket`` stamped ``t_k``, with
the lead, slot and slot offset it steers to; the channel alone reads it), ``reference``
(``x_ref``) and, on change, the transient-local ``mode``.  Planner events (mode switch,
lead change ...) are logged.  Realtime: on each ``/clock`` tick with the latest inputs
(contacts used once; every delivery applied as it arrives).

Lost vehicles (lockstep): the channel follows the clock's live set (``/sim/alive``) and
delivers nothing of a vehicle while it is down, so the core simply hears nothing from it,
marks it stale, then lost, and re-forms; this node also ignores a delivered packet
stamped in its sender's down interval.  Bad input (NaN/Inf/huge fields, wrong frame or
receiver, a packet of itself or of an unknown sender, bad mode code, non-PSD packet
covariance, stamped before the step being computed) is rejected and counted on
/diagnostics; in lockstep a rejected odometry holds the last good one, rejected contacts
count as no detection, a rejected delivery as nothing heard.  A core exception holds the
last reference (``core_errors``).  A new subscriber of ``reference`` (a restarted
controller) gets the last reference again.
"""

from __future__ import annotations

from auv_common.core import topics as T
from auv_common.core.codecs import (
    odom_fields, OdomCodec, raw_contacts, raw_odom_state, raw_pose_array_xy)
from auv_common.core.lockstep import REJECTED
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.qos import LATCHED_QOS, LOCKSTEP_PUB_QOS
from auv_interfaces.msg import AcousticDelivery, AcousticPacket
from formation_planner import params as P
from formation_planner.conversions import delivery_peers, PacketCodec
from formation_planner.estimator import covariance_defect
from formation_planner.markers import formation_markers
from formation_planner.planner import FormationPlanner
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray


def _checked_by_decoder(_buf: bytes) -> tuple:
    """No numbers left to screen: :func:`delivery_peers` checks each packet's itself."""
    return ()


class PlannerNode(GraphNode):
    """``formation_planner``: own odometry, contacts and the acoustic packets -> reference."""

    def __init__(self, namespace: str | None = None, node_name: str = 'formation_planner'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        self.index = i = int(self.flat['index'])
        self.n_veh = n = int(self.flat['n_vehicles'])
        self.planner = FormationPlanner(self.config, i)
        if self.config.slot_policy == 'nearest' and n > 7:
            # the core assigns > 6 wings with scipy.optimize, imported on first use: load
            # it now, not inside the first lockstep step (seconds of CPU per process)
            import scipy.optimize  # noqa: F401
        self.k_next = 0
        self.mode = None
        self.inbox.add('odom')                                  # held when rejected
        self.inbox.add('contacts', 'substitute', substitute=None)   # rejected: no contact
        self.inbox.add('delivery', 'substitute', substitute=())    # rejected: heard nothing
        self.peers: dict = {}           # sender -> newest PeerMessage heard of it
        self.n_heard = 0                # packets delivered to this planner
        self.latest = {'odom': (-1, None), 'contacts': (-1, None)}     # realtime
        self.k_delivery = -1                                            # realtime
        self.k_contacts_used = -1
        self._packet = PacketCodec(self.dt)
        self._ref = OdomCodec('map', f'auv{i}/reference')
        self.pub_state = self.create_publisher(AcousticPacket, T.topic('packet', i),
                                               LOCKSTEP_PUB_QOS)
        self.pub_ref = self.create_publisher(Odometry, 'reference', LOCKSTEP_PUB_QOS)
        self.pub_mode = self.create_publisher(String, 'mode', LATCHED_QOS)
        self.viz_period = int(self.flat['viz_period'])
        self.pub_markers = (self.create_publisher(MarkerArray, 'formation/markers',
                                                  LOCKSTEP_PUB_QOS)
                            if self.viz_period > 0 else None)
        self.sub_odom = self.subscribe_input(Odometry, 'odom', self.on_odom)
        self.sub_contacts = self.subscribe_input(PoseArray, 'sonar/contacts', self.on_contacts)
        self.sub_delivery = self.subscribe_input(AcousticDelivery, T.topic('delivery', i),
                                                 self.on_delivery)
        self.expect(self.pub_state, consumers=T.consumers('packet', i, n))
        self.expect(self.pub_ref, consumers=T.consumers('reference', i))
        self.expect(self.sub_odom, 1)
        self.expect(self.sub_contacts, 1)
        self.expect(self.sub_delivery, 1)           # /acoustic_channel
        self.t_odom, self.t_contacts = T.topic('odom', i), T.topic('contacts', i)
        self.t_delivery = T.topic('delivery', i)
        self.frame_contacts = f'auv{i}/base_link'
        self.last_out = None
        self._late = self.republish_to_late(self.pub_ref)
        if not self.realtime:
            self.follow_alive()
        self.announce_when_ready()

    def on_alive(self) -> None:
        if not self.realtime:
            self._advance()

    def _decode_delivery(self, buf: bytes):
        """Decode a delivery to its packets as ``[(sender, PeerMessage)]`` (raises RejectInput)."""
        return delivery_peers(self._packet, self.index, self.n_veh, buf, covariance_defect)

    # ---- inputs --------------------------------------------------------------------------
    def _k_min(self, name: str) -> int:
        return max(self.latest[name][0], 0) if self.realtime else self.k_next

    def on_odom(self, msg: bytes) -> None:
        k, x = self.screen(self.t_odom, msg, raw_odom_state, self._k_min('odom'), frame='map',
                           numbers=odom_fields)
        self._take('odom', k, x, x)

    def on_contacts(self, msg: bytes) -> None:
        k, v = self.screen(self.t_contacts, msg, raw_pose_array_xy, self._k_min('contacts'),
                           frame=self.frame_contacts)
        self._take('contacts', k, v, msg)

    def _take(self, name: str, k, screened, value) -> None:
        """Take a screened own input: the latest (realtime) or the inbox (lockstep)."""
        if k is None:
            return
        if self.realtime:
            if k > self.latest[name][0] and screened is not REJECTED:
                self.latest[name] = (k, value)
            return
        self.inbox.put(name, k, REJECTED if screened is REJECTED else value)
        if k == self.k_next:
            self._advance()

    def on_delivery(self, msg: bytes) -> None:
        k_min = max(self.k_delivery + 1, 0) if self.realtime else self.k_next
        k, v = self.screen(self.t_delivery, msg, self._decode_delivery, k_min, frame='map',
                           numbers=_checked_by_decoder)
        if k is None:
            return
        if self.realtime:
            if v is not REJECTED:
                self.k_delivery = k
                self._hear(k, v)
            return
        self.inbox.put('delivery', k, v)
        if k == self.k_next:
            self._advance()

    def _required(self, k: int) -> list[tuple[str, int]]:
        """Return the inputs of step k: own odometry, contacts and delivery of step k."""
        return [('odom', k), ('contacts', k), ('delivery', k)]

    def _hear(self, k: int, heard) -> None:
        """
        Keep the newest packet of every sender.

        A packet whose sender was down when it was stamped is ignored.
        """
        peers = self.peers
        for j, m in heard:
            if m.stamp >= k * self.dt + 1e-9 or not self.alive_at(j, round(m.stamp / self.dt)):
                continue
            old = peers.get(j)
            if old is None or m.stamp > old.stamp:
                peers[j] = m
            self.n_heard += 1

    def _heard(self) -> dict:
        """Return what the core gets: the newest packet of each vehicle heard, in index order."""
        p = self.peers
        return {j: p[j] for j in sorted(p)}

    def _advance(self) -> None:
        while self.inbox.ready_at(self._required(self.k_next)):
            k = self.k_next
            self._hear(k, self.inbox.take('delivery', k))
            peers = self._heard()
            x = self.inbox.take('odom', k)
            cmsg = self.inbox.take('contacts', k)
            contacts = [] if cmsg is None else raw_contacts(cmsg, k * self.dt)
            self._compute(k, x, contacts, peers)

    def _compute(self, k: int, x, contacts, peers) -> None:
        t = k * self.dt
        try:
            out = self.planner.step(t, x, contacts, peers)
        except Exception as exc:        # noqa: BLE001 - never die on a bad input
            self.core_errors += 1
            if self.core_errors == 1:
                self.get_logger().error(f'step {k}: planner failed ({exc}); holding the '
                                        f'last reference')
            out = self.last_out
            if out is None:
                self.k_next = k + 1
                self.step_done(k)
                return
        self.last_out = out
        ns = k * self.dt_ns
        self.pub_state.publish(self._packet.encode(ns, out.broadcast, out.lead_index,
                                                   out.slot, out.slot_offset))
        ref = self._ref.encode_state(ns, out.x_ref)
        self.publish_kept(self._late, ref)
        if out.mode != self.mode:
            self.mode = out.mode
            self.pub_mode.publish(String(data=out.mode))
        if self.pub_markers is not None and k % self.viz_period == 0:
            self.pub_markers.publish(formation_markers(self.index, k * self.dt_ns, x, out))
        for e in out.events:
            self.get_logger().info(f't = {t:.3f} s: {e}')
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        k = self.k_next
        out = [f'{topic} @ {self.t_of(k):.3f} s' for name, topic in
               (('odom', self.t_odom), ('contacts', self.t_contacts))
               if not self.inbox.has(name, k)]
        if not self.inbox.has('delivery', k):
            out.append(f'{self.t_delivery} @ {self.t_of(k):.3f} s')
        return out

    # ---- realtime ------------------------------------------------------------------------
    def on_tick(self, k: int) -> None:
        ko, x = self.latest['odom']
        if x is None:
            self.n_held_realtime += 1
            return
        if ko < k - 1:
            self.n_stale += 1
        kc, cmsg = self.latest['contacts']
        contacts = []
        if cmsg is not None and kc > self.k_contacts_used:
            self.k_contacts_used = kc
            contacts = raw_contacts(cmsg, kc * self.dt)
        peers = self._heard()
        self._compute(k, x, contacts, peers)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('mode', str(self.mode)), ('buffered_odom', str(self.inbox.buffered('odom'))),
                ('acomms_heard', str(self.n_heard)), ('acomms_peers', str(len(self.peers))),
                ('buffered_deliveries', str(self.inbox.buffered('delivery')))]


def main(args=None) -> int:
    return main_for(PlannerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
