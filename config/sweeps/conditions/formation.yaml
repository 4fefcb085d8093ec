# Mission conditions for the tracking scenarios (auv_evaluate, auv_sweep): is the formation
# where the thesis puts it?  Format: README "Mission evaluation".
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
  - name: wings tracking by 12 s
    series: mode
    vehicles: wings
    reach: track
    by: 12.0
