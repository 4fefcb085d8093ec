# Table 4.1 of the thesis (section 4.7): five Q/R weightings of the LQ tracker, one
# vehicle tracking a target on a straight line.  Used by
# auv_lq_controller.table41 (python -m auv_lq_controller.table41 prints the table) and
# src/auv_lq_controller/test/test_table4_1.py (which also holds a literal copy of the
# thesis's numbers and checks this file against it).
# Numbers the thesis leaves open are chosen here and marked "chosen".
name: table4_1
time:
  dt: 0.1                  # s (auvProc.m step; Table 4.1's Range - |X| = 0.15 m = 1.5 m/s * dt)
  duration: 200.0          # s (chosen; the thesis's figures run to about 150-200 s)
  substeps: 1              # RK4 substeps (auvProc.m: ii = 1)
steady_fraction: 0.2       # steady-state value = mean over the last 20 % of the run (chosen)
L: 15.0                    # m, target-to-vehicle tracking distance (section 4.7)
target:
  x0: 15.0                 # m: the vehicle starts on its first reference point (L = 15 m
                           # behind the target): "the initial vehicle heading error and
                           # position error was kept to a minimum" (section 4.7)
  y0: 0.0                  # m
  heading_deg: 0.0         # deg, "a heading of zero degrees, or in the positive x direction"
  speed: 1.5               # m/s (chosen; consistent with the 0.15 m per 0.1 s step above)
vehicle:
  x0: [0.1, 0.0, 0.0, 0.0, 0.0, 0.0]   # [u m/s, v, r, X m, Y m, psi rad]: "initially much
                                       # less [speed] than the target" (chosen: 0.1 m/s, the
                                       # speed at which the gain of section 4.8 reproduces)
controller:
  law: seed                # auvControl.m law
  gain_policy: fixed       # gain computed at the first step (ii == 1)
  range_gain: 5.0          # N/m (auvControl.m)
# Reference every step (eqs 8.1-8.3): the point L behind the target on the line of sight
# from the vehicle to the target, psi_ref = LOS angle, u_ref = target speed, v = r = 0.
trials:                    # Q = diag(Q_diag), R = diag(R_diag); thesis: the table's results
  - trial: 1
    Q_diag: [1.0, 1.0, 1.0, 1.0, 1.0, 1.0]
    R_diag: [1.0, 1.0]
    thesis: {X: -0.4973, Y: -0.6533e-3, range: 0.6471, heading: 0.3653e-3}
  - trial: 2
    Q_diag: [10.0, 0.0, 10.0, 1.0, 1.0, 10.0]
    R_diag: [1.0, 1.0]
    thesis: {X: -0.4951, Y: 0.0026e-3, range: 0.6449, heading: -0.0013e-3}
  - trial: 3
    Q_diag: [0.0, 0.0, 0.0, 25.0, 25.0, 100.0]
    R_diag: [1.0, 10.0]
    thesis: {X: -0.2963, Y: 0.0032e-3, range: 0.4463, heading: -0.0045e-3}
  - trial: 4
    Q_diag: [0.0, 0.0, 0.0, 500.0, 500.0, 1000.0]
    R_diag: [10.0, 500.0]
    thesis: {X: -0.2346, Y: 0.0310e-3, range: 0.3846, heading: 0.5519e-3}
  - trial: 5                # selected for the rest of the thesis (section 4.8)
    Q_diag: [0.0, 0.0, 0.0, 500.0, 500.0, 1500.0]
    R_diag: [5.0, 500.0]
    thesis: {X: -0.1718, Y: -0.7194e-3, range: 0.3218, heading: 0.3206e-3}
