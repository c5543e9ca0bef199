# Mass scaling asked for in a 2D scene: it scales tetrahedra (3D only), refused by key rather than
# ignored.
name: mass_scaling_2d
geometry:
  dimension: 2d
  span: 20 mm
  plies:
    - {name: glass, material: glass, thickness: 4 mm}
  supports:
    - {name: line, type: simple, positions: [8 mm]}
impactor: {shape: cylinder, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 2 mm
materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
solver:
  mass_scaling: {element_step: 20 ns}
