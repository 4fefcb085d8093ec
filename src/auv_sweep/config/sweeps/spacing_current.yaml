# At which spacing does the formation hold its slots in a current?  Scenario 1 (thesis 6.2)
# on the fossen plant (Fossen's REMUS 100 with the plant defaults: its LQ design, the
# improved law, ILOS guidance; README "A REMUS 100 in a current") with the tracking spacing
# W against a constant ocean current across the target's track (the target heads 60 deg;
# the water moves toward 150 deg, its port side): 5 x 4 grid = 20 runs of 150 s.
#   make sweep ARGS='spacing_current --out runs/sweeps/spacing_current --workers 2'
#
# Perfect links and a noiseless sonar: nothing is random, so one seed (the scenario's).
# The figures are the target-frame errors over the steady window (last 20 % after the
# switch): the lead's along error (vs -L) and cross-track offset, each wing's along and
# cross error from its slot.
base: scenario1
description: scenario 1 on the fossen plant, tracking spacing W x current speed across the track
set:
  vehicle.profile: fossen          # with its plant defaults (controller, guidance)
  current.direction_deg: 150.0     # deg, map frame: across the target's 60 deg track, to port
grid:
  formation.W: [6.0, 8.0, 10.0, 12.0, 15.0]
  current.speed: [0.0, 0.1, 0.2, 0.3]    # m/s
conditions: conditions/formation.yaml
metrics:
  - target_frame.lead.along_error_steady_m
  - target_frame.lead.cross_offset_max_steady_m
  - target_frame.vehicles.1.along_error_max_steady_m
  - target_frame.vehicles.1.cross_error_max_steady_m
  - target_frame.vehicles.2.along_error_max_steady_m
  - target_frame.vehicles.2.cross_error_max_steady_m
  - formation.spacing_error_max_after_switch_m
