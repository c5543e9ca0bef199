# A circular pane asked for in 2D: a 2D model is a section along a span.
name: circular_in_2d
geometry:
  dimension: 2d
  shape: circular
  diameter: 40 mm
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: line, type: simple, positions: [18 mm]}
impactor: {shape: cylinder, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
