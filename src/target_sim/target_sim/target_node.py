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
Target node (``/target_sim``): the target's motion and every vehicle's sonar.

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

from auv_common.core import topics as T
from auv_common.core.codecs import (contacts_poses, encode_tf, odom_fields, OdomCodec,
                                    PoseArrayCodec)
from auv_common.core.lockstep import REJECTED
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.qos import LOCKSTEP_PUB_QOS, TF_QOS
from geometry_msgs.msg import PoseArray
from nav_msgs.msg import Odometry
from target_sim import params as P
from target_sim.conversions import encode_target_odom, raw_odom_pose
from target_sim.motion import TargetModel
from target_sim.sonar import SonarModel
from tf2_msgs.msg import TFMessage


def _pose(i: int) -> str:
    return f'pose{i}'


class TargetNode(GraphNode):
    """``target_sim``: target truth and sonar contacts for every vehicle."""

    def __init__(self, namespace: str | None = None, node_name: str = 'target_sim'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        cfg = self.config
        self.n_veh = n = cfg.n_vehicles
        self.model = TargetModel(cfg.target)
        self.sonar = SonarModel(cfg.sonar, cfg.seed)
        self.k_next = 0
        self.k_model = 0                # step the target model is at
        for i in range(n):
            self.inbox.add(_pose(i))    # a rejected pose holds the vehicle's last good one
        self.latest: dict[int, tuple] = {}      # realtime
        self._odom = OdomCodec('map', 'target')
        self._contacts = [PoseArrayCodec(f'auv{i}/base_link') for i in range(n)]
        self.pub_odom = self.create_publisher(Odometry, T.topic('target'), LOCKSTEP_PUB_QOS)
        self.pub_tf = (self.create_publisher(TFMessage, T.topic('tf'), TF_QOS)
                       if self.flat['publish_tf'] else None)
        self.pub_contacts = []
        self.subs = []
        for i in range(n):
            pub = self.create_publisher(PoseArray, T.topic('contacts', i), LOCKSTEP_PUB_QOS)
            sub = self.subscribe_input(Odometry, T.topic('odom', i),
                                       lambda m, i=i: self.on_odom(i, m))
            self.pub_contacts.append(pub)
            self.subs.append(sub)
            self.expect(pub, consumers=T.consumers('contacts', i))
            self.expect(sub, 1)         # dynamics_sim i
        self.expect(self.pub_odom)      # no graph consumer: the observers only (recorder)
        self.history: dict[int, tuple] = {}     # step -> target (x, y) (late vehicles)
        self.served: dict[int, int] = {}        # vehicle -> last step it got contacts
        if not self.realtime:
            self.follow_alive()
        self.announce_when_ready()

    def on_alive(self) -> None:
        self._advance()

    def on_odom(self, i: int, msg: bytes) -> None:
        topic = T.topic('odom', i)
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
        self.inbox.put(_pose(i), k, pose)
        self._advance()

    def _required(self, k: int) -> list[str]:
        return [_pose(i) for i in range(self.n_veh) if self.alive_at(i, k)]

    def _advance(self) -> None:
        while self.inbox.ready(self.k_next, self._required(self.k_next)):
            k = self.k_next
            poses = {i: self.inbox.take(_pose(i), k) for i in range(self.n_veh)
                     if self.inbox.usable(_pose(i), k)}
            for i in range(self.n_veh):
                self.inbox.discard(_pose(i), k)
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
        if self.pub_tf is not None:
            self.pub_tf.publish(encode_tf(ns, [('map', 'target', xt, yt, psit)]))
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
        k = self.k_next
        return [f'{T.topic("odom", i)} @ {self.t_of(k):.3f} s'
                for i in range(self.n_veh)
                if not self.inbox.has(_pose(i), k) and self.alive_at(i, k)]

    def on_tick(self, k: int) -> None:
        poses = {}
        for i in range(self.n_veh):
            if i not in self.latest:
                self.n_held_realtime += 1
                continue
            ki, pose = self.latest[i]
            if ki < k - 1:
                self.n_stale += 1
            poses[i] = pose
        self._compute(k, poses)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('buffered_steps', str(self.inbox.buffered()))]


def main(args=None) -> int:
    return main_for(TargetNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
