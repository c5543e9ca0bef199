// The reference materials of VERIFICATION.md as a scene's `materials` section, shared by tests
// and benchmarks: glass G0 (fracturing), Flocker-Dharani PVB, steel, a soft rubber, and the
// glass/PVB bond (an `interfaces` section follows the materials).
#pragma once

namespace fdem::testing {

inline constexpr const char* kReferenceMaterials = R"(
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
    fracture: {tensile_strength: 25 MPa, fracture_energy_I: 5000 J/m2}
  steel: {E: 210 GPa, nu: 0.3, density: 7850 kg/m3}
  rubber: {E: 5 MPa, nu: 0.45, density: 1200 kg/m3}
interfaces:
  - between: [glass, pvb]
    bond: {tensile_strength: 8 MPa, fracture_energy_I: 600 J/m2, fracture_energy_II: 1000 J/m2}
)";

}  // namespace fdem::testing
