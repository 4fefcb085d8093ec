# How much packet loss and modem latency can the formation take?  Scenario 1 (thesis 6.2)
# over lossy, late acoustic links: 4 x 4 grid x 3 seeds = 48 runs of 120 s.
#   make sweep ARGS='loss_latency --out runs/sweeps/loss_latency'
base: scenario1
description: scenario 1, acoustic packet loss x modem latency
set:
  time.duration: 120.0
  acomms.enabled: true          # the channel model (perfect links without it)
seeds: [1, 2, 3]                # seed the loss draws (and a noisy sonar)
grid:
  acomms.loss_prob: [0.0, 0.1, 0.3, 0.5]
  acomms.modem_latency: [0.0, 1.0, 2.0, 4.0]
conditions: conditions/formation.yaml
metrics:
  - formation.spacing_error_max_after_switch_m
  - target_frame.vehicles.1.settling_time_s
