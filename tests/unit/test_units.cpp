// Quantities with units: every accepted unit converts to the right SI value and dimension, and
// wrong dimensions, bare angles and malformed text are refused with a message that says why.
#include <gtest/gtest.h>
// <signal.h> (pulled in by gtest) defines si_value as a macro, which breaks the parameter name
// of formatQuantity in units.hpp (until the header renames it).

#include <cmath>
#include <numbers>
#include <string>
#include <vector>

#include "fdem/common/units.hpp"

namespace fdem {
namespace {

struct UnitCase {
  std::string text;
  double si;
  Dimension dimension;
};

const Dimension kPower = dim::kEnergy / dim::kTime;

void expectQuantity(const UnitCase& c) {
  SCOPED_TRACE(c.text);
  const Quantity q = parseQuantity(c.text);
  EXPECT_NEAR(q.value, c.si, std::fabs(c.si) * 1e-12) << c.text;
  EXPECT_EQ(q.dimension, c.dimension) << c.text << " is " << describeDimension(q.dimension);
}

TEST(ParseQuantity, EveryListedUnit) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  const std::vector<UnitCase> cases = {
      {"1 m", 1.0, dim::kLength},
      {"1 cm", 1e-2, dim::kLength},
      {"1 mm", 1e-3, dim::kLength},
      {"1 um", 1e-6, dim::kLength},
      {"1 \xC2\xB5m", 1e-6, dim::kLength},  // micro sign
      {"1 \xCE\xBCm", 1e-6, dim::kLength},  // Greek mu
      {"1 nm", 1e-9, dim::kLength},
      {"1 km", 1e3, dim::kLength},
      {"1 g", 1e-3, dim::kMass},
      {"1 kg", 1.0, dim::kMass},
      {"1 mg", 1e-6, dim::kMass},
      {"1 t", 1e3, dim::kMass},
      {"1 s", 1.0, dim::kTime},
      {"1 ms", 1e-3, dim::kTime},
      {"1 us", 1e-6, dim::kTime},
      {"1 \xC2\xB5s", 1e-6, dim::kTime},
      {"1 ns", 1e-9, dim::kTime},
      {"1 min", 60.0, dim::kTime},
      {"1 h", 3600.0, dim::kTime},
      {"1 Hz", 1.0, dim::kFrequency},
      {"1 kHz", 1e3, dim::kFrequency},
      {"1 MHz", 1e6, dim::kFrequency},
      {"1 N", 1.0, dim::kForce},
      {"1 kN", 1e3, dim::kForce},
      {"1 MN", 1e6, dim::kForce},
      {"1 mN", 1e-3, dim::kForce},
      {"1 Pa", 1.0, dim::kStress},
      {"1 kPa", 1e3, dim::kStress},
      {"1 MPa", 1e6, dim::kStress},
      {"1 GPa", 1e9, dim::kStress},
      {"1 J", 1.0, dim::kEnergy},
      {"1 kJ", 1e3, dim::kEnergy},
      {"1 mJ", 1e-3, dim::kEnergy},
      {"1 W", 1.0, kPower},
      {"1 rad", 1.0, dim::kAngle},
      {"1 mrad", 1e-3, dim::kAngle},
      {"1 deg", kDeg, dim::kAngle},
      {"1 \xC2\xB0", kDeg, dim::kAngle},  // °
      {"1\xC2\xB0", kDeg, dim::kAngle},
      {"50 %", 0.5, dim::kNone},
      {"50%", 0.5, dim::kNone},
  };
  for (const UnitCase& c : cases) expectQuantity(c);
}

TEST(ParseQuantity, TypicalSceneValues) {
  expectQuantity({"4.76 mm", 0.00476, dim::kLength});
  expectQuantity({"72 GPa", 7.2e10, dim::kStress});
  expectQuantity({"2500 kg/m3", 2500.0, dim::kDensity});
  expectQuantity({"8 J/m2", 8.0, dim::kEnergyPerArea});
  expectQuantity({"2 us", 2e-6, dim::kTime});
  expectQuantity({"39.6 m/s", 39.6, dim::kVelocity});
  const Quantity angle = parseQuantity("30 deg");
  EXPECT_NEAR(angle.value, 0.5236, 1e-4);
  EXPECT_EQ(angle.dimension, dim::kAngle);
}

TEST(ParseQuantity, NumberForms) {
  expectQuantity({"4.76", 4.76, dim::kNone});
  expectQuantity({"-1", -1.0, dim::kNone});
  expectQuantity({"+2", 2.0, dim::kNone});
  expectQuantity({"1e-3", 1e-3, dim::kNone});
  expectQuantity({"2.5E9", 2.5e9, dim::kNone});
  expectQuantity({".5", 0.5, dim::kNone});
  expectQuantity({"  3 mm  ", 3e-3, dim::kLength});
  expectQuantity({"\t72GPa\n", 72e9, dim::kStress});
  expectQuantity({"72 GPa", 72e9, dim::kStress});
  expectQuantity({"1e-3m", 1e-3, dim::kLength});
  expectQuantity({"-9.81 m/s2", -9.81, dim::kAcceleration});
}

TEST(ParseQuantity, ExponentsProductsAndQuotients) {
  expectQuantity({"2 m2", 2.0, dim::kArea});
  expectQuantity({"2 m^2", 2.0, dim::kArea});
  expectQuantity({"2 m\xC2\xB2", 2.0, dim::kArea});  // m²
  expectQuantity({"1 m3", 1.0, dim::kLength.pow(3)});
  expectQuantity({"5 s-1", 5.0, dim::kFrequency});
  expectQuantity({"5 s^-1", 5.0, dim::kFrequency});
  expectQuantity({"5 s^-2", 5.0, dim::kNone / dim::kTime.pow(2)});
  expectQuantity({"9.81 m/s2", 9.81, dim::kAcceleration});
  expectQuantity({"9.81 m/s^2", 9.81, dim::kAcceleration});
  expectQuantity({"2500 kg/m^3", 2500.0, dim::kDensity});
  expectQuantity({"2500 kg m^-3", 2500.0, dim::kDensity});
  expectQuantity({"3 N/m", 3.0, dim::kForce / dim::kLength});
  expectQuantity({"100 1/s", 100.0, dim::kFrequency});
  expectQuantity({"1/s", 1.0, dim::kFrequency});
  expectQuantity({"7 N*m", 7.0, dim::kEnergy});
  expectQuantity({"7 N.m", 7.0, dim::kEnergy});
  expectQuantity({"7 N\xC2\xB7m", 7.0, dim::kEnergy});  // N·m
  expectQuantity({"7 N m", 7.0, dim::kEnergy});
  expectQuantity({"2 kg / m3", 2.0, dim::kDensity});
  expectQuantity({"10 rad/s", 10.0, dim::kAngle / dim::kTime});
  // The exponent applies to the prefixed unit.
  expectQuantity({"1 mm2", 1e-6, dim::kArea});
  expectQuantity({"1 cm3", 1e-6, dim::kLength.pow(3)});
  expectQuantity({"1 g/cm3", 1000.0, dim::kDensity});
  expectQuantity({"1 kN/mm", 1e6, dim::kForce / dim::kLength});
  expectQuantity({"1 J/mm2", 1e6, dim::kEnergyPerArea});
}

void expectUnitError(const std::string& text, const std::string& part) {
  SCOPED_TRACE(text);
  try {
    parseQuantity(text);
    ADD_FAILURE() << "'" << text << "' was accepted";
  } catch (const UnitError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos)
        << "message: " << e.what() << "\nexpected to contain: " << part;
  }
}

TEST(ParseQuantity, RefusesMalformedText) {
  expectUnitError("", "empty");
  expectUnitError("   ", "empty");
  expectUnitError("mm", "does not start with a number");
  expectUnitError("abc", "does not start with a number");
  expectUnitError("- 3 mm", "does not start with a number");
  expectUnitError("inf", "does not start with a number");
  expectUnitError("nan m", "does not start with a number");
  expectUnitError("3 mm )", "unexpected ')'");
  expectUnitError("3 mm 4", "unexpected '4'");
  expectUnitError("1.5.2 mm", "unexpected '.2 mm'");
  expectUnitError("3 kg/m/s", "more than one '/'");
  expectUnitError("3 kg/", "a unit is missing");
  expectUnitError("3 N*", "a unit is missing");
  expectUnitError("3 N**m", "unexpected '*'");
  expectUnitError("3 m^", "'^' must be followed");
  expectUnitError("3 m2kg", "unexpected 'kg'");
  expectUnitError("1e999 m", "out of range");
}

TEST(ParseQuantity, UnknownUnitNamesItAndSuggests) {
  expectUnitError("3 parsec", "unknown unit 'parsec'");
  expectUnitError("3 xyzzy", "unknown unit 'xyzzy' in '3 xyzzy'");
  expectUnitError("72 gpa", "did you mean 'GPa'");
  expectUnitError("3 mmm", "did you mean");
  expectUnitError("3 M", "unknown unit 'M'");  // a prefix alone is not a unit
  expectUnitError("3 Mm", "unknown unit 'Mm'");
}

// "1,52 mm" read as 1 and an unknown unit ",52": the message says to write a decimal point.
TEST(ParseQuantity, DecimalCommaGetsAHint) {
  expectUnitError("1,52 mm", "a decimal comma in '1,52 mm': use a decimal point: 1.52 mm");
  expectUnitError("-0,5 GPa", "use a decimal point: -0.5 GPa");
  expectUnitError("3, mm", "unexpected ', mm' after the number");  // no digit: no decimal comma
}

// The text is quoted in at most 80 characters and its size, however long it is.
TEST(ParseQuantity, LongTextIsQuotedShort) {
  const std::string text = "3 " + std::string(100000, 'q');
  try {
    parseQuantity(text);
    FAIL();
  } catch (const UnitError& e) {
    EXPECT_LT(std::string(e.what()).size(), 400u) << std::string(e.what()).substr(0, 400);
    EXPECT_NE(std::string(e.what()).find("(100002 bytes)"), std::string::npos) << e.what();
  }
}

TEST(ParseQuantityAs, ConvertsWhenTheDimensionMatches) {
  EXPECT_DOUBLE_EQ(parseQuantityAs("4.76 mm", dim::kLength), 0.00476);
  EXPECT_DOUBLE_EQ(parseQuantityAs("72 GPa", dim::kStress), 7.2e10);
  EXPECT_DOUBLE_EQ(parseQuantityAs("3", dim::kLength), 3.0);  // a bare number is SI
  EXPECT_DOUBLE_EQ(parseQuantityAs("50 %", dim::kNone), 0.5);
  EXPECT_NEAR(parseQuantityAs("30 deg", dim::kAngle), std::numbers::pi / 6.0, 1e-15);
  EXPECT_DOUBLE_EQ(parseQuantityAs("0.52 rad", dim::kAngle), 0.52);
}

TEST(ParseQuantityAs, RefusesAWrongDimension) {
  try {
    parseQuantityAs("4 GPa", dim::kLength);
    FAIL() << "accepted a stress for a length";
  } catch (const UnitError& e) {
    EXPECT_STREQ(e.what(), "'4 GPa' is a stress (Pa), expected a length (m)");
  }
  EXPECT_THROW(parseQuantityAs("30 deg", dim::kLength), UnitError);
  EXPECT_THROW(parseQuantityAs("3 mm", dim::kAngle), UnitError);
  EXPECT_THROW(parseQuantityAs("5 m/s", dim::kAcceleration), UnitError);
  // A dimensionless unit is not a bare number: 50 % is no length.
  EXPECT_THROW(parseQuantityAs("50 %", dim::kLength), UnitError);
  try {
    parseQuantityAs("2 J/m2", dim::kEnergy);
    FAIL();
  } catch (const UnitError& e) {
    EXPECT_STREQ(e.what(), "'2 J/m2' is a fracture energy (J/m2), expected an energy (J)");
  }
}

TEST(ParseQuantityAs, BareAngleIsRefusedExceptZero) {
  try {
    parseQuantityAs("30", dim::kAngle);
    FAIL() << "accepted a bare angle";
  } catch (const UnitError& e) {
    EXPECT_STREQ(e.what(), "an angle needs a unit ('30 deg' or '0.52 rad')");
  }
  EXPECT_EQ(parseQuantityAs("0", dim::kAngle), 0.0);
  EXPECT_THROW(parseQuantityAs("2", dim::kAngle / dim::kTime), UnitError);
}

TEST(DescribeDimension, NamesTheCommonOnes) {
  EXPECT_EQ(describeDimension(dim::kNone), "a plain number");
  EXPECT_EQ(describeDimension(dim::kLength), "length (m)");
  EXPECT_EQ(describeDimension(dim::kMass), "mass (kg)");
  EXPECT_EQ(describeDimension(dim::kTime), "time (s)");
  EXPECT_EQ(describeDimension(dim::kAngle), "angle (rad)");
  EXPECT_EQ(describeDimension(dim::kArea), "area (m2)");
  EXPECT_EQ(describeDimension(dim::kVelocity), "velocity (m/s)");
  EXPECT_EQ(describeDimension(dim::kAcceleration), "acceleration (m/s2)");
  EXPECT_EQ(describeDimension(dim::kFrequency), "frequency (1/s)");
  EXPECT_EQ(describeDimension(dim::kForce), "force (N)");
  EXPECT_EQ(describeDimension(dim::kStress), "stress (Pa)");
  EXPECT_EQ(describeDimension(dim::kEnergy), "energy (J)");
  EXPECT_EQ(describeDimension(dim::kEnergyPerArea), "fracture energy (J/m2)");
  EXPECT_EQ(describeDimension(dim::kDensity), "density (kg/m3)");
  EXPECT_EQ(describeDimension(Dimension{2, 1, -1, 0}), "m^2 kg s^-1");
  EXPECT_EQ(describeDimension(dim::kMass / dim::kTime), "kg s^-1");
  EXPECT_EQ(describeDimension(dim::kAngle / dim::kTime), "s^-1 rad");
  // The exponent form parses back to the same dimension.
  EXPECT_EQ(parseQuantity("1 m^2 kg s^-1").dimension, (Dimension{2, 1, -1, 0}));
}

TEST(FormatQuantity, PicksAReadablePrefix) {
  EXPECT_EQ(formatQuantity(0.00476, dim::kLength), "4.76 mm");
  EXPECT_EQ(formatQuantity(1.5, dim::kLength), "1.5 m");
  EXPECT_EQ(formatQuantity(2.5e-6, dim::kLength), "2.5 um");
  EXPECT_EQ(formatQuantity(2e-9, dim::kLength), "0.002 um");
  EXPECT_EQ(formatQuantity(0.0, dim::kLength), "0 m");
  EXPECT_EQ(formatQuantity(-0.003, dim::kLength), "-3 mm");
  EXPECT_EQ(formatQuantity(2e-6, dim::kTime), "2 us");
  EXPECT_EQ(formatQuantity(1e-3, dim::kTime), "1 ms");
  EXPECT_EQ(formatQuantity(5e-9, dim::kTime), "5 ns");
  EXPECT_EQ(formatQuantity(12.0, dim::kTime), "12 s");
  EXPECT_EQ(formatQuantity(7.2e10, dim::kStress), "72 GPa");
  EXPECT_EQ(formatQuantity(45e6, dim::kStress), "45 MPa");
  EXPECT_EQ(formatQuantity(300e3, dim::kStress), "300 kPa");
  EXPECT_EQ(formatQuantity(12.0, dim::kStress), "12 Pa");
  EXPECT_EQ(formatQuantity(0.0, dim::kStress), "0 Pa");
  EXPECT_EQ(formatQuantity(2500.0, dim::kDensity), "2500 kg/m3");
  EXPECT_EQ(formatQuantity(8.0, dim::kEnergyPerArea), "8 J/m2");
  EXPECT_EQ(formatQuantity(0.25, dim::kNone), "0.25");
  // What it prints parses back to the same value.
  for (const double v : {0.00476, 3.3e-5, 0.25}) {
    EXPECT_NEAR(parseQuantityAs(formatQuantity(v, dim::kLength), dim::kLength), v, v * 1e-5);
  }
}

}  // namespace
}  // namespace fdem
