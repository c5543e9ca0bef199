# Bad workflow for the CLI tests: a scene file name with a Latin-1 byte: exit 2 at the scene key.
scene: "sméll_2d.yaml"
