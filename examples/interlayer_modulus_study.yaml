# How the interlayer's stiffness changes the impact: its Young's modulus from 1 MPa to 1 GPa.
#
# What it shows: laminate_interlayer_stiff.yaml (4.76 / 1.52 / 4.76 mm glass / interlayer / glass,
# the 2 g ball at 39.6 m/s) with a neo-Hookean interlayer of E = 1, 10, 100, 300 MPa and 1 GPa
# (PVB at impact rates is ~1 GPa at first and relaxes; an ionoplast ~300 MPa), the same mesh for
# every case (only a material changes: the mesh is made once and reused). The study asks whether a
# stiffer interlayer reduces the laminate's deformation at little expense of the energy it absorbs
# (the published finding). 30 us of impact: the back face's deflection is the early, local
# response, not the plate's bending over milliseconds. What fdem finds: docs/verification.md, P3.
#
# Run:   build/bin/fdem run examples/interlayer_modulus_study.yaml --out out/interlayer_study
#        (5 cases of 2-5 minutes each on 2 cores; --jobs 2 runs two at once on 1 core each)
# Look:  out/interlayer_study/comparison.md: one row per modulus (peak force, contact duration,
#        energy absorbed, back-face deflection, crack length per ply, fragments, cone angle,
#        wall time) and a plot of each against E; each case's report under <case>/report/.
name: interlayer modulus study
description: The interlayer's Young's modulus from 1 MPa to 1 GPa under the small-missile impact.
scene: laminate_interlayer_stiff.yaml
overrides:
  # 30 us keeps the study to minutes. The cases run to 1 ms on demand (the plate's bending, the
  # ball's exit): set solver.end_time: 1 ms and output_interval: 20 us, about 50 minutes a case
  # on 2 cores; docs/verification.md, P3, has them at a 0.3 mm impact zone (8-10 minutes each).
  solver.end_time: 30 us
  solver.output_interval: 3 us
sweep:
  # The joint penalties are factors of the interlayer's E. At E = 1 MPa a factor of 50 leaves the
  # interface's and the interlayer's joints so soft that their elastic range would store more
  # than half of their fracture energy, which the model refuses; 200 keeps them stiff.
  combine: zip
  parameters:
    materials.ionoplast.E: ["1 MPa", "10 MPa", "100 MPa", "300 MPa", "1 GPa"]
    # The bulk modulus held at PVB's 2 GPa, nu = 1/2 - E / (6 K): real interlayers are stiff in
    # volume whatever their shear stiffness. At nu = 0.45 throughout, the 1 MPa interlayer's
    # K = 3.3 MPa let the glass crush it until an element inverted at 20.7 us (docs/theory.md,
    # "Triangle internal forces"; linear triangles lock somewhat near nu = 1/2, so the softest
    # cases are resolved a little stiff).
    materials.ionoplast.nu: [0.4999167, 0.4991667, 0.4916667, 0.475, 0.4166667]
    interfaces[0].bond.penalty_factor: [200, 50, 50, 50, 50]
    materials.ionoplast.fracture.penalty_factor: [200, 50, 50, 50, 50]
