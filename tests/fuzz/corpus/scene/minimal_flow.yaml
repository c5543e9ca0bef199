name: minimal
geometry: {dimension: 2d, span: 20 mm, plies: [{name: g, material: glass, thickness: 2 mm}]}
mesh: {element_size: 1 mm}
materials: {glass: {E: 70 GPa, nu: 0.22, density: 2500 kg/m3}}
