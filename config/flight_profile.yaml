# Default flight profile for `make run` (flutter-monitor run): an ascent through
# Mach 1.5 to 5 with rising dynamic pressure and aerodynamic heating of the
# leading edge, that comes close to the flutter boundary of the default panel.
#
# The default panel (config/flutter_monitor.yaml) is a stiff 3 mm laminate, so its
# critical dynamic pressure q_cr lies in the MPa range (about 1 MPa at Mach 1.5,
# 4 MPa at Mach 5); the q values here are chosen to approach it, not to follow a
# real trajectory. Temperatures stay inside the material table (20-180 °C), so
# any WARN comes from the margin (or from Mach < 1.6 at the start).
#
# Values are interpolated linearly between waypoints and sampled at rate_hz, in
# wall time. Units: t_s [s], dynamic_pressure_pa [Pa], temperatures [°C].
flight_profile:
  rate_hz: 20.0
  points:
    - {t_s: 0.0, mach: 1.5, dynamic_pressure_pa: 5.0e+4,
       leading_edge_temperature_c: 20.0, trailing_edge_temperature_c: 20.0}
    - {t_s: 5.0, mach: 2.4, dynamic_pressure_pa: 4.0e+5,
       leading_edge_temperature_c: 45.0, trailing_edge_temperature_c: 30.0}
    - {t_s: 10.0, mach: 3.25, dynamic_pressure_pa: 1.1e+6,
       leading_edge_temperature_c: 80.0, trailing_edge_temperature_c: 50.0}
    - {t_s: 15.0, mach: 4.1, dynamic_pressure_pa: 2.1e+6,
       leading_edge_temperature_c: 125.0, trailing_edge_temperature_c: 75.0}
    - {t_s: 20.0, mach: 5.0, dynamic_pressure_pa: 3.2e+6,
       leading_edge_temperature_c: 180.0, trailing_edge_temperature_c: 110.0}
    - {t_s: 23.0, mach: 5.0, dynamic_pressure_pa: 3.45e+6,
       leading_edge_temperature_c: 180.0, trailing_edge_temperature_c: 110.0}
    - {t_s: 25.0, mach: 4.8, dynamic_pressure_pa: 2.9e+6,
       leading_edge_temperature_c: 175.0, trailing_edge_temperature_c: 110.0}
