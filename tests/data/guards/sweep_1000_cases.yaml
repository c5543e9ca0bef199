# Guard case: a 1000-case sweep of a long run passes validation, and `fdem check` warns what all
# of it would cost (issue 15, defect 9; tests/examples/guard_reliability.cmake).
name: sweep of 1000 cases
scene: ../small_2d.yaml
overrides:
  solver.end_time: 200 us
sweep:
  combine: product
  parameters:
    impactor.velocity: ["10 m/s", "11 m/s", "12 m/s", "13 m/s", "14 m/s", "15 m/s", "16 m/s", "17 m/s", "18 m/s", "19 m/s"]
    impactor.radius: ["2 mm", "2.1 mm", "2.2 mm", "2.3 mm", "2.4 mm", "2.5 mm", "2.6 mm", "2.7 mm", "2.8 mm", "2.9 mm"]
    impactor.gap: ["0.1 mm", "0.11 mm", "0.12 mm", "0.13 mm", "0.14 mm", "0.15 mm", "0.16 mm", "0.17 mm", "0.18 mm", "0.19 mm"]
