# A valid  notèing and exit 2.
name: failing_check
geometry:
  dimension: 2d
  span: 60888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888888 km
  plies:
    - {name: glass, material: glass, thickness: 8 mm}
mesh:
  element_size: 1.5 mm
  checks: {aspect_ratio_warning: 1, aspect_ratio_error: 2}
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
