# One case of the sweep is not a valid scene (a negative speed): exit 2 before anything runs.
scene: ../small_2d.yaml
sweep:
  parameters:
    impactor.velocity:
      [5 m/s, -5 m/s]
