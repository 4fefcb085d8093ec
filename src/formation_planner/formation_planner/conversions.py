"""Serialized messages <-> core objects for the formation planner and target nodes.

Pure module (struct and the core only, no ROS import), so that the monolithic runner can
push its values through exactly the encoding the graph uses (:class:`GraphWire`).  The
bytes are the standard CDR of the standard message types (see
:mod:`auv_common.core.codecs`, "Serialized (CDR) fast path").

Vehicle state and reference (nav_msgs/Odometry): pose X, Y, psi in ``map``; twist u, v,
r (:class:`~auv_common.core.codecs.OdomCodec`).

Sonar contacts (``/auvN/sonar/contacts``, geometry_msgs/PoseArray, frame
``auvN/base_link``, stamp ``t_k``): one pose per contact at the target's position in the
vehicle's FLU frame, ``(bx, by) = contact_to_base_link(range, rel_bearing)``
(``bx = r cos(rel)``, ``by = -r sin(rel)``), orientation = the line of sight
``atan2(by, bx)`` about z; an EMPTY array = no detection at this ping.  The receiver
gets ``base_link_to_contact(bx, by)`` (equal to the sonar's values to about 1 ulp).

The acoustic packet of vehicle N at step k (what :class:`PeerMessage` holds) is ONE
nav_msgs/Odometry on ``/acomms/auvN/state`` stamped with the broadcast step ``t_k`` (the
lockstep key), child frame ``auvN/base_link``: pose and twist = the sender's state ``x_k``
(as ``/auvN/odom``); the two covariance arrays carry the rest of the packet (a documented
packing -- the standard messages have no field for it):

* ``pose.covariance[30]`` = mode code (``MODE_CODES``: 0 search, 1 track);
* ``twist.covariance`` = the broadcast target estimate as a *payload* of 36 doubles:
  ``[0] = -1`` when there is none; else the upper-left 4x4 block (indices ``6 r + c``,
  ``r, c < 4``) = its covariance over ``[x, y, vx, vy]`` (zeros when none), ``[24], [25]``
  = its position x, y (m), and ``[30]`` = its own stamp (s, time of the last contact),
  ``[31]`` heading known (1/0), ``[32]`` speed known (1/0), ``[33]`` covariance known
  (1/0), ``[34]`` heading (rad), ``[35]`` speed (m/s).

One message per packet keeps the n (n - 1) acoustic deliveries per step at one each (they
dominate the cost of a large graph).  The estimate is also published, for tools and bags,
as a plain target Odometry on ``/acomms/auvN/target`` (same stamp; frame ``map``, child
``auvN/target_estimate``; pose position x, y, orientation = heading (identity when
unknown), ``twist.linear.x`` = speed (0 when unknown), ``pose.covariance`` = the same
payload, so ``pose.covariance[0] = -1`` means no estimate).  The planners read the packet
from ``/acomms/auvJ/state`` only.
"""

from __future__ import annotations

import math

import numpy as np

from auv_common.core.codecs import (OdomCodec, PoseArrayCodec, contacts_poses,  # noqa: F401
                                   odom_fields, quat_to_yaw, raw_contacts, wire_state)
from formation_planner.estimator import TargetEstimate
from formation_planner.modes import MODES
from formation_planner.planner import PeerMessage

MODE_CODES = {m: float(i) for i, m in enumerate(MODES)}
_CODE_MODES = {i: m for i, m in enumerate(MODES)}
NO_ESTIMATE = -1.0
_META = 30                      # first index of the packet row in pose.covariance


# ---- acoustic packet ------------------------------------------------------------------------
def _payload(est: TargetEstimate | None) -> list:
    """The 36-double target payload of a packet (see the module docstring)."""
    cov = [0.0] * 36
    if est is None:
        cov[0] = NO_ESTIMATE
        return cov
    h = est.heading
    if est.cov is not None:
        c = np.asarray(est.cov, dtype=float).tolist()
        for r in range(4):
            cov[6 * r:6 * r + 4] = c[r]
    cov[24] = float(est.x)
    cov[25] = float(est.y)
    cov[_META:_META + 6] = (
        float(est.stamp), 1.0 if h is not None else 0.0,
        1.0 if est.speed is not None else 0.0, 1.0 if est.cov is not None else 0.0,
        float(h) if h is not None else 0.0,
        float(est.speed) if est.speed is not None else 0.0)
    return cov


def payload_target(c) -> TargetEstimate | None:
    """36-double target payload -> TargetEstimate (None when ``c[0] == -1``)."""
    if c[0] == NO_ESTIMATE:
        return None
    m = c[_META:_META + 6]
    cov = None
    if m[3] > 0.5:
        cov = np.array([[c[6 * r + j] for j in range(4)] for r in range(4)])
    return TargetEstimate(float(m[0]), c[24], c[25], float(m[4]) if m[1] > 0.5 else None,
                          float(m[5]) if m[2] > 0.5 else None, cov)


class PacketCodec:
    """The acoustic packet of one sender (``/acomms/auvN/state``) and its estimate topic."""

    def __init__(self, index: int):
        self.state = OdomCodec('map', f'auv{index}/base_link')
        self.target = OdomCodec('map', f'auv{index}/target_estimate')

    def encode_packet(self, ns: int, state, mode: str, est: TargetEstimate | None) -> bytes:
        """``/acomms/auvN/state``: state, mode and target estimate in one Odometry."""
        cov = [0.0] * 36
        cov[_META] = MODE_CODES[mode]
        u, v, r, X, Y, psi = state
        half = 0.5 * float(psi)
        return self.state.encode(ns, (float(X), float(Y), 0.0, 0.0, 0.0, math.sin(half),
                                      math.cos(half)), cov,
                                 (float(u), float(v), 0.0, 0.0, 0.0, float(r)), _payload(est))

    def encode_target(self, ns: int, est: TargetEstimate | None) -> bytes:
        """``/acomms/auvN/target``: the estimate as a target Odometry (for tools, bags)."""
        payload = _payload(est)
        if est is None:
            return self.target.encode(ns, (0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0), payload)
        h = est.heading
        half = 0.5 * h if h is not None else 0.0
        speed = float(est.speed) if est.speed is not None else 0.0
        return self.target.encode(
            ns, (float(est.x), float(est.y), 0.0, 0.0, 0.0, math.sin(half), math.cos(half)),
            payload, (speed, 0.0, 0.0, 0.0, 0.0, 0.0))


def raw_target(buf: bytes) -> TargetEstimate | None:
    """Serialized ``/acomms/auvN/target`` -> TargetEstimate or None."""
    return payload_target(odom_fields(buf)[7:43])


def raw_packet_to_peer(index: int, stamp: float, buf: bytes) -> PeerMessage:
    """Serialized ``/acomms/auvN/state`` of vehicle ``index`` -> :class:`PeerMessage`.

    ``stamp`` is the broadcast time as the core computes it (``k * dt``).
    """
    d = odom_fields(buf)
    code = int(round(d[7 + _META]))
    mode = _CODE_MODES.get(code)
    if mode is None:
        raise ValueError(f'/acomms/auv{index}/state: pose.covariance[30] (mode code): '
                         f'expected one of {sorted(_CODE_MODES)}, found {code}')
    state = [d[43], d[44], d[48], d[0], d[1], quat_to_yaw(d[5], d[6])]
    return PeerMessage(index, stamp, state, mode, payload_target(d[49:85]))


# ---- the graph's transport as a pure function, for the monolithic runner --------------------
class GraphWire:
    """What a value looks like after one trip over a graph topic (same codecs as the nodes).

    The graph carries headings as quaternions (wrapped to (-pi, pi], sometimes 1 ulp off)
    and contacts as base_link points; with the closed loop's sensitivity (a 1e-16
    difference at the first contact grows to ~0.3 m over scenario 1) the runner must feed
    its core the same numbers to match the graph to 1e-6 m.  Where the graph sends a
    value over a topic, the runner applies the matching method:

    ``state(x)``       /auvN/odom -> planner, controller; and the pose target_sim senses
    ``reference(r)``   /auvN/reference -> controller
    ``contacts(cs)``   /auvN/sonar/contacts -> planner
    ``peer(msg)``      /acomms/auvN/state (the packet) -> the other planners
    """

    def __init__(self):
        self._pc = PoseArrayCodec('wire')
        self._packets: dict[int, PacketCodec] = {}

    @staticmethod
    def state(x) -> list:
        return wire_state(x)

    reference = state

    def contacts(self, contacts, stamp: float) -> list:
        if not contacts:
            return []
        return raw_contacts(self._pc.encode(0, contacts_poses(contacts)), stamp)

    def peer(self, msg: PeerMessage) -> PeerMessage:
        pc = self._packets.get(msg.index)
        if pc is None:
            pc = self._packets[msg.index] = PacketCodec(msg.index)
        return raw_packet_to_peer(msg.index, msg.stamp,
                                  pc.encode_packet(0, msg.state, msg.mode, msg.target))
