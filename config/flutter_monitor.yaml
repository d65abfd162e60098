# flutter_monitor default panel: the paper's main model (Kazancı and Mecitoğlu 2016, CITATION.cff; Tables 3-8).
#
# An eight-layer [0/90]4 cross-ply square panel, a = b = 0.3 m, t/a = 0.01,
# all edges simply supported, flow along x (leading edge at x = 0).
#
# Ply properties at 20 °C are the paper's (E1 = 62 GPa, E2 = 24.8 GPa,
# G12 = 17.38 GPa, nu12 = 0.23, rho = 2000 kg/m³). The paper gives no values
# at its second table temperature T2 = 180 °C (Eq 12). The 180 °C values below
# come from fitting its Tables 5 and 7 (kappa_1 and lambda_cr against uniform
# temperature): E1 and E2 scale by 0.8565 at 180 °C, G12 by 0.7984.
# Above 180 °C (e.g. the paper's 300 °C) the properties are extrapolated
# linearly from this segment, and the monitor flags the extrapolation.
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
