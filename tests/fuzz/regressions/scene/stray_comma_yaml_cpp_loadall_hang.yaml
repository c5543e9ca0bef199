#:
, 10 m/s, 20 m/s]
~    materials.st    impactor.velocity: [5 m/s, 10 m/s, 20 m/s]
~    materials.steel.E: [200 GPa, 210 GPa]
