# REMUS 100 vehicle parameters, read by auv_dynamics_sim.model.load_params().
# Sources (thesis seed/000_45cb9c291edd422b.txt): Table 2.1 (basic characteristics),
# Table 2.4 (hydrodynamic coefficients, from Prestero), Appendix A.1 auvDynamics.m (every
# constant it defines, listed in its order), chapter 4 eqs (7.29)-(7.30) (actuator limits).
# Every value is SI as printed; the unit and the source are in the comment.  Write every
# number with a decimal point and a signed exponent (2.99e+02, not 2.99e02): YAML 1.1 reads
# "2.99e02" as a string, and load_params() rejects it.
# Only the horizontal-plane (surge/sway/yaw) coefficients enter the model (eqs 5.18-5.23);
# the Myring, fin-geometry, hull, heave, roll and pitch entries are kept for completeness.

# --- model selection -----------------------------------------------------------------------
profile: seed            # seed: auvProc.m arithmetic (sway / (m - Y_vdot), yaw / (I_zz - N_rdot))
                         # coupled: full 3x3 mass matrix of eqs (5.18)-(5.20)
fins: code               # code: Y_deltar = rho*c_Lalpha*S_fin, N_deltar = Y_deltar*x_fin
                         #       (auvDynamics.m; reproduces the gain of section 4.8)
                         # table: Y_uudr, N_uudr of Table 2.4

# --- Table 2.1, Basic REMUS Vehicle Characteristics -------------------------------------------
W: 2.99e+02              # N, weight (Table 2.1; auvDynamics.m W, defined twice)
B: 3.06e+02              # N, buoyancy (Table 2.1; auvDynamics.m B)
L: 1.33                  # m, vehicle total length (Table 2.1; auvDynamics.m L)
D: 1.91e-01              # m, diameter (Table 2.1; = auvDynamics.m d)
U_max: 2.88              # m/s, max speed (Table 2.1)
Z_max: 1.00e+02          # m, max depth (Table 2.1)

# --- auvDynamics.m: Myring parameters for STD REMUS ------------------------------------------
a: 1.91e-01              # m, nose length (auvDynamics.m)
a_offset: 1.65e-02       # m, nose offset (auvDynamics.m)
b: 6.54e-01              # m, midbody length (auvDynamics.m)
c: 5.41e-01              # m, tail length (auvDynamics.m)
c_offset: 3.68e-02       # m, tail offset (auvDynamics.m)
n: 2.0                   # 1, Myring exponential coefficient (auvDynamics.m)
theta_tail: 4.36e-01     # rad, included tail angle (auvDynamics.m)
d: 1.91e-01              # m, max hull diameter (auvDynamics.m)
L_f: 8.28e-01            # m, vehicle forward length (auvDynamics.m)

# --- auvDynamics.m: REMUS fin parameters -----------------------------------------------------
S_fin: 6.65e-03          # m^2, fin planform area (auvDynamics.m)
b_fin: 8.57e-02          # m, fin span (auvDynamics.m)
x_finpost: -6.38e-01     # m, fin moment arm wrt vehicle origin at CB (auvDynamics.m; x_fin)
delta_max: 1.36e+01      # deg, maximum fin angle (auvDynamics.m; unused, rudder_sat = 15 is)
a_fin: 5.14              # m as printed, max fin height above centerline (auvDynamics.m;
                         # Prestero has 5.14e-02 m: the printed exponent is likely lost)
c_mean: 7.47e-02         # m, mean chord length (auvDynamics.m)
t_fin: 6.54e-01          # 1, fin taper ratio (auvDynamics.m)
c_df: 5.58e-01           # 1, fin crossflow drag coefficient (auvDynamics.m)
AR_e: 2.21               # 1, effective aspect ratio (auvDynamics.m)
a_bar: 9.00e-01          # 1, lift slope parameter (auvDynamics.m)
c_Lalpha: 3.12           # 1/rad, fin lift slope (auvDynamics.m; defined as c_lalpha, used as
                         # c_Lalpha in Y_deltar)

# --- auvDynamics.m: center, moments, weights -------------------------------------------------
x_cb: -6.11e-01          # m, center of buoyancy wrt origin at nose (auvDynamics.m)
y_cb: 0.0                # m, center of buoyancy (auvDynamics.m)
z_cb: 0.0                # m, center of buoyancy (auvDynamics.m)
x_cg: 0.0                # m, center of gravity wrt origin at nose (auvDynamics.m)
y_cg: 0.0                # m, center of gravity (auvDynamics.m)
z_cg: 1.96e-02           # m, center of gravity (auvDynamics.m; the model assumes 0, eq 5.16)
I_xx: 1.77e-01           # kg*m^2, moment of inertia wrt origin at CB (auvDynamics.m)
I_yy: 3.45               # kg*m^2, moment of inertia wrt origin at CB (auvDynamics.m)
I_zz: 3.45               # kg*m^2, moment of inertia wrt origin at CB (auvDynamics.m; eq 5.20)

# --- auvDynamics.m: hull parameters for STD REMUS --------------------------------------------
rho: 1.03e+03            # kg/m^3, seawater density (auvDynamics.m)
A_f: 2.85e-02            # m^2, hull frontal area (auvDynamics.m)
A_p: 2.26e-01            # m^2, hull projected area, xz plane (auvDynamics.m)
S_w: 7.09e-01            # m^2, hull wetted surface area (auvDynamics.m)
delta: 3.15e-02          # m^3, estimated hull volume (auvDynamics.m; not the rudder angle)
B_est: 3.17e+02          # N, estimated hull buoyancy (auvDynamics.m)
x_cb_est: 5.54e-03       # m, estimated longitudinal center of buoyancy (auvDynamics.m)

# --- auvDynamics.m: additional hull parameters -----------------------------------------------
c_d: 3.00e-01            # 1, REMUS axial drag coefficient (auvDynamics.m)
c_dc: 1.10               # 1, cylinder crossflow drag coefficient (auvDynamics.m)
c_ydBeta: 1.20           # 1, Hoerner body lift coefficient (auvDynamics.m)
x_cp: -3.21e-01          # m, center of pressure (auvDynamics.m prints "n/a")
alpha: 3.59e-02          # 1, ellipsoid added mass coefficient (auvDynamics.m)

# --- auvDynamics.m: hull points and coordinates ----------------------------------------------
x_t: -7.21e-01           # m, aft end of tail section (auvDynamics.m)
x_t1: -2.18e-01          # m, forward end of tail section (auvDynamics.m)
x_f: -6.85e-01           # m, aft end of fin section (auvDynamics.m)
x_f2: -6.11e-01          # m, forward end of fin section (auvDynamics.m)
x_b: 4.37e-01            # m, aft end of bow section (auvDynamics.m)
x_b2: 6.10e-01           # m, forward end of bow section (auvDynamics.m)

# --- Table 2.4 / auvDynamics.m: surge coefficients (eqs 5.13, 5.18) --------------------------
X_uu: -1.62              # kg/m, cross-flow (axial) drag X_u|u| (Table 2.4; auvDynamics.m)
X_udot: -9.30e-01        # kg, added mass (Table 2.4; auvDynamics.m)
X_wq: -3.55e+01          # kg/rad, added mass cross-term (auvDynamics.m; vertical plane)
X_qq: -1.93              # kg*m/rad, added mass cross-term (auvDynamics.m; vertical plane)
X_vr: 3.55e+01           # kg/rad, added mass cross-term (Table 2.4; auvDynamics.m)
X_rr: -1.93              # kg*m/rad, added mass cross-term (Table 2.4; auvDynamics.m)
X_prop: 3.86             # N, propeller thrust (auvDynamics.m; unused, thrust is an input)

# --- Table 2.4 / auvDynamics.m: sway coefficients (eqs 5.14, 5.19) ---------------------------
Y_vv: -1.31e+02          # kg/m, cross-flow drag Y_v|v| (Table 2.4; auvDynamics.m)
Y_rr: 6.32e-01           # kg*m/rad^2, cross-flow drag Y_r|r| (Table 2.4; auvDynamics.m)
Y_uv: -2.86e+01          # kg/m, body lift force and fin lift (Table 2.4; auvDynamics.m)
Y_vdot: -3.55e+01        # kg, added mass (Table 2.4; auvDynamics.m)
Y_rdot: 1.93             # kg*m/rad, added mass (Table 2.4; auvDynamics.m)
Y_ur: 5.22               # kg/rad, added mass cross-term and fin lift (Table 2.4; auvDynamics.m)
Y_wp: 3.55e+01           # kg/rad, added mass cross-term (auvDynamics.m; roll)
Y_pq: 1.93               # kg*m/rad, added mass cross-term (auvDynamics.m; roll/pitch)
Y_uudr: 9.64             # kg/(m*rad), fin lift force (Table 2.4; auvDynamics.m; fins: table)

# --- auvDynamics.m: heave coefficients (vertical plane, unused) ------------------------------
Z_ww: -1.31e+02          # kg/m, cross-flow drag (auvDynamics.m)
Z_qq: -6.32e-01          # kg*m/rad^2, cross-flow drag (auvDynamics.m)
Z_uw: -2.86e+01          # kg/m, body lift force and fin lift (auvDynamics.m)
Z_wdot: -3.55e+01        # kg, added mass (auvDynamics.m)
Z_qdot: -1.93            # kg*m/rad, added mass (auvDynamics.m)
Z_uq: -5.22              # kg/rad, added mass cross-term and fin lift (auvDynamics.m)
Z_vp: -3.55e+01          # kg/rad, added mass cross-term (auvDynamics.m)
Z_rp: 1.93               # kg/rad, added mass cross-term (auvDynamics.m)
Z_uuds: -9.64            # kg/(m*rad), fin lift force (auvDynamics.m)

# --- auvDynamics.m: roll coefficients (unused) -----------------------------------------------
K_pp: -1.30e-03          # kg*m^2/rad^2, rolling resistance (auvDynamics.m)
K_pdot: -1.41e-02        # kg*m^2/rad, added mass (auvDynamics.m)
K_prop: -5.43e-01        # N*m, propeller torque (auvDynamics.m)

# --- auvDynamics.m: pitch coefficients (vertical plane, unused) ------------------------------
M_ww: 3.18               # kg, cross-flow drag (auvDynamics.m)
M_qq: -9.40              # kg*m^2/rad^2, cross-flow drag (auvDynamics.m)
M_uw: 2.40e+01           # kg, body and fin lift and Munk moment (auvDynamics.m)
M_wdot: -1.93            # kg*m, added mass (auvDynamics.m)
M_qdot: -4.88            # kg*m^2/rad, added mass (auvDynamics.m)
M_uq: -2.00              # kg*m/rad, added mass cross-term and fin lift (auvDynamics.m)
M_vp: -1.93              # kg*m/rad, added mass cross-term (auvDynamics.m)
M_rp: 4.86               # kg*m^2/rad^2, added mass cross-term (auvDynamics.m)
M_uuds: -6.15            # kg/rad, fin lift moment (auvDynamics.m)

# --- Table 2.4 / auvDynamics.m: yaw coefficients (eqs 5.15, 5.20) ----------------------------
N_vv: -3.18              # kg, cross-flow drag N_v|v| (Table 2.4; auvDynamics.m)
N_rr: -9.40              # kg*m^2/rad^2, cross-flow drag N_r|r| (Table 2.4; auvDynamics.m)
N_uv: -2.40e+01          # kg, body and fin lift and Munk moment (Table 2.4; auvDynamics.m)
N_vdot: 1.93             # kg*m, added mass (Table 2.4; auvDynamics.m)
N_rdot: -4.88            # kg*m^2/rad, added mass (Table 2.4; auvDynamics.m)
N_ur: -2.00              # kg*m/rad, added mass cross-term and fin lift (Table 2.4; auvDynamics.m)
N_wp: -1.93              # kg*m/rad, added mass cross-term (auvDynamics.m; roll)
N_pq: -4.86              # kg*m^2/rad^2, added mass cross-term (auvDynamics.m; roll/pitch)
N_uudr: -6.15            # kg/rad, fin lift moment (Table 2.4; auvDynamics.m; used if fins: table)

# --- auvDynamics.m / chapter 4: environment and actuator limits ------------------------------
g: 9.81                  # m/s^2, gravity (auvDynamics.m g; mass m = W/g = 30.479 kg)
thrust_max: 19.845       # N, propeller thrust limit (eq 7.29; auvControl.m clamp); min is 0 N
thrust_coeff: 7.938e-01  # N*s^2/m^2, c = thrust_max / v_max^2 = 19.845 / 5^2 (eq 7.29;
                         # auvControl.m trust_coeff; only in the disabled Uss feed-forward)
rudder_max_deg: 15.0     # deg, rudder limit (eq 7.30 = 0.2618 rad; auvDynamics.m rudder_sat)
