# YAML anchors and aliases, a 3D plate with half symmetry off, a quarter model's keys.
name: anchors
geometry:
  dimension: 3d
  span: &s 50 mm
  width: *s
  symmetry: quarter
  plies:
    - &ply {name: top, material: &m glass, thickness: 3 mm}
    - {name: bottom, material: *m, thickness: 3 mm}
impactor: {shape: sphere, radius: 5 mm, material: steel, gap: 0.1 mm, velocity: 5 m/s}
mesh: {element_size: 5 mm, impact_zone: {radius: 8 mm, element_size: 1 mm}}
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {model: rigid, density: 7850 kg/m3}
solver: {end_time: 10 us, output_interval: 1 us, threads: 1}
