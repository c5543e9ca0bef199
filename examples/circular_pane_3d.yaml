# A round laminated pane struck at its centre by a steel ball, 3D tetrahedra, quarter model.
#
# What it shows: a circular pane (geometry.shape: circular), 60 mm across, of 3 / 1.52 / 3 mm
# glass / PVB / glass, resting on a ring of radius 27 mm under its bottom face (a simple support:
# the ring's nodes are held vertically), struck at its centre by the 2 g steel ball of the ASTM
# E1996 small missile (R = 3.97 mm) at 10 m/s. Modelled as a quarter (symmetry planes x = 0 and
# y = 0): the plies are stacked quarter discs, the support a quarter circle cut into the bottom
# face (docs/input.md "Geometry"). The glass has no fracture section: the run is elastic, so what
# is seen is the contact, the bending wave running out from the impact and the ring holding the
# pane; a fracture section on the glass (as in laminate_3d_ball.yaml) lets the plies crack.
# `supports` may instead clamp the rim (`{type: clamped, edges: [rim]}`) or set the pane on an
# annular rubber strip (`{type: rubber_strip, positions: [27 mm], strip_width: 4 mm, ...}`).
#
# Resolution: 0.5 mm within 3 mm of the impact, graded to 3 mm far away, 2 tetrahedra through
# each ply: 123 k tetrahedra, 2656 steps of 15 ns, 2 min on 2 cores at a load average of 5 (85 s
# of CPU). This mesh gives a contact of about 30 us peaking at 0.55 kN on the quarter (2.2 kN on
# the pane) at 17 us, the ball leaving at 6.1 m/s, the back face 36 um down at most, the ledger's
# balance within 1e-6.
#
# Run:   ./run.sh examples/circular_pane_3d.yaml   (mesh, solve, report into out/circular_pane_3d)
# Look:  out/.../mesh/mesh_preview.vtu in ParaView (colour by `ply`: the quarter discs);
#        out/.../results/frames.pvd (Warp By Vector on `displacement` x 200, colour by
#        `max_principal_stress`: the bending wave reaching the ring at r = 27 mm).
name: circular_pane_3d
description: 2 g steel ball at 10 m/s on the centre of a round 3/1.52/3 mm laminated pane on a ring support, quarter, 3D

geometry:
  dimension: 3d
  shape: circular
  diameter: 60 mm
  symmetry: quarter
  plies:
    - {name: outer, material: glass, thickness: 3 mm}
    - {name: interlayer, material: pvb, thickness: 1.52 mm}
    - {name: inner, material: glass, thickness: 3 mm}
  supports:
    - {name: ring, type: simple, positions: [27 mm]}

impactor:
  shape: sphere
  radius: 3.97 mm
  material: steel
  impact_point: [0 mm, 0 mm]
  gap: 0.05 mm
  velocity: 10 m/s

mesh:
  element_size: 3 mm
  impact_zone: {radius: 3 mm, element_size: 0.5 mm, transition: 12 mm}
  min_elements_through_ply: 2
  checks:
    min_angle_warning: 10 deg
    min_angle_error: 2 deg
    aspect_ratio_warning: 8

materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
  pvb:
    # Flocker & Dharani's PVB: G(t) = G_inf + (G0 - G_inf) exp(-beta t), G0 = 1 GPa.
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

solver:
  end_time: 40 us
  output_interval: 4 us
  contact: {friction: 0.1}
