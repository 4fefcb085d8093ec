# At which spacing does the formation hold its slots?  Scenario 1 (thesis 6.2) with the
# tracking spacing W against a disturbance: 5 x 4 grid x 3 seeds = 60 runs of 120 s.
#   make sweep ARGS='spacing_current --out runs/sweeps/spacing_current'
#
# The disturbance is meant to be the ocean current (scenario section `current: {speed,
# direction_deg}`, being added on another branch).  Until that exists the second axis is the
# acoustic modem latency, over lossy links (30 % loss, so the seeds differ).  Once
# `current.speed` exists, replace the `acomms.modem_latency` axis by
#     current.speed: [0.0, 0.1, 0.2, 0.3]      # m/s
# and add `current.direction_deg: 90.0` (or a third axis) under `set`.
base: scenario1
description: scenario 1, tracking spacing W x modem latency (stand-in for the current)
set:
  time.duration: 120.0
  acomms.enabled: true
  acomms.loss_prob: 0.3
seeds: [1, 2, 3]
grid:
  formation.W: [6.0, 8.0, 10.0, 12.0, 15.0]
  acomms.modem_latency: [0.0, 1.0, 2.0, 4.0]
conditions: conditions/formation.yaml
metrics:
  - formation.spacing_error_max_after_switch_m
  - target_frame.vehicles.1.settling_time_s
  - formation.spacing_error_max_steady_m
