# A rigid impactor in a 3D scene: the tetrahedra's step has no rigid bodies yet (refused by key).
name: rigid_impactor_3d
geometry:
  dimension: 3d
  span: 20 mm
  width: 20 mm
  symmetry: quarter
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: ring, type: simple, positions: [8 mm]}
impactor: {shape: sphere, radius: 2 mm, material: steel, rigid: true, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
  min_elements_through_ply: 2
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
