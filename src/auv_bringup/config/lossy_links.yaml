# Scenario 1 (thesis section 6.2) over lossy, late acoustic links (issue 5): 30 % packet loss
# and 2 s modem latency on every link, everything else as config/scenario1.yaml.
# Run: run_scenario lossy_links.  Add a vehicle loss with e.g.
#   failures: [{vehicle: 0, t: 60.0}]          # the lead stops at t = 60 s
name: lossy_links
description: scenario1 with 30 % loss and 2 s latency on the acoustic links
seed: 1                      # chosen; seeds the sonar and the link loss draws
time:
  dt: 0.05                   # s; 20 Hz control and integration step (chosen). The thesis gives no
                             # step; Table 4.1's Range - |X| = 0.15 m = 1.5 m/s * 0.1 s points to
                             # 0.1 s there, but at 10 Hz the rudder of the section 4.8 gain bangs
                             # between +-15 deg while a vehicle sprints (~100 limit-to-limit flips
                             # per vehicle per run); at 20 Hz there are 0-2 (README deviation 16)
  duration: 150.0            # s (chosen)
  substeps: 1                # RK4 substeps per step (auvProc.m: ii = 1)
vehicle:
  params_file: remus100.yaml # config/remus100.yaml (Table 2.1, Table 2.4, auvDynamics.m)
  profile: seed              # seed: auvProc.m arithmetic | coupled: full mass matrix (eqs 5.18-5.20)
  fins: code                 # code: Y_deltar = rho*c_Lalpha*S_fin | table: Table 2.4 Y_uudr, N_uudr
controller:
  law: seed                  # seed: auvControl.m | improved: drag feed-forward + signed along-track term
  gain_policy: printed       # the K printed in section 4.8, "used for further simulation of this
                             # thesis work" (K_printed below) | fixed: linearise once at the
                             # first step (ii == 1) | scheduled: re-linearise every 10 deg / 0.25 m/s
  K_printed: [[24.7417, 0.0, 0.0, 6.3298, 7.7417, 0.0],     # section 4.8
              [0.0, 9.6012, 0.0, 0.0, 0.0, -3.0132]]
  Q_diag: [0.0, 0.0, 0.0, 500.0, 500.0, 1500.0]   # section 4.8
  R_diag: [5.0, 500.0]                            # section 4.8
  range_gain: 5.0            # auvControl.m range_gain
formation:
  n_vehicles: 3              # thesis: three vehicles (chapter 5); any n >= 1 works
  L: 15.0                    # m, lead-to-target distance (section 4.7)
  W: 10.0                    # m, spacing between tracking vehicles (chosen; Fig 5.2)
  search:                    # Fig 5.1: triangle, common heading and speed
    type: triangle
    along: 10.0              # m behind the vehicle ahead (chosen)
    cross: 10.0              # m to either side (chosen)
  track:                     # Fig 5.2: line abreast at +-W, perpendicular to the target heading
    type: line_abreast
  search_heading_deg: 90.0   # section 6.2
  search_speed: 2.0          # m/s (chosen: faster than the target so the group closes in)
  lead_start: [0.0, 0.0]     # m, lead position at t = 0; the others start in their search slots
  initial_speed: 0.1         # m/s; vehicles start slow, as the run that printed K (section 4.8)
  lookahead: 10.0            # m; guidance look-ahead along the formation heading (eq 6.12 reading)
target:
  x0: 0.0                    # m (chosen: in front of the lead)
  y0: 50.0                   # m
  heading_deg: 60.0          # section 6.2
  speed: 1.5                 # m/s (chosen; the speed of Table 4.1: its 0.15 m Range offset = 1.5 m/s * 0.1 s)
  mode: constant
sonar:
  detection_radius: 45.0     # m (chosen; detection about 7 s into the run)
  range_noise_std: 0.0       # m
  bearing_noise_std_deg: 0.0
  p_detect: 1.0
  ping_interval: 1           # steps between pings
acomms:                      # auv_acomms.channel, applied to what each planner hears
  enabled: true
  sound_speed: 1500.0        # m/s: propagation delay = range / sound_speed
  modem_latency: 2.0         # s, added to the propagation delay (chosen: issue 5)
  max_range: .inf            # m (unlimited; the formation spans ~20 m)
  loss_prob: 0.3             # packet loss probability (chosen: issue 5)
  loss_range_exponent: 0.0   # 0: loss independent of range
  min_interval: 0.0          # s between one sender's messages (0: every step; a WHOI
                             # Micro-Modem rate-0 frame, 32 B at 80 bit/s, takes 3.2 s)
  max_bytes: 0               # 0: no size limit (a message is 30 B, 50 B with a target estimate)
peers:                       # lost and late vehicles (formation_planner.planner)
  stale_timeout: 3.0         # s: > 2.1 s, the age of every message on these links
  lost_timeout: 6.0          # s: lost after ~39 consecutive losses at 10 Hz (p = 0.3^39)
  slot_policy: nearest       # survivors keep their side when the formation re-forms
