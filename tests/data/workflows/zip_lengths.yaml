# Zipped lists of unequal lengths: exit 2.
scene: ../small_2d.yaml
sweep:
  combine: zip
  parameters:
    impactor.velocity: [5 m/s, 10 m/s, 20 m/s]
    materials.steel.E: [200 GPa, 210 GPa]
