# An annular rubber strip that reaches past a circular pane's rim (9 mm + 2 mm > 10 mm).
name: circular_strip_past_rim
geometry:
  dimension: 3d
  shape: circular
  diameter: 20 mm
  symmetry: quarter
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: pad, type: rubber_strip, positions: [9 mm], strip_width: 4 mm, strip_thickness: 1 mm, material: rubber}
impactor: {shape: sphere, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
  min_elements_through_ply: 2
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
  rubber: {E: 5 MPa, nu: 0.45, density: 1200 kg/m3}
