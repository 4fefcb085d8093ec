"""Formation planner node of one vehicle (namespace ``/auvN``, parameter ``index`` N).

Lockstep step k (INTERFACES.md "Step semantics", step 3) needs: own ``odom`` and
``sonar/contacts`` stamped ``t_k``, and for ``k >= 1`` the acoustic packet
``/acomms/auvJ/state`` stamped ``t_{k-1}`` from every other vehicle J (state, mode and
target estimate in one message, see :mod:`formation_planner.conversions`).  Then
``FormationPlanner.step(t_k, x_k, contacts_k, peers)`` and publishes
``/acomms/auvN/state`` (the broadcast packet, stamped ``t_k``), ``/acomms/auvN/target``
(the broadcast estimate alone, for tools and bags),
``reference`` (``x_ref``) and, on change, the transient-local ``mode``.  What the planner
hears goes through its receiver's ``AcousticChannel.receive`` (parameters ``acomms_*``;
disabled = perfect links = exactly the step k-1 packets), as in the runner.  Planner events
(mode switch, lead change ...) are logged.  Realtime: on each ``/clock`` tick with the
latest inputs (contacts used once; peers' latest packets).
"""

from __future__ import annotations

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from std_msgs.msg import String

from auv_dynamics_sim.base_node import (LATCHED_QOS, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS,
                                        GraphNode, main_for)
from auv_dynamics_sim.conversions import OdomCodec, raw_odom_state, raw_step
from formation_planner import params as P
from formation_planner.acomms import AcousticChannel, total_counters
from formation_planner.conversions import PacketCodec, raw_contacts, raw_packet_to_peer
from formation_planner.planner import FormationPlanner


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
            from auv_dynamics_sim.base_node import ParamError
            raise ParamError(self, self.fqn, str(exc)) from None
        self.peers_idx = [j for j in range(n) if j != i]
        self.k_next = 0
        self.mode = None
        self.odoms: dict[int, list] = {}
        self.contacts: dict[int, bytes] = {}
        self.packets = {j: {} for j in self.peers_idx}    # j -> k -> serialized packet
        self.latest = {'odom': (-1, None), 'contacts': (-1, None)}
        self.k_contacts_used = -1
        self._packet = PacketCodec(i)
        self._ref = OdomCodec('map', f'auv{i}/reference')
        self.pub_state = self.create_publisher(Odometry, f'/acomms/auv{i}/state',
                                               LOCKSTEP_PUB_QOS)
        self.pub_target = self.create_publisher(Odometry, f'/acomms/auv{i}/target',
                                                LOCKSTEP_PUB_QOS)
        self.pub_ref = self.create_publisher(Odometry, 'reference', LOCKSTEP_PUB_QOS)
        self.pub_mode = self.create_publisher(String, 'mode', LATCHED_QOS)
        self.sub_odom = self.create_subscription(Odometry, 'odom', self.on_odom, LOCKSTEP_QOS,
                                                 raw=True)
        self.sub_contacts = self.create_subscription(PoseArray, 'sonar/contacts',
                                                     self.on_contacts, LOCKSTEP_QOS, raw=True)
        self.expect(self.pub_state, n - 1)
        self.expect(self.pub_ref, 1)
        self.expect(self.sub_odom, 1)
        self.expect(self.sub_contacts, 1)
        self._subs = []
        for j in self.peers_idx:
            sub = self.create_subscription(Odometry, f'/acomms/auv{j}/state',
                                           lambda m, j=j: self.on_peer(self.packets[j], m),
                                           LOCKSTEP_QOS, raw=True)
            self._subs.append(sub)
            self.expect(sub, 1)
        self.announce_when_ready()

    # ---- inputs --------------------------------------------------------------------------
    def on_odom(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        if self.realtime:
            if k > self.latest['odom'][0]:
                self.latest['odom'] = (k, raw_odom_state(msg))
            return
        self.odoms[k] = raw_odom_state(msg)
        if k == self.k_next:
            self._advance()

    def on_contacts(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        if self.realtime:
            if k > self.latest['contacts'][0]:
                self.latest['contacts'] = (k, msg)
            return
        self.contacts[k] = msg
        if k == self.k_next:
            self._advance()

    def on_peer(self, buf: dict, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        buf[k] = msg
        if not self.realtime and k + 1 == self.k_next:
            self._advance()

    def _complete(self, k: int) -> bool:
        if k not in self.odoms or k not in self.contacts:
            return False
        if k == 0:
            return True
        for j in self.peers_idx:
            if (k - 1) not in self.packets[j]:
                return False
        return True

    def _advance(self) -> None:
        while self._complete(self.k_next):
            k = self.k_next
            peers = {}
            if k > 0:
                t_prev = (k - 1) * self.dt
                for j in self.peers_idx:
                    peers[j] = raw_packet_to_peer(j, t_prev, self.packets[j].pop(k - 1))
            t = k * self.dt
            self._compute(k, self.odoms.pop(k),
                          raw_contacts(self.contacts.pop(k), t), peers)

    def _compute(self, k: int, x, contacts, raw) -> None:
        t = k * self.dt
        peers = self.channel.receive(k, t, (x[3], x[4]), raw)
        out = self.planner.step(t, x, contacts, peers)
        ns = k * self.dt_ns
        b = out.broadcast
        self.pub_state.publish(self._packet.encode_packet(ns, b.state, b.mode, b.target))
        self.pub_target.publish(self._packet.encode_target(ns, b.target))
        self.pub_ref.publish(self._ref.encode_state(ns, out.x_ref))
        if out.mode != self.mode:
            self.mode = out.mode
            self.pub_mode.publish(String(data=out.mode))
        for e in out.events:
            self.get_logger().info(f't = {t:.3f} s: {e}')
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        k = self.k_next
        ns = self.get_namespace()
        out = []
        if k not in self.odoms:
            out.append(f'{ns}/odom @ {self.t_of(k):.3f} s')
        if k not in self.contacts:
            out.append(f'{ns}/sonar/contacts @ {self.t_of(k):.3f} s')
        if k > 0:
            for j in self.peers_idx:
                if (k - 1) not in self.packets[j]:
                    out.append(f'/acomms/auv{j}/state @ {self.t_of(k - 1):.3f} s')
        return out

    # ---- realtime ------------------------------------------------------------------------
    def on_tick(self, k: int) -> None:
        ko, x = self.latest['odom']
        if x is None:
            self.n_held += 1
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
            buf = self.packets[j]
            if not buf:
                continue
            ks = max(buf)
            if ks < k - 1:
                self.n_stale += 1
            peers[j] = raw_packet_to_peer(j, ks * self.dt, buf[ks])
            for old in [kk for kk in buf if kk != ks]:
                del buf[old]
        self._compute(k, x, contacts, peers)

    def diag_values(self) -> list[tuple[str, str]]:
        tot = total_counters(self.channel.counters())
        return [('mode', str(self.mode)), ('buffered_odom', str(len(self.odoms))),
                ('acomms_offered', str(tot.get('offered', 0))),
                ('acomms_delivered', str(tot.get('delivered', 0))),
                ('acomms_dropped', str(tot.get('dropped_total', 0))),
                ('buffered_peer_msgs', str(sum(len(b) for b in self.packets.values())))]


def main(args=None) -> int:
    return main_for(PlannerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
