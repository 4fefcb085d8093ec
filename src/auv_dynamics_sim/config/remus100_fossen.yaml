# REMUS 100, horizontal-plane (surge, sway, yaw) reduction of Fossen's model, read by
# auv_dynamics_sim.model.load_params(profile='fossen') -> auv_dynamics_sim.fossen.load_fossen()
# (8 states [u, v, r, X, Y, psi, delta_r, n]).
# Sources:
#   PVS = PythonVehicleSimulator src/python_vehicle_simulator/vehicles/remus100.py (class
#         remus100, commit c717e07, 2025-05-13; "l." = line in that file) and lib/gnc.py;
#   MSS = MSS CRAFT/AUV/models/remus100.m (commit 736a3d1, 2026-07-24) and LIBRARY/modeling;
#   Allen, Vorus, Prestero (2000), OCEANS 2000 (drag, wake, propeller);
#   Prestero (2001), MIT MS thesis (fin area);
#   Fossen (2021), Handbook of Marine Craft Hydrodynamics and Motion Control, 2nd ed.
# Every value is SI unless the key says otherwise (_deg, _rpm); the unit and the source are in
# the comment.  Write every number with a decimal point and a signed exponent (6.65e-03,
# 1.0e+03; not 1e-3 or 6.65e03): YAML 1.1 (PyYAML) reads those as strings and load_fossen()
# rejects them.
# Derived (not in this file): m = 4/3 pi rho a b^2 = 31.03 kg, I_z = m (a^2+b^2)/5, Lamb's k1,
# k2, k', M = M_RB + M_A, S = 0.7 L diam, C_D0 = Cd_axial pi b^2 / S, x_r = -a, A_r.

profile: fossen          # the model this file is for (auv_dynamics_sim.fossen.FossenParams)

# --- environment and hull geometry -------------------------------------------------------
rho: 1026.0              # kg/m^3, sea water density (PVS l.83; MSS remus100.m l.98)
L: 1.6                   # m, vehicle length (PVS l.110; MSS L_auv l.131)
diam: 0.19               # m, hull diameter (PVS l.111; MSS D_auv l.132)
spheroid_scale: 1.0      # 1, spheroid semi-axes a = s*L/2, b = s*diam/2 (PVS l.139-140: 1.0,
                         # m = 31.03 kg; MSS l.134-135: 1.0096, m = 31.9 kg)
x_g: 0.0                 # m, CG ahead of the CO (PVS r_bg[0] l.141; MSS r_bG(1) l.137);
                         # z_g = 0.02 m of PVS does not enter the horizontal plane
MA26: 0.0                # kg*m, sway-yaw added mass -Y_rdot = -N_vdot (0: spheroid about its
                         # centre, PVS MA diagonal l.178, MSS imlay61.m)

# --- hull resistance and damping -----------------------------------------------------------
Cd_axial: 0.42           # 1, axial drag coefficient on the frontal area pi b^2 (Allen et al.
                         # 2000; PVS Cd l.147; MSS l.143)
S_ratio: 0.7             # 1, planform area S = 0.7 L diam (PVS l.138; MSS l.133)
e_oswald: 0.7            # 1, Oswald efficiency (PVS gnc.forceLiftDrag l.307); used only by
                         # surge_drag: pvs for reverse flow (alpha = pi)
surge_drag: smooth       # smooth: X = -1/2 rho S C_D0 U_r u_r (continuous, symmetric)
                         # pvs:    PVS forceLiftDrag exactly (-1/2 rho S C_D0 U_r^2 for u_r >= 0,
                         #         its alpha = pi branch, 35x the drag, for u_r < 0)
T_surge: 20.0            # s, linear damping time constant D11 = M11/T (PVS l.203; MSS T1)
T_sway: 20.0             # s, D22 = M22/T (PVS l.204; MSS T2)
T_yaw: 1.0               # s, D66 = M66/T (PVS l.208; MSS T6)
damping_decay: 3.0       # s/m, D11 and D22 scaled by exp(-3 U_r) (PVS l.349-350; MSS scales
                         # D11 only, with the typo U_g = sqrt(u^1 + v^2), remus100.m l.215)
Cd_2D: 1.1977288343558283  # 1, 2-D cross-flow drag coefficient = Hoerner(B = T = diam) at
                         # B/2T = 0.5 (PVS gnc.crossFlowDrag l.216 / gnc.Hoerner; MSS uses a
                         # DNV-RP-C205 cylinder curve since 2025-06, PR #75)
n_strips: 20             # 1, strips of the cross-flow integral, dx = L/20, 21 points
                         # (PVS gnc.crossFlowDrag l.213-228)
ca_horizontal: false     # true: keep the horizontal added-mass Coriolis terms incl. the Munk
                         # moment (false: PVS l.331-334 and MSS l.206-207 set them to zero)

# --- rudder (tail fins) -----------------------------------------------------------------------
S_fin: 6.65e-03          # m^2, planform area of one fin (PVS S_fin l.190; Prestero 2001)
n_rudder_fins: 2         # 1, rudder area A_r = 2 S_fin (PVS l.194; torpedo.py: 2 rudder fins)
CL_delta_r: 0.5          # 1/rad, rudder lift coefficient (PVS l.193; MSS l.182)
rudder_max_deg: 15.0     # deg, rudder limit (PVS deltaMax_r l.125; MSS delta_max = 20 l.109;
                         # thesis eq 7.30 = 15)
T_delta: 0.1             # s, rudder servo time constant (PVS l.128)
rudder_rate_max_deg: .inf  # deg/s, rudder rate limit (.inf = none, as PVS and MSS)

# --- propeller (Allen et al. 2000; PVS l.283-319; MSS l.146-177) ---------------------------
D_prop: 0.14             # m, propeller diameter, 5.5 in (PVS l.285)
t_prop: 0.1              # 1, thrust deduction number (PVS l.286)
wake_factor: 0.944       # 1, 1 - w: V_a = 0.944 U (PVS l.288; Allen et al. 2000)
Ja_max: 0.6632           # 1, advance number at 2.5 m/s, 1525 rpm (PVS l.291)
KT_0: 0.4566             # 1, K_T(J = 0), Wageningen B-series, 3 blades, BAR 0.718 (PVS l.296)
KT_max: 0.1798           # 1, K_T(Ja_max) (PVS l.299)
KQ_0: 7.00e-02           # 1, K_Q(J = 0) (PVS l.297; torque, reported only: no roll here)
KQ_max: 3.12e-02         # 1, K_Q(Ja_max) (PVS l.300)
n_max_rpm: 1525.0        # rpm, max propeller speed (PVS nMax l.127; MSS n_max l.110)
n_min_rpm: 0.0           # rpm, min commanded propeller speed (no reverse: thesis thrust >= 0)
T_n: 1.0                 # s, shaft speed time constant (PVS l.129 since 2025-01-15; 0.1
                         # before, PVS issue #17)
thrust_inversion: advance  # thrust command -> rpm: advance (invert at the current advance
                         # speed, delivers the commanded thrust) | bollard (invert K_T(0))
advance_speed: relative  # V_a from the relative speed U_r (PVS PR #23) | ground (PVS c717e07,
                         # MSS: ground speed U)
U_max: 2.5               # m/s, rated speed, the planners' speed limit (PVS remus100.py and MSS
                         # remus100.m docstrings: "max speed 2.5 m/s at 1525 rpm"; this model's
                         # top speed at 1525 rpm is 2.554 m/s)
