"""Formation planner node of one vehicle (namespace ``/auvN``, parameter ``index`` N).

Lockstep step k (INTERFACES.md "Step semantics", step 3) needs: own ``odom`` and
``sonar/contacts`` stamped ``t_k``, and for ``k >= 1`` the acoustic packet
``/acomms/auvJ/state`` stamped ``t_{k-1}`` from every other vehicle J (state, mode and
target estimate in one message, see :mod:`formation_planner.conversions`).  Then
``FormationPlanner.step(t_k, x_k, contacts_k, peers)`` and publishes
``/acomms/auvN/state`` (the broadcast packet, an ``auv_interfaces/msg/AcousticPacket``
stamped ``t_k``, with the lead, slot and slot offset the planner steers to),
``reference`` (``x_ref``) and, on change, the transient-local ``mode``.  What the planner
hears goes through its receiver's ``AcousticChannel.receive`` (parameters ``acomms_*``;
disabled = perfect links = exactly the step k-1 packets), as in the runner.  Planner events
(mode switch, lead change ...) are logged.  Realtime: on each ``/clock`` tick with the
latest inputs (contacts used once; peers' latest packets).

Lost vehicles (lockstep): the node follows the clock's live set (``/sim/alive``, see
sim_clock_node): at step k it waits for ``/acomms/auvJ/state`` @ t_{k-1} only while J was
alive at step k-1 and ignores J's packets stamped in its down interval, so the core simply
hears nothing from J and marks it stale, then lost, and re-forms.  Bad input (NaN/Inf/huge
fields, wrong frame, bad mode code, non-PSD packet covariance, stamped before the step
being computed) is rejected and counted on /diagnostics; in lockstep a rejected odometry
holds the last good one, rejected contacts count as no detection, a rejected packet as
not received.  A core exception holds the last reference (``core_errors``).  A new
subscriber of ``reference`` (a restarted controller) gets the last reference again.
"""

from __future__ import annotations

from geometry_msgs.msg import PoseArray
from auv_interfaces.msg import AcousticPacket
from nav_msgs.msg import Odometry
from std_msgs.msg import String
from visualization_msgs.msg import MarkerArray

from auv_common.core import topics as T
from auv_common.core.codecs import (OdomCodec, odom_fields, raw_contacts, raw_odom_state,
                                    raw_pose_array_xy)
from auv_common.core.lockstep import REJECTED, RejectInput
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.params import ParamError
from auv_common.ros.qos import LATCHED_QOS, LOCKSTEP_PUB_QOS
from formation_planner import params as P
from formation_planner.acomms import AcousticChannel, total_counters
from formation_planner.conversions import PacketCodec, packet_numbers
from formation_planner.estimator import covariance_defect
from formation_planner.markers import formation_markers
from formation_planner.planner import FormationPlanner


def _packet(j: int) -> str:
    return f'packet{j}'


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
        try:
            self.channel = AcousticChannel(P.build_channel(self.flat, self.fqn), i)
        except ValueError as exc:
            raise ParamError(self, self.fqn, str(exc)) from None
        self.peers_idx = [j for j in range(n) if j != i]
        self.k_next = 0
        self.mode = None
        self.inbox.add('odom')                                  # held when rejected
        self.inbox.add('contacts', 'substitute', substitute=None)   # rejected: no contact
        for j in self.peers_idx:
            self.inbox.add(_packet(j), 'substitute', substitute=None)   # : not received
        self.latest = {'odom': (-1, None), 'contacts': (-1, None)}     # realtime
        self.rt_packets = {j: {} for j in self.peers_idx}               # realtime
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
        self.expect(self.pub_state, consumers=T.consumers('packet', i, n))
        self.expect(self.pub_ref, consumers=T.consumers('reference', i))
        self.expect(self.sub_odom, 1)
        self.expect(self.sub_contacts, 1)
        self._subs = []
        for j in self.peers_idx:
            sub = self.subscribe_input(AcousticPacket, T.topic('packet', j),
                                       lambda m, j=j: self.on_peer(j, m))
            self._subs.append(sub)
            self.expect(sub, 1)
        self.t_odom, self.t_contacts = T.topic('odom', i), T.topic('contacts', i)
        self.frame_contacts = f'auv{i}/base_link'
        self.last_out = None
        self._late = self.republish_to_late(self.pub_ref)
        if not self.realtime:
            self.follow_alive()
        self.announce_when_ready()

    def on_alive(self) -> None:
        if not self.realtime:
            self._advance()

    def _decode_packet(self, j: int):
        def decode(buf: bytes):
            est = self._packet.decode(j, 0.0, buf).target   # raises: sender, mode code
            defect = None if est is None or est.cov is None else covariance_defect(est.cov)
            if defect:
                raise RejectInput(defect)
            return buf
        return decode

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
        """A screened own input: the latest (realtime) or the inbox (lockstep)."""
        if k is None:
            return
        if self.realtime:
            if k > self.latest[name][0] and screened is not REJECTED:
                self.latest[name] = (k, value)
            return
        self.inbox.put(name, k, REJECTED if screened is REJECTED else value)
        if k == self.k_next:
            self._advance()

    def on_peer(self, j: int, msg: bytes) -> None:
        topic = T.topic('packet', j)
        if self.realtime:
            buf = self.rt_packets[j]
            k_min = max(max(buf) if buf else 0, self.tick_k - 50, 0)
        else:
            k_min = max(self.k_next - 1, 0)
        k, v = self.screen(topic, msg, self._decode_packet(j), k_min, frame='map',
                           numbers=packet_numbers)
        if k is None:
            return
        if self.realtime:
            if v is not REJECTED:
                self.rt_packets[j][k] = msg
            return
        self.inbox.put(_packet(j), k, v)
        if k + 1 == self.k_next:
            self._advance()

    def _required(self, k: int) -> list[tuple[str, int]]:
        """The inputs of step k: own odometry and contacts of step k, and the step k-1
        packet of every peer that was alive then."""
        needs = [('odom', k), ('contacts', k)]
        if k > 0:
            needs += [(_packet(j), k - 1) for j in self.peers_idx if self.alive_at(j, k - 1)]
        return needs

    def _heard(self, k: int) -> dict:
        """The peers' packets of step k-1 (a down or rejected one: not received)."""
        peers = {}
        if k == 0:
            return peers
        t_prev = (k - 1) * self.dt
        for j in self.peers_idx:
            name = _packet(j)
            if not self.inbox.has(name, k - 1):
                continue
            buf = self.inbox.take(name, k - 1)
            if buf is not None and self.alive_at(j, k - 1):
                peers[j] = self._packet.decode(j, t_prev, buf)
        return peers

    def _advance(self) -> None:
        while self.inbox.ready_at(self._required(self.k_next)):
            k = self.k_next
            peers = self._heard(k)
            x = self.inbox.take('odom', k)
            cmsg = self.inbox.take('contacts', k)
            contacts = [] if cmsg is None else raw_contacts(cmsg, k * self.dt)
            self._compute(k, x, contacts, peers)

    def _compute(self, k: int, x, contacts, raw) -> None:
        t = k * self.dt
        try:
            peers = self.channel.receive(k, t, (x[3], x[4]), raw)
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
        if k > 0:
            out += [f'{T.topic("packet", j)} @ {self.t_of(k - 1):.3f} s'
                    for j in self.peers_idx if not self.inbox.has(_packet(j), k - 1)]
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
        peers = {}
        for j in self.peers_idx:
            buf = self.rt_packets[j]
            if not buf:
                continue
            ks = max(buf)
            if ks < k - 1:
                self.n_stale += 1
            peers[j] = self._packet.decode(j, ks * self.dt, buf[ks])
            for old in [kk for kk in buf if kk != ks]:
                del buf[old]
        self._compute(k, x, contacts, peers)

    def diag_values(self) -> list[tuple[str, str]]:
        links = self.channel.counters()
        tot = total_counters(links)
        values = [('mode', str(self.mode)), ('buffered_odom', str(self.inbox.buffered('odom'))),
                  ('acomms_offered', str(tot.get('offered', 0))),
                  ('acomms_delivered', str(tot.get('delivered', 0))),
                  ('acomms_dropped', str(tot.get('dropped_total', 0))),
                  ('buffered_peer_msgs', str(sum(self.inbox.buffered(_packet(j))
                                                 for j in self.peers_idx)))]
        for name, c in links.items():           # per link 'j->i': what i heard of j
            age = c.get('mean_age_s')
            values += [(f'link {name} sent', str(c['sent'])),
                       (f'link {name} delivered', str(c['delivered'])),
                       (f'link {name} dropped', str(c['dropped_total'])),
                       (f'link {name} mean_age_s', 'nan' if age is None else f'{age:.3f}')]
        return values


def main(args=None) -> int:
    return main_for(PlannerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
