# The laminate_2d_ball impact with a stiff, ionoplast-like interlayer instead of PVB.
#
# What it shows: the same 4.76 / 1.52 / 4.76 mm laminate, supports and 2 g steel ball at 39.6 m/s
# as examples/laminate_2d_ball.yaml, with an interlayer of E = 300 MPa (ionoplast, e.g. SentryGlas,
# at impact rates; neo-Hookean here, its relaxation is slow against 20 us) for the PVB's
# instantaneous 2.6 GPa relaxing to 2 MPa. Compare the two runs: the stiffer interlayer carries
# more of the bending, so the inner ply's flexural cracks and the interface's debonding differ.
# Same resolution and caveats as laminate_2d_ball (0.15 mm, cohesive_zone downgraded).
#
# Run:   ./run.sh examples/laminate_interlayer_stiff.yaml
# Look:  as laminate_2d_ball: frames.pvd by `fragment`, cracks.pvd by `kind`; run.json
#        fracture.broken_by_ply; energy.csv.
name: laminate_interlayer_stiff
description: ASTM E1996 small missile (2 g steel ball, 39.6 m/s) on 4.76/1.52/4.76 mm glass/ionoplast/glass

geometry:
  dimension: 2d
  formulation: plane_strain
  span: 100 mm
  plies:
    - {name: outer, material: glass, thickness: 4.76 mm}
    - {name: interlayer, material: ionoplast, thickness: 1.52 mm}
    - {name: inner, material: glass, thickness: 4.76 mm}
  supports:
    - {name: line, type: simple, positions: [45 mm]}

impactor:
  shape: cylinder
  radius: 3.97 mm
  material: steel
  impact_point: [0 mm]
  gap: 0.05 mm
  velocity: 39.6 m/s
  angle: 0 deg

mesh:
  element_size: 2 mm
  # Delaunay, not frontal: frontal meshes a uniform zone in near-equilateral rows whose edges at
  # 0° and ±60° the cracks follow, so a cone's angle would be the mesh's (fdem post warns).
  algorithm: delaunay
  impact_zone: {radius: 6 mm, element_size: 0.15 mm, transition: 20 mm}
  min_elements_through_ply: 4
  checks: {downgrade: [cohesive_zone]}  # 0.15 mm: see the resolution note above

materials:
  glass:
    model: neo_hookean
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture:
      tensile_strength: 45 MPa
      # Cohesion c of Mohr-Coulomb: with mu_i = 0.5 the compressive strength 2c cos(phi)/(1 - sin(phi))
      # is then 1.3 GPa, as glass's; with c = f_t (145 MPa) the glass under the ball crushes in
      # shear before any tension crack opens (tests/verification/test_cone.cpp).
      shear_strength: 400 MPa
      internal_friction: 0.5
      fracture_energy_I: 8 J/m2
      fracture_energy_II: 40 J/m2
      penalty_factor: 50
      softening: munjiza
  ionoplast:
    # Ionoplast interlayer at impact rates (E ~ 300 MPa); tensile strength and tearing energy of
    # the order reported for SentryGlas.
    model: neo_hookean
    E: 300 MPa
    nu: 0.45
    density: 950 kg/m3
    fracture:
      tensile_strength: 34.5 MPa
      fracture_energy_I: 20000 J/m2
      penalty_factor: 50
  steel:
    model: neo_hookean
    E: 210 GPa
    nu: 0.3
    density: 7850 kg/m3

interfaces:
  - between: [glass, ionoplast]
    # Ionoplast adheres more strongly to glass than PVB does.
    bond: {tensile_strength: 12 MPa, fracture_energy_I: 800 J/m2, fracture_energy_II: 1500 J/m2}

solver:
  end_time: 20 us
  output_interval: 2 us
  contact: {friction: 0.1}  # the automatic penalty, as laminate_2d_ball.yaml
