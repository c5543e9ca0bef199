# An elastic steel cylinder striking a thick glass block, plane strain: Hertz line contact.
#
# What it shows: the contact of a steel cylinder (R = 5 mm, per metre of depth) on the reference
# glass (E = 70 GPa, nu = 0.22) at 2 m/s, fracture off, no damping. At the peak force F' per
# unit length Hertz gives the contact half-width a = sqrt(4 F' R / (pi E*)) and the peak
# pressure p0 = 2 F' / (pi a), E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) = 55.8 GPa; the
# impactor.csv force pulse is symmetric and the cylinder rebounds with nearly all its speed.
# Half model (symmetry at x = 0). `mesh.impact_zone.element_size` sets the resolution at the
# contact (a is about 0.15 mm at the peak force: 0.015 mm resolves it with 10 elements).
#
# Run:   build/bin/fdem mesh THIS --out out/hertz/mesh && build/bin/fdem solve THIS --mesh out/hertz/mesh/mesh.msh --out out/hertz/results
# Look:  out/hertz/results/frames.pvd in ParaView, colour by `max_principal_stress` (tension
#        peaks just outside the contact edge, where Hertzian cone cracks start); plot
#        impactor.csv's force_y against time.
name: hertz_cylinder_2d
description: Elastic steel cylinder on a glass block at 2 m/s, compared with Hertz line contact

geometry:
  dimension: 2d
  formulation: plane_strain
  span: 40 mm
  symmetry: half
  plies:
    - {name: block, material: glass, thickness: 12 mm}
  supports:
    - {name: base, type: clamped, edges: [bottom]}

impactor:
  shape: cylinder
  radius: 5 mm
  material: steel
  gap: 0.002 mm
  velocity: 2 m/s

mesh:
  element_size: 2 mm
  impact_zone: {shape: around_point, radius: 0.6 mm, element_size: 0.015 mm, transition: 4 mm}
  min_elements_through_ply: 4

materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}

solver:
  end_time: 22 us
  output_interval: 1 us
  contact: {penalty_factor: 20, friction: 0}
