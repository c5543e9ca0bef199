# Pre-inserted (intrinsic) joints asked for in a 3D scene: the tetrahedra's facets open on demand
# only (refused by key).
name: intrinsic_joints_3d
geometry:
  dimension: 3d
  span: 20 mm
  width: 20 mm
  symmetry: quarter
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: ring, type: simple, positions: [8 mm]}
impactor: {shape: sphere, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
  min_elements_through_ply: 2
materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
solver:
  fracture_insertion: intrinsic
