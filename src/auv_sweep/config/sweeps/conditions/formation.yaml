# Mission conditions for the tracking scenarios (auv_evaluate RUN --conditions FILE; the
# sweeps record each case's verdicts).  Format: README "Mission evaluation".
conditions:
  - name: lead on track
    # the lead on the target's track over the steady window (last 20 % after the switch)
    metric: target_frame.lead.cross_offset_max_steady_m
    op: '<'
    value: 1.0
  - name: lead cross-track after switch+30
    series: lead_cross_offset_m
    after: switch+30
    op: abs<
    value: 1.0
    fraction: 0.95
  - name: wings in their slots after switch+40
    series: slot_error_m
    vehicles: wings
    after: switch+40
    op: '<'
    value: 1.0
    fraction: 0.95
  - name: no vehicle down
    series: alive
    op: '=='
    value: true
  - name: wings tracking within 3 s of the switch
    series: mode
    vehicles: wings
    reach: track
    by: switch+3
  - name: formation within 8 m of its shape after the switch
    series: spacing_error_m
    after: switch
    op: '<'
    value: 8.0
  - name: no two vehicles closer than 3 m
    series: min_separation_m
    op: '>='
    value: 3.0
