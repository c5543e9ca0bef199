// Physical quantities in input files: "4.76 mm", "72 GPa", "2500 kg/m3", "8 J/m2", "2 us",
// parsed to SI with their dimension checked. Inside fdem every number is SI.
#pragma once

#include <compare>
#include <stdexcept>
#include <string>
#include <string_view>

namespace fdem {

// Exponents of the base dimensions. Angle is kept as its own dimension so that "30 deg" cannot be
// given where a length is expected, and so that a bare "30" can be refused for an angle.
struct Dimension {
  int length = 0;
  int mass = 0;
  int time = 0;
  int angle = 0;

  friend constexpr bool operator==(const Dimension&, const Dimension&) = default;
  constexpr Dimension operator*(const Dimension& o) const {
    return {length + o.length, mass + o.mass, time + o.time, angle + o.angle};
  }
  constexpr Dimension operator/(const Dimension& o) const {
    return {length - o.length, mass - o.mass, time - o.time, angle - o.angle};
  }
  constexpr Dimension pow(int n) const { return {length * n, mass * n, time * n, angle * n}; }
  constexpr bool isDimensionless() const { return *this == Dimension{}; }
};

namespace dim {
inline constexpr Dimension kNone{};
inline constexpr Dimension kLength{1, 0, 0, 0};
inline constexpr Dimension kMass{0, 1, 0, 0};
inline constexpr Dimension kTime{0, 0, 1, 0};
inline constexpr Dimension kAngle{0, 0, 0, 1};
inline constexpr Dimension kArea = kLength.pow(2);
inline constexpr Dimension kVelocity = kLength / kTime;
inline constexpr Dimension kAcceleration = kVelocity / kTime;
inline constexpr Dimension kFrequency = kNone / kTime;         // 1/s, Hz
inline constexpr Dimension kForce = kMass * kAcceleration;     // N
inline constexpr Dimension kStress = kForce / kArea;           // Pa
inline constexpr Dimension kEnergy = kForce * kLength;         // J
inline constexpr Dimension kEnergyPerArea = kEnergy / kArea;   // J/m2 (fracture energy)
inline constexpr Dimension kDensity = kMass / kLength.pow(3);  // kg/m3
}  // namespace dim

// Human-readable name of a dimension with its SI unit: "length (m)", "stress (Pa)", or the
// exponent form "m^2 kg s^-1" for dimensions without a common name.
std::string describeDimension(const Dimension& d);

struct Quantity {
  double value = 0.0;  // SI
  Dimension dimension;
};

// Thrown by parseQuantity; the message says what is wrong with the text (unknown unit, no number).
class UnitError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

// Parses "<number> [unit expression]". A unit expression is a product of units with optional
// integer exponents ("m2", "m^2", "s-1", "s^-1"), separated by '*', '.' or '·', with at most one
// '/' whose right side divides ("kg/m3", "J/m2", "m/s2", "1/s"). SI prefixes apply to the usual
// units (mm, um or µm, GPa, kN, us or µs, ...). A bare number has no dimension.
Quantity parseQuantity(std::string_view text);

// Parses text and requires the given dimension. A bare number is taken as SI in that dimension,
// except for angles, which must carry a unit (a bare "30" is ambiguous): a UnitError says so.
double parseQuantityAs(std::string_view text, const Dimension& expected);

// Formats an SI value with a suitable unit for messages and reports, e.g. 0.00476 m -> "4.76 mm".
std::string formatQuantity(double value, const Dimension& d);

}  // namespace fdem
