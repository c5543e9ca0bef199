# The speed-against-error report (../shared/VERIFICATION.md, "Speed against error"): the
# verification cases at several mesh sizes, contact penalties and time-step safety factors, each
# case's error against its wall time.
#
# What it shows, one study each (DIR/<study>/ holds its cases, manifest and comparison):
#   hertz_mesh     Hertz line contact (V3) as the contact zone's mesh is halved: the contact
#                  half-width against Hertz (a^2 = 4 F' R / (pi E*), the closed form 2D has), and
#                  the peak force and contact time against the finest mesh (in 2D plane strain
#                  they depend on the body's size through a log term: no closed form).
#   hertz_penalty  the same contact with the penalty factor alpha from 1 to 1000 (expected:
#                  error ~ 1/alpha, dt ~ alpha^-1/2), against alpha = 1000 and against Hertz.
#   energy_dt      the ledger's balance error (V5, V5b) against solver.time_step_safety.
#   fracture_mesh  a coarse laminate impact (the quickstart's) as the impact zone is halved,
#                  on demand: fracture energy, crack length per glass ply, fragment count.
#   fracture_mesh_intrinsic  the same with the joints pre-inserted: the two modes' speed and
#                  error side by side.
#   fracture_mesh_p5  on demand at 0.18, 0.09 and 0.045 mm, the last two at 3 and 6 elements
#                  per glass cohesive zone (P5: within 10 % on halving).
# Run:   build/bin/fdem run examples/verification.yaml --out out/verification --jobs 2
#        (about 30 minutes on 2 cores), then copy out/verification/verification.{md,json} and
#        its PNGs to docs/verification/ (README.md, "Verification report").
# Look:  out/verification/verification.md: per study a table (value, reference, error, change,
#        dt, wall time per case) and plots of error against wall time and the swept parameter.
name: verification
description: Speed against error of the Hertz contact, the energy ledger and a fracture case.
studies:
  - name: hertz_mesh
    description: Hertz line contact, the contact zone's element size halved twice (alpha = 20).
    scene: hertz_cylinder_2d.yaml
    overrides:
      # The contact at the peak is averaged over every step of one frame interval (0.2 us):
      # many ringing periods of the penalty contact, 1 % of the ~20 us pulse.
      solver.output_interval: 0.2 us
      solver.end_time: 24 us
    stages: {post: {render: false}}
    sweep:
      parameters:
        mesh.impact_zone.element_size: ["0.08 mm", "0.04 mm", "0.02 mm"]
    errors:
      contact_half_width: {against: hertz_line_contact}
      contact_peak_force: {against: finest}
      contact_duration: {against: finest}
  - name: hertz_penalty
    description: Hertz line contact at 0.04 mm with the contact penalty factor alpha from the automatic 0.127 to 1000.
    scene: hertz_cylinder_2d.yaml
    overrides:
      mesh.impact_zone.element_size: 0.04 mm
      solver.output_interval: 0.2 us
      # A soft penalty lengthens the contact: alpha = 1 needs about 30 us.
      solver.end_time: 36 us
    stages: {post: {render: false}}
    sweep:
      parameters:
        # 0.127 is the factor the solver chooses when penalty_factor is left out (run.json's
        # contact.penalty_factor on this scene): the automatic choice's error, beside 1 to 1000.
        solver.contact.penalty_factor: [0.127, 1, 10, 100, 1000]
    errors:
      contact_peak_force: {against: finest, finest: largest}
      contact_duration: {against: finest, finest: largest}
      contact_half_width: {against: hertz_line_contact}
  - name: energy_dt
    description: The energy balance of the elastic Hertz contact (0.08 mm) against the time-step safety factor.
    scene: hertz_cylinder_2d.yaml
    overrides:
      mesh.impact_zone.element_size: 0.08 mm
      solver.output_interval: 0.5 us
    stages: {post: {render: false}}
    sweep:
      parameters:
        solver.time_step_safety: [0.9, 0.45, 0.225, 0.1125]
    errors:
      energy_balance_error: {against: value, value: 0}
      contact_peak_force: {against: finest}
  - name: fracture_mesh
    description: The quickstart's laminate impact (8 us), on demand, with the impact zone meshed at 0.8, 0.4 and 0.2 mm.
    scene: laminate_2d_ball.yaml
    overrides:
      mesh.impact_zone.radius: 6 mm
      mesh.impact_zone.transition: 15 mm
      solver.end_time: 8 us
      solver.output_interval: 1 us
      # Both modes crack the same zone, so that the two studies compare.
      mesh.fracture: [{plies: [outer, interlayer, inner], radius: 5 mm}]
    stages: {post: {render: false}}
    sweep:
      parameters:
        mesh.impact_zone.element_size: ["0.8 mm", "0.4 mm", "0.2 mm"]
    errors:
      fracture_energy: {against: finest}
      crack_length_outer: {against: finest}
      crack_length_inner: {against: finest}
      fracture_energy_outer: {against: finest}
      fracture_energy_inner: {against: finest}
      glass_fragments: {against: finest}
      peak_contact_force: {against: finest}
  - name: fracture_mesh_intrinsic
    description: The same, with every edge of the zone carrying a penalty joint from the start (fracture_insertion intrinsic).
    scene: laminate_2d_ball.yaml
    overrides:
      mesh.impact_zone.radius: 6 mm
      mesh.impact_zone.transition: 15 mm
      solver.end_time: 8 us
      solver.output_interval: 1 us
      mesh.fracture: [{plies: [outer, interlayer, inner], radius: 5 mm}]
      solver.fracture_insertion: intrinsic
      # Coarse joints need a stiffer joint penalty (the shear law's elastic range must store
      # less than half of G_II): 200 for all three sizes.
      materials.glass.fracture.penalty_factor: 200
    stages: {post: {render: false}}
    sweep:
      parameters:
        mesh.impact_zone.element_size: ["0.8 mm", "0.4 mm", "0.2 mm"]
    errors:
      fracture_energy: {against: finest}
      crack_length_outer: {against: finest}
      crack_length_inner: {against: finest}
      fracture_energy_outer: {against: finest}
      fracture_energy_inner: {against: finest}
      glass_fragments: {against: finest}
      peak_contact_force: {against: finest}
  - name: fracture_mesh_p5
    description: On demand at 0.18, 0.09 and 0.045 mm, the last two resolving glass's cohesive zone (0.28 mm) by 3 and 6 elements (P5).
    scene: laminate_2d_ball.yaml
    overrides:
      mesh.impact_zone.radius: 4 mm
      mesh.impact_zone.transition: 10 mm
      solver.end_time: 8 us
      solver.output_interval: 1 us
      mesh.fracture: [{plies: [outer, interlayer, inner], radius: 4 mm}]
    stages: {post: {render: false}}
    sweep:
      parameters:
        mesh.impact_zone.element_size: ["0.18 mm", "0.09 mm", "0.045 mm"]
    errors:
      fracture_energy: {against: finest}
      crack_length_outer: {against: finest}
      crack_length_inner: {against: finest}
      fracture_energy_outer: {against: finest}
      fracture_energy_inner: {against: finest}
      interlayer_tearing: {against: finest}
      interface_debonding: {against: finest}
      glass_fragments: {against: finest}
      peak_contact_force: {against: finest}
