"""Dynamics node of one vehicle (namespace ``/auvN``): integrates the REMUS model.

Lockstep (INTERFACES.md "Step semantics", step 5): ``odom_0`` is the initial state,
published once ``/clock`` has reached ``t_0``; for ``k >= 1`` it needs ``/clock >= t_k``
AND the command ``/auvN/cmd`` stamped ``t_{k-1}``, then ``x_k = rk4_step(x_{k-1},
tau_{k-1}, dt, params, substeps)`` and ``/auvN/odom`` stamped ``t_k``.  Realtime: on each
``/clock`` tick ``t_k``, integrate with the latest command (held; counted stale when older
than ``t_{k-1}``).

Bad input: a command with NaN/Inf/huge values, wrong array lengths or a wrong frame is
rejected and counted (``rejected_<reason>:/auvN/cmd`` on /diagnostics); in lockstep its
step is integrated with the last good command (held), a command stamped before the step
being computed is dropped ('past').  A new subscriber of ``odom`` (a restarted
controller/planner) gets the last odometry again.

Subscribes ``/clock`` (own reliable subscription; lockstep gate), ``cmd``; publishes
``odom``.
"""

from __future__ import annotations

from nav_msgs.msg import Odometry
from rosgraph_msgs.msg import Clock
from sensor_msgs.msg import JointState

from auv_dynamics_sim import params as P
from auv_dynamics_sim.base_node import (LOCKSTEP_PUB_QOS, LOCKSTEP_QOS, REJECTED, GraphNode,
                                        main_for)
from auv_dynamics_sim.conversions import OdomCodec, raw_cmd, raw_step
from auv_dynamics_sim.model import rk4_step


class DynamicsNode(GraphNode):
    """``dynamics_sim``: x_k from x_{k-1} and the command of step k-1."""

    def __init__(self, namespace: str | None = None, node_name: str = 'dynamics_sim'):
        super().__init__(node_name, P.SPECS, P.build, namespace=namespace)
        self.params, x0, _dt, self.substeps = self.config
        self.index = int(self.flat['index'])
        self.x = x0.copy()
        self.k_next = 0                 # next step to publish
        self.clock_k = -1               # latest step announced by /clock
        self.cmds: dict[int, tuple] = {}
        self.tau_held = (0.0, 0.0)
        self.k_cmd = -1                 # stamp (step) of the latest command
        self._odom = OdomCodec('map', f'auv{self.index}/base_link')
        self.pub_odom = self.create_publisher(Odometry, 'odom', LOCKSTEP_PUB_QOS)
        self.sub_cmd = self.create_subscription(JointState, 'cmd', self.on_cmd, LOCKSTEP_QOS,
                                                raw=True)
        # odom -> lq_controller, formation_planner, target_sim (+ sim_clock, lockstep);
        # cmd <- lq_controller
        ns = self.get_namespace().rstrip('/')
        self.expect(self.pub_odom, consumers=[f'{ns}/lq_controller', f'{ns}/formation_planner',
                                              '/target_sim'] + ([] if self.realtime
                                                                else ['/sim_clock']))
        self.expect(self.sub_cmd, 1)
        self.cmd_topic = f'{ns}/cmd'
        self._late = self.republish_to_late(self.pub_odom)
        if not self.realtime:
            self.sub_clock = self.create_subscription(Clock, '/clock', self.on_clock,
                                                      LOCKSTEP_QOS, raw=True)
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
        if tau is REJECTED:
            self.cmds.setdefault(k, REJECTED)       # never replaces a good command
        else:
            self.cmds[k] = tau
        self._advance()

    def _advance(self) -> None:
        while self.k_next <= self.clock_k:
            k = self.k_next
            if k > 0:
                tau = self.cmds.pop(k - 1, None)
                if tau is None:
                    return
                if tau is REJECTED:
                    tau = self.tau_held
                    self.n_held += 1
                else:
                    self.tau_held = tau
                self.x = rk4_step(self.x, tau, self.dt, self.params, self.substeps)
            self._publish(k)

    def _publish(self, k: int) -> None:
        msg = self._odom.encode_state(k * self.dt_ns, self.x)
        self.publish_kept(self._late, msg)
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        k = self.k_next
        out = []
        if self.clock_k < k:
            out.append(f'/clock >= {self.t_of(k):.3f} s')
        if k > 0 and (k - 1) not in self.cmds:
            out.append(f'{self.get_namespace()}/cmd @ {self.t_of(k - 1):.3f} s')
        return out

    # ---- realtime ----------------------------------------------------------------------
    def on_tick(self, k: int) -> None:
        while self.k_next <= k:
            kn = self.k_next
            if kn > 0:
                if self.k_cmd < kn - 1:
                    self.n_stale += 1
                if self.k_cmd < 0:
                    self.n_held += 1
                self.x = rk4_step(self.x, self.tau_held, self.dt, self.params, self.substeps)
            self._publish(kn)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('buffered_cmds', str(len(self.cmds))), ('clock_step', str(self.clock_k))]


def main(args=None) -> int:
    return main_for(DynamicsNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
