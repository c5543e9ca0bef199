# Bad workflow for the CLI tests: an override's list index with 20 digits (stoul threw out_of_range:
# exit 1 "internal failure: stoul"): exit 2 with file, line and key path.
scene: ../small_2d.yaml
overrides:
  geometry.plies[99999999999999999999].thickness: 2 mm
