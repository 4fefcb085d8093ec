"""LQ controller node of one vehicle (namespace ``/auvN``).

Lockstep step k (INTERFACES.md "Step semantics", step 4): needs ``odom`` and
``reference`` stamped ``t_k``; ``tau_k = LQTracker.step(t_k, x_k, x_ref_k)`` -> ``cmd``
stamped ``t_k``.  On every (re)linearisation the gain and its linearisation point go to
the transient-local ``lq/gain`` and ``lq/operating_point``, so a bag shows which K drove
the run.  Bad input (NaN/Inf/huge fields, wrong frame, stamped before the step being
computed) is rejected and counted on /diagnostics; in lockstep the step uses the last good
odometry / reference (held).  An uncontrollable linearisation (LQTracker keeps the last
good gain and warns) is counted and its message shown on /diagnostics (``gain_warnings``,
``last_gain_warning``).  Restart: a controller whose first step is k > 0 (a fresh process
joining a running graph) linearises its first gain at the straight-line point (v = r = 0,
the current speed floored at ``lin_speed_min``, the current heading), not at a possibly
drifting and spinning state, and a ``fixed`` gain policy becomes ``scheduled`` from there
(a fixed gain at that point did not recover in scenario 1; the scheduled one does).  Realtime: on each ``/clock`` tick with the latest odometry and reference.
"""

from __future__ import annotations

import warnings

import numpy as np
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

from auv_dynamics_sim.base_node import (LATCHED_QOS, LOCKSTEP_PUB_QOS, LOCKSTEP_QOS,
                                        REJECTED, GraphNode, main_for)
from auv_dynamics_sim.conversions import CmdCodec, odom_fields, raw_odom_state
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
        ns = self.get_namespace().rstrip('/')
        self.expect(self.pub_cmd, consumers=[f'{ns}/dynamics_sim', '/sim_clock'])
        self.expect(self.sub_odom, 1)
        self.expect(self.sub_ref, 1)
        self.t_odom, self.t_ref = f'{ns}/odom', f'{ns}/reference'
        self.first_step = None
        # a consumer that matched late (the dynamics, after a restart of this node) gets the
        # last command again
        self._late = self.republish_to_late(self.pub_cmd)
        self.gain_warnings = 0
        self.last_gain_warning = ''
        self.announce_when_ready()

    def _take(self, topic: str, buf: dict, msg: bytes, k_latest: int):
        """Screen one input; store it in ``buf`` (lockstep); returns (k, value)."""
        k_min = max(k_latest, 0) if self.realtime else self.k_next
        # before its first step a (restarted) controller takes any stamp: the graph may be
        # far beyond t_0
        k_max = 2 ** 62 if (self.first_step is None and not self.realtime) else None
        k, x = self.screen(topic, msg, raw_odom_state, k_min, frame='map',
                           numbers=odom_fields, k_max=k_max)
        if k is None or self.realtime:
            return k, x
        if x is REJECTED:
            buf.setdefault(k, REJECTED)
        else:
            buf[k] = x
        return k, x

    def on_odom(self, msg: bytes) -> None:
        k, x = self._take(self.t_odom, self.odoms, msg, self.k_odom)
        if k is None:
            return
        if self.realtime:
            if k > self.k_odom and x is not REJECTED:
                self.k_odom, self.x_latest = k, x
            return
        if (k == self.k_next or self.first_step is None) and k in self.refs:
            self._advance()

    def on_ref(self, msg: bytes) -> None:
        k, r = self._take(self.t_ref, self.refs, msg, self.k_ref)
        if k is None:
            return
        if self.realtime:
            if k > self.k_ref and r is not REJECTED:
                self.k_ref, self.ref_latest = k, r
            return
        if (k == self.k_next or self.first_step is None) and k in self.odoms:
            self._advance()

    def on_ready(self) -> None:
        self._advance()

    def _advance(self) -> None:
        if self.first_step is None and not self.is_ready:
            return      # a restarted controller: its cmd must reach dynamics and clock first
        if self.k_next == 0 and self.first_step is None and self.odoms and self.refs:
            # a restarted controller: its first complete step is the graph's current one
            common = sorted(self.odoms.keys() & self.refs.keys())
            if common and common[0] > 0:
                self.k_next = common[0]
        while self.k_next in self.odoms and self.k_next in self.refs:
            k = self.k_next
            x, r = self.odoms[k], self.refs[k]
            # a rejected input holds the last good value; before any, wait for a good one
            if (x is REJECTED and self.x_latest is None) or (
                    r is REJECTED and self.ref_latest is None):
                return
            del self.odoms[k], self.refs[k]
            if x is REJECTED:
                x = self.x_latest
                self.n_held += 1
            if r is REJECTED:
                r = self.ref_latest
                self.n_held += 1
            self.x_latest, self.ref_latest = x, r
            self._compute(k, x, r)

    def _late_start_gain(self, k: int, x, x_ref) -> None:
        """First step k > 0: :meth:`LQTracker.restart` (straight-line point, see there)."""
        tr = self.tracker
        if not tr.restart(x, x_ref):
            self.get_logger().info(f'late start at step {k}: keeping the '
                                   f'{tr.cfg.gain_policy} gain policy\'s own first gain')
            return
        self.get_logger().info(f'late start at step {k} (t = {k * self.dt:.3f} s): gain '
                               f'linearised at the straight-line point {tr.x_lin.tolist()}')
        self.pub_gain.publish(gain_msg(tr.K.tolist()))
        self.pub_op.publish(operating_point_msg(tr.x_lin.tolist()))

    def _compute(self, k: int, x, x_ref) -> None:
        tr = self.tracker
        if self.first_step is None:
            self.first_step = k
            if k > 0:
                self._late_start_gain(k, x, x_ref)
        try:
            with warnings.catch_warnings(record=True) as caught:
                warnings.simplefilter('always')
                tau = tr.step(k * self.dt, x, x_ref)
        except Exception as exc:        # noqa: BLE001 - never die on a bad state
            self.core_errors += 1
            if self.core_errors == 1:
                self.get_logger().error(f'step {k}: LQTracker failed ({exc}); holding '
                                        f'the last command')
            tau = getattr(self, '_tau_last', (0.0, 0.0))
            caught = []
        for w in caught:
            self.gain_warnings += 1
            self.last_gain_warning = ' '.join(str(w.message).split())[:200]
            self.get_logger().warning(f'step {k}: {self.last_gain_warning}')
        self._tau_last = (float(tau[0]), float(tau[1]))
        cmd = self._cmd.encode(k * self.dt_ns, tau[0], tau[1])
        self.publish_kept(self._late, cmd)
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
        out = [('gain_warnings', str(self.gain_warnings))]
        if self.last_gain_warning:
            out.append(('last_gain_warning', self.last_gain_warning))
        return out + [('gain_computations', str(self.tracker.n_relin)),
                ('buffered_odom', str(len(self.odoms))), ('buffered_ref', str(len(self.refs)))]


def main(args=None) -> int:
    return main_for(ControllerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
