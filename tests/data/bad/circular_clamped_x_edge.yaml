# A clamped edge of a rectangle (x_max) on a circular pane, whose one edge is its rim.
name: circular_clamped_x_edge
geometry:
  dimension: 3d
  shape: circular
  diameter: 20 mm
  symmetry: quarter
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: edge, type: clamped, edges: [x_max]}
impactor: {shape: sphere, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
  min_elements_through_ply: 2
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
  rubber: {E: 5 MPa, nu: 0.45, density: 1200 kg/m3}
