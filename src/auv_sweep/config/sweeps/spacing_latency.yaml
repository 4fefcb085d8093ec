# At which spacing does the formation hold its slots?  Scenario 1 (thesis 6.2) with the
# tracking spacing W against the acoustic modem latency, over lossy links (30 % loss, so the
# seeds differ): 5 x 4 grid x 3 seeds = 60 runs of 120 s.
#   make sweep ARGS='spacing_latency --out runs/sweeps/spacing_latency'
#
# It stood in for the ocean current before the scenarios had one; spacing_current.yaml is
# the sweep against the current.
base: scenario1
description: scenario 1, tracking spacing W x modem latency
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
