# Laminated glass struck by a small steel missile, 2D plane-strain cross-section.
#
# What it shows: a 4.76 / 1.52 / 4.76 mm glass / PVB / glass laminate, simply supported 90 mm
# apart, hit at mid-span by the ASTM E1996 small missile (2 g steel ball, R = 3.97 mm) at
# 39.6 m/s. In plane strain the ball is a cylinder of the same radius (0.39 kg per metre of depth).
# Every ply may fracture, anywhere, on demand (no `mesh.fracture`: the default): the mesh stays
# conforming, and a facet opens into a cohesive joint when its traction reaches the strength
# (cracking the glass, debonding the glass/PVB interface, tearing the PVB); broken faces touch
# through friction and contact (docs/theory.md, "On-demand fracture"). `mesh.fracture` zones
# would restrict it; `solver.fracture_insertion: intrinsic` puts a penalty joint on every edge of
# such zones instead (the joints' penalty_factor below is for that mode).
#
# Resolution: 0.15 mm in the impact zone, so the default runs in under a minute on 2 cores
# (23-31 s on 2 threads, docs/performance.md: 5.5k steps of 3.6 ns to 20 us, 25k triangles, 10k
# facets opened). That resolves glass's cohesive zone l_cz = E G / f_t^2 = 0.28 mm by under 2
# elements, so the cohesive_zone check is downgraded to a warning: the crack pattern still depends on the mesh. For a mesh-independent
# pattern set impact_zone.element_size to 0.09 mm (l_cz / 3) and its radius to 10 mm.
#
# Run:   ./run.sh examples/laminate_2d_ball.yaml   (mesh, solve and the `fdem post` report)
#        (or: build/bin/fdem mesh THIS --out out/ball/mesh &&
#             build/bin/fdem solve THIS --mesh out/ball/mesh/mesh.msh --out out/ball/results)
# Look:  out/.../mesh_preview.vtu in ParaView, colour by `ply`, `fracture_zone` or `quality`;
#        mesh_report.json lists the checks, element counts, the stable time step and joint count.
#        out/.../results/frames.pvd: colour by `fragment` or `damage` (and `max_principal_stress`);
#        cracks.pvd (lines per damaged or broken joint): colour by `kind`, `break_time`, `layer`;
#        run.json: `fracture.broken_by_ply`; energy.csv: fracture and friction energies;
#        impactor.csv: the contact force pulse and the rebound.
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
      penalty_factor: 50  # pre-inserted joints only (fracture_insertion: intrinsic)
      softening: munjiza
      # Rate-independent, as docs/verification.md's figures were made. For glass's crack speed
      # (~0.48 c_R instead of ~0.76 c_R; V9) add `viscous_opening_rate: 10 m/s` together with
      # fracture_insertion: intrinsic (rate-dependent cohesion, docs/theory.md; the step gets 9 %
      # shorter); on-demand joints do not take it yet.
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
  end_time: 20 us
  output_interval: 2 us
  # The automatic contact penalty (no penalty_factor: 0.22 x E here), whose bound matches the
  # elements': the step is 3.6 ns against 2.2 ns at 1 x E. On the Hertz example (0.127 x E) it
  # costs 1.3 % of the peak force and 7.7 % of the half-width (1 x E: 0.2 % and 1.2 %;
  # docs/theory.md, "Stable time step"): set penalty_factor for a contact resolved closer.
  contact: {friction: 0.1}
