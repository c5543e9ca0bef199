# An elastic steel ball striking a thick glass block, 3D: Hertz contact of a sphere (V3 in 3D).
#
# What it shows: the contact of a steel ball (R = 5 mm, 4.11 g) on the reference glass
# (E = 70 GPa, nu = 0.22) at 10 m/s, fracture off, no damping. Hertz gives, with
# E* = 1 / ((1 - nu1^2)/E1 + (1 - nu2^2)/E2) = 55.8 GPa, the largest indentation 99 um, the peak
# force 5.19 kN, the contact time 2.94 delta_max / v = 29.1 us and the contact radius 0.70 mm at
# the peak (ctest's V3 compares with Hertz for the meshed ball's own mass, within 0.5 % of the
# sphere's). impactor.csv's force_z is a quarter of the ball's (quarter model, symmetry
# planes x = 0 and y = 0). VERIFICATION.md's V3 case is this one at 1 m/s (327 N, 46 us): its
# 0.28 mm contact radius needs about 0.1 mm elements (110 k tetrahedra, 94 k steps; see
# docs/verification.md), so the example strikes at 10 m/s, where the contact radius is 2.5 times
# larger, 2.8 times the 0.25 mm elements (the same ratio as 0.1 mm at 1 m/s), in one to two
# minutes on 2 cores.
#
# Run:   ./run.sh examples/hertz_sphere_3d.yaml   (mesh and solve; 3D has no report yet)
# Look:  out/hertz_sphere_3d/results/frames.pvd in ParaView (Clip, colour by
#        `max_principal_stress`: tension peaks in a ring just outside the contact, where Hertzian
#        cone cracks start); plot impactor.csv's force_z against time.
name: hertz_sphere_3d
description: Elastic steel ball on a glass block at 10 m/s, compared with Hertz contact of a sphere

geometry:
  dimension: 3d
  span: 24 mm
  width: 24 mm
  symmetry: quarter
  plies:
    - {name: block, material: glass, thickness: 12 mm}
  supports:
    - {name: base, type: clamped, edges: [bottom]}

impactor:
  shape: sphere
  radius: 5 mm
  material: steel
  impact_point: [0 mm, 0 mm]
  gap: 0.002 mm
  velocity: 10 m/s

mesh:
  # The zone reaches well past the 0.70 mm contact radius, so the pressure's whole footprint,
  # and the tension ring just outside it, are at the fine size.
  element_size: 2 mm
  impact_zone: {shape: around_point, radius: 2 mm, element_size: 0.25 mm, transition: 4 mm}
  min_elements_through_ply: 2

materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}

solver:
  end_time: 32 us
  output_interval: 1 us
  # The 3D contact bound on the meshed bodies' nodes (docs/theory.md "3D contact in the step") is
  # 1.3-1.4 x under the true limit here: 0.9 of it is stable. A penalty of 3 E keeps the
  # penalty's own overlap to about 1.5 % of the indentation (12 E takes 1.5 % off it, on a
  # 0.3 mm mesh, at twice the steps).
  time_step_safety: 0.9
  contact: {penalty_factor: 3, friction: 0}
