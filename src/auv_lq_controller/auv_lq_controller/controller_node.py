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
LQ controller node of one vehicle (namespace ``/auvN``).

Lockstep step k (INTERFACES.md "Step semantics", step 4): needs ``odom`` and
``reference`` stamped ``t_k``; ``tau_k = LQTracker.step(t_k, x_k, x_ref_k)`` -> ``cmd``
stamped ``t_k``.  On every (re)linearisation the gain and its linearisation point go to
the transient-local ``lq/gain`` and ``lq/operating_point``, so a bag shows which K drove
the run.  Bad input (NaN/Inf/huge fields, wrong frame, stamped before the step being
computed) is rejected and counted on /diagnostics; in lockstep the step uses the last good
odometry / reference (held).  An uncontrollable linearisation (LQTracker keeps the last
good gain and warns) is counted and its message shown on /diagnostics (``gain_warnings``,
``last_gain_warning``).  Restart: a controller whose first step is k > 0 (a fresh process
joining a running graph) calls :meth:`LQTracker.restart`: the printed gain is kept; a
``fixed`` policy becomes ``scheduled`` and its first gain is linearised at the
straight-line point (v = r = 0, the current speed floored at ``lin_speed_min``, the
current heading), not at a possibly drifting and spinning state.  Realtime: on each
``/clock`` tick with the latest odometry and reference.
"""

from __future__ import annotations

import warnings

from auv_common.core import topics as T
from auv_common.core.codecs import CmdCodec, odom_fields, raw_odom_state
from auv_common.core.lockstep import REJECTED
from auv_common.ros.graph_node import GraphNode
from auv_common.ros.main import main_for
from auv_common.ros.qos import LATCHED_QOS, LOCKSTEP_PUB_QOS
from auv_lq_controller import params as P
from auv_lq_controller.conversions import gain_msg, operating_point_msg
from auv_lq_controller.lq import LQTracker
from nav_msgs.msg import Odometry
from sensor_msgs.msg import JointState
from std_msgs.msg import Float64MultiArray

INPUTS = ('odom', 'reference')


class ControllerNode(GraphNode):
    """``lq_controller``: /auvN/odom + /auvN/reference -> /auvN/cmd."""

    def __init__(self, namespace: str | None = None, node_name: str = 'lq_controller'):
        super().__init__(node_name, P.SPECS, P.build_node, namespace=namespace)
        self.tracker = LQTracker(self.config.controller, self.config.vehicle)
        i = int(self.flat['index'])
        self.k_next = 0
        for name in INPUTS:
            self.inbox.add(name)        # a rejected input holds the last good one
        self.latest = {name: (-1, None) for name in INPUTS}     # realtime
        self._cmd = CmdCodec()
        self.pub_cmd = self.create_publisher(JointState, 'cmd', LOCKSTEP_PUB_QOS)
        self.pub_gain = self.create_publisher(Float64MultiArray, 'lq/gain', LATCHED_QOS)
        self.pub_op = self.create_publisher(Float64MultiArray, 'lq/operating_point',
                                            LATCHED_QOS)
        self.topics = {name: T.topic(name, i) for name in INPUTS}
        self.subs = {name: self.subscribe_input(
            Odometry, name, lambda m, name=name: self.on_input(name, m)) for name in INPUTS}
        self.expect(self.pub_cmd, consumers=T.consumers('cmd', i))
        for sub in self.subs.values():
            self.expect(sub, 1)
        self.first_step = None
        # a consumer that matched late (the dynamics, after a restart of this node) gets the
        # last command again
        self._late = self.republish_to_late(self.pub_cmd)
        self.gain_warnings = 0
        self.last_gain_warning = ''
        self.announce_when_ready()

    def on_input(self, name: str, msg: bytes) -> None:
        """Take a screened odometry or reference: lockstep inbox, or the latest (realtime)."""
        k_latest = self.latest[name][0]
        k_min = max(k_latest, 0) if self.realtime else self.k_next
        # before its first step a (restarted) controller takes any stamp: the graph may be
        # far beyond t_0
        k_max = 2 ** 62 if (self.first_step is None and not self.realtime) else None
        k, x = self.screen(self.topics[name], msg, raw_odom_state, k_min, frame='map',
                           numbers=odom_fields, k_max=k_max)
        if k is None:
            return
        if self.realtime:
            if k > k_latest and x is not REJECTED:
                self.latest[name] = (k, x)
            return
        self.inbox.put(name, k, x)
        if k == self.k_next or self.first_step is None:
            self._advance()

    def on_ready(self) -> None:
        self._advance()

    def _first_common_step(self) -> int | None:
        steps = set(self.inbox.steps('odom')) & set(self.inbox.steps('reference'))
        return min(steps) if steps else None

    def _advance(self) -> None:
        if self.first_step is None:
            if not self.is_ready:
                return  # a restarted controller: its cmd must reach dynamics and clock first
            first = self._first_common_step()
            if first is not None and first > 0 and self.k_next == 0:
                self.k_next = first     # a restarted controller: the graph's current step
        while self.inbox.ready(self.k_next, INPUTS):
            k = self.k_next
            x = self.inbox.take('odom', k)
            r = self.inbox.take('reference', k)
            self._compute(k, x, r)

    def _late_start_gain(self, k: int, x, x_ref) -> None:
        """First step k > 0: :meth:`LQTracker.restart` (straight-line point, see there)."""
        tr = self.tracker
        if not tr.restart(x, x_ref):
            self.get_logger().info(f'late start at step {k}: keeping the '
                                   f"{tr.cfg.gain_policy} gain policy's own first gain")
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
        return [f'{self.topics[n]} @ {self.t_of(k):.3f} s'
                for n in self.inbox.missing(k, INPUTS)]

    def on_tick(self, k: int) -> None:
        (k_odom, x), (k_ref, r) = self.latest['odom'], self.latest['reference']
        if x is None or r is None:
            self.n_held_realtime += 1
            return
        if k_odom < k - 1 or k_ref < k - 1:
            self.n_stale += 1
        self._compute(k, x, r)

    def diag_values(self) -> list[tuple[str, str]]:
        out = [('gain_warnings', str(self.gain_warnings))]
        if self.last_gain_warning:
            out.append(('last_gain_warning', self.last_gain_warning))
        return out + [('gain_computations', str(self.tracker.n_relin)),
                      ('buffered_odom', str(self.inbox.buffered('odom'))),
                      ('buffered_ref', str(self.inbox.buffered('reference')))]


def main(args=None) -> int:
    return main_for(ControllerNode, args)


if __name__ == '__main__':
    import sys
    sys.exit(main())
