# A quarter of a square laminated-glass plate under a steel ball, 3D tetrahedra.
#
# What it shows: the same 4.76 / 1.52 / 4.76 mm glass / PVB / glass laminate and 2 g steel ball
# as laminate_2d_ball.yaml, on a 60 x 60 mm plate simply supported along a 50 x 50 mm square,
# modelled as a quarter (symmetry planes x = 0 and y = 0). The mesh is graded from 0.3 mm within
# 3 mm of the impact to 3 mm far away; the outer ply may fracture within 3 mm of the impact.
#
# Run:   build/bin/fdem mesh examples/laminate_3d_plate.yaml --out out/plate
# Look:  out/plate/mesh_preview.vtu in ParaView (Clip or Slice, colour by `ply` or `quality`).
name: laminate_3d_plate
description: Quarter-symmetric 3D laminate plate with a refined impact zone

geometry:
  dimension: 3d
  span: 60 mm
  width: 60 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 4.76 mm}
    - {name: interlayer, material: pvb, thickness: 1.52 mm}
    - {name: inner, material: glass, thickness: 4.76 mm}
  supports:
    - {name: ring, type: simple, positions: [25 mm, 25 mm]}

impactor:
  shape: sphere
  radius: 3.97 mm
  material: steel
  impact_point: [0 mm, 0 mm]
  gap: 0.05 mm
  velocity: 39.6 m/s

mesh:
  element_size: 3 mm
  impact_zone: {radius: 3 mm, element_size: 0.3 mm, transition: 12 mm}
  min_elements_through_ply: 2
  fracture:
    - {plies: [outer], radius: 3 mm}
  checks:
    # A 0.3 mm mesh cannot resolve glass's 0.28 mm cohesive zone: this preview mesh says so
    # (a warning in mesh_report.json) rather than hiding it.
    min_angle_warning: 10 deg
    min_angle_error: 2 deg
    aspect_ratio_warning: 8

materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}
  pvb:
    model: viscoelastic
    density: 1100 kg/m3
    bulk_modulus: 2 GPa
    long_term_shear_modulus: 0.69 MPa
    prony:
      - {shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}
  steel:
    E: 210 GPa
    nu: 0.3
    density: 7850 kg/m3
interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}
