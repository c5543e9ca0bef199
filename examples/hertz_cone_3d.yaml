# A Hertzian cone crack under a steel ball on a thick glass block, 3D (issue 16's cone check).
#
# What it shows: hertz_sphere_3d.yaml's steel ball (R = 5 mm) striking a glass block at 10 m/s,
# now with the glass fracturing on demand within 2 mm of the impact axis. Hertz's point contact
# leaves a radial tension (1 - 2 nu) p0 / 3 on the surface at the contact's edge; a ring crack
# starts there once it reaches the strength and runs down and outward as a cone, whose angle to
# the surface is about 22 deg in glass (half-angle 68 deg). `fdem post` classifies the crack
# triangles and fits the cone's meridian: report.json `cone` (`found`, `angle_deg` against
# `reference_angle_deg` 22). 10 m/s, not a slow press, keeps the run short: the contact time is
# 29 us, so the first 6 us, in which the cone starts and grows, are a quasi-static loading
# (the ball's speed is 2e-3 of glass's Rayleigh speed).
#
# Resolution, honestly: glass's cohesive zone (0.28 mm for 45 MPa and 8 J/m2) is about the
# 0.2 mm elements, and the crack can only run along the tetrahedra's facets, whose tilts scatter
# by tens of degrees; the contact radius when the cone starts is far below one element. The
# angle measured here is the mesh's as much as the physics' (docs/verification.md, "3D Hertzian
# cone", has it at three mesh sizes: 0.3, 0.2 and 0.15 mm). The strength is the reference glass's, not tuned.
# Mohr-Coulomb cohesion 400 MPa with internal friction 0.5 (compressive strength 1.3 GPa), as
# laminate_2d_ball.yaml: with the default cohesion f_t the glass crushes in shear under the
# contact before any cone (tests/verification/test_cone.cpp, 2D).
#
# Run:   ./run.sh examples/hertz_cone_3d.yaml   (mesh, solve, report; a few minutes on 2 cores)
# Look:  out/hertz_cone_3d/report/report.md (the cone's angle and the crack classes), the
#        section picture through the axis; results/cracks.vtu in ParaView.
name: hertz_cone_3d
description: Steel ball at 10 m/s on a fracturing glass block, the cone crack against 22 deg

geometry:
  dimension: 3d
  span: 16 mm
  width: 16 mm
  symmetry: quarter
  plies:
    - {name: block, material: glass, thickness: 8 mm}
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
  element_size: 2 mm
  impact_zone: {shape: around_point, radius: 2 mm, element_size: 0.2 mm, transition: 4 mm}
  min_elements_through_ply: 2
  fracture:
    - {plies: [block], radius: 2 mm}
  checks:
    downgrade: [cohesive_zone]  # 0.2 mm against a 0.28 mm cohesive zone: see above
    min_angle_warning: 10 deg
    min_angle_error: 2 deg
    aspect_ratio_warning: 8

materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture:
      tensile_strength: 45 MPa
      shear_strength: 400 MPa
      internal_friction: 0.5
      fracture_energy_I: 8 J/m2
      fracture_energy_II: 40 J/m2
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}

solver:
  end_time: 6 us
  output_interval: 1 us
  time_step_safety: 0.9
  contact: {penalty_factor: 3, friction: 0}
