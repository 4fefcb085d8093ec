"""Target node (``/target_sim``): the target's motion and every vehicle's sonar.

Lockstep step k (INTERFACES.md "Step semantics", steps 1-2): needs ``/auvN/odom``
stamped ``t_k`` from every vehicle; the target state at ``t_k`` (initial at k = 0, then
stepped by ``dt`` once per step); publishes ``/target/odom`` and, for every vehicle,
``/auvN/sonar/contacts`` from ``SonarModel.measure(k, t_k, N, X, Y, psi, xt, yt)`` --
an EMPTY PoseArray when nothing is detected, so the planner knows the ping happened.
Realtime: on each ``/clock`` tick with the latest pose of each vehicle.

Lost vehicles (lockstep): follows the clock's live set (``/sim/alive``): step k waits for
``/auvJ/odom`` @ t_k only while J is alive at step k.  A down vehicle that comes back
(catching up on old steps) gets its contacts of those steps from the stored target states.
Bad input (NaN/Inf/huge, wrong frame, past stamps) is rejected and counted on
/diagnostics; in lockstep a rejected pose holds that vehicle's last good pose.
"""

from __future__ import annotations

from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry

from auv_dynamics_sim.base_node import (LOCKSTEP_PUB_QOS, LOCKSTEP_QOS, REJECTED, GraphNode,
                                        main_for)
from auv_dynamics_sim.conversions import OdomCodec, PoseArrayCodec, odom_fields
from formation_planner.conversions import contacts_poses
from target_sim import params as P
from target_sim.conversions import encode_target_odom, raw_odom_pose
from target_sim.motion import TargetModel
from target_sim.sonar import SonarModel


class TargetNode(GraphNode):
    """``target_sim``: target truth and sonar contacts for every vehicle."""

    def __init__(self, namespace: str | None = None, node_name: str = 'target_sim'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        tcfg, scfg, seed, n = self.config
        self.n_veh = n
        self.model = TargetModel(tcfg)
        self.sonar = SonarModel(scfg, seed)
        self.k_next = 0
        self.k_model = 0                # step the target model is at
        self.poses: dict[int, dict] = {}
        self.latest: dict[int, tuple] = {}
        self._odom = OdomCodec('map', 'target')
        self._contacts = [PoseArrayCodec(f'auv{i}/base_link') for i in range(n)]
        self.pub_odom = self.create_publisher(Odometry, '/target/odom', LOCKSTEP_PUB_QOS)
        self.pub_contacts = []
        self.subs = []
        for i in range(n):
            pub = self.create_publisher(PoseArray, f'/auv{i}/sonar/contacts', LOCKSTEP_PUB_QOS)
            sub = self.create_subscription(Odometry, f'/auv{i}/odom',
                                           lambda m, i=i: self.on_odom(i, m), LOCKSTEP_QOS,
                                           raw=True)
            self.pub_contacts.append(pub)
            self.subs.append(sub)
            self.expect(pub, consumers=[f'/auv{i}/formation_planner'])
            self.expect(sub, 1)         # dynamics_sim i
        self.good: dict[int, tuple] = {}        # last good pose per vehicle (lockstep)
        self.history: dict[int, tuple] = {}     # step -> target (x, y) (late vehicles)
        self.served: dict[int, int] = {}        # vehicle -> last step it got contacts
        if not self.realtime:
            self.follow_alive()
        self.announce_when_ready()

    def on_alive(self) -> None:
        self._advance()

    def on_odom(self, i: int, msg: bytes) -> None:
        topic = f'/auv{i}/odom'
        if self.realtime:
            lk = self.latest.get(i, (-1,))[0]
            k, pose = self.screen(topic, msg, raw_odom_pose, max(lk, 0), frame='map',
                                  numbers=odom_fields)
            if k is not None and k > lk and pose is not REJECTED:
                self.latest[i] = (k, pose)
            return
        k_min = min(self.k_next, self.served.get(i, -1) + 1)
        k, pose = self.screen(topic, msg, raw_odom_pose, k_min, frame='map',
                              numbers=odom_fields)
        if k is None:
            return
        if k < self.k_next:             # a down vehicle catching up on old steps
            if pose is not REJECTED and k in self.history and not self.alive_at(i, k):
                self._late_contacts(i, k, pose)
            return
        got = self.poses.get(k)
        if got is None:
            got = self.poses[k] = {}
        if pose is REJECTED:
            got.setdefault(i, REJECTED)
        else:
            got[i] = pose
        self._advance()

    def _ready_step(self, k: int) -> bool:
        got = self.poses.get(k, {})
        for i in range(self.n_veh):
            if i in got:
                if got[i] is REJECTED and i not in self.good:
                    return False
            elif self.alive_at(i, k):
                return False
        return True

    def _advance(self) -> None:
        while self._ready_step(self.k_next):
            k = self.k_next
            poses = {}
            for i, pose in self.poses.pop(k, {}).items():
                if pose is REJECTED:
                    pose = self.good[i]
                    self.n_held += 1
                self.good[i] = pose
                poses[i] = pose
            self._compute(k, poses)

    def _late_contacts(self, i: int, k: int, pose) -> None:
        xt, yt = self.history[k]
        X, Y, psi = pose
        contacts = self.sonar.measure(k, k * self.dt, i, X, Y, psi, xt, yt)
        self.pub_contacts[i].publish(self._contacts[i].encode(k * self.dt_ns,
                                                              contacts_poses(contacts)))
        self.served[i] = k

    def _compute(self, k: int, poses: dict) -> None:
        while self.k_model < k:
            self.model.step(self.dt)
            self.k_model += 1
        xt, yt, psit, vt = self.model.state
        ns = k * self.dt_ns
        t = k * self.dt
        self.pub_odom.publish(encode_target_odom(self._odom, ns, xt, yt, psit, vt,
                                                 self.model.r))
        if not self.realtime:
            self.history[k] = (xt, yt)
            self.history.pop(k - 20000, None)
        for i, (X, Y, psi) in poses.items():
            self.served[i] = k
            contacts = self.sonar.measure(k, t, i, X, Y, psi, xt, yt)
            self.pub_contacts[i].publish(self._contacts[i].encode(ns, contacts_poses(contacts)))
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        got = self.poses.get(self.k_next, {})
        return [f'/auv{i}/odom @ {self.t_of(self.k_next):.3f} s'
                for i in range(self.n_veh) if i not in got and self.alive_at(i, self.k_next)]

    def on_tick(self, k: int) -> None:
        poses = {}
        for i in range(self.n_veh):
            if i not in self.latest:
                self.n_held += 1
                continue
            ki, pose = self.latest[i]
            if ki < k - 1:
                self.n_stale += 1
            poses[i] = pose
        self._compute(k, poses)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('buffered_steps', str(len(self.poses)))]


def main(args=None) -> int:
    return main_for(TargetNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
