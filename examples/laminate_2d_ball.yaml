# Laminated glass struck by a small steel missile, 2D plane-strain cross-section.
#
# What it shows: a 4.76 / 1.52 / 4.76 mm glass / PVB / glass laminate, simply supported 90 mm
# apart, hit at mid-span by the ASTM E1996 small missile (2 g steel ball, R = 3.97 mm) at
# 39.6 m/s. In plane strain the ball is a cylinder of the same radius (0.39 kg per metre of depth).
# The mesh is refined to 0.09 mm within 10 mm of the impact (a third of glass's cohesive-zone
# length l_cz = E G / f_t^2 = 0.28 mm) and every ply may fracture there.
#
# The solver runs it elastically for now (solver.fracture: false below; the fracture zones are
# meshed and tagged, and the joint elements exist): about 27k steps of 1.5 ns to 40 us, about 70 s
# on 2 cores.
#
# Run:   ./run.sh examples/laminate_2d_ball.yaml
#        (or: build/bin/fdem mesh THIS --out out/ball/mesh &&
#             build/bin/fdem solve THIS --mesh out/ball/mesh/mesh.msh --out out/ball/results)
# Look:  out/.../mesh_preview.vtu in ParaView, colour by `ply`, `fracture_zone` or `quality`;
#        mesh_report.json lists the checks, element counts, the stable time step and joint count.
#        out/.../results/frames.pvd: colour by `max_principal_stress` (tension under the ball's
#        contact edge in the outer ply, flexural tension at the back of the inner ply);
#        impactor.csv: the contact force pulse (about 1.3 to 13.6 us) and the rebound.
name: laminate_2d_ball
description: ASTM E1996 small missile (2 g steel ball, 39.6 m/s) on 4.76/1.52/4.76 mm glass/PVB/glass

geometry:
  dimension: 2d
  formulation: plane_strain
  span: 100 mm
  plies:
    - {name: outer, material: glass, thickness: 4.76 mm}
    - {name: interlayer, material: pvb, thickness: 1.52 mm}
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
  impact_zone: {radius: 10 mm, element_size: 0.09 mm, transition: 25 mm}
  min_elements_through_ply: 4
  fracture:
    - {plies: [outer, interlayer, inner], radius: 10 mm}

materials:
  glass:
    model: neo_hookean
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture:
      tensile_strength: 45 MPa
      shear_strength: 45 MPa
      internal_friction: 0.5
      fracture_energy_I: 8 J/m2
      fracture_energy_II: 40 J/m2
      penalty_factor: 50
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
      penalty_factor: 50
  steel:
    model: neo_hookean
    E: 210 GPa
    nu: 0.3
    density: 7850 kg/m3

interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}

solver:
  end_time: 40 us
  output_interval: 2 us
  contact: {penalty_factor: 10, friction: 0.1}
  # The joint elements exist (solver.fracture) and pass their verification (V8, the patch test
  # across joints), but cracking under this impact still creates energy in the ledger within
  # about 20 us of contact (see docs/verification.md): until that is fixed, this example solves the
  # fracture zones as continuum. Set `fracture: true` to see the cracks start.
  fracture: false
