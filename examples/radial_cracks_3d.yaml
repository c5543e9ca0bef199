# Radial cracks in a thin glass plate under a central impact, 3D: the count at four impact speeds.
#
# What it shows: a steel ball (R = 3.97 mm, 2 g, ASTM E1996's small missile) strikes the centre of
# a 3 mm monolithic glass plate (60 x 60 mm, simply supported along a 50 x 50 mm square, a
# quarter model) at 10, 20, 40 and 80 m/s. The plate bends under the ball; the back face's
# tension under the impact opens radial cracks that run out from the axis (a star), more of them
# the faster the ball, as expected of a star whose count grows with the impact energy. The glass
# fractures on demand within 6 mm of the axis, through the whole thickness. Each case's
# report.json has the count per glass ply, in the model and in the full pane
# (cracks.per_ply.plate.radial: model_count, full_pane_count; docs/output.md "3D report"), and
# the cone. What fdem finds: docs/verification.md, "3D radial cracks against the impact speed".
#
# Resolution and size, honestly: 0.6 mm elements near the impact (5 through the 3 mm thickness),
# far coarser than glass's 0.28 mm cohesive zone; cracks run along the tetrahedra's facets. 10 us
# of impact, the fracture zone 6 mm: at 40 and 80 m/s the whole zone shatters and the report's
# azimuth grouping joins its radial facets into one group (a count of 1: a shattered disc, not a
# star), and every crack stops at the zone's edge. A 12 mm zone at 0.5 mm to 25 us (66 k
# tetrahedra) costs over 30 minutes a case on 2 cores: set the zone's and the fracture's radius
# and solver.end_time for it.
#
# Run:   build/bin/fdem run examples/radial_cracks_3d.yaml --out out/radial_cracks_3d
#        (4 cases of 0.5 to 5 minutes each on 2 cores)
# Look:  out/radial_cracks_3d/comparison.md; each case's report/report.md ("Radial cracks") and
#        its top view of the plate.
name: radial cracks 3d
description: Radial cracks in a 3 mm glass plate under a 2 g steel ball at 10 to 80 m/s.
scene:
  name: radial_cracks_3d
  description: 2 g steel ball on the centre of a 3 mm glass plate, fracturing near the impact
  geometry:
    dimension: 3d
    span: 60 mm
    width: 60 mm
    symmetry: quarter
    plies:
      - {name: plate, material: glass, thickness: 3 mm}
    supports:
      - {name: ring, type: simple, positions: [25 mm, 25 mm]}
  impactor:
    shape: sphere
    radius: 3.97 mm
    material: steel
    impact_point: [0 mm, 0 mm]
    gap: 0.01 mm
    velocity: 20 m/s
  mesh:
    element_size: 3 mm
    impact_zone: {radius: 6 mm, element_size: 0.6 mm, transition: 10 mm}
    min_elements_through_ply: 2
    fracture:
      - {plies: [plate], radius: 6 mm}
    checks:
      downgrade: [cohesive_zone]  # 0.6 mm against a 0.28 mm cohesive zone: see above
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
    end_time: 10 us
    output_interval: 2 us
    contact: {friction: 0.1}
sweep:
  parameters:
    impactor.velocity: ["10 m/s", "20 m/s", "40 m/s", "80 m/s"]
