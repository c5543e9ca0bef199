// Back-face deflection: the plate's (the laminate's largest piece), not a fragment's that came off
// the back face and falls on its own; where the last ply's glass has left the plate, the bare
// interlayer above is the back face; nodes above the back face and cells outside the laminate
// never count.
#include <gtest/gtest.h>

#include <array>
#include <vector>

#include "fdem/postprocess/run_report.hpp"

namespace fdem::postprocess {
namespace {

constexpr int kColumns = 10;
constexpr double kDx = 1e-3;
constexpr double kDy = 1e-3;
// The plies' reference bottoms: an (empty) ply 0 above, the back ply 1 from y = 0 to kDy.
constexpr std::array<double, 2> kPlies{kDy, 0.0};

// One row of 2 kColumns triangles, the back ply (ply 1) from y = 0 to kDy, every cell of fragment
// `plate` except those of columns `loose_from` on, fragment 7, whose back-face nodes have their own
// copies (a piece off the back face). Plate nodes move down by plate_sag at the back face, the
// loose piece's by loose_drop; the top nodes do not move.
ResultsFrame laminateFrame(int plate, int loose_from, double plate_sag, double loose_drop) {
  ResultsFrame f;
  auto addPoint = [&](double x, double y, double dy) {
    f.reference_points.push_back({x, y});
    f.displacement.push_back({0.0, -dy});
    return static_cast<std::int64_t>(f.reference_points.size() - 1);
  };
  std::vector<std::int64_t> bottom, top, loose_bottom;
  for (int i = 0; i <= kColumns; ++i) {
    bottom.push_back(addPoint(i * kDx, 0.0, plate_sag));
    top.push_back(addPoint(i * kDx, kDy, 0.0));
  }
  for (int i = 0; i <= kColumns; ++i) loose_bottom.push_back(addPoint(i * kDx, 0.0, loose_drop));
  for (int i = 0; i < kColumns; ++i) {
    const bool loose = i >= loose_from;
    const auto& b = loose ? loose_bottom : bottom;
    f.mesh.triangles.push_back({b[i], b[i + 1], top[i + 1]});
    f.mesh.triangles.push_back({b[i], top[i + 1], top[i]});
    for (int k = 0; k < 2; ++k) {
      f.mesh.fragment.push_back(loose ? 7 : plate);
      f.mesh.ply.push_back(1);
    }
  }
  // An impactor cell below everything, moving down fastest: outside the laminate.
  const auto a = addPoint(0.0, -5 * kDy, 1.0), b = addPoint(kDx, -5 * kDy, 1.0),
             c = addPoint(0.0, -4 * kDy, 1.0);
  f.mesh.triangles.push_back({a, b, c});
  f.mesh.fragment.push_back(9);
  f.mesh.ply.push_back(-1);
  f.mesh.points = f.reference_points;
  return f;
}

TEST(PlateBackFaceDeflection, IsThePlatesNotAFallingFragments) {
  // 8 columns of plate, 2 loose and falling 10 times further.
  const ResultsFrame frame = laminateFrame(3, 8, 0.5e-3, 5e-3);
  const BackFaceDeflection d = plateBackFaceDeflection(frame, kPlies, 1e-9);
  EXPECT_DOUBLE_EQ(d.deflection, 0.5e-3);
  EXPECT_LE(d.x, 8 * kDx);
}

TEST(PlateBackFaceDeflection, ThePlateIsTheLargestPieceWhateverItsId) {
  // The loose piece now has the larger area (7 of 10 columns): it is the plate.
  const ResultsFrame frame = laminateFrame(3, 3, 0.5e-3, 2e-3);
  EXPECT_DOUBLE_EQ(plateBackFaceDeflection(frame, kPlies, 1e-9).deflection, 2e-3);
}

TEST(PlateBackFaceDeflection, OnlyTheBackFaceOfTheLastPlyCounts) {
  ResultsFrame frame = laminateFrame(0, kColumns, 0.0, 0.0);
  // The top nodes sag instead: they are not on the back face.
  for (std::size_t n = 0; n < frame.displacement.size(); ++n)
    if (frame.reference_points[n][1] == kDy) frame.displacement[n][1] = -1e-3;
  EXPECT_EQ(plateBackFaceDeflection(frame, kPlies, 1e-9).deflection, 0.0);
  // Another ply's back face is not this one's.
  const std::array<double, 1> one_ply{0.0};
  EXPECT_EQ(plateBackFaceDeflection(frame, one_ply, 1e-9).deflection, 0.0);
}

// Two plies: an interlayer (ply 0, kDy to 2 kDy) on glass (ply 1, 0 to kDy), one piece, except
// the glass of columns [gap_from, gap_to) when `debonded`: a piece of its own with its own node
// copies, falling by 5 mm. The interlayer's bottom sags by 2 mm, the glass's bottom by 0.5 mm.
ResultsFrame bondedFrame(int gap_from, int gap_to, bool debonded) {
  ResultsFrame f;
  auto addPoint = [&](double x, double y, double dy) {
    f.reference_points.push_back({x, y});
    f.displacement.push_back({0.0, -dy});
    return static_cast<std::int64_t>(f.reference_points.size() - 1);
  };
  std::vector<std::int64_t> bottom, middle, top, loose_bottom, loose_middle;
  for (int i = 0; i <= kColumns; ++i) {
    bottom.push_back(addPoint(i * kDx, 0.0, 0.5e-3));
    middle.push_back(addPoint(i * kDx, kDy, 2e-3));
    top.push_back(addPoint(i * kDx, 2 * kDy, 0.0));
    loose_bottom.push_back(addPoint(i * kDx, 0.0, 5e-3));
    loose_middle.push_back(addPoint(i * kDx, kDy, 5e-3));
  }
  auto addCell = [&](std::int64_t a, std::int64_t b, std::int64_t c, int fragment, int ply) {
    f.mesh.triangles.push_back({a, b, c});
    f.mesh.fragment.push_back(fragment);
    f.mesh.ply.push_back(ply);
  };
  for (int i = 0; i < kColumns; ++i) {
    addCell(middle[i], middle[i + 1], top[i + 1], 0, 0);
    addCell(middle[i], top[i + 1], top[i], 0, 0);
    const bool loose = debonded && i >= gap_from && i < gap_to;
    const auto& b = loose ? loose_bottom : bottom;
    const auto& m = loose ? loose_middle : middle;
    addCell(b[i], b[i + 1], m[i + 1], loose ? 4 : 0, 1);
    addCell(b[i], m[i + 1], m[i], loose ? 4 : 0, 1);
  }
  f.mesh.points = f.reference_points;
  return f;
}

TEST(PlateBackFaceDeflection, WhereTheGlassDebondedTheBareInterlayerIsTheBackFace) {
  constexpr std::array<double, 2> plies{kDy, 0.0};
  // Bonded throughout: the interlayer's bottom lies on the glass, which is the back face.
  const BackFaceDeflection bonded = plateBackFaceDeflection(bondedFrame(4, 6, false), plies, 1e-9);
  EXPECT_DOUBLE_EQ(bonded.deflection, 0.5e-3);
  // Columns 4 and 5 of glass came off: the interlayer above them is the plate's back face there
  // (its inner nodes, x = 5 mm), not the falling glass, and not where glass still covers it.
  const BackFaceDeflection bare = plateBackFaceDeflection(bondedFrame(4, 6, true), plies, 1e-9);
  EXPECT_DOUBLE_EQ(bare.deflection, 2e-3);
  EXPECT_DOUBLE_EQ(bare.x, 5 * kDx);
}

TEST(PlateBackFaceDeflection, WhereOnlyTheGlassesLowerCellsSpalledTheBackFaceIsNotLost) {
  // Glass (ply 1) in two rows, 0 to kDy and kDy to 2 kDy, under an interlayer (ply 0, 2 kDy to
  // 3 kDy); the lower row's columns 4 and 5 came off. The plate keeps glass above them but no
  // bottom face there: the interlayer shows through (its bottom sags 2 mm), not nothing.
  ResultsFrame f;
  auto addPoint = [&](double x, double y, double dy) {
    f.reference_points.push_back({x, y});
    f.displacement.push_back({0.0, -dy});
    return static_cast<std::int64_t>(f.reference_points.size() - 1);
  };
  std::vector<std::int64_t> y0, y1, y2, y3;
  for (int i = 0; i <= kColumns; ++i) {
    y0.push_back(addPoint(i * kDx, 0.0, 0.5e-3));
    y1.push_back(addPoint(i * kDx, kDy, 1e-3));
    y2.push_back(addPoint(i * kDx, 2 * kDy, 2e-3));
    y3.push_back(addPoint(i * kDx, 3 * kDy, 0.0));
  }
  auto addRow = [&](const std::vector<std::int64_t>& lo, const std::vector<std::int64_t>& hi, int i,
                    int fragment, int ply) {
    f.mesh.triangles.push_back({lo[i], lo[i + 1], hi[i + 1]});
    f.mesh.triangles.push_back({lo[i], hi[i + 1], hi[i]});
    for (int k = 0; k < 2; ++k) {
      f.mesh.fragment.push_back(fragment);
      f.mesh.ply.push_back(ply);
    }
  };
  for (int i = 0; i < kColumns; ++i) {
    addRow(y2, y3, i, 0, 0);
    addRow(y1, y2, i, 0, 1);
    if (i < 4 || i >= 6) addRow(y0, y1, i, 0, 1);
  }
  f.mesh.points = f.reference_points;
  const std::array<double, 2> plies{2 * kDy, 0.0};
  const BackFaceDeflection d = plateBackFaceDeflection(f, plies, 1e-9);
  EXPECT_DOUBLE_EQ(d.deflection, 2e-3);
  EXPECT_DOUBLE_EQ(d.x, 5 * kDx);
}

}  // namespace
}  // namespace fdem::postprocess
