# Bad workflow for the CLI tests: a sweep key path's list index of 2^64: exit 2 with file, line and key path.
scene: ../small_2d.yaml
sweep:
  parameters:
    geometry.plies[18446744073709551616].thickness: [2 mm, 3 mm]
