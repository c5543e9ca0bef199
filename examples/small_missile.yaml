# The ASTM E1996 small missile on laminated glass, at the resolution of laminate_2d_ball.yaml.
#
# What it shows: a 2 g steel ball (R = 3.97 mm; in plane strain a cylinder of 0.39 kg per metre
# of depth) at 39.6 m/s, mid-span on 4.76 / 1.52 / 4.76 mm glass / PVB / glass simply supported
# 90 mm apart; 0.15 mm Delaunay mesh at the impact, every ply fracturing within 5 mm, 20 us.
# Measured (docs/verification.md): the outer ply crushes under the ball and opens a fan of median
# cracks and two cone flanks; the inner ply cracks in bending; the interface and the PVB hold.
#
# Run:   build/bin/fdem run examples/small_missile.yaml --out out/small_missile   (~2-4 min)
# Look:  out/small_missile/base/report/report.md and its pictures (cracks_impact_zone.png: the
#        crack classes under the ball); report.json for the numbers.
name: small missile
description: ASTM E1996 small missile (2 g steel ball, 39.6 m/s) on 4.76/1.52/4.76 mm glass/PVB/glass.
scene: laminate_2d_ball.yaml
