# The ASTM E1996 small missile in 3D: a 2 g steel ball at 39.6 m/s on a quarter of a 60 x 60 mm
# laminated pane, 4.76 / 1.52 / 4.76 mm glass / PVB / glass, simply supported along a 50 x 50 mm
# square (symmetry planes x = 0 and y = 0), tetrahedra.
#
# What it shows: where laminate_2d_ball.yaml's plane-strain section has a 0.39 kg/m cylinder, this
# is the ball itself, so the cracks a façade engineer looks at first exist here: the radial cracks
# from the impact point, the rings around it and the Hertzian cone beneath it (the report counts
# and measures them per ply, docs/output.md "3D report"). Every ply may fracture, anywhere, on
# demand (no `mesh.fracture`: the default): a facet between two tetrahedra opens into a cohesive
# joint when its traction reaches the strength (glass cracking, glass/PVB debonding, PVB tearing;
# docs/theory.md "3D fracture"), the mesh's nodes are duplicated where the cracks separate it.
#
# Resolution: 0.5 mm within 3 mm of the impact, graded to 4 mm far away, 2 tetrahedra through the
# plies there (edge-smoothed tetrahedra are within 1 % in bending with 2 through, docs/theory.md
# "3D element"), so that 100 us take tens of minutes on 2 cores, not hours (docs/performance.md
# "3D step with fracture" has the measured runs). The glass's cohesive zone (0.28 mm) is not
# resolved at 0.5 mm (the mesh report says so): crack paths and counts are this mesh's, a mesh
# study (mesh.impact_zone.element_size) is the way to converge them.
#
# Run:   ./run.sh examples/laminate_3d_ball.yaml   (mesh, solve, report into out/laminate_3d_ball)
# Look:  out/.../results/frames.pvd in ParaView (Clip or Slice; colour by `fragment`, `damage`,
#        `max_principal_stress`); cracks.pvd (a triangle per opened facet: colour by `kind`,
#        `layer`, `break_time`); out/.../report/report.md with the crack pattern's pictures.
name: laminate_3d_ball
description: ASTM E1996 small missile (2 g steel ball, 39.6 m/s) on a quarter of a 4.76/1.52/4.76 mm laminated pane, 3D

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
  element_size: 4 mm
  impact_zone: {radius: 3 mm, element_size: 0.5 mm, transition: 15 mm}
  min_elements_through_ply: 2
  checks:
    downgrade: [cohesive_zone]  # 0.5 mm: see the resolution note above
    min_angle_warning: 10 deg
    min_angle_error: 2 deg
    aspect_ratio_warning: 8

materials:
  glass:
    model: neo_hookean
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture:
      tensile_strength: 45 MPa
      # Mohr-Coulomb cohesion and friction as laminate_2d_ball.yaml's (its compressive strength
      # 1.3 GPa, as glass's).
      shear_strength: 400 MPa
      internal_friction: 0.5
      fracture_energy_I: 8 J/m2
      fracture_energy_II: 40 J/m2
      softening: munjiza
  pvb:
    # Flocker & Dharani's PVB: G(t) = G_inf + (G0 - G_inf) exp(-beta t), G0 = 1 GPa.
    model: viscoelastic
    density: 1100 kg/m3
    bulk_modulus: 2 GPa
    long_term_shear_modulus: 0.69 MPa
    prony:
      - {shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}
    fracture:
      tensile_strength: 25 MPa
      fracture_energy_I: 5000 J/m2
  steel:
    model: neo_hookean
    E: 210 GPa
    nu: 0.3
    density: 7850 kg/m3

interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}

solver:
  end_time: 100 us
  output_interval: 10 us
  contact: {friction: 0.1}
  # Every tetrahedron may crack loose, so the stiffest lone one (a sliver near the impact) would
  # set the step at 3.5 ns; 17 ns gives the ~1500 stiffest of them 3e-4 of the plies' mass (up to
  # 3x their density) and the step 6.0 ns (docs/theory.md "Mass scaling"; the log and run.json
  # say what was added).
  mass_scaling: {element_step: 17 ns}
