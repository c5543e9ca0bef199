# Bad input for the CLI tests: a material name (a key) with a Latin-1 byte: exit 2 naming the key
name: small_2d
geometry:
  dimension: 2d
  span: 40 mm
  plies:
    - {name: outer, material: glass, thickness: 3 mm}
    - {name: interlayer, material: pvb, thickness: 0.76 mm}
    - {name: inner, material: glass, thickness: 3 mm}
  supports:
    - {name: line, type: simple, positions: [18 mm]}
impactor: {shape: cylinder, radius: 2 mm, material: steel, gap: 0.1 mm, velocity: 10 m/s}
mesh:
  element_size: 1.5 mm
  impact_zone: {radius: 3 mm, element_size: 0.25 mm}
  min_elements_through_ply: 3
  fracture:
    - {plies: [outer, inner], radius: 3 mm}
  checks: {downgrade: [cohesive_zone]}
materials:
  glass:
    E: 70 GPa
    nu: 0.22
    density: 2500 kg/m3
    fracture: {tensile_strength: 45 MPa, fracture_energy_I: 8 J/m2}
  pvb:
    model: viscoelastic
    density: 1100 kg/m3
    bulk_modulus: 2 GPa
    long_term_shear_modulus: 0.69 MPa
    prony: [{shear_modulus: 999.31 MPa, decay_rate: 12.6 1/s}]
  stéel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}
solver:
  # Elastic: the fracture zones are meshed (and checked) but solve as continuum, which keeps this
  # fixture fast and its results comparable across changes of the fracture model.
  fracture: false
