# A valid 3-case study of the impact speed on tests/data/small_2d.yaml (for `fdem check`).
name: tiny study
scene: ../small_2d.yaml
overrides:
  solver.end_time: 3 us
  solver.output_interval: 1 us
sweep:
  parameters:
    impactor.velocity: {from: 5 m/s, to: 15 m/s, steps: 3}
stages:
  stop_after: solve
