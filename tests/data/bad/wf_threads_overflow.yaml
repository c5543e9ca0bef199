# Bad workflow for the CLI tests: solve threads of 2^32 (cut to 0 = all cores by a 32-bit int): exit 2.
scene: ../small_2d.yaml
stages:
  solve: {threads: 4294967296}
