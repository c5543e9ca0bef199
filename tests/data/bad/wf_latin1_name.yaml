# Bad workflow for the CLI tests: a study name with a Latin-1 byte (0xE9). fdem run left .fdem-run.lock
# and a case folder without a manifest; now exit 2 before anything is written.
name: "débonding"
scene: ../small_2d.yaml
sweep:
  parameters:
    impactor.velocity: [5 m/s, 10 m/s]
stages: {stop_after: mesh}
