# Quick start: one laminated-glass impact, meshed, solved and reported by one command.
#
# What it shows: the small-missile impact of laminate_2d_ball.yaml (a 2 g steel ball at 39.6 m/s
# on 4.76 / 1.52 / 4.76 mm glass / PVB / glass, 2D plane strain) at a coarse resolution, so that
# the whole chain runs in about 10 s on 2 cores: 0.3 mm elements at the impact, 12 us of
# impact. The outer ply cracks under the ball; the report names the crack length per ply, the
# cone, the fragments and the energy absorbed. The crack pattern at 0.3 mm is coarse (the glass's
# cohesive zone is 0.28 mm): for the real pattern run laminate_2d_ball.yaml (0.15 mm) or
# small_missile.yaml.
#
# Run:   ./run.sh                     (this file; prints where the report is)
#        or: build/bin/fdem run examples/quickstart.yaml --out out/quickstart
# Look:  out/quickstart/base/report/report.md (with its pictures), report.json;
#        out/quickstart/base/results/frames.pvd and cracks.pvd in ParaView;
#        out/quickstart/manifest.json: what ran, with which inputs, how long.
#        Run it again: every stage is skipped (its inputs did not change).
name: quickstart
description: The small-missile impact on laminated glass at a coarse resolution, end to end.
scene: laminate_2d_ball.yaml
overrides:
  mesh.impact_zone: {radius: 6 mm, element_size: 0.3 mm, transition: 15 mm}
  solver.end_time: 12 us
  # With solver.fracture_insertion: intrinsic the 0.3 mm joints need twice the glass's joint
  # penalty: with 50 the elastic range of their shear law (cohesion 400 MPa) would store more than
  # half of G_II, which the model refuses. On demand (the default) the penalty is not used.
  materials.glass.fracture.penalty_factor: 100
