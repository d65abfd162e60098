# Golden-bag configuration: the default panel of config/flutter_monitor.yaml (copied, so
# that the golden outputs do not move when the default changes), with a 0.5 s input
# timeout and /diagnostics period. Used by tests/data/make_golden_bag.py and tests/ros/test_bag.py.
flutter_monitor:
  ros__parameters:
    plate:
      length_m: 0.3          # a, along the flow; leading edge at x = 0
      width_m: 0.3           # b
      thickness_m: 0.003     # total laminate thickness, plies of equal thickness
      boundary: "SSSS"       # edges x=0, x=a, y=0, y=b; each S, C or F
      layup_deg: [0.0, 90.0, 0.0, 90.0, 0.0, 90.0, 0.0, 90.0]   # from z = -t/2 up
    material:
      temperatures_c: [20.0, 180.0]
      e1_pa: [62.0e9, 53.1e9]
      e2_pa: [24.8e9, 21.24e9]
      g12_pa: [17.38e9, 13.88e9]
      nu12: [0.23, 0.23]
      density_kg_m3: 2000.0
    mesh:
      nx: 10
      ny: 10
    monitor:
      margin_warn_threshold: 0.32
      input_timeout_s: 0.5
      max_update_rate_hz: 200.0
      diagnostics_period_s: 0.5
      leading_edge_temperature_type: "sensor_msgs/Temperature"
