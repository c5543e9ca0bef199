name: inline sweep
scene:
  name: inline
  geometry: {dimension: 2d, span: 20 mm, plies: [{name: g, material: glass, thickness: 2 mm}]}
  impactor: {shape: cylinder, radius: 2 mm, material: glass, gap: 0.1 mm, velocity: 5 m/s}
  mesh: {element_size: 1 mm}
  materials: {glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}}
overrides:
  geometry.plies[0].thickness: 3 mm
  solver.end_time: 2 us
sweep:
  combine: zip
  parameters:
    impactor.velocity: {values: [1 m/s, 2 m/s]}
    materials.glass.E: {from: 60 GPa, to: 80 GPa, steps: 2}
stages:
  stop_after: mesh
  post: {histogram_bins: 10}
