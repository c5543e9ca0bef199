# A workflow whose override names a material the scene does not have (a typo): exit 2.
scene: ../small_2d.yaml
overrides:
  materials.glas.E: 60 GPa
