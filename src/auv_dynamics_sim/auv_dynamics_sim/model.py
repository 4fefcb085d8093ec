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
REMUS 100 three-degree-of-freedom steering model and its RK4 integrator (no ROS).

State ``x = [u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad), input
``tau = [thrust N, rudder rad]``.  The model is the thesis's reduced nonlinear model,
eqs (5.18)-(5.23), with the coefficients of Table 2.4 / ``auvDynamics.m``:

.. math::

    (m - X_{\dot u})\dot u = X_{u|u|}u|u| + (X_{vr} + m)vr + X_{rr}r^2 + X_{prop}

    (m - Y_{\dot v})\dot v - Y_{\dot r}\dot r = Y_{v|v|}v|v| + Y_{r|r|}r|r|
        + (Y_{ur} - m)ur + Y_{uv}uv + Y_{\delta_r}u^2\delta_r

    -N_{\dot v}\dot v + (I_{zz} - N_{\dot r})\dot r = N_{v|v|}v|v| + N_{r|r|}r|r|
        + N_{ur}ur + N_{uv}uv + N_{\delta_r}u^2\delta_r

    \dot X = u\cos\psi - v\sin\psi, \quad \dot Y = u\sin\psi + v\cos\psi,
    \quad \dot\psi = r

The signs are the code's (``auvProc.m``): ``(Y_ur - m)`` and ``Y_uv`` in sway, where eq
(5.19) prints ``(Y_ur + m)`` and ``X_uv`` (docs/THESIS_NOTES.md).

Two profiles:

``'seed'``
    ``auvProc.m``'s arithmetic, term by term and in its order: sway divided by
    ``(m - Y_vdot)`` only, yaw by ``(I_zz - N_rdot)`` only (the added-mass coupling
    ``Y_rdot``, ``N_vdot`` is dropped), surge by ``(m - X_udot)``.  Results match the
    MATLAB code to rounding.
``'coupled'``
    The full 3x3 mass matrix of eqs (5.18)-(5.20) is solved for ``(u_dot, v_dot, r_dot)``;
    its Jacobian at zero rudder is exactly ``inv(M) A_0`` of ``auvControl.m``.

Two fin models: ``'code'`` (``Y_deltar = rho c_Lalpha S_fin`` = 21.37 kg/m,
``N_deltar = Y_deltar x_fin`` = -13.63 kg, ``auvDynamics.m``; reproduces the gain of
section 4.8) and ``'table'`` (``Y_uudr`` = 9.64, ``N_uudr`` = -6.15 of Table 2.4).

With these coefficients the open-loop vehicle is directionally unstable at cruise speed
(the linearised sway/yaw block has an eigenvalue of +0.995 1/s at u = 1.5 m/s) and, with a
small fixed rudder (0.001 rad, cruise thrust 3.645 N), settles on a circle of radius
1.34 m at u = 0.45 m/s; only the closed loop is stable.  A positive rudder gives a
negative yaw rate (``N_deltar < 0``).

A third profile, ``'fossen'``, is Fossen's REMUS 100 (MSS ``remus100.m``,
PythonVehicleSimulator ``remus100.py``) reduced to the horizontal plane, with actuator
states: see :mod:`auv_dynamics_sim.fossen`.  :func:`load_params` returns its
:class:`~auv_dynamics_sim.fossen.FossenParams` (``n_states = 8``, state
``[u, v, r, X, Y, psi, delta_r, n]``) and :func:`derivatives` / :func:`rk4_step` dispatch
to it; :class:`RemusParams` has ``n_states = 6``.

Ocean current
-------------
``current=(Vx, Vy)`` (m/s, map frame, the direction the water moves toward), held over a
step.  Every profile uses the relative-velocity form (Fossen's Handbook, section 10.3 in
the numbering MSS ``oceanCurrents.m`` cites; MSS issue #17: a vehicle drifting with the
water feels no force): with the body-frame current
``u_c = Vx cos psi + Vy sin psi``, ``v_c = -Vx sin psi + Vy cos psi`` and
``nu_r = [u - u_c, v - v_c, r]``, every term of (5.18)-(5.20) -- drag, lift, the fin term
``u_r^2 delta_r`` and the Coriolis/added-mass terms ``(X_vr + m) v_r r``,
``(Y_ur - m) u_r r`` -- is evaluated at ``nu_r`` (``M_RB nu_dot + C_RB(nu) nu =
M_RB nu_r_dot + C_RB(nu_r) nu_r`` for a current constant in the map frame), and
``nu_dot = nu_r_dot + [r v_c, -r u_c, 0]`` (the body-frame current turns with the hull);
the kinematics use the absolute ``u, v`` (velocities over ground).  ``current`` None or
(0, 0) runs today's arithmetic unchanged: bit-identical results (tested).

Performance: the scalar math is done with Python floats and :mod:`math` (no per-element
numpy); one :func:`rk4_step` of the seed profile without current costs about 6 us here
(2-core machine, CPython 3.11); with a current about 1.5x that.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
import math
import numbers
from pathlib import Path
from typing import Any, ClassVar, Mapping, Sequence

from auv_common.core.util import find_config, load_yaml_strict
import numpy as np

THESIS_PROFILES = ('seed', 'coupled')
PROFILES = ('seed', 'coupled', 'fossen')
FINS = ('code', 'table')
CONFIG_NAME = 'remus100.yaml'
FOSSEN_CONFIG_NAME = 'remus100_fossen.yaml'

# Fields that must be strictly positive (mass, inertia, density, lengths, areas, limits).
_POSITIVE = (
    'W', 'B', 'L', 'D', 'U_max', 'Z_max', 'a', 'b', 'c', 'd', 'L_f', 'S_fin', 'b_fin',
    'c_mean', 'c_Lalpha', 'I_xx', 'I_yy', 'I_zz', 'rho', 'A_f', 'A_p', 'S_w', 'delta',
    'B_est', 'g', 'thrust_max', 'thrust_coeff', 'rudder_max_deg',
)


@dataclass(frozen=True)
class RemusParams:
    """
    Constants of the REMUS 100 model (SI units), with the derived model quantities.

    Every field carries its unit and source in the comment next to it.  The defaults are
    the thesis's values; :func:`load_params` builds an instance from
    ``config/remus100.yaml`` (a test asserts the two agree).

    Derived attributes (not constructor arguments)
    ----------------------------------------------
    m : float
        kg, mass ``W / g`` (``auvDynamics.m``) = 30.479 kg.
    Y_deltar, N_deltar : float
        kg/m and kg, rudder force and moment coefficients of the chosen ``fins`` model.
    M : numpy.ndarray, shape (6, 6)
        Mass matrix of ``auvDynamics.m`` (read-only): ``M[0,0] = m - X_udot``,
        ``M[1,1] = m - Y_vdot``, ``M[1,2] = -Y_rdot``, ``M[2,1] = -N_vdot``,
        ``M[2,2] = I_zz - N_rdot``, identity elsewhere.
    rudder_max : float
        rad, rudder limit ``rudder_max_deg * pi / 180`` (eq 7.30: 0.2618 rad).
    n_states : int
        6, the length of the state (class constant; the fossen profile has 8).
    """

    n_states: ClassVar[int] = 6

    # --- model selection
    profile: str = 'seed'          # 'seed' (auvProc.m arithmetic) | 'coupled' (eqs 5.18-5.20)
    fins: str = 'code'             # 'code' (auvDynamics.m Y_deltar) | 'table' (Table 2.4)
    # --- Table 2.1
    W: float = 2.99e+02            # N, weight (Table 2.1; auvDynamics.m)
    B: float = 3.06e+02            # N, buoyancy (Table 2.1; auvDynamics.m)
    L: float = 1.33                # m, total length (Table 2.1; auvDynamics.m)
    D: float = 1.91e-01            # m, diameter (Table 2.1; = auvDynamics.m d)
    U_max: float = 2.88            # m/s, max speed (Table 2.1)
    Z_max: float = 1.00e+02        # m, max depth (Table 2.1)
    # --- auvDynamics.m: Myring parameters
    a: float = 1.91e-01            # m, nose length (auvDynamics.m)
    a_offset: float = 1.65e-02     # m, nose offset (auvDynamics.m)
    b: float = 6.54e-01            # m, midbody length (auvDynamics.m)
    c: float = 5.41e-01            # m, tail length (auvDynamics.m)
    c_offset: float = 3.68e-02     # m, tail offset (auvDynamics.m)
    n: float = 2.0                 # 1, Myring exponential coefficient (auvDynamics.m)
    theta_tail: float = 4.36e-01   # rad, included tail angle (auvDynamics.m)
    d: float = 1.91e-01            # m, max hull diameter (auvDynamics.m)
    L_f: float = 8.28e-01          # m, forward length (auvDynamics.m)
    # --- auvDynamics.m: fin parameters
    S_fin: float = 6.65e-03        # m^2, fin planform area (auvDynamics.m)
    b_fin: float = 8.57e-02        # m, fin span (auvDynamics.m)
    x_finpost: float = -6.38e-01   # m, fin moment arm wrt origin at CB (auvDynamics.m x_fin)
    delta_max: float = 1.36e+01    # deg, max fin angle (auvDynamics.m; unused)
    a_fin: float = 5.14            # m as printed, max fin height (auvDynamics.m; 5.14e-2?)
    c_mean: float = 7.47e-02       # m, mean chord length (auvDynamics.m)
    t_fin: float = 6.54e-01        # 1, fin taper ratio (auvDynamics.m)
    c_df: float = 5.58e-01         # 1, fin crossflow drag coefficient (auvDynamics.m)
    AR_e: float = 2.21             # 1, effective aspect ratio (auvDynamics.m)
    a_bar: float = 9.00e-01        # 1, lift slope parameter (auvDynamics.m)
    c_Lalpha: float = 3.12         # 1/rad, fin lift slope (auvDynamics.m c_lalpha)
    # --- auvDynamics.m: center, moments, weights
    x_cb: float = -6.11e-01        # m, center of buoyancy wrt nose (auvDynamics.m)
    y_cb: float = 0.0              # m, center of buoyancy (auvDynamics.m)
    z_cb: float = 0.0              # m, center of buoyancy (auvDynamics.m)
    x_cg: float = 0.0              # m, center of gravity (auvDynamics.m)
    y_cg: float = 0.0              # m, center of gravity (auvDynamics.m)
    z_cg: float = 1.96e-02         # m, center of gravity (auvDynamics.m; model: 0, eq 5.16)
    I_xx: float = 1.77e-01         # kg*m^2, roll inertia (auvDynamics.m)
    I_yy: float = 3.45             # kg*m^2, pitch inertia (auvDynamics.m)
    I_zz: float = 3.45             # kg*m^2, yaw inertia (auvDynamics.m; eq 5.20)
    # --- auvDynamics.m: hull parameters
    rho: float = 1.03e+03          # kg/m^3, seawater density (auvDynamics.m)
    A_f: float = 2.85e-02          # m^2, hull frontal area (auvDynamics.m)
    A_p: float = 2.26e-01          # m^2, hull projected area, xz plane (auvDynamics.m)
    S_w: float = 7.09e-01          # m^2, hull wetted surface area (auvDynamics.m)
    delta: float = 3.15e-02        # m^3, estimated hull volume (auvDynamics.m)
    B_est: float = 3.17e+02        # N, estimated hull buoyancy (auvDynamics.m)
    x_cb_est: float = 5.54e-03     # m, estimated longitudinal CB (auvDynamics.m)
    c_d: float = 3.00e-01          # 1, axial drag coefficient (auvDynamics.m)
    c_dc: float = 1.10             # 1, cylinder crossflow drag coefficient (auvDynamics.m)
    c_ydBeta: float = 1.20         # 1, Hoerner body lift coefficient (auvDynamics.m)
    x_cp: float = -3.21e-01        # m, center of pressure (auvDynamics.m)
    alpha: float = 3.59e-02        # 1, ellipsoid added mass coefficient (auvDynamics.m)
    x_t: float = -7.21e-01         # m, aft end of tail section (auvDynamics.m)
    x_t1: float = -2.18e-01        # m, forward end of tail section (auvDynamics.m)
    x_f: float = -6.85e-01         # m, aft end of fin section (auvDynamics.m)
    x_f2: float = -6.11e-01        # m, forward end of fin section (auvDynamics.m)
    x_b: float = 4.37e-01          # m, aft end of bow section (auvDynamics.m)
    x_b2: float = 6.10e-01         # m, forward end of bow section (auvDynamics.m)
    # --- surge (eqs 5.13, 5.18; Table 2.4; auvDynamics.m)
    X_uu: float = -1.62            # kg/m, axial drag X_u|u| (Table 2.4)
    X_udot: float = -9.30e-01      # kg, added mass (Table 2.4)
    X_wq: float = -3.55e+01        # kg/rad, added mass cross-term (auvDynamics.m; unused)
    X_qq: float = -1.93            # kg*m/rad, added mass cross-term (auvDynamics.m; unused)
    X_vr: float = 3.55e+01         # kg/rad, added mass cross-term (Table 2.4)
    X_rr: float = -1.93            # kg*m/rad, added mass cross-term (Table 2.4)
    X_prop: float = 3.86           # N, propeller thrust (auvDynamics.m; unused: an input)
    # --- sway (eqs 5.14, 5.19; Table 2.4; auvDynamics.m)
    Y_vv: float = -1.31e+02        # kg/m, cross-flow drag Y_v|v| (Table 2.4)
    Y_rr: float = 6.32e-01         # kg*m/rad^2, cross-flow drag Y_r|r| (Table 2.4)
    Y_uv: float = -2.86e+01        # kg/m, body and fin lift (Table 2.4)
    Y_vdot: float = -3.55e+01      # kg, added mass (Table 2.4)
    Y_rdot: float = 1.93           # kg*m/rad, added mass (Table 2.4)
    Y_ur: float = 5.22             # kg/rad, added mass cross-term and fin lift (Table 2.4)
    Y_wp: float = 3.55e+01         # kg/rad, added mass cross-term (auvDynamics.m; unused)
    Y_pq: float = 1.93             # kg*m/rad, added mass cross-term (auvDynamics.m; unused)
    Y_uudr: float = 9.64           # kg/(m*rad), fin lift force (Table 2.4; fins='table')
    # --- heave (auvDynamics.m; unused)
    Z_ww: float = -1.31e+02        # kg/m, cross-flow drag (auvDynamics.m)
    Z_qq: float = -6.32e-01        # kg*m/rad^2, cross-flow drag (auvDynamics.m)
    Z_uw: float = -2.86e+01        # kg/m, body and fin lift (auvDynamics.m)
    Z_wdot: float = -3.55e+01      # kg, added mass (auvDynamics.m)
    Z_qdot: float = -1.93          # kg*m/rad, added mass (auvDynamics.m)
    Z_uq: float = -5.22            # kg/rad, added mass cross-term and fin lift (auvDynamics.m)
    Z_vp: float = -3.55e+01        # kg/rad, added mass cross-term (auvDynamics.m)
    Z_rp: float = 1.93             # kg/rad, added mass cross-term (auvDynamics.m)
    Z_uuds: float = -9.64          # kg/(m*rad), fin lift force (auvDynamics.m)
    # --- roll (auvDynamics.m; unused)
    K_pp: float = -1.30e-03        # kg*m^2/rad^2, rolling resistance (auvDynamics.m)
    K_pdot: float = -1.41e-02      # kg*m^2/rad, added mass (auvDynamics.m)
    K_prop: float = -5.43e-01      # N*m, propeller torque (auvDynamics.m)
    # --- pitch (auvDynamics.m; unused)
    M_ww: float = 3.18             # kg, cross-flow drag (auvDynamics.m)
    M_qq: float = -9.40            # kg*m^2/rad^2, cross-flow drag (auvDynamics.m)
    M_uw: float = 2.40e+01         # kg, body and fin lift, Munk moment (auvDynamics.m)
    M_wdot: float = -1.93          # kg*m, added mass (auvDynamics.m)
    M_qdot: float = -4.88          # kg*m^2/rad, added mass (auvDynamics.m)
    M_uq: float = -2.00            # kg*m/rad, added mass cross-term, fin lift (auvDynamics.m)
    M_vp: float = -1.93            # kg*m/rad, added mass cross-term (auvDynamics.m)
    M_rp: float = 4.86             # kg*m^2/rad^2, added mass cross-term (auvDynamics.m)
    M_uuds: float = -6.15          # kg/rad, fin lift moment (auvDynamics.m)
    # --- yaw (eqs 5.15, 5.20; Table 2.4; auvDynamics.m)
    N_vv: float = -3.18            # kg, cross-flow drag N_v|v| (Table 2.4)
    N_rr: float = -9.40            # kg*m^2/rad^2, cross-flow drag N_r|r| (Table 2.4)
    N_uv: float = -2.40e+01        # kg, body and fin lift, Munk moment (Table 2.4)
    N_vdot: float = 1.93           # kg*m, added mass (Table 2.4)
    N_rdot: float = -4.88          # kg*m^2/rad, added mass (Table 2.4)
    N_ur: float = -2.00            # kg*m/rad, added mass cross-term and fin lift (Table 2.4)
    N_wp: float = -1.93            # kg*m/rad, added mass cross-term (auvDynamics.m; unused)
    N_pq: float = -4.86            # kg*m^2/rad^2, added mass cross-term (auvDynamics.m; unused)
    N_uudr: float = -6.15          # kg/rad, fin lift moment (Table 2.4; fins='table')
    # --- environment and actuator limits
    g: float = 9.81                # m/s^2, gravity (auvDynamics.m)
    thrust_max: float = 19.845     # N, thrust limit, min 0 N (eq 7.29; auvControl.m clamp)
    thrust_coeff: float = 7.938e-01  # N*s^2/m^2, 19.845/5^2 (eq 7.29; auvControl.m)
    rudder_max_deg: float = 15.0   # deg, rudder limit (eq 7.30; auvDynamics.m rudder_sat)

    # --- derived (computed in __post_init__)
    m: float = field(init=False)          # kg, W / g (auvDynamics.m)
    Y_deltar: float = field(init=False)   # kg/m, rudder force coefficient (fins)
    N_deltar: float = field(init=False)   # kg, rudder moment coefficient (fins)
    rudder_max: float = field(init=False)  # rad, rudder_max_deg in rad (eq 7.30)
    M: np.ndarray = field(init=False, repr=False, compare=False)  # (6, 6) mass matrix
    _coef: tuple = field(init=False, repr=False, compare=False)   # constants, fast path

    def __post_init__(self) -> None:
        _validate_values(
            {f.name: getattr(self, f.name) for f in dataclasses.fields(self) if f.init},
            'RemusParams')
        s = object.__setattr__
        m = self.W / self.g
        s(self, 'm', m)
        if self.fins == 'code':
            y_d = self.rho * self.c_Lalpha * self.S_fin        # auvDynamics.m Y_deltar
            n_d = self.rho * self.c_Lalpha * self.S_fin * self.x_finpost  # N_deltar
        else:
            y_d = self.Y_uudr
            n_d = self.N_uudr
        s(self, 'Y_deltar', y_d)
        s(self, 'N_deltar', n_d)
        s(self, 'rudder_max', self.rudder_max_deg * math.pi / 180.0)
        mm = np.eye(6)
        mm[0, 0] = m - self.X_udot
        mm[1, 1] = m - self.Y_vdot
        mm[1, 2] = -self.Y_rdot
        mm[2, 1] = -self.N_vdot
        mm[2, 2] = self.I_zz - self.N_rdot
        mm.setflags(write=False)
        s(self, 'M', mm)
        m11 = m - self.X_udot
        m22 = m - self.Y_vdot
        m23 = -self.Y_rdot
        m32 = -self.N_vdot
        m33 = self.I_zz - self.N_rdot
        det = m22 * m33 - m23 * m32
        s(self, '_coef', (
            self.X_uu, self.X_vr + m, self.X_rr, m11,
            self.Y_vv, self.Y_rr, self.Y_ur - m, self.Y_uv, y_d, m22,
            self.N_vv, self.N_rr, self.N_ur, self.N_uv, n_d, m33,
            m33 / det, -m23 / det, -m32 / det, m22 / det,
            self.thrust_max, self.rudder_max_deg * math.pi / 180.0,
            self.profile == 'seed',
        ))


# ------------------------------------------------------------------------------------------
# loading and validation

_NUMERIC = tuple(f.name for f in dataclasses.fields(RemusParams)
                 if f.init and f.name not in ('profile', 'fins'))
_STRING = {'profile': THESIS_PROFILES, 'fins': FINS}


def _validate_values(values: Mapping[str, Any], where: str) -> None:
    """
    Check types and physical ranges of RemusParams values; raise ValueError.

    The message is one line and names ``where`` (file or class), the key, the expected
    and the found value.
    """
    for key, choices in _STRING.items():
        val = values.get(key)
        if val not in choices:
            raise ValueError(f'{where}: key {key!r}: expected one of {list(choices)}, '
                             f'found {val!r}')
    for key in _NUMERIC:
        val = values[key]
        if isinstance(val, (bool, np.bool_)) or not isinstance(val, numbers.Real):
            raise ValueError(f'{where}: key {key!r}: expected a number, found {val!r} '
                             f'({type(val).__name__})')
        if not math.isfinite(val):
            raise ValueError(f'{where}: key {key!r}: expected a finite number, found {val!r}')
    for key in _POSITIVE:
        if not values[key] > 0.0:
            raise ValueError(f'{where}: key {key!r}: expected a positive value (physical), '
                             f'found {values[key]!r}')
    if not values['rudder_max_deg'] < 90.0:
        found = values['rudder_max_deg']
        raise ValueError(f'{where}: key {"rudder_max_deg"!r}: expected 0 < value < 90 deg, '
                         f'found {found!r}')
    m = values['W'] / values['g']
    for name, val in (('m - X_udot', m - values['X_udot']),
                      ('m - Y_vdot', m - values['Y_vdot']),
                      ('I_zz - N_rdot', values['I_zz'] - values['N_rdot'])):
        if not val > 0.0:
            raise ValueError(f'{where}: mass matrix entry {name} (keys W, g, X_udot, Y_vdot, '
                             f'I_zz, N_rdot): expected > 0, found {val!r}')
    det = ((m - values['Y_vdot']) * (values['I_zz'] - values['N_rdot'])
           - values['Y_rdot'] * values['N_vdot'])
    if not det > 0.0:
        raise ValueError(f'{where}: sway/yaw mass matrix determinant (keys Y_vdot, Y_rdot, '
                         f'N_vdot, N_rdot): expected > 0, found {det!r}')


def load_params(path: str | Path | None = None, profile: str | None = 'seed',
                fins: str | None = None):
    """
    Read, validate and build the vehicle parameters.

    Parameters
    ----------
    path : str or Path, optional
        YAML file with one key per :class:`RemusParams` field (a plain mapping, or a ROS 2
        params file ``{'/**': {'ros__parameters': {...}}}``), or for the fossen profile one
        key per :class:`~auv_dynamics_sim.fossen.FossenParams` field.  None: the shipped
        ``config/remus100.yaml`` (``config/remus100_fossen.yaml`` for ``'fossen'``), found
        by :func:`auv_common.core.util.find_config`.
    profile : {'seed', 'coupled', 'fossen'} or None
        Dynamics profile; None takes the file's ``profile`` key.
    fins : {'code', 'table'} or None
        Fin coefficient model of the thesis profiles; None takes the file's ``fins`` key.
        Ignored by ``'fossen'`` (its rudder is ``CL_delta_r`` of its file).

    Returns
    -------
    RemusParams or FossenParams
        ``n_states`` is 6 (seed, coupled) or 8 (fossen).

    Raises
    ------
    ValueError
        One line naming the file, the key, the expected and the found value: missing key,
        unknown key, wrong type (e.g. a string where a number is expected), non-physical
        value (non-positive mass, inertia, density ...), unknown profile or fins.
    FileNotFoundError
        When the file does not exist.

    """
    if profile == 'fossen':
        from auv_dynamics_sim.fossen import load_fossen
        return load_fossen(path if path is not None
                           else find_config(FOSSEN_CONFIG_NAME, 'auv_dynamics_sim'))
    p = Path(path) if path is not None else find_config(CONFIG_NAME, 'auv_dynamics_sim')
    if profile is not None and profile not in THESIS_PROFILES:
        raise ValueError(f'{p}: key {"profile"!r}: expected one of {list(PROFILES)}, found '
                         f'{profile!r}')
    data = load_yaml_strict(p)          # YamlFileError (a ValueError): one line
    if isinstance(data, dict) and len(data) == 1:
        (only,) = data.values()
        if isinstance(only, dict) and 'ros__parameters' in only:
            data = only['ros__parameters']
    if not isinstance(data, dict):
        raise ValueError(f'{p}: expected a mapping of parameter names to values, found '
                         f'{type(data).__name__}')
    values = dict(data)
    if profile is None and values.get('profile') == 'fossen':
        from auv_dynamics_sim.fossen import load_fossen
        return load_fossen(p)
    if profile is not None:
        values['profile'] = profile
    if fins is not None:
        values['fins'] = fins
    names = [f.name for f in dataclasses.fields(RemusParams) if f.init]
    for key in names:
        if key not in values:
            raise ValueError(f'{p}: key {key!r}: expected a value (missing), found nothing')
    for key in values:
        if key not in names:
            raise ValueError(f'{p}: key {key!r}: expected one of the RemusParams fields '
                             f'(unknown key), found {values[key]!r}')
    _validate_values(values, str(p))
    return RemusParams(**{k: (float(values[k]) if k in _NUMERIC else values[k])
                          for k in names})


# ------------------------------------------------------------------------------------------
# dynamics

def _deriv_seed(u: float, v: float, r: float, psi: float, T: float, dr: float,
                c: tuple) -> tuple:
    """auvProc.m's f(x, U), term by term in its order (Python floats)."""
    (X_uu, X_vrm, X_rr, m11, Y_vv, Y_rr, Y_urm, Y_uv, Y_d, m22,
     N_vv, N_rr, N_ur, N_uv, N_d, m33) = c[:16]
    ud = (X_uu * u * abs(u) + X_vrm * v * r + X_rr * r ** 2) / m11 + T / m11
    vd = ((Y_vv * v * abs(v) + Y_rr * r * abs(r) + Y_urm * u * r + Y_uv * u * v) / m22
          + (Y_d * u ** 2 * dr) / m22)
    rd = ((N_vv * v * abs(v) + N_rr * r * abs(r) + N_ur * u * r + N_uv * u * v) / m33
          + (N_d * u ** 2 * dr) / m33)
    cp = math.cos(psi)
    sp = math.sin(psi)
    return ud, vd, rd, u * cp - v * sp, u * sp + v * cp, r


def _deriv_coupled(u: float, v: float, r: float, psi: float, T: float, dr: float,
                   c: tuple) -> tuple:
    """Eqs (5.18)-(5.23) with the full mass matrix (code signs), Python floats."""
    (X_uu, X_vrm, X_rr, m11, Y_vv, Y_rr, Y_urm, Y_uv, Y_d, _m22,
     N_vv, N_rr, N_ur, N_uv, N_d, _m33, i11, i12, i21, i22) = c[:20]
    ud = (X_uu * u * abs(u) + X_vrm * v * r + X_rr * r ** 2 + T) / m11
    uu = u * u
    fy = Y_vv * v * abs(v) + Y_rr * r * abs(r) + Y_urm * u * r + Y_uv * u * v + Y_d * uu * dr
    fn = N_vv * v * abs(v) + N_rr * r * abs(r) + N_ur * u * r + N_uv * u * v + N_d * uu * dr
    cp = math.cos(psi)
    sp = math.sin(psi)
    return ud, i11 * fy + i12 * fn, i21 * fy + i22 * fn, u * cp - v * sp, u * sp + v * cp, r


def _as_floats(a: Any, n: int, name: str) -> list:
    """Array-like of n numbers -> list of Python floats (fast for ndarray and lists)."""
    if type(a) is np.ndarray:
        if a.shape != (n,):
            raise ValueError(f'{name}: expected shape ({n},), found {a.shape}')
        return a.tolist()
    if len(a) != n:
        raise ValueError(f'{name}: expected {n} elements, found {len(a)}')
    return [float(e) for e in a]


def _saturate(tau: Any, c: tuple) -> tuple:
    thrust, rudder = _as_floats(tau, 2, 'tau')
    t_max = c[20]
    r_max = c[21]
    if thrust > t_max:
        thrust = t_max
    elif thrust < 0.0:
        thrust = 0.0
    if rudder > r_max:
        rudder = r_max
    elif rudder < -r_max:
        rudder = -r_max
    return thrust, rudder


def saturate(tau: Sequence[float], params: RemusParams) -> np.ndarray:
    """
    Clamp an input to the plant limits.

    Parameters
    ----------
    tau : array_like, shape (2,)
        ``[thrust N, rudder rad]``.
    params : RemusParams
        The vehicle model (``thrust_max``, ``rudder_max``).

    Returns
    -------
    numpy.ndarray, shape (2,)
        thrust in ``[0, thrust_max]`` N (eq 7.29), rudder in ``[-rudder_max, rudder_max]``
        rad (eq 7.30).  A large negative thrust gives 0 N.

    """
    return np.array(_saturate(tau, params._coef))


def derivatives(x: Sequence[float], tau: Sequence[float], params: RemusParams,
                current: Sequence[float] | None = None) -> np.ndarray:
    """
    State derivative of the REMUS 3-DOF model, eqs (5.18)-(5.23).

    Parameters
    ----------
    x : array_like, shape (n_states,)
        ``[u m/s, v m/s, r rad/s, X m, Y m, psi rad]`` (fossen: then ``delta_r rad, n rpm``);
        ``u, v`` over ground.
    tau : array_like, shape (2,)
        ``[thrust N, rudder rad]``; saturated to the plant limits first (thrust
        ``[0, 19.845]`` N, rudder +-15 deg).
    params : RemusParams or FossenParams
        ``params.profile`` selects ``'seed'`` (auvProc.m), ``'coupled'`` arithmetic or
        ``'fossen'`` (:func:`auv_dynamics_sim.fossen.derivatives`).
    current : array_like, shape (2,), optional
        ``(Vx, Vy)`` m/s, map frame, direction the water moves toward (module docstring,
        "Ocean current").  None or (0, 0): today's arithmetic, bit-identical.

    Returns
    -------
    numpy.ndarray, shape (n_states,)
        ``xdot`` (m/s^2, m/s^2, rad/s^2, m/s, m/s, rad/s).  The inputs are not modified.

    Raises
    ------
    ValueError
        A ``current`` that is not two finite numbers (one line naming it), a wrong-size
        ``x`` or ``tau``.

    """
    if current is not None or params.profile == 'fossen':
        return _derivatives_other(x, tau, params, current)
    c = params._coef
    u, v, r, _, _, psi = _as_floats(x, 6, 'x')
    thrust, rudder = _saturate(tau, c)
    f = _deriv_seed if c[22] else _deriv_coupled
    return np.array(f(u, v, r, psi, thrust, rudder, c))


def rk4_step(x: Sequence[float], tau: Sequence[float], dt: float, params: RemusParams,
             substeps: int = 1, current: Sequence[float] | None = None) -> np.ndarray:
    """
    Advance the state by ``dt`` with classical RK4 (eq 7.33), as ``auvProc.m``.

    The input is held constant (zero-order hold) and saturated first.  Each of the
    ``substeps`` sub-steps of length ``h = dt / substeps`` computes
    ``k1 = h f(X)``, ``k2 = h f(X + k1/2)``, ``k3 = h f(X + k2/2)``, ``k4 = h f(X + k3)``,
    ``X = X + k1/6 + k2/3 + k3/3 + k4/6`` in this order (auvProc.m, ``ii = substeps``).

    Parameters
    ----------
    x : array_like, shape (n_states,)
        State ``[u, v, r, X, Y, psi]`` (m/s, m/s, rad/s, m, m, rad); fossen: 8 states
        (:func:`auv_dynamics_sim.fossen.rk4_step`).
    tau : array_like, shape (2,)
        ``[thrust N, rudder rad]``.
    dt : float
        Step, s (> 0).
    params : RemusParams or FossenParams
        The vehicle model (:func:`load_params`).
    substeps : int
        Number of RK4 sub-steps (>= 1).
    current : array_like, shape (2,), optional
        ``(Vx, Vy)`` m/s, map frame, held over the step (see :func:`derivatives`).  None
        or (0, 0): today's arithmetic, bit-identical.

    Returns
    -------
    numpy.ndarray, shape (n_states,)
        The state at ``t + dt``; the heading is not wrapped (as in auvProc.m).

    """
    if current is not None or params.profile == 'fossen':
        return _rk4_other(x, tau, dt, params, substeps, current)
    if not dt > 0.0:
        raise ValueError(f'rk4_step: dt: expected > 0 s, found {dt!r}')
    if substeps < 1:
        raise ValueError(f'rk4_step: substeps: expected an integer >= 1, found {substeps!r}')
    c = params._coef
    u, v, r, X, Y, psi = _as_floats(x, 6, 'x')
    T, dr = _saturate(tau, c)
    f = _deriv_seed if c[22] else _deriv_coupled
    h = dt / substeps
    for _ in range(substeps):
        a1, a2, a3, a4, a5, a6 = f(u, v, r, psi, T, dr, c)
        k1u = h * a1
        k1v = h * a2
        k1r = h * a3
        k1x = h * a4
        k1y = h * a5
        k1p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k1u / 2, v + k1v / 2, r + k1r / 2, psi + k1p / 2,
                                   T, dr, c)
        k2u = h * a1
        k2v = h * a2
        k2r = h * a3
        k2x = h * a4
        k2y = h * a5
        k2p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k2u / 2, v + k2v / 2, r + k2r / 2, psi + k2p / 2,
                                   T, dr, c)
        k3u = h * a1
        k3v = h * a2
        k3r = h * a3
        k3x = h * a4
        k3y = h * a5
        k3p = h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k3u, v + k3v, r + k3r, psi + k3p, T, dr, c)
        u = u + k1u / 6 + k2u / 3 + k3u / 3 + h * a1 / 6
        v = v + k1v / 6 + k2v / 3 + k3v / 3 + h * a2 / 6
        r = r + k1r / 6 + k2r / 3 + k3r / 3 + h * a3 / 6
        X = X + k1x / 6 + k2x / 3 + k3x / 3 + h * a4 / 6
        Y = Y + k1y / 6 + k2y / 3 + k3y / 3 + h * a5 / 6
        psi = psi + k1p / 6 + k2p / 3 + k3p / 3 + h * a6 / 6
    return np.array((u, v, r, X, Y, psi))


# ------------------------------------------------------------------------------------------
# ocean current (relative-velocity form) and the fossen profile

def _with_current(f0):
    """
    Relative-velocity version of a thesis right-hand side (non-zero current only).

    Every dynamic term of (5.18)-(5.20) sees ``nu_r = nu - nu_c``; ``nu_dot = nu_r_dot +
    [r v_c, -r u_c, 0]``; the kinematics use the absolute ``u, v``.
    """
    def f(u, v, r, psi, T, dr, c, vx, vy):
        cp = math.cos(psi)
        sp = math.sin(psi)
        uc = vx * cp + vy * sp
        vc = -vx * sp + vy * cp
        a1, a2, a3, _, _, _ = f0(u - uc, v - vc, r, psi, T, dr, c)
        return a1 + r * vc, a2 - r * uc, a3, u * cp - v * sp, u * sp + v * cp, r
    f.__doc__ = f'{f0.__name__} evaluated at nu_r, plus the turning body-frame current.'
    return f


_deriv_seed_current = _with_current(_deriv_seed)
_deriv_coupled_current = _with_current(_deriv_coupled)


def _current_pair(current: Any) -> tuple:
    from auv_dynamics_sim.fossen import _check_current
    return _check_current(current)


def _derivatives_other(x, tau, params, current) -> np.ndarray:
    """:func:`derivatives` for the fossen profile or a given ``current``."""
    if params.profile == 'fossen':
        from auv_dynamics_sim import fossen
        return fossen.derivatives(x, tau, params, current)
    vx, vy = _current_pair(current)
    if not (vx or vy):
        return derivatives(x, tau, params)          # (0, 0): today's path, bit-identical
    c = params._coef
    u, v, r, _, _, psi = _as_floats(x, 6, 'x')
    thrust, rudder = _saturate(tau, c)
    f = _deriv_seed_current if c[22] else _deriv_coupled_current
    return np.array(f(u, v, r, psi, thrust, rudder, c, vx, vy))


def _rk4_other(x, tau, dt, params, substeps, current) -> np.ndarray:
    """
    :func:`rk4_step` for the fossen profile or a given ``current``.

    The stage arithmetic is :func:`rk4_step`'s, in its order, with the relative-velocity
    right-hand side.
    """
    if params.profile == 'fossen':
        from auv_dynamics_sim import fossen
        return fossen.rk4_step(x, tau, dt, params, substeps, current)
    vx, vy = _current_pair(current)
    if not (vx or vy):
        return rk4_step(x, tau, dt, params, substeps)   # (0, 0): today's path
    if not dt > 0.0:
        raise ValueError(f'rk4_step: dt: expected > 0 s, found {dt!r}')
    if substeps < 1:
        raise ValueError(f'rk4_step: substeps: expected an integer >= 1, found {substeps!r}')
    c = params._coef
    u, v, r, X, Y, psi = _as_floats(x, 6, 'x')
    T, dr = _saturate(tau, c)
    f = _deriv_seed_current if c[22] else _deriv_coupled_current
    h = dt / substeps
    for _ in range(substeps):
        a1, a2, a3, a4, a5, a6 = f(u, v, r, psi, T, dr, c, vx, vy)
        k1u, k1v, k1r, k1x, k1y, k1p = h * a1, h * a2, h * a3, h * a4, h * a5, h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k1u / 2, v + k1v / 2, r + k1r / 2, psi + k1p / 2,
                                   T, dr, c, vx, vy)
        k2u, k2v, k2r, k2x, k2y, k2p = h * a1, h * a2, h * a3, h * a4, h * a5, h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k2u / 2, v + k2v / 2, r + k2r / 2, psi + k2p / 2,
                                   T, dr, c, vx, vy)
        k3u, k3v, k3r, k3x, k3y, k3p = h * a1, h * a2, h * a3, h * a4, h * a5, h * a6
        a1, a2, a3, a4, a5, a6 = f(u + k3u, v + k3v, r + k3r, psi + k3p, T, dr, c, vx, vy)
        u = u + k1u / 6 + k2u / 3 + k3u / 3 + h * a1 / 6
        v = v + k1v / 6 + k2v / 3 + k3v / 3 + h * a2 / 6
        r = r + k1r / 6 + k2r / 3 + k3r / 3 + h * a3 / 6
        X = X + k1x / 6 + k2x / 3 + k3x / 3 + h * a4 / 6
        Y = Y + k1y / 6 + k2y / 3 + k3y / 3 + h * a5 / 6
        psi = psi + k1p / 6 + k2p / 3 + k3p / 3 + h * a6 / 6
    return np.array((u, v, r, X, Y, psi))


def full_state(x6: Sequence[float], params) -> np.ndarray:
    """
    Return the full state (``params.n_states``) of a vehicle given its first six entries.

    Parameters
    ----------
    x6 : array_like, shape (6,)
        ``[u, v, r, X, Y, psi]`` (e.g. a scenario's initial state).
    params : RemusParams or FossenParams
        The vehicle model (:func:`load_params`).

    Returns
    -------
    numpy.ndarray, shape (n_states,)
        A float copy for the thesis profiles; for fossen the actuator states of a steady
        straight run at ``u`` appended (:func:`auv_dynamics_sim.fossen.full_state`).

    """
    if params.n_states == 6:
        xs = np.array(x6, dtype=float).reshape(-1)
        if xs.shape != (6,):
            raise ValueError(f'full_state: x: expected 6 numbers, found shape {xs.shape}')
        return xs
    from auv_dynamics_sim import fossen
    return fossen.full_state(x6, params)
