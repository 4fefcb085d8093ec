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

r"""
REMUS 100 horizontal-plane (surge, sway, yaw) model after Fossen, with ocean current.

Profile ``'fossen'`` of :mod:`auv_dynamics_sim.model` (``load_params(profile='fossen')``,
``derivatives`` and ``rk4_step`` dispatch here).  Pure module: ``math``, ``numpy`` and
``yaml`` (through ``auv_common.core.util.load_yaml_strict``); no ROS, no scipy.  Written by
the team from the equations of

* PVS  -- T. I. Fossen, *PythonVehicleSimulator*, ``src/python_vehicle_simulator/
  vehicles/remus100.py`` class ``remus100`` (``__init__`` and ``dynamics``) and
  ``lib/gnc.py`` (``m2c``, ``Hoerner``, ``crossFlowDrag``, ``forceLiftDrag``), commit
  c717e07 (2025-05-13).  Line numbers below refer to that commit.
* MSS  -- T. I. Fossen, *MSS*, ``CRAFT/AUV/models/remus100.m`` (function ``remus100``) and
  ``LIBRARY/modeling/{spheroid,imlay61,m2c,Dmtrx,crossFlowDrag,forceLiftDrag}.m``, commit
  736a3d1 (2026-07-24).
* Fossen (2021), *Handbook of Marine Craft Hydrodynamics and Motion Control*, 2nd ed.:
  Theorem 3.2 (C from M, ``m2c``), Section 8.4.2 (prolate spheroid, Lamb's k-factors), the
  relative-velocity equations of motion for an irrotational current (restated in MSS
  ``spheroid.m``'s header; the equation number is not checked here).
* Allen, Vorus, Prestero (2000), "Propulsion system performance enhancements on REMUS
  AUVs", OCEANS 2000 (axial drag C_d = 0.42, wake 1 - w = 0.944, 5.5 in propeller);
  Prestero (2001) MIT thesis (fin area S_fin = 6.65e-3 m^2, the only Prestero number used).

No line of PVS or MSS is copied; the arithmetic below was written from the equations.

State and input
---------------
``x = [u, v, r, X, Y, psi, delta_r, n]``: surge and sway velocity (m/s, body frame,
**absolute**, i.e. over ground), yaw rate (rad/s), map-frame position (m), heading (rad,
from +X toward +Y), actual rudder angle (rad), actual propeller speed (rpm).  The first six
are those of ``auv_dynamics_sim.model``; ``n_states = 8``.

``tau = [thrust N, rudder rad]``: commanded propeller thrust (the effective surge force
``(1 - t) X_prop``) and commanded rudder angle.  The thrust command is turned into an rpm
command by inverting the propeller's thrust curve at the **current** relative advance
speed (``thrust_inversion: advance``; ``bollard`` inverts ``K_T(0)``), clamped to
``[n_min_rpm, n_max_rpm]``; in steady state the delivered thrust equals the command, so
the LQ design can treat thrust as the input.  The rudder command is saturated to
``+-rudder_max_deg`` and followed by a first-order lag ``T_delta`` (optionally rate
limited); the shaft speed follows a first-order lag ``T_n``.

Sign conventions (Fossen's): a positive rudder angle gives a negative sway force and a
positive yaw moment (``x_r < 0``), i.e. a **positive** yaw rate.  The thesis model
('seed'/'coupled') has the opposite sign (``N_deltar < 0``).

Equations (relative-velocity form, irrotational current constant in the map frame)
---------------------------------------------------------------------------------
``current = (Vx, Vy)`` (m/s, map frame, direction the water moves to).  Body-frame current
``u_c = Vx cos psi + Vy sin psi``, ``v_c = -Vx sin psi + Vy cos psi`` (PVS ``dynamics``
l.254-255 with ``Vx = V_c cos beta_c``), ``nu_r = [u - u_c, v - v_c, r]``.  Because C_RB is
used in its linear-velocity-independent form, ``M_RB nu_dot + C_RB nu = M_RB nu_r_dot +
C_RB(nu_r) nu_r`` with ``nu_c_dot = [r v_c, -r u_c, 0]`` (MSS ``spheroid.m`` header; PVS
``Dnu_c`` l.258), so

    M nu_r_dot = tau_prop + tau_fin + tau_hull + tau_cf - C(nu_r) nu_r - D(U_r) nu_r
    nu_dot     = nu_r_dot + [r v_c, -r u_c, 0]
    X_dot = u cos psi - v sin psi,  Y_dot = u sin psi + v cos psi,  psi_dot = r

with (U_r = sqrt(u_r^2 + v_r^2))

* ``M = M_RB + M_A`` (3x3): ``M_RB = [[m,0,0],[0,m,m x_g],[0,m x_g,I_z]]`` (PVS l.150-157,
  ``H^T M_CG H`` reduced to surge/sway/yaw; ``z_g`` drops out), ``m = 4/3 pi rho a b^2``,
  ``I_z = m (a^2 + b^2) / 5`` (l.151-154); ``M_A = diag(m k1, m k2, k' I_y)`` plus an
  optional sway-yaw coupling ``MA26`` (0 for the spheroid: l.168-178, MSS ``imlay61.m``).
* ``C_RB(nu_r) nu_r = [-m (v_r + x_g r) r, m u_r r, m x_g u_r r]`` (``m2c``, Theorem 3.2).
* ``C_A(nu_r) nu_r``: PVS l.322-334 and MSS l.200-207 zero CA(1,6), CA(6,1), CA(2,6),
  CA(6,2) ("Munk moment in yaw"); in the horizontal plane these are *all* the C_A terms,
  so the faithful reduction has ``C_A = 0``.  ``ca_horizontal: true`` restores
  ``[-(A22 v_r + A26 r) r, A11 u_r r, (A22 v_r + A26 r) u_r - A11 u_r v_r]`` (3-DOF
  ``m2c`` of M_A; includes the destabilising Munk moment ``(A22 - A11) u_r v_r``).
* ``D = diag(M11/T_surge e^{-3 U_r}, M22/T_sway e^{-3 U_r}, M66/T_yaw)`` (PVS l.339-350).
* hull axial resistance (``forceLiftDrag`` at alpha = atan2(w_r, u_r) = 0, l.352):
  ``X_hull = -1/2 rho S C_D0 U_r u_r`` (``surge_drag: smooth``, default) or PVS's exact
  ``-1/2 rho S C_D0 U_r^2`` for ``u_r >= 0`` and its alpha = pi branch for ``u_r < 0``
  (``surge_drag: pvs``); ``S = 0.7 L D``, ``C_D0 = C_d pi b^2 / S`` (l.138, l.147-148).
* cross-flow drag (strip theory, ``crossFlowDrag``): ``Y_cf = -1/2 rho D Cd_2D dx
  sum_i |v_r + x_i r| (v_r + x_i r)``, ``N_cf`` the same with weight ``x_i``, 21 points
  ``x_i = -L/2 + i L/20`` (gnc.py l.212-228); the sum is evaluated exactly in O(1) with
  prefix sums of ``x_i^k`` (split at the sign change of ``v_r + x r``).
  ``Cd_2D = Hoerner(D, D)`` (2-D Hoerner curve at B/2T = 0.5).
* rudder (PVS l.359-380; two rudder fins, cf. PVS ``torpedo.py``'s four ``fin`` objects):
  ``Y_r = -1/2 rho U_r^2 A_r CL_delta_r delta_r``, ``X_r = -1/2 rho U_r^2 A_r CL_delta_r
  delta_r^2``, ``N_r = x_r Y_r``, ``A_r = 2 S_fin``, ``x_r = -a``.
* propeller (PVS l.283-319): ``n_p = n/60``, ``V_a = 0.944 U_r`` (relative speed; PVS and
  MSS use the ground speed U -- fixed by PVS PR #23), for ``n_p > 0``
  ``X_prop = rho D_p^4 (K_T0 n_p^2 + (K_Tmax - K_T0)/J_max (V_a/D_p) n_p)``, else
  ``rho D_p^4 K_T0 |n_p| n_p``; surge force ``(1 - t) X_prop``.  The torque ``K_prop``
  (roll, scaled by 1/10 in PVS) is not modelled (no roll).
* actuators: ``delta_dot = sat_rate((delta_c - delta)/T_delta)``, ``n_dot = (n_c - n)/T_n``
  (PVS l.387-389); the actual values are clamped before use (l.274-281).

Performance: the hot path uses Python floats and :mod:`math` (no per-element numpy); one
:func:`rk4_step` costs about 12 us on the 2-core test machine, CPython 3.11 (the seed
profile's ``model.rk4_step``: 6 us); :func:`derivatives` about 4-5 us.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import numbers
from pathlib import Path
from typing import Any, Mapping, Sequence

from auv_common.core.util import find_config, load_yaml_strict
import numpy as np

PROFILE = 'fossen'
N_STATES = 8
CONFIG_NAME = 'remus100_fossen.yaml'
SURGE_DRAG = ('smooth', 'pvs')
THRUST_INVERSION = ('advance', 'bollard')
ADVANCE_SPEED = ('relative', 'ground')

# Hoerner's 2-D cross-flow drag coefficient vs B/(2T): the digitised curve of PVS gnc.py
# ``Hoerner`` (l.180-201) / MSS HYDRO/Hoerner.m (Leite et al. 1998).  Data, not code.
_HOERNER_B2T = (0.0109, 0.1766, 0.3530, 0.4519, 0.4728, 0.4929, 0.4933, 0.5585, 0.6464,
                0.8336, 0.9880, 1.3081, 1.6392, 1.8600, 2.3129, 2.6000, 3.0088, 3.4508,
                3.7379, 4.0031)
_HOERNER_CD = (1.9661, 1.9657, 1.8976, 1.7872, 1.5837, 1.2786, 1.2108, 1.0836, 0.9986,
               0.8796, 0.8284, 0.7599, 0.6914, 0.6571, 0.6307, 0.5962, 0.5868, 0.5859,
               0.5599, 0.5593)


def hoerner_cd2d(B: float, T: float) -> float:
    """
    2-D Hoerner cross-flow drag coefficient for beam B and draft T (m), clamped ends.

    Linear interpolation of the digitised curve (as ``numpy.interp`` in PVS gnc.Hoerner).
    For the REMUS (B = T = 0.19 m, B/2T = 0.5) it gives 1.1977.
    """
    return float(np.interp(B / (2.0 * T), _HOERNER_B2T, _HOERNER_CD))


# ------------------------------------------------------------------------------------------
# parameters

@dataclass(frozen=True)
class FossenParams:
    """
    Constants of the 3-DOF Fossen REMUS 100 model (SI), with derived quantities.

    Defaults are PVS's (see :data:`CHOICES` for where MSS differs and why).  Every field
    carries unit and source.  :func:`load_fossen` builds an instance from
    ``remus100_fossen.yaml``; a test asserts the file and these defaults agree.
    """

    # --- environment and hull geometry
    rho: float = 1026.0            # kg/m^3, sea water (PVS remus100.py l.83; MSS remus100.m l.98)
    L: float = 1.6                 # m, length (PVS l.110; MSS L_auv l.131)
    diam: float = 0.19             # m, hull diameter (PVS l.111; MSS D_auv l.132)
    spheroid_scale: float = 1.0    # 1, a = s L/2, b = s diam/2 (PVS l.139-140: 1 -> m = 31.03 kg;
    #                                   MSS l.134-135: 1.0096 -> m = 31.9 kg)
    x_g: float = 0.0               # m, CG ahead of the CO (PVS r_bg[0] l.141; MSS r_bG(1) l.137)
    MA26: float = 0.0              # kg*m, sway-yaw added mass (= -Y_rdot = -N_vdot); 0 for a
    #                                   spheroid about its centre (PVS l.178, MSS imlay61.m)
    # --- hull resistance and damping
    Cd_axial: float = 0.42         # 1, axial drag coefficient on pi b^2 (Allen et al. 2000;
    #                                   PVS l.147; MSS l.143)
    S_ratio: float = 0.7           # 1, planform S = S_ratio L diam (PVS l.138; MSS l.133)
    e_oswald: float = 0.7          # 1, Oswald number (gnc.forceLiftDrag l.307; surge_drag 'pvs'
    #                                   only, reverse flow alpha = pi)
    surge_drag: str = 'smooth'     # 'smooth': -q S C_D0 U_r u_r; 'pvs': PVS exact (see module doc)
    T_surge: float = 20.0          # s, linear damping time constant (PVS l.203; MSS T1 l.192)
    T_sway: float = 20.0           # s, (PVS l.204; MSS T2 l.193)
    T_yaw: float = 1.0             # s, (PVS l.208; MSS T6 l.196)
    damping_decay: float = 3.0     # s/m, D11, D22 scaled by exp(-3 U_r) (PVS l.349-350; MSS
    #                                   l.215-216 scales D11 only, by U_g)
    Cd_2D: float = 1.1977288343558283  # 1, Hoerner(diam, diam) (PVS gnc.crossFlowDrag l.216;
    #                                   MSS since 2025-06 uses a DNV cylinder curve, PR #75)
    n_strips: int = 20             # 1, dx = L/n_strips, n_strips+1 points (gnc.py l.213-222)
    ca_horizontal: bool = False    # include horizontal C_A terms (PVS l.331-334 and MSS l.206-207
    #                                   zero them)
    # --- rudder (tail fins)
    S_fin: float = 6.65e-03        # m^2, one fin's planform area (PVS l.190; Prestero 2001)
    n_rudder_fins: int = 2         # 1, A_r = n S_fin (PVS A_r = 2 S_fin l.194; torpedo.py: 2 fins)
    CL_delta_r: float = 0.5        # 1/rad, rudder lift coefficient (PVS l.193; MSS l.182)
    rudder_max_deg: float = 15.0   # deg, rudder limit (PVS deltaMax_r l.125; MSS delta_max 20)
    T_delta: float = 0.1           # s, rudder time constant (PVS l.128)
    rudder_rate_max_deg: float = math.inf  # deg/s, rudder rate limit (none in PVS/MSS: inf)
    # --- propeller (Allen et al. 2000; PVS l.283-319; MSS l.146-177)
    D_prop: float = 0.14           # m, 5.5 in propeller (PVS l.285)
    t_prop: float = 0.1            # 1, thrust deduction (PVS l.286)
    wake_factor: float = 0.944     # 1, 1 - w, V_a = 0.944 U (PVS l.288; Allen et al. 2000)
    Ja_max: float = 0.6632         # 1, = 0.944*2.5/(0.14*1525/60) (PVS l.291)
    KT_0: float = 0.4566           # 1, Wageningen B3-71.8 K_T(J=0) (PVS l.296)
    KT_max: float = 0.1798         # 1, K_T(Ja_max) (PVS l.299)
    KQ_0: float = 0.0700           # 1, K_Q(J=0) (PVS l.297; roll torque, reported only)
    KQ_max: float = 0.0312         # 1, K_Q(Ja_max) (PVS l.300; reported only)
    n_max_rpm: float = 1525.0      # rpm, max shaft speed (PVS nMax l.127; MSS n_max l.110)
    n_min_rpm: float = 0.0         # rpm, min commanded speed (thesis clamps thrust >= 0)
    T_n: float = 1.0               # s, shaft speed time constant (PVS l.129, 1.0 since 2025-01;
    #                                   0.1 before, PVS issue #17)
    thrust_inversion: str = 'advance'  # thrust -> rpm: 'advance' (current J) or 'bollard' (J = 0)
    advance_speed: str = 'relative'    # V_a from U_r ('relative', PVS PR #23) or ground U
    #                                       ('ground': PVS c717e07, MSS remus100.m l.150)
    U_max: float = 2.5             # m/s, rated speed: the planners' speed limit (PVS and MSS
    #                                   docstrings: "max speed 2.5 m/s at 1525 rpm"; the model's
    #                                   top speed at 1525 rpm is 2.554 m/s)

    # --- derived (computed in __post_init__)
    a: float = field(init=False)        # m, spheroid semi-axis s L/2
    b: float = field(init=False)        # m, spheroid semi-axis s diam/2
    m: float = field(init=False)        # kg, 4/3 pi rho a b^2
    I_z: float = field(init=False)      # kg m^2, m (a^2 + b^2)/5 (= I_y)
    k1: float = field(init=False)       # 1, Lamb's k-factor surge
    k2: float = field(init=False)       # 1, Lamb's k-factor sway
    k_prime: float = field(init=False)  # 1, Lamb's k-factor yaw
    MA11: float = field(init=False)     # kg, -X_udot = m k1
    MA22: float = field(init=False)     # kg, -Y_vdot = m k2
    MA66: float = field(init=False)     # kg m^2, -N_rdot = k' I_y
    M: np.ndarray = field(init=False, repr=False, compare=False)  # (3, 3) M_RB + M_A
    S: float = field(init=False)        # m^2, planform area
    CD_0: float = field(init=False)     # 1, parasitic drag on S
    x_r: float = field(init=False)      # m, rudder position -a
    A_r: float = field(init=False)      # m^2, rudder area
    rudder_max: float = field(init=False)  # rad
    thrust_max_bollard: float = field(init=False)  # N, (1-t) X_prop at n_max, U = 0
    thrust_max: float = field(init=False)  # N, = thrust_max_bollard: the thrust clamp of
    #                                           generic users (the plant saturates the rpm)
    n_states: int = field(init=False)   # 8
    profile: str = field(init=False)    # 'fossen'
    _c: tuple = field(init=False, repr=False, compare=False)  # constants of the hot path

    def __post_init__(self) -> None:
        vals = {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init}
        _validate_values(vals, 'FossenParams')
        s = object.__setattr__
        a = self.spheroid_scale * self.L / 2.0
        b = self.spheroid_scale * self.diam / 2.0
        m = 4.0 / 3.0 * math.pi * self.rho * a * b ** 2
        I_y = 0.2 * m * (a ** 2 + b ** 2)
        e = math.sqrt(1.0 - (b / a) ** 2)
        lg = math.log((1.0 + e) / (1.0 - e))
        alpha0 = 2.0 * (1.0 - e ** 2) / e ** 3 * (0.5 * lg - e)
        beta0 = 1.0 / e ** 2 - (1.0 - e ** 2) / (2.0 * e ** 3) * lg
        k1 = alpha0 / (2.0 - alpha0)
        k2 = beta0 / (2.0 - beta0)
        kp = e ** 4 * (beta0 - alpha0) / (
            (2.0 - e ** 2) * (2.0 * e ** 2 - (2.0 - e ** 2) * (beta0 - alpha0)))
        A11, A22, A66, A26 = m * k1, m * k2, kp * I_y, self.MA26
        M11 = m + A11
        M22 = m + A22
        M26 = m * self.x_g + A26
        M66 = I_y + m * self.x_g ** 2 + A66
        det = M22 * M66 - M26 * M26
        if not det > 0.0:
            raise ValueError(f'FossenParams: sway/yaw mass matrix (keys x_g, MA26): expected '
                             f'a positive determinant, found {det!r}')
        Mm = np.array([[M11, 0.0, 0.0], [0.0, M22, M26], [0.0, M26, M66]])
        Mm.setflags(write=False)
        S = self.S_ratio * self.L * self.diam
        CD_0 = self.Cd_axial * math.pi * b ** 2 / S
        AR = self.diam ** 2 / S
        CL_a = math.pi * AR / (1.0 + math.sqrt(1.0 + (AR / 2.0) ** 2))
        CD_pi = CD_0 + (CL_a * math.pi) ** 2 / (math.pi * self.e_oswald * AR)
        A_r = self.n_rudder_fins * self.S_fin
        rD4 = self.rho * self.D_prop ** 4
        n_mx = self.n_max_rpm / 60.0
        s(self, 'a', a)
        s(self, 'b', b)
        s(self, 'm', m)
        s(self, 'I_z', I_y)
        s(self, 'k1', k1)
        s(self, 'k2', k2)
        s(self, 'k_prime', kp)
        s(self, 'MA11', A11)
        s(self, 'MA22', A22)
        s(self, 'MA66', A66)
        s(self, 'M', Mm)
        s(self, 'S', S)
        s(self, 'CD_0', CD_0)
        s(self, 'x_r', -a)
        s(self, 'A_r', A_r)
        s(self, 'rudder_max', math.radians(self.rudder_max_deg))
        s(self, 'thrust_max_bollard', (1.0 - self.t_prop) * rD4 * self.KT_0 * n_mx * n_mx)
        s(self, 'thrust_max', self.thrust_max_bollard)
        s(self, 'n_states', N_STATES)
        s(self, 'profile', PROFILE)
        # strip points and prefix sums of x^k (k = 0..3) for the O(1) cross-flow sum
        npts = self.n_strips + 1
        dx = self.L / self.n_strips
        xs = [-self.L / 2.0 + i * dx for i in range(npts)]
        P = [[0.0] * (npts + 1) for _ in range(4)]
        for i, xi in enumerate(xs):
            for k in range(4):
                P[k][i + 1] = P[k][i] + xi ** k
        rate = math.radians(self.rudder_rate_max_deg)
        s(self, '_c', (
            m, self.x_g, M11, det,                                   # 0-3
            M66 / det, -M26 / det, -M26 / det, M22 / det,           # 4-7  inv of sway/yaw
            0.5 * self.rho * S * CD_0, 0.5 * self.rho * S * CD_pi,   # 8-9  hull drag q S CD
            self.surge_drag == 'pvs',                                # 10
            M11 / self.T_surge, M22 / self.T_sway, M66 / self.T_yaw,  # 11-13
            self.damping_decay,                                      # 14
            0.5 * self.rho * self.diam * self.Cd_2D * dx,            # 15 cross-flow k
            -self.L / 2.0, dx, npts,                                 # 16-18
            tuple(P[0]), tuple(P[1]), tuple(P[2]), tuple(P[3]),      # 19-22
            0.5 * self.rho * A_r * self.CL_delta_r, -a,              # 23-24 fin
            self.ca_horizontal, A11, A22, A26,                       # 25-28
            rD4, self.KT_0, (self.KT_max - self.KT_0) / self.Ja_max,  # 29-31
            self.D_prop, 1.0 - self.t_prop, self.wake_factor,        # 32-34
            self.advance_speed == 'relative',                        # 35
            self.thrust_inversion == 'advance',                      # 36
            self.n_min_rpm, self.n_max_rpm,                          # 37-38
            math.radians(self.rudder_max_deg), 1.0 / self.T_delta,   # 39-40
            rate, math.isfinite(rate), 1.0 / self.T_n,               # 41-43
        ))


_STRINGS = {'surge_drag': SURGE_DRAG, 'thrust_inversion': THRUST_INVERSION,
            'advance_speed': ADVANCE_SPEED}
_BOOLS = ('ca_horizontal',)
_INTS = ('n_strips', 'n_rudder_fins')
_INIT_FIELDS = tuple(f.name for f in dataclasses.fields(FossenParams) if f.init)
_FLOATS = tuple(n for n in _INIT_FIELDS if n not in _STRINGS and n not in _BOOLS
                and n not in _INTS)
_POSITIVE = ('rho', 'L', 'diam', 'spheroid_scale', 'Cd_axial', 'S_ratio', 'e_oswald',
             'T_surge', 'T_sway', 'T_yaw', 'Cd_2D', 'S_fin', 'CL_delta_r', 'rudder_max_deg',
             'T_delta', 'rudder_rate_max_deg', 'D_prop', 'wake_factor', 'Ja_max', 'KT_0',
             'n_max_rpm', 'T_n', 'U_max')
_NONNEG = ('damping_decay', 'KT_max', 'KQ_0', 'KQ_max', 'n_min_rpm', 't_prop')
_MAY_BE_INF = ('rudder_rate_max_deg',)


def _validate_values(values: Mapping[str, Any], where: str) -> None:
    """Check types and physical ranges; raise a one-line ValueError naming the key."""
    for key, choices in _STRINGS.items():
        if values[key] not in choices:
            raise ValueError(f'{where}: key {key!r}: expected one of {list(choices)}, '
                             f'found {values[key]!r}')
    for key in _BOOLS:
        if not isinstance(values[key], (bool, np.bool_)):
            raise ValueError(f'{where}: key {key!r}: expected true or false, '
                             f'found {values[key]!r}')
    for key in _INTS:
        val = values[key]
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Integral) \
                or val < 1:
            raise ValueError(f'{where}: key {key!r}: expected an integer >= 1, found {val!r}')
    for key in _FLOATS:
        val = values[key]
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Real):
            raise ValueError(f'{where}: key {key!r}: expected a number, found {val!r} '
                             f'({type(val).__name__})')
        if math.isnan(val) or (math.isinf(val) and key not in _MAY_BE_INF):
            raise ValueError(f'{where}: key {key!r}: expected a finite number, found {val!r}')
    for key in _POSITIVE:
        if not values[key] > 0.0:
            raise ValueError(f'{where}: key {key!r}: expected a positive value, '
                             f'found {values[key]!r}')
    for key in _NONNEG:
        if not values[key] >= 0.0:
            raise ValueError(f'{where}: key {key!r}: expected a value >= 0, '
                             f'found {values[key]!r}')
    if not values['t_prop'] < 1.0:
        raise ValueError(f"{where}: key 't_prop': expected 0 <= value < 1, "
                         f"found {values['t_prop']!r}")
    if not values['rudder_max_deg'] < 90.0:
        raise ValueError(f"{where}: key 'rudder_max_deg': expected 0 < value < 90 deg, "
                         f"found {values['rudder_max_deg']!r}")
    if not values['n_min_rpm'] < values['n_max_rpm']:
        raise ValueError(f"{where}: keys 'n_min_rpm', 'n_max_rpm': expected min < max, "
                         f"found {values['n_min_rpm']!r}, {values['n_max_rpm']!r}")
    if not values['L'] > values['diam']:
        raise ValueError(f"{where}: keys 'L', 'diam': expected a prolate hull L > diam, "
                         f"found {values['L']!r}, {values['diam']!r}")


def default_config_path() -> Path:
    """
    Return the shipped ``config/remus100_fossen.yaml``.

    Found with :func:`auv_common.core.util.find_config`.
    """
    return find_config(CONFIG_NAME, 'auv_dynamics_sim')


def load_fossen(path: str | Path | None = None) -> FossenParams:
    """
    Read, validate and build :class:`FossenParams` from a YAML file.

    Parameters
    ----------
    path : str or Path, optional
        A plain mapping of the :class:`FossenParams` constructor fields, or a ROS 2 params
        file ``{'/**': {'ros__parameters': {...}}}``.  None: :func:`default_config_path`.
        ``.inf`` is accepted for ``rudder_rate_max_deg`` (no rate limit).  An optional
        ``profile`` key must be ``'fossen'``.

    Raises
    ------
    ValueError
        One line naming the file, the key, the expected and the found value (missing or
        unknown key, wrong type, non-physical value, unknown option).
    FileNotFoundError

    """
    p = Path(path) if path is not None else default_config_path()
    data = load_yaml_strict(p)          # YamlFileError (a ValueError): one line
    if isinstance(data, dict) and len(data) == 1:
        (only,) = data.values()
        if isinstance(only, dict) and 'ros__parameters' in only:
            data = only['ros__parameters']
    if not isinstance(data, dict):
        raise ValueError(f'{p}: expected a mapping of parameter names to values, found '
                         f'{type(data).__name__}')
    data = dict(data)
    if 'profile' in data:                # optional: says which model the file is for
        if data['profile'] != PROFILE:
            raise ValueError(f'{p}: key {"profile"!r}: expected {PROFILE!r} (a FossenParams '
                             f'file), found {data["profile"]!r}')
        del data['profile']
    for key in _INIT_FIELDS:
        if key not in data:
            raise ValueError(f'{p}: key {key!r}: expected a value (missing), found nothing')
    for key in data:
        if key not in _INIT_FIELDS:
            raise ValueError(f'{p}: key {key!r}: expected one of the FossenParams fields '
                             f'(unknown key), found {data[key]!r}')
    _validate_values(data, str(p))
    kw = {k: (float(data[k]) if k in _FLOATS else data[k]) for k in _INIT_FIELDS}
    return FossenParams(**kw)


# ------------------------------------------------------------------------------------------
# input checking

def _check_current(current: Any) -> tuple:
    """``None`` -> (0.0, 0.0); else two finite floats (Vx, Vy) m/s, or ValueError."""
    if current is None:
        return 0.0, 0.0
    try:
        arr = np.asarray(current, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f'current: expected 2 finite numbers (Vx, Vy) in m/s, map frame, '
                         f'found {current!r}') from None
    if arr.shape != (2,):
        raise ValueError(f'current: expected shape (2,) = (Vx, Vy) in m/s, map frame, '
                         f'found shape {arr.shape}')
    vx, vy = float(arr[0]), float(arr[1])
    if not (math.isfinite(vx) and math.isfinite(vy)):
        raise ValueError(f'current: expected 2 finite numbers (Vx, Vy) in m/s, map frame, '
                         f'found [{vx!r}, {vy!r}]')
    return vx, vy


def _as_floats(a: Any, n: int, name: str) -> list:
    if type(a) is np.ndarray:
        if a.shape != (n,):
            raise ValueError(f'{name}: expected shape ({n},), found {a.shape}')
        out = a.tolist()
    else:
        if len(a) != n:
            raise ValueError(f'{name}: expected {n} elements, found {len(a)}')
        out = [float(e) for e in a]
    for e in out:
        if not math.isfinite(e):
            raise ValueError(f'{name}: expected {n} finite numbers, found {out!r}')
    return out


# ------------------------------------------------------------------------------------------
# model terms (Python floats; c = params._c)

def _crossflow(vr: float, r: float, c: tuple) -> tuple:
    """
    (sum |w|w, sum x|w|w) over the strip points, w = v_r + x_i r, in O(1).

    Exact (up to rounding) equivalent of gnc.crossFlowDrag's loop: the sign of w is
    monotone in i, so the points split into one negative and one positive block whose
    sums of w^2 and x w^2 follow from prefix sums of x^k.
    """
    npts = c[18]
    P0, P1, P2, P3 = c[19], c[20], c[21], c[22]
    t0 = vr * vr * npts + 2.0 * vr * r * P1[npts] + r * r * P2[npts]
    t1 = vr * vr * P1[npts] + 2.0 * vr * r * P2[npts] + r * r * P3[npts]
    if r == 0.0:
        if vr >= 0.0:
            return t0, t1
        return -t0, -t1
    # w_i = 0 at i* = (-vr/r - x0)/dx
    ist = (-vr / r - c[16]) / c[17]
    if r > 0.0:          # w increasing in i: the first k points are negative
        if ist <= 0.0:
            k = 0
        elif ist >= npts:
            k = npts
        else:
            k = math.ceil(ist)
        sgn = -1.0
    else:                # w decreasing in i: the first k points are positive
        if ist < 0.0:
            k = 0
        elif ist >= npts - 1:
            k = npts
        else:
            k = math.floor(ist) + 1
        sgn = 1.0
    f0 = vr * vr * P0[k] + 2.0 * vr * r * P1[k] + r * r * P2[k]
    f1 = vr * vr * P1[k] + 2.0 * vr * r * P2[k] + r * r * P3[k]
    # first block has sign sgn, the rest -sgn: sum = sgn f - sgn (t - f) = sgn (2f - t)
    return sgn * (2.0 * f0 - t0), sgn * (2.0 * f1 - t1)


def _hull_drag(ur: float, U: float, c: tuple) -> float:
    """Axial hull resistance, N (forceLiftDrag at w_r = 0)."""
    if c[10]:                           # 'pvs': alpha = atan2(0, u_r)
        if ur > 0.0 or (ur == 0.0 and math.copysign(1.0, ur) > 0.0):
            return -c[8] * U * U        # alpha = 0: drag -q S CD_0 along x
        return c[9] * U * U             # alpha = pi: +q S CD(pi) (PVS's branch)
    return -c[8] * U * ur               # 'smooth'


def _thrust(n_rpm: float, Ua: float, c: tuple) -> float:
    """Effective surge force (1 - t) X_prop, N, at shaft speed n (rpm), advance base Ua."""
    nmx = c[38]
    if n_rpm > nmx:
        n_rpm = nmx
    elif n_rpm < -nmx:
        n_rpm = -nmx
    nr = n_rpm / 60.0
    if nr > 0.0:
        xp = c[29] * (c[30] * nr * nr + c[31] * (c[34] * Ua / c[32]) * nr)
    else:
        xp = c[29] * c[30] * abs(nr) * nr
    return c[33] * xp


def _rpm_command(T: float, Ua: float, c: tuple) -> float:
    """Commanded rpm that delivers thrust T (N) at advance base speed Ua, clamped."""
    if T <= 0.0:
        return c[37]
    tp = T / (c[33] * c[29])            # K_T0 n^2 + s (Va/D) n = T / ((1-t) rho D^4)
    if c[36]:
        bq = c[31] * c[34] * Ua / c[32]  # <= 0
        n = (-bq + math.sqrt(bq * bq + 4.0 * c[30] * tp)) / (2.0 * c[30])
    else:
        n = math.sqrt(tp / c[30])
    n *= 60.0
    if n > c[38]:
        return c[38]
    if n < c[37]:
        return c[37]
    return n


def _forces(ur: float, vr: float, r: float, d: float, U: float, c: tuple) -> tuple:
    """Hydrodynamic + rudder generalized force (no propeller), N and N m."""
    m, xg = c[0], c[1]
    U2 = U * U
    q = c[23] * U2
    yf = -q * d
    ex = math.exp(-c[14] * U)
    sw, sxw = _crossflow(vr, r, c)
    kcf = c[15]
    fx = (-q * d * d + _hull_drag(ur, U, c) - c[11] * ex * ur + m * (vr + xg * r) * r)
    fy = yf - kcf * sw - c[12] * ex * vr - m * ur * r
    fn = c[24] * yf - kcf * sxw - c[13] * r - m * xg * ur * r
    if c[25]:
        a11, a22, a26 = c[26], c[27], c[28]
        t = a22 * vr + a26 * r
        fx += t * r
        fy -= a11 * ur * r
        fn -= t * ur - a11 * ur * vr
    return fx, fy, fn


def _f(u: float, v: float, r: float, psi: float, dl: float, n: float, T: float, dc: float,
       vx: float, vy: float, c: tuple, ncmd: float | None = None) -> tuple:
    """8-state derivative (floats).  T, dc: saturated commands; ncmd overrides the rpm."""
    cp = math.cos(psi)
    sp = math.sin(psi)
    if vx or vy:
        uc = vx * cp + vy * sp
        vc = -vx * sp + vy * cp
        ur = u - uc
        vr = v - vc
    else:
        uc = vc = 0.0
        ur = u
        vr = v
    U = math.sqrt(ur * ur + vr * vr)
    Ua = U if c[35] else math.sqrt(u * u + v * v)
    dmx = c[39]
    d = dmx if dl > dmx else (-dmx if dl < -dmx else dl)
    fx, fy, fn = _forces(ur, vr, r, d, U, c)
    fx += _thrust(n, Ua, c)
    urd = fx / c[2]
    vrd = c[4] * fy + c[5] * fn
    rd = c[6] * fy + c[7] * fn
    if ncmd is None:
        ncmd = _rpm_command(T, Ua, c)
    dd = (dc - dl) * c[40]
    if c[42]:
        rt = c[41]
        dd = rt if dd > rt else (-rt if dd < -rt else dd)
    return (urd + r * vc, vrd - r * uc, rd, u * cp - v * sp, u * sp + v * cp, r,
            dd, (ncmd - n) * c[43])


def _sat_tau(tau: Any, c: tuple) -> tuple:
    thrust, rudder = _as_floats(tau, 2, 'tau')
    if thrust < 0.0:
        thrust = 0.0
    dmx = c[39]
    if rudder > dmx:
        rudder = dmx
    elif rudder < -dmx:
        rudder = -dmx
    return thrust, rudder


# ------------------------------------------------------------------------------------------
# public dynamics

def derivatives(x: Sequence[float], tau: Sequence[float], params: FossenParams,
                current: Sequence[float] | None = None) -> np.ndarray:
    """
    State derivative of the 8-state Fossen REMUS 100 model.

    Parameters
    ----------
    x : array_like, shape (8,)
        ``[u, v, r, X, Y, psi, delta_r, n]`` (m/s, m/s, rad/s, m, m, rad, rad, rpm);
        ``u, v`` are absolute (over ground) body-frame velocities.
    tau : array_like, shape (2,)
        ``[thrust N, rudder rad]`` commands: thrust clamped at >= 0 and turned into an rpm
        command (clamped to the shaft limits), rudder clamped to ``+-rudder_max``.
    params : FossenParams
        The vehicle model (:func:`load_fossen`).
    current : array_like, shape (2,), optional
        ``(Vx, Vy)`` m/s, map frame, direction the water moves to.  None or (0, 0): no
        current (identical code path, bit-identical results).

    Returns
    -------
    numpy.ndarray, shape (8,)

    Raises
    ------
    ValueError
        Wrong shape or non-finite ``x``, ``tau`` or ``current`` (the message names it).

    """
    c = params._c
    u, v, r, _, _, psi, dl, n = _as_floats(x, N_STATES, 'x')
    T, dc = _sat_tau(tau, c)
    vx, vy = _check_current(current)
    return np.array(_f(u, v, r, psi, dl, n, T, dc, vx, vy, c))


def _rk4(state: list, T: float, dc: float, dt: float, substeps: int, vx: float, vy: float,
         c: tuple, ncmd: float | None) -> np.ndarray:
    u, v, r, X, Y, psi, dl, n = state
    h = dt / substeps
    h2 = 0.5 * h
    f = _f
    for _ in range(substeps):
        a1, a2, a3, a4, a5, a6, a7, a8 = f(u, v, r, psi, dl, n, T, dc, vx, vy, c, ncmd)
        b1, b2, b3, b4, b5, b6, b7, b8 = f(u + h2 * a1, v + h2 * a2, r + h2 * a3,
                                           psi + h2 * a6, dl + h2 * a7, n + h2 * a8,
                                           T, dc, vx, vy, c, ncmd)
        c1, c2, c3, c4, c5, c6, c7, c8 = f(u + h2 * b1, v + h2 * b2, r + h2 * b3,
                                           psi + h2 * b6, dl + h2 * b7, n + h2 * b8,
                                           T, dc, vx, vy, c, ncmd)
        d1, d2, d3, d4, d5, d6, d7, d8 = f(u + h * c1, v + h * c2, r + h * c3,
                                           psi + h * c6, dl + h * c7, n + h * c8,
                                           T, dc, vx, vy, c, ncmd)
        h6 = h / 6.0
        u += h6 * (a1 + 2.0 * (b1 + c1) + d1)
        v += h6 * (a2 + 2.0 * (b2 + c2) + d2)
        r += h6 * (a3 + 2.0 * (b3 + c3) + d3)
        X += h6 * (a4 + 2.0 * (b4 + c4) + d4)
        Y += h6 * (a5 + 2.0 * (b5 + c5) + d5)
        psi += h6 * (a6 + 2.0 * (b6 + c6) + d6)
        dl += h6 * (a7 + 2.0 * (b7 + c7) + d7)
        n += h6 * (a8 + 2.0 * (b8 + c8) + d8)
    return np.array((u, v, r, X, Y, psi, dl, n))


def _check_step(dt: Any, substeps: Any) -> None:
    if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(dt) \
            or not dt > 0.0:
        raise ValueError(f'rk4_step: dt: expected a finite number > 0 s, found {dt!r}')
    if isinstance(substeps, bool) or not isinstance(substeps, numbers.Integral) \
            or substeps < 1:
        raise ValueError(f'rk4_step: substeps: expected an integer >= 1, found {substeps!r}')


def rk4_step(x: Sequence[float], tau: Sequence[float], dt: float, params: FossenParams,
             substeps: int = 1, current: Sequence[float] | None = None) -> np.ndarray:
    """
    Advance the 8-state model by ``dt`` with classical RK4.

    ``tau`` and ``current`` are held over the step (zero-order hold); each of the
    ``substeps`` sub-steps of ``h = dt/substeps`` is one RK4 step.  The rpm command is
    recomputed from the thrust command in every stage (it depends on the advance speed,
    i.e. on the state), so the right-hand side is a smooth function of x and RK4 keeps its
    order.  The heading is not wrapped (as ``auv_dynamics_sim.model.rk4_step``).

    Returns
    -------
    numpy.ndarray, shape (8,)

    """
    _check_step(dt, substeps)
    c = params._c
    state = _as_floats(x, N_STATES, 'x')
    T, dc = _sat_tau(tau, c)
    vx, vy = _check_current(current)
    return _rk4(state, T, dc, float(dt), int(substeps), vx, vy, c, None)


def rk4_step_rpm(x: Sequence[float], rpm: float, rudder: float, dt: float,
                 params: FossenParams, substeps: int = 1,
                 current: Sequence[float] | None = None) -> np.ndarray:
    """
    As :func:`rk4_step` but with an rpm command instead of a thrust command.

    For validation against PVS/MSS, whose input is the shaft speed.  ``rpm`` is clamped
    to ``[n_min_rpm, n_max_rpm]``, ``rudder`` to ``+-rudder_max``.
    """
    _check_step(dt, substeps)
    c = params._c
    state = _as_floats(x, N_STATES, 'x')
    _, dc = _sat_tau((0.0, rudder), c)
    ncmd = float(rpm)
    if not math.isfinite(ncmd):
        raise ValueError(f'rk4_step_rpm: rpm: expected a finite number, found {rpm!r}')
    ncmd = min(max(ncmd, c[37]), c[38])
    vx, vy = _check_current(current)
    return _rk4(state, 0.0, dc, float(dt), int(substeps), vx, vy, c, ncmd)


# ------------------------------------------------------------------------------------------
# propeller helpers

def thrust_at(n_rpm: float, U_a: float, params: FossenParams) -> float:
    """
    Return the effective thrust ``(1 - t) X_prop`` (N) at shaft speed ``n_rpm``.

    ``U_a`` is the advance base speed (m/s, the speed V_a = 0.944 U_a is computed from).
    """
    return _thrust(float(n_rpm), float(U_a), params._c)


def rpm_for_thrust(thrust: float, U_a: float, params: FossenParams) -> float:
    """Commanded rpm for a thrust command at advance base speed ``U_a`` (clamped)."""
    return _rpm_command(float(thrust), float(U_a), params._c)


def drag_thrust(u_r: float, params: FossenParams) -> float:
    """
    Return the thrust (N) that holds a steady straight run at relative surge speed ``u_r``.

    ``u_r`` in m/s.  The hull resistance plus the (vanishing) linear surge damping; the LQ
    feed-forward.
    """
    c = params._c
    u = float(u_r)
    return -_forces(u, 0.0, 0.0, 0.0, abs(u), c)[0]


def max_thrust(U_a: float, params: FossenParams) -> float:
    """Largest deliverable thrust (N) at relative speed ``U_a``: thrust at ``n_max_rpm``."""
    return _thrust(params.n_max_rpm, float(U_a), params._c)


def rated_thrust(params: FossenParams) -> float:
    """
    Return the thrust (N) that holds the rated speed ``U_max`` through the water.

    ``drag_thrust(U_max)`` (38.18 N at 2.5 m/s).  A thrust command never above it keeps
    the vehicle at or below ``U_max`` relative to the water; it is below ``max_thrust(u)``
    for every ``u <= U_max``, so the propeller can always deliver it.
    """
    return drag_thrust(params.U_max, params)


def full_state(x6: Sequence[float], params: FossenParams) -> np.ndarray:
    """
    Return the 8-state of a vehicle in a steady straight run at the state ``x6``.

    Parameters
    ----------
    x6 : array_like, shape (6,) or (8,)
        ``[u, v, r, X, Y, psi]`` (an 8-vector is returned as a float copy).
    params : FossenParams
        The vehicle model (:func:`load_fossen`).

    Returns
    -------
    numpy.ndarray, shape (8,)
        ``[u, v, r, X, Y, psi, 0, n0]``: rudder at 0 and the shaft at the rpm that delivers
        the drag thrust at ``u`` (``rpm_for_thrust(drag_thrust(u), u)``), so a vehicle that
        starts at speed does not first brake while the shaft spins up (T_n = 1 s).

    """
    xs = np.array(x6, dtype=float).reshape(-1)
    if xs.shape == (N_STATES,):
        return xs
    if xs.shape != (6,) or not np.all(np.isfinite(xs)):
        raise ValueError(f'full_state: x: expected 6 finite numbers, found {xs.tolist()}')
    u = float(xs[0])
    n0 = rpm_for_thrust(drag_thrust(u, params), abs(u), params) if u > 0.0 else 0.0
    return np.concatenate((xs, [0.0, n0]))


# ------------------------------------------------------------------------------------------
# linearisation (ideal actuators)

def rigid_derivatives(x6: Sequence[float], thrust: float, rudder: float,
                      params: FossenParams,
                      current: Sequence[float] | None = None) -> np.ndarray:
    """
    Return the derivative of ``[u, v, r, X, Y, psi]`` with ideal actuators (for the LQ design).

    The rudder angle equals ``rudder`` (not clamped: the linearisation point may be
    anywhere) and the propeller delivers exactly ``thrust`` (N).  This is the model
    :func:`linearize` differentiates; it equals :func:`derivatives`' first six entries
    when ``delta_r = rudder`` and ``n`` is the steady rpm for ``thrust``.
    """
    c = params._c
    u, v, r, _, _, psi = _as_floats(x6, 6, 'x')
    vx, vy = _check_current(current)
    cp = math.cos(psi)
    sp = math.sin(psi)
    uc = vx * cp + vy * sp
    vc = -vx * sp + vy * cp
    ur, vr = (u - uc, v - vc) if (vx or vy) else (u, v)
    U = math.sqrt(ur * ur + vr * vr)
    fx, fy, fn = _forces(ur, vr, r, float(rudder), U, c)
    fx += float(thrust)
    return np.array((fx / c[2] + r * vc, c[4] * fy + c[5] * fn - r * uc,
                     c[6] * fy + c[7] * fn, u * cp - v * sp, u * sp + v * cp, r))


def _dforces(ur: float, vr: float, r: float, d: float, c: tuple) -> np.ndarray:
    """
    Return the Jacobian of :func:`_forces` and its rudder column as a (3, 4) array.

    The 3x3 Jacobian of (fx, fy, fn) of :func:`_forces` w.r.t. (u_r, v_r, r); and the
    rudder column (3,).
    """
    m, xg = c[0], c[1]
    U = math.sqrt(ur * ur + vr * vr)
    kf = c[23]
    kcf = c[15]
    lam = c[14]
    ex = math.exp(-lam * U)
    if U > 0.0:
        uu, uv, vv = ur * ur / U, ur * vr / U, vr * vr / U
    else:
        uu = uv = vv = 0.0
    J = np.zeros((3, 4))
    # hull axial drag
    if c[10]:
        if ur > 0.0 or (ur == 0.0 and math.copysign(1.0, ur) > 0.0):
            J[0, 0] += -2.0 * c[8] * ur
            J[0, 1] += -2.0 * c[8] * vr
        else:
            J[0, 0] += 2.0 * c[9] * ur
            J[0, 1] += 2.0 * c[9] * vr
    else:
        J[0, 0] += -c[8] * (U + uu)
        J[0, 1] += -c[8] * uv
    # fins: q = kf U^2
    q = kf * U * U
    J[0, 0] += -2.0 * kf * ur * d * d
    J[0, 1] += -2.0 * kf * vr * d * d
    J[1, 0] += -2.0 * kf * ur * d
    J[1, 1] += -2.0 * kf * vr * d
    J[2, 0] += c[24] * -2.0 * kf * ur * d
    J[2, 1] += c[24] * -2.0 * kf * vr * d
    J[0, 3] = -2.0 * q * d
    J[1, 3] = -q
    J[2, 3] = -c[24] * q
    # linear damping with exp(-lam U)
    J[0, 0] += -c[11] * ex * (1.0 - lam * uu)
    J[0, 1] += c[11] * ex * lam * uv
    J[1, 0] += c[12] * ex * lam * uv
    J[1, 1] += -c[12] * ex * (1.0 - lam * vv)
    J[2, 2] += -c[13]
    # cross-flow: d/dvr sum|w|w = 2 sum|w|, d/dr = 2 sum x|w|, d/dr sum x|w|w = 2 sum x^2|w|
    s0, s1, s2 = _abs_sums(vr, r, c)
    J[1, 1] += -kcf * 2.0 * s0
    J[1, 2] += -kcf * 2.0 * s1
    J[2, 1] += -kcf * 2.0 * s1
    J[2, 2] += -kcf * 2.0 * s2
    # rigid-body Coriolis
    J[0, 1] += m * r
    J[0, 2] += m * vr + 2.0 * m * xg * r
    J[1, 0] += -m * r
    J[1, 2] += -m * ur
    J[2, 0] += -m * xg * r
    J[2, 2] += -m * xg * ur
    if c[25]:
        a11, a22, a26 = c[26], c[27], c[28]
        J[0, 1] += a22 * r
        J[0, 2] += a22 * vr + 2.0 * a26 * r
        J[1, 0] += -a11 * r
        J[1, 2] += -a11 * ur
        J[2, 0] += -(a22 - a11) * vr - a26 * r
        J[2, 1] += -(a22 - a11) * ur
        J[2, 2] += -a26 * ur
    return J


def _abs_sums(vr: float, r: float, c: tuple) -> tuple:
    """(sum |w|, sum x|w|, sum x^2|w|) over the strip points, w = v_r + x_i r."""
    npts = c[18]
    P0, P1, P2, P3 = c[19], c[20], c[21], c[22]
    t = (vr * npts + r * P1[npts], vr * P1[npts] + r * P2[npts],
         vr * P2[npts] + r * P3[npts])
    if r == 0.0:
        sg = 1.0 if vr >= 0.0 else -1.0
        return sg * t[0], sg * t[1], sg * t[2]
    ist = (-vr / r - c[16]) / c[17]
    if r > 0.0:
        k = 0 if ist <= 0.0 else (npts if ist >= npts else math.ceil(ist))
        sgn = -1.0
    else:
        k = 0 if ist < 0.0 else (npts if ist >= npts - 1 else math.floor(ist) + 1)
        sgn = 1.0
    f = (vr * P0[k] + r * P1[k], vr * P1[k] + r * P2[k], vr * P2[k] + r * P3[k])
    return tuple(sgn * (2.0 * f[i] - t[i]) for i in range(3))


def linearize(x: Sequence[float], params: FossenParams,
              current: Sequence[float] | None = None) -> tuple:
    """
    Analytic Jacobian of :func:`rigid_derivatives` (ideal actuators).

    Parameters
    ----------
    x : array_like, shape (6,) or (8,)
        Linearisation point ``[u, v, r, X, Y, psi(, delta_r, n)]``; the rudder angle of the
        point is ``x[6]`` (0 for a 6-vector).  The thrust of the point does not matter:
        it enters additively.
    params : FossenParams
        The vehicle model (:func:`load_fossen`).
    current : (Vx, Vy), optional
        Ocean current, m/s, map frame (as in :func:`derivatives`); None: no current.

    Returns
    -------
    A : numpy.ndarray, shape (6, 6)
        d xdot / d [u, v, r, X, Y, psi].
    B : numpy.ndarray, shape (6, 2)
        d xdot / d [thrust, rudder].

    Actuators are ideal (thrust and rudder act instantly); the rudder lag T_delta = 0.1 s
    and shaft lag T_n = 1 s are fast against the sway/yaw and surge modes.

    """
    xs = np.asarray(x, dtype=float)
    if xs.shape not in ((6,), (8,)) or not np.all(np.isfinite(xs)):
        raise ValueError(f'linearize: x: expected 6 or 8 finite numbers, found {xs.tolist()}')
    u, v, r, _, _, psi = xs[:6].tolist()
    d = float(xs[6]) if xs.shape == (8,) else 0.0
    vx, vy = _check_current(current)
    c = params._c
    cp = math.cos(psi)
    sp = math.sin(psi)
    uc = vx * cp + vy * sp
    vc = -vx * sp + vy * cp
    ur, vr = u - uc, v - vc
    J = _dforces(ur, vr, r, d, c)
    Minv = np.array([[1.0 / c[2], 0.0, 0.0], [0.0, c[4], c[5]], [0.0, c[6], c[7]]])
    G = Minv @ J                          # d nu_r_dot / d (ur, vr, r, delta)
    A = np.zeros((6, 6))
    A[0:3, 0] = G[:, 0]
    A[0:3, 1] = G[:, 1]
    A[0:3, 2] = G[:, 2]
    # psi enters through nu_r: d ur/d psi = -v_c, d vr/d psi = u_c
    A[0:3, 5] = G[:, 0] * (-vc) + G[:, 1] * uc
    # nu_c_dot = [r v_c, -r u_c]
    A[0, 2] += vc
    A[1, 2] += -uc
    A[0, 5] += -r * uc
    A[1, 5] += -r * vc
    A[3, 0], A[3, 1], A[3, 5] = cp, -sp, -u * sp - v * cp
    A[4, 0], A[4, 1], A[4, 5] = sp, cp, u * cp - v * sp
    A[5, 2] = 1.0
    B = np.zeros((6, 2))
    B[0:3, 0] = Minv[:, 0]
    B[0:3, 1] = G[:, 3]
    return A, B


def numerical_jacobian(x: Sequence[float], params: FossenParams,
                       current: Sequence[float] | None = None,
                       eps: float = 1e-6) -> tuple:
    """Central finite-difference (A, B) of :func:`rigid_derivatives` at ``x`` (6 or 8)."""
    xs = np.asarray(x, dtype=float)
    x6 = xs[:6].copy()
    d0 = float(xs[6]) if xs.shape == (8,) else 0.0
    T0 = 0.0

    def f(xx, T, d):
        return rigid_derivatives(xx, T, d, params, current)

    A = np.zeros((6, 6))
    for j in range(6):
        h = eps * max(1.0, abs(x6[j]))
        xp, xm = x6.copy(), x6.copy()
        xp[j] += h
        xm[j] -= h
        A[:, j] = (f(xp, T0, d0) - f(xm, T0, d0)) / (2.0 * h)
    B = np.zeros((6, 2))
    B[:, 0] = (f(x6, T0 + eps, d0) - f(x6, T0 - eps, d0)) / (2.0 * eps)
    B[:, 1] = (f(x6, T0, d0 + eps) - f(x6, T0, d0 - eps)) / (2.0 * eps)
    return A, B


def check_linearization(x: Sequence[float], params: FossenParams,
                        current: Sequence[float] | None = None,
                        eps: float = 1e-6) -> float:
    """
    Return the largest difference between :func:`linearize` and :func:`numerical_jacobian`.

    The largest absolute difference (A and B together), scaled by ``max(1, |entry|)``.
    """
    A, B = linearize(x, params, current)
    An, Bn = numerical_jacobian(x, params, current, eps)
    ea = np.abs(A - An) / np.maximum(1.0, np.abs(An))
    eb = np.abs(B - Bn) / np.maximum(1.0, np.abs(Bn))
    return float(max(ea.max(), eb.max()))


# where MSS and PVS differ, and what this module uses (also in the report)
CHOICES = {
    'rudder_max_deg': 'PVS 15 deg (MSS remus100.m 20): matches the thesis limit (eq 7.30) and '
                      'the project; Prestero/auvDynamics.m give 13.6 deg',
    'mass': 'PVS 31.03 kg (a = L/2, b = D/2); MSS scales a, b by 1.0096 -> 31.9 kg '
            '(spheroid_scale). Validation is against PVS, so PVS values',
    'C_RB': 'PVS m2c(MRB, nu_r), MSS spheroid(nu2): the same C nu_r in the horizontal plane',
    'D11/D22 decay': 'PVS exp(-3 U_r) on D11 and D22; MSS only D11 and with U_g = '
                     'sqrt(u^1 + v^2) (typo, l.215): PVS',
    'cross-flow Cd_2D': 'PVS Hoerner(B/2T = 0.5) = 1.198; MSS (since 2025-06) DNV cylinder '
                        '(Re, L/D) ~0.7-1.0: PVS, configurable',
    'advance speed': 'PVS/MSS V_a = 0.944 U (ground); here U_r (PVS PR #23); identical '
                     'without current',
    'T_n': 'PVS 1.0 s (since 2025-01; PVS issue #17); MSS has no shaft lag but a rate limit',
    'rho': '1026 everywhere here (MSS spheroid.m / crossFlowDrag.m use 1025)',
}
