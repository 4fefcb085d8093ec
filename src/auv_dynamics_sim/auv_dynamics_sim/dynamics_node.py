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
Dynamics node of one vehicle (namespace ``/auvN``): integrates the REMUS model.

Lockstep (INTERFACES.md "Step semantics", step 5): ``odom_0`` is the initial state,
published once ``/clock`` has reached ``t_0``; for ``k >= 1`` it needs ``/clock >= t_k``
AND the command ``/auvN/cmd`` stamped ``t_{k-1}``, then ``x_k = rk4_step(x_{k-1},
tau_{k-1}, dt, params, substeps, current=c_{k-1})`` and ``/auvN/odom`` stamped ``t_k``.
Realtime: on each ``/clock`` tick ``t_k``, integrate with the latest command (held; counted
stale when older than ``t_{k-1}``).

The state has ``params.n_states`` entries (the fossen plant appends its rudder angle and
shaft speed); the odometry carries the first six, ``[u, v, r, X, Y, psi]``.  The water
``c_k = CurrentField(current_*).current_at(k)`` (None in still water) is held over
``[t_k, t_{k+1})``: the monolithic runner's arithmetic, step for step.  The sim clock
publishes the same field on ``/ocean/current``.

Bad input: a command with NaN/Inf/huge values, wrong array lengths or a wrong frame is
rejected and counted (``rejected_<reason>:/auvN/cmd`` on /diagnostics); in lockstep its
step is integrated with the last good command (held), a command stamped before the step
being computed is dropped ('past').  A new subscriber of ``odom`` (a restarted
controller/planner) gets the last odometry again.

Subscribes ``/clock`` (own reliable subscription; lockstep gate), ``cmd``; publishes
``odom``.
"""

from __future__ import annotations

from auv_common.core import topics as T
from auv_common.core.codecs import encode_tf, OdomCodec, raw_cmd, raw_step
from auv_common.core.lockstep import REJECTED
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.qos import LOCKSTEP_PUB_QOS, TF_QOS
from auv_dynamics_sim import params as P
from auv_dynamics_sim.current import CurrentField
from auv_dynamics_sim.model import rk4_step
from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState
from tf2_msgs.msg import TFMessage


class DynamicsNode(GraphNode):
    """``dynamics_sim``: x_k from x_{k-1} and the command of step k-1."""

    def __init__(self, namespace: str | None = None, node_name: str = 'dynamics_sim'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        cfg = self.config
        self.params, self.substeps = cfg.params, cfg.substeps
        self.index = i = int(self.flat['index'])
        self.x = cfg.initial_state.copy()       # params.n_states entries
        self.water = None if cfg.current.still else CurrentField(cfg.current)
        self.k_next = 0                 # next step to publish
        self.clock_k = -1               # latest step announced by /clock
        self.inbox.add('cmd', initial=(0.0, 0.0))   # a rejected first command: zero input
        self.tau_held = (0.0, 0.0)      # realtime: the latest good command
        self.k_cmd = -1                 # realtime: stamp (step) of the latest command
        self._odom = OdomCodec('map', f'auv{i}/base_link')
        self.pub_odom = self.create_publisher(Odometry, 'odom', LOCKSTEP_PUB_QOS)
        self.frame = f'auv{i}/base_link'
        self.pub_tf = (self.create_publisher(TFMessage, T.topic('tf'), TF_QOS)
                       if self.flat['publish_tf'] else None)
        self.sub_cmd = self.subscribe_input(JointState, 'cmd', self.on_cmd)
        self.expect(self.pub_odom, consumers=T.consumers('odom', i, lockstep=not self.realtime))
        self.expect(self.sub_cmd, 1)
        self.cmd_topic = T.topic('cmd', i)
        self._late = self.republish_to_late(self.pub_odom)
        if not self.realtime:
            self.sub_clock = self.subscribe_input(Clock, T.topic('clock'), self.on_clock)
            self.expect(self.sub_clock, 1)
        self.announce_when_ready()

    # ---- lockstep ----------------------------------------------------------------------
    def on_clock(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        if k > self.clock_k:
            self.clock_k = k
            self._advance()

    def on_cmd(self, msg: bytes) -> None:
        k_min = max(self.k_cmd, 0) if self.realtime else max(self.k_next - 1, 0)
        k, tau = self.screen(self.cmd_topic, msg, raw_cmd, k_min, frame='')
        if k is None:
            return
        if self.realtime:
            if k > self.k_cmd and tau is not REJECTED:
                self.k_cmd = k
                self.tau_held = tau
            return
        self.inbox.put('cmd', k, tau)
        self._advance()

    def _advance(self) -> None:
        while self.k_next <= self.clock_k:
            k = self.k_next
            if k > 0:
                if not self.inbox.usable('cmd', k - 1):
                    return
                tau = self.inbox.take('cmd', k - 1)
                self._integrate(k - 1, tau)
            self._publish(k)

    def _integrate(self, k: int, tau) -> None:
        """``x_{k+1}`` from ``x_k``: the command and the current of step k held."""
        cur = None if self.water is None else self.water.current_at(k)
        self.x = rk4_step(self.x, tau, self.dt, self.params, self.substeps, current=cur)

    def _publish(self, k: int) -> None:
        ns = k * self.dt_ns
        self.publish_kept(self._late, self._odom.encode_state(ns, self.x[:6]))
        if self.pub_tf is not None:
            self.pub_tf.publish(encode_tf(ns, [('map', self.frame, self.x[3], self.x[4],
                                                self.x[5])]))
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        k = self.k_next
        out = []
        if self.clock_k < k:
            out.append(f'/clock >= {self.t_of(k):.3f} s')
        if k > 0 and not self.inbox.has('cmd', k - 1):
            out.append(f'{self.cmd_topic} @ {self.t_of(k - 1):.3f} s')
        return out

    # ---- realtime ----------------------------------------------------------------------
    def on_tick(self, k: int) -> None:
        while self.k_next <= k:
            kn = self.k_next
            if kn > 0:
                if self.k_cmd < kn - 1:
                    self.n_stale += 1
                if self.k_cmd < 0:
                    self.n_held_realtime += 1
                self._integrate(kn - 1, self.tau_held)
            self._publish(kn)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('buffered_cmds', str(self.inbox.buffered('cmd'))),
                ('clock_step', str(self.clock_k))]


def main(args=None) -> int:
    return main_for(DynamicsNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
