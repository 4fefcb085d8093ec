"""LQ controller node of one vehicle (namespace ``/auvN``).

Lockstep step k (INTERFACES.md "Step semantics", step 4): needs ``odom`` and
``reference`` stamped ``t_k``; ``tau_k = LQTracker.step(t_k, x_k, x_ref_k)`` -> ``cmd``
stamped ``t_k``.  On every (re)linearisation the gain and its linearisation point go to
the transient-local ``lq/gain`` and ``lq/operating_point``, so a bag shows which K drove
the run.  Realtime: on each ``/clock`` tick with the latest odometry and reference.
"""

from __future__ import annotations

from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from auv_dynamics_sim.base_node import (LATCHED_QOS, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS,
                                        GraphNode, main_for)
from auv_dynamics_sim.conversions import CmdCodec, raw_odom_state, raw_step
from auv_lq_controller import params as P
from auv_lq_controller.conversions import gain_msg, operating_point_msg
from auv_lq_controller.lq import LQTracker


def _build(flat: dict, source: str):
    return P.build(flat, source), P.build_vehicle(flat, source)


class ControllerNode(GraphNode):
    """``lq_controller``: /auvN/odom + /auvN/reference -> /auvN/cmd."""

    def __init__(self, namespace: str | None = None, node_name: str = 'lq_controller'):
        super().__init__(node_name, P.SPECS, _build, namespace=namespace)
        cfg, vehicle = self.config
        self.tracker = LQTracker(cfg, vehicle)
        self.k_next = 0
        self.odoms: dict[int, list] = {}
        self.refs: dict[int, list] = {}
        self.x_latest = None
        self.ref_latest = None
        self.k_odom = -1
        self.k_ref = -1
        self._cmd = CmdCodec()
        self.pub_cmd = self.create_publisher(JointState, 'cmd', LOCKSTEP_PUB_QOS)
        self.pub_gain = self.create_publisher(Float64MultiArray, 'lq/gain', LATCHED_QOS)
        self.pub_op = self.create_publisher(Float64MultiArray, 'lq/operating_point',
                                            LATCHED_QOS)
        self.sub_odom = self.create_subscription(Odometry, 'odom', self.on_odom, LOCKSTEP_QOS,
                                                 raw=True)
        self.sub_ref = self.create_subscription(Odometry, 'reference', self.on_ref,
                                                LOCKSTEP_QOS, raw=True)
        self.expect(self.pub_cmd, 2)        # dynamics_sim + sim_clock
        self.expect(self.sub_odom, 1)
        self.expect(self.sub_ref, 1)
        self.announce_when_ready()

    def on_odom(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        x = raw_odom_state(msg)
        if self.realtime:
            if k > self.k_odom:
                self.k_odom, self.x_latest = k, x
            return
        self.odoms[k] = x
        if k == self.k_next and k in self.refs:
            self._advance()

    def on_ref(self, msg: bytes) -> None:
        k = raw_step(msg, self.dt_ns)
        r = raw_odom_state(msg)
        if self.realtime:
            if k > self.k_ref:
                self.k_ref, self.ref_latest = k, r
            return
        self.refs[k] = r
        if k == self.k_next and k in self.odoms:
            self._advance()

    def _advance(self) -> None:
        while self.k_next in self.odoms and self.k_next in self.refs:
            k = self.k_next
            self._compute(k, self.odoms.pop(k), self.refs.pop(k))

    def _compute(self, k: int, x, x_ref) -> None:
        tr = self.tracker
        tau = tr.step(k * self.dt, x, x_ref)
        self.pub_cmd.publish(self._cmd.encode(k * self.dt_ns, tau[0], tau[1]))
        if tr.last_relinearized:
            self.pub_gain.publish(gain_msg(tr.K.tolist()))
            self.pub_op.publish(operating_point_msg(tr.x_lin.tolist()))
        self.k_next = k + 1
        self.step_done(k)

    def missing_inputs(self) -> list[str]:
        k = self.k_next
        ns = self.get_namespace()
        return [f'{ns}/{name} @ {self.t_of(k):.3f} s'
                for name, buf in (('odom', self.odoms), ('reference', self.refs))
                if k not in buf]

    def on_tick(self, k: int) -> None:
        if self.x_latest is None or self.ref_latest is None:
            self.n_held += 1
            return
        if self.k_odom < k - 1 or self.k_ref < k - 1:
            self.n_stale += 1
        self._compute(k, self.x_latest, self.ref_latest)

    def diag_values(self) -> list[tuple[str, str]]:
        return [('gain_computations', str(self.tracker.n_relin)),
                ('buffered_odom', str(len(self.odoms))), ('buffered_ref', str(len(self.refs)))]


def main(args=None) -> int:
    return main_for(ControllerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
