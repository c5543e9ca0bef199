// Crack speeds along connected crack paths, and the report's rules around them. The Rayleigh
// speed's approximation against the root of the Rayleigh equation; two cracks far apart broken at
// nearly the same time (the farthest-crack slope the report used gives many times c_R, each
// connected crack its own speed); a crack initiated inside running both ways; a branched crack's
// two paths; a path broken all at once is faster than c_R and the report flags it, never
// showing it as a speed; without material data nothing is compared; a 2D cone is not compared
// with the 3D 22° cone.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "fdem/postprocess/crack_network.hpp"
#include "fdem/postprocess/crack_speed.hpp"
#include "fdem/postprocess/run_report.hpp"

namespace fdem::postprocess {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
// Soda-lime glass as the examples have it: E = 70 GPa, ν = 0.22, ρ = 2500 kg/m³.
constexpr double kGlassNu = 0.22;
constexpr double kGlassMu = 70e9 / (2.0 * (1.0 + kGlassNu));
constexpr double kGlassRho = 2500.0;

// A straight crack of `count` joints from `start` along `angle_deg`, each `step` long, the ends
// of neighbours a small random opening apart (the current configuration); joint i breaks at
// t0 + i·step/speed, so its tip runs at `speed` from the first joint.
std::vector<CrackSegment> runningCrack(Point2 start, double angle_deg, double step, int count,
                                       double t0, double speed, std::mt19937_64& random,
                                       int layer = 0) {
  std::uniform_real_distribution<double> opening(-0.02 * step, 0.02 * step);
  const Point2 d = {std::cos(angle_deg * kDeg), std::sin(angle_deg * kDeg)};
  std::vector<CrackSegment> segments;
  for (int i = 0; i < count; ++i) {
    CrackSegment s;
    s.a = {start[0] + i * step * d[0] + opening(random),
           start[1] + i * step * d[1] + opening(random)};
    s.b = {start[0] + (i + 1) * step * d[0] + opening(random),
           start[1] + (i + 1) * step * d[1] + opening(random)};
    s.break_time = t0 + i * step / speed;
    s.layer = layer;
    s.kind = kJointKindCrack;
    s.mode = 1;
    segments.push_back(s);
  }
  return segments;
}

// c_R/c_S from the Rayleigh equation (2 − x)² = 4 √(1 − x k²) √(1 − x), x = (c/c_S)², k = c_S/c_P,
// by bisection on its root in (0.5, 1).
double exactRayleighRatio(double nu) {
  const double k2 = (1.0 - 2.0 * nu) / (2.0 * (1.0 - nu));
  auto f = [&](double x) {
    return (2.0 - x) * (2.0 - x) - 4.0 * std::sqrt(1.0 - x * k2) * std::sqrt(1.0 - x);
  };
  double lo = 0.5, hi = 1.0 - 1e-15;
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (f(lo) * f(mid) <= 0.0 ? hi : lo) = mid;
  }
  return std::sqrt(0.5 * (lo + hi));
}

// The report's former per-ply figure: the farthest crack joint from the impact point at each
// break, and the least-squares slope of that distance on time.
double farthestCrackSlope(const std::vector<CrackSegment>& segments, Point2 impact) {
  std::vector<std::pair<double, double>> samples;
  for (const CrackSegment& s : segments)
    samples.emplace_back(s.break_time, std::hypot(0.5 * (s.a[0] + s.b[0]) - impact[0],
                                                  0.5 * (s.a[1] + s.b[1]) - impact[1]));
  std::sort(samples.begin(), samples.end());
  std::vector<double> t, r;
  for (const auto& [time, radius] : samples)
    if (r.empty() || radius > r.back()) {
      t.push_back(time);
      r.push_back(radius);
    }
  double mt = 0, mr = 0;
  for (std::size_t i = 0; i < t.size(); ++i) mt += t[i], mr += r[i];
  mt /= static_cast<double>(t.size());
  mr /= static_cast<double>(t.size());
  double cov = 0, var = 0;
  for (std::size_t i = 0; i < t.size(); ++i) {
    cov += (t[i] - mt) * (r[i] - mr);
    var += (t[i] - mt) * (t[i] - mt);
  }
  return cov / var;
}

TEST(PostCrackSpeed, RayleighSpeedAgainstTheRayleighEquation) {
  for (double nu : {0.2, 0.22, 0.25, 0.3, 0.4, 0.5}) {
    const double approx = rayleighSpeed(1.0, nu, 1.0);  // c_S = 1
    const double exact = exactRayleighRatio(nu);
    EXPECT_LE(approx, exact) << "nu " << nu;
    EXPECT_NEAR(approx, exact, 0.003 * exact) << "nu " << nu;
  }
  EXPECT_NEAR(rayleighSpeed(0.0 + 1.0, 0.0, 1.0), exactRayleighRatio(0.0),
              0.014 * exactRayleighRatio(0.0));
  // Glass: c_S ≈ 3388 m/s, c_R ≈ 3090 m/s (docs/verification: c_R ≈ 3100 m/s).
  EXPECT_NEAR(shearWaveSpeed(kGlassMu, kGlassRho), 3387.5, 0.5);
  EXPECT_NEAR(rayleighSpeed(kGlassMu, kGlassNu, kGlassRho), 3089.9, 0.5);
  EXPECT_DOUBLE_EQ(planeStressPoissonRatio(0.25), 0.2);
  // No material, no speed: nothing to compare with.
  EXPECT_EQ(rayleighSpeed(0.0, 0.22, 2500.0), 0.0);
  EXPECT_EQ(rayleighSpeed(kGlassMu, 0.22, 0.0), 0.0);
  EXPECT_EQ(rayleighSpeed(kGlassMu, 0.6, kGlassRho), 0.0);
}

// Two cracks 20 mm apart, the second nucleating 0.1 µs after the first: the farthest-crack slope
// reads the jump between them as a speed far above c_R; each connected crack has its own.
TEST(PostCrackSpeed, DisconnectedCracksAreMeasuredApart) {
  std::mt19937_64 random(3);
  const double step = 0.1e-3, t0 = 2e-6;
  std::vector<CrackSegment> segments =
      runningCrack({0.0, 0.0}, -80.0, step, 20, t0, 1500.0, random);
  const std::vector<CrackSegment> far =
      runningCrack({20e-3, -0.5e-3}, -100.0, step, 20, t0 + 0.1e-6, 1000.0, random);
  segments.insert(segments.end(), far.begin(), far.end());
  std::shuffle(segments.begin(), segments.end(), random);

  const double c_r = rayleighSpeed(kGlassMu, kGlassNu, kGlassRho);
  EXPECT_GT(farthestCrackSlope(segments, {0.0, 0.0}), 10.0 * c_r);  // ≈ 170 km/s

  const CrackNetwork network = buildCrackNetwork(segments);
  const std::vector<ConnectedCrack> cracks = connectedCrackSpeeds(network, segments, 0);
  ASSERT_EQ(cracks.size(), 2u);
  std::vector<double> speeds;
  for (const ConnectedCrack& c : cracks) {
    EXPECT_EQ(c.joints, 20u);
    EXPECT_EQ(c.paths, 1u);  // initiated at one end: one tip
    ASSERT_TRUE(c.fastest.valid);
    EXPECT_EQ(c.fastest.joints, 20u);
    EXPECT_NEAR(c.fastest.length, 19 * step, 0.03 * 19 * step);
    speeds.push_back(c.fastest.speed);
  }
  std::sort(speeds.begin(), speeds.end());
  EXPECT_NEAR(speeds[0], 1000.0, 0.02 * 1000.0);
  EXPECT_NEAR(speeds[1], 1500.0, 0.02 * 1500.0);
  // No crack of another ply.
  EXPECT_TRUE(connectedCrackSpeeds(network, segments, 1).empty());

  // The ply's figure is the fastest connected crack's, below c_R, nothing flagged.
  PlyInfo ply;
  ply.name = "outer";
  ply.rayleigh_speed = c_r;
  measurePlyCrackSpeeds(ply, 0, network, segments);
  EXPECT_EQ(ply.connected_cracks, 2u);
  EXPECT_EQ(ply.measured_paths, 2u);
  EXPECT_EQ(ply.paths_above_rayleigh, 0u);
  ASSERT_TRUE(ply.fastest_path.valid);
  EXPECT_NEAR(ply.fastest_path.speed, 1500.0, 0.02 * 1500.0);
  EXPECT_FALSE(ply.fastestAboveRayleigh());
  ASSERT_TRUE(ply.fastest_path_below_rayleigh.valid);
  EXPECT_EQ(ply.fastest_path_below_rayleigh.speed, ply.fastest_path.speed);
  EXPECT_NEAR(ply.fastest_path.start[0], 0.0, step);  // the 1500 m/s crack's first joint
}

// Initiated in its middle with two tips at 1500 m/s: two paths from the first break, one per tip,
// each the speed of its tip; too few joints and one break time give no path.
TEST(PostCrackSpeed, CrackInitiatedInsideRunsBothWays) {
  std::mt19937_64 random(5);
  const double step = 0.1e-3, speed = 1500.0, t0 = 1e-6;
  std::vector<CrackSegment> segments = runningCrack({0.0, 0.0}, 20.0, step, 21, t0, speed, random);
  for (int k = 0; k < 21; ++k) segments[k].break_time = t0 + std::abs(k - 10) * step / speed;
  segments[4].break_time = -1.0;  // unknown: on the path, not a sample
  std::shuffle(segments.begin(), segments.end(), random);
  const CrackNetwork network = buildCrackNetwork(segments);
  const auto cracks = connectedCrackSpeeds(network, segments, 0);
  ASSERT_EQ(cracks.size(), 1u);
  EXPECT_EQ(cracks[0].paths, 2u);
  EXPECT_DOUBLE_EQ(cracks[0].first_time, t0);
  const CrackPath& p = cracks[0].fastest;
  ASSERT_TRUE(p.valid);
  EXPECT_NEAR(p.speed, speed, 0.02 * speed);
  EXPECT_EQ(p.joints, 11u);
  EXPECT_GE(p.timed_joints, 10u);
  EXPECT_NEAR(p.length, 10 * step, 0.03 * 10 * step);
  EXPECT_DOUBLE_EQ(p.first_time, t0);
  EXPECT_NEAR(p.last_time, t0 + 10 * step / speed, 1e-15);
  ASSERT_EQ(p.polylines.size(), 1u);
  EXPECT_EQ(p.segments.size(), p.joints);

  CrackPathParams strict;
  strict.min_joints = 12;  // more than either half has
  EXPECT_EQ(connectedCrackSpeeds(network, segments, 0, strict)[0].paths, 0u);
  for (CrackSegment& s : segments) s.break_time = t0;  // one time: no slope
  EXPECT_FALSE(connectedCrackSpeeds(network, segments, 0)[0].fastest.valid);
}

// A trunk at 1500 m/s that branches into a 1500 m/s and a 600 m/s branch: one path per tip, each
// through the trunk's polyline and its branch's; a limit between them sets the slow one apart.
TEST(PostCrackSpeed, BranchedCrackHasAPathPerTip) {
  std::mt19937_64 random(7);
  const double step = 0.1e-3, t0 = 1e-6;
  std::vector<CrackSegment> segments = runningCrack({0.0, 0.0}, -90.0, step, 10, t0, 1500, random);
  const Point2 fork = {0.0, -10 * step};
  const double t_fork = t0 + 10 * step / 1500.0;
  const auto fast = runningCrack(fork, -60.0, step, 10, t_fork, 1500.0, random);
  const auto slow = runningCrack(fork, -130.0, step, 10, t_fork, 600.0, random);
  segments.insert(segments.end(), fast.begin(), fast.end());
  segments.insert(segments.end(), slow.begin(), slow.end());
  const CrackNetwork network = buildCrackNetwork(segments);
  ASSERT_EQ(network.polylines.size(), 3u);
  CrackPathParams params;
  params.speed_limit = 1200.0;
  const auto cracks = connectedCrackSpeeds(network, segments, 0, params);
  ASSERT_EQ(cracks.size(), 1u);
  EXPECT_EQ(cracks[0].paths, 2u);
  EXPECT_EQ(cracks[0].paths_above_limit, 1u);
  ASSERT_TRUE(cracks[0].fastest.valid);
  EXPECT_NEAR(cracks[0].fastest.speed, 1500.0, 0.02 * 1500.0);
  EXPECT_EQ(cracks[0].fastest.polylines.size(), 2u);
  EXPECT_EQ(cracks[0].fastest.joints, 20u);
  EXPECT_GT(cracks[0].fastest.tip[0], 0.0);  // the fast branch runs to +x
  ASSERT_TRUE(cracks[0].fastest_within_limit.valid);
  EXPECT_LT(cracks[0].fastest_within_limit.speed, 1200.0);
  EXPECT_GT(cracks[0].fastest_within_limit.speed, 600.0);
  EXPECT_LT(cracks[0].fastest_within_limit.tip[0], 0.0);  // the slow one to −x
}

// A path whose joints all broke within 0.2 ns: 1e6 m/s, far above c_R. It is flagged in
// report.json (above_rayleigh with the c_R used, a warning) and report.md (a warning line), and
// the speed column shows no figure above c_R.
TEST(PostCrackSpeed, PathFasterThanRayleighIsFlagged) {
  std::mt19937_64 random(11);
  const double step = 0.1e-3, t0 = 3e-6;
  std::vector<CrackSegment> segments = runningCrack({0.0, 0.0}, -70.0, step, 12, t0, 1e6, random);
  const auto slow = runningCrack({10e-3, 0.0}, -90.0, step, 8, t0, 900.0, random);
  segments.insert(segments.end(), slow.begin(), slow.end());
  const CrackNetwork network = buildCrackNetwork(segments);

  RunAnalysis a;
  a.formulation = "plane_strain";
  a.plies.resize(1);
  PlyInfo& ply = a.plies[0];
  ply.name = "outer";
  ply.glass = true;
  ply.shear_speed = shearWaveSpeed(kGlassMu, kGlassRho);
  ply.rayleigh_speed = rayleighSpeed(kGlassMu, kGlassNu, kGlassRho);
  measurePlyCrackSpeeds(ply, 0, network, segments);
  ASSERT_TRUE(ply.fastest_path.valid);
  EXPECT_NEAR(ply.fastest_path.speed, 1e6, 0.03e6);
  EXPECT_TRUE(ply.fastestAboveRayleigh());
  EXPECT_EQ(ply.paths_above_rayleigh, 1u);
  ASSERT_TRUE(ply.fastest_path_below_rayleigh.valid);
  EXPECT_NEAR(ply.fastest_path_below_rayleigh.speed, 900.0, 0.03 * 900.0);

  const auto json = nlohmann::json::parse(reportJson(a, {}, ""));
  const auto& speed = json["cracks"]["path_speed"]["outer"];
  EXPECT_EQ(speed["above_rayleigh"], true);
  EXPECT_NEAR(speed["rayleigh_speed"].get<double>(), 3089.9, 0.5);
  EXPECT_EQ(speed["fastest"]["above_rayleigh"], true);
  EXPECT_EQ(speed["fastest_below_rayleigh"]["above_rayleigh"], false);
  EXPECT_EQ(speed["paths_above_rayleigh"], 1);
  ASSERT_EQ(json["cracks"]["speed_warnings"].size(), 1u);
  EXPECT_NE(json["cracks"]["speed_warnings"][0].get<std::string>().find("not physical"),
            std::string::npos);
  EXPECT_EQ(json["formulation"], "plane_strain");
  EXPECT_FALSE(json["cracks"]["front"]["outer"].contains("speed"));

  const std::string md = reportMarkdown(a, {}, "");
  EXPECT_NE(md.find("faster than the Rayleigh speed (c_R = 3089.88 m/s): not physical, a sign of "
                    "simultaneous nucleation or a numerical artefact"),
            std::string::npos)
      << md;
  // The figure appears once, in the warning; the table row has the 900 m/s path.
  const std::string figure = fmt::format("{:.6g}", ply.fastest_path.speed);
  const std::size_t at = md.find(figure);
  ASSERT_NE(at, std::string::npos);
  EXPECT_EQ(md.find(figure, at + 1), std::string::npos);
  const std::size_t line_start = md.rfind('\n', at);
  EXPECT_EQ(md.compare(line_start + 1, 13, "- **Warning**"), 0) << md;
  const std::size_t row = md.find("| outer |");
  ASSERT_NE(row, std::string::npos);
  const std::string table_row = md.substr(row, md.find('\n', row) - row);
  EXPECT_NE(table_row.find(fmt::format("{:.6g}", ply.fastest_path_below_rayleigh.speed)),
            std::string::npos)
      << table_row;
  EXPECT_NE(table_row.find("flagged"), std::string::npos) << table_row;
}

// Without the material (no scene) there is no c_R: the speed is given, said not compared, and no
// flag is raised either way.
TEST(PostCrackSpeed, WithoutMaterialNothingIsCompared) {
  std::mt19937_64 random(13);
  const std::vector<CrackSegment> segments =
      runningCrack({0.0, 0.0}, -70.0, 0.1e-3, 12, 3e-6, 1e6, random);
  const CrackNetwork network = buildCrackNetwork(segments);
  RunAnalysis a;
  a.plies.resize(1);
  a.plies[0].name = "ply0";
  a.plies[0].rayleigh_note = "no scene";
  measurePlyCrackSpeeds(a.plies[0], 0, network, segments);
  EXPECT_FALSE(a.plies[0].fastestAboveRayleigh());
  EXPECT_FALSE(a.plies[0].fastest_path_below_rayleigh.valid);
  const auto json = nlohmann::json::parse(reportJson(a, {}, ""));
  const auto& speed = json["cracks"]["path_speed"]["ply0"];
  EXPECT_TRUE(speed["rayleigh_speed"].is_null());
  EXPECT_TRUE(speed["above_rayleigh"].is_null());
  EXPECT_TRUE(speed["fastest"]["above_rayleigh"].is_null());
  EXPECT_EQ(speed["rayleigh_note"], "no scene");
  EXPECT_TRUE(json["cracks"]["speed_warnings"].empty());
  EXPECT_TRUE(json["formulation"].is_null());
  const std::string md = reportMarkdown(a, {}, "");
  EXPECT_NE(md.find("not compared with the Rayleigh speed: no scene"), std::string::npos) << md;
  EXPECT_EQ(md.find("Warning"), std::string::npos);
}

// A 2D (plane-strain) cone is not compared with the 3D 22° cone: the angle is reported, the
// reference is said to be none; a 2D reference the scene gives is compared.
TEST(PostCrackSpeed, Cone2dReportHasNo22DegreeComparison) {
  RunAnalysis a;
  a.formulation = "plane_strain";
  a.plies.resize(1);
  a.plies[0].name = "outer";
  ConeFlank left;
  left.side = -1;
  left.angle_deg = 37.5;
  left.point_count = 10;
  a.cone.left = left;
  // As the scene's default parses: 22 deg in radians and back.
  a.cone_reference_deg = (22.0 * std::numbers::pi / 180.0) * 180.0 / std::numbers::pi;
  a.cone_reference_applies = coneReferenceApplies2d(a.cone_reference_deg);
  EXPECT_FALSE(a.cone_reference_applies);

  std::string md = reportMarkdown(a, {}, "");
  const std::string cone = md.substr(md.find("## Hertzian cone"));
  EXPECT_NE(cone.find("37.5°"), std::string::npos) << cone;
  EXPECT_EQ(cone.find("(reference"), std::string::npos) << cone;
  EXPECT_EQ(cone.find("reference 22"), std::string::npos) << cone;
  EXPECT_NE(cone.find(kNo2dConeReference), std::string::npos) << cone;
  auto json = nlohmann::json::parse(reportJson(a, {}, ""));
  EXPECT_TRUE(json["cone"]["reference_angle_deg"].is_null());
  EXPECT_EQ(json["cone"]["reference_note"], kNo2dConeReference);
  EXPECT_DOUBLE_EQ(json["cone"]["mean_angle_deg"].get<double>(), 37.5);

  a.cone.left.reset();  // no cone: still no 22° reference
  md = reportMarkdown(a, {}, "");
  EXPECT_EQ(md.find("reference angle 22"), std::string::npos) << md;
  EXPECT_NE(md.find(std::string("No cone (") + kNo2dConeReference), std::string::npos) << md;

  a.cone.left = left;  // a 2D reference of the scene's own is compared
  a.cone_reference_deg = 45.0;
  a.cone_reference_applies = coneReferenceApplies2d(a.cone_reference_deg);
  EXPECT_TRUE(a.cone_reference_applies);
  md = reportMarkdown(a, {}, "");
  EXPECT_NE(md.find("37.5° to the surface (reference 45°)"), std::string::npos) << md;
  json = nlohmann::json::parse(reportJson(a, {}, ""));
  EXPECT_EQ(json["cone"]["reference_angle_deg"], 45.0);
}

}  // namespace
}  // namespace fdem::postprocess
