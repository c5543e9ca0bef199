# A valid scene whose mesh fails a geometric check: the aspect-ratio error threshold is set
# below what any real mesh reaches, so `fdem mesh` must write nothing and exit 2.
name: failing_check
geometry:
  dimension: 2d
  span: 40 mm
  plies:
    - {name: glass, material: glass, thickness: 3 mm}
mesh:
  element_size: 1.5 mm
  checks: {aspect_ratio_warning: 1, aspect_ratio_error: 1}
materials:
  glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}
