// Report pictures: a hand-built two-ply laminate with cracks of two classes is rendered and read
// back; each class's colour lies on its cracks (world → pixel through the picture's map), a
// horizontal and a vertical crack of one length come out equally long (true aspect), the fills
// and the legend are where they belong; a chart has its bar and line colours and a title. The
// headless display starts and stops its own Xvfb; bad inputs are std::invalid_argument.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fdem/postprocess/pictures.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

constexpr double kLength = 60e-3;  // laminate span, m
constexpr double kGlassTop = 6e-3, kInterface = 3e-3;
constexpr int kColumns = 40, kRowsPerPly = 4;
constexpr double kCrackLength = 2.4e-3;  // the horizontal and the vertical crack
const std::array<double, 2> kHorizontalStart{10e-3, 4.5e-3};
const std::array<double, 2> kVerticalStart{40e-3, 0.6e-3};

// Restores DISPLAY (and PATH) as found, whatever a test did to them.
class EnvGuard {
 public:
  explicit EnvGuard(const char* name) : name_(name) {
    if (const char* v = std::getenv(name)) value_ = v;
  }
  ~EnvGuard() {
    if (value_) {
      ::setenv(name_.c_str(), value_->c_str(), 1);
    } else {
      ::unsetenv(name_.c_str());
    }
  }
  EnvGuard(const EnvGuard&) = delete;
  EnvGuard& operator=(const EnvGuard&) = delete;

 private:
  std::string name_;
  std::optional<std::string> value_;
};

// Ply 0 glass on top (y 3 … 6 mm), ply 1 interlayer below, one grey impactor triangle above.
// Each ply has its own points, as the solver's split nodes.
PictureMesh laminate() {
  PictureMesh mesh;
  mesh.ply_is_glass = {true, false};
  for (int ply = 0; ply < 2; ++ply) {
    const double y0 = ply == 0 ? kInterface : 0.0;
    const double dy = (kGlassTop - kInterface) / kRowsPerPly;
    const int base = static_cast<int>(mesh.points.size());
    for (int j = 0; j <= kRowsPerPly; ++j) {
      for (int i = 0; i <= kColumns; ++i)
        mesh.points.push_back({i * kLength / kColumns, y0 + j * dy});
    }
    auto id = [base](int i, int j) { return base + j * (kColumns + 1) + i; };
    for (int j = 0; j < kRowsPerPly; ++j) {
      for (int i = 0; i < kColumns; ++i) {
        mesh.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
        mesh.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
        mesh.ply.push_back(ply);
        mesh.ply.push_back(ply);
      }
    }
  }
  const int top = static_cast<int>(mesh.points.size());
  mesh.points.push_back({28e-3, 8e-3});
  mesh.points.push_back({32e-3, 8e-3});
  mesh.points.push_back({30e-3, 6.2e-3});
  mesh.triangles.push_back({top, top + 1, top + 2});
  mesh.ply.push_back(-1);
  return mesh;
}

// Class 0: a horizontal crack in the glass, in two joints; class 1: a vertical one in the
// interlayer, in two joints. Class 2 has a name but no crack.
CrackPicture picture() {
  CrackPicture p;
  p.mesh = laminate();
  const auto h = kHorizontalStart, v = kVerticalStart;
  const double half = 0.5 * kCrackLength;
  p.cracks.push_back({{h[0], h[1]}, {h[0] + half, h[1]}, 0});
  p.cracks.push_back({{h[0] + half, h[1]}, {h[0] + kCrackLength, h[1]}, 0});
  p.cracks.push_back({{v[0], v[1]}, {v[0], v[1] + half}, 1});
  p.cracks.push_back({{v[0], v[1] + half}, {v[0], v[1] + kCrackLength}, 1});
  p.class_names = {"cone", "flexural", "lateral"};
  p.title = "Crack pattern at t = 1.0 ms";
  p.impact_point = std::array<double, 2>{30e-3, kGlassTop};
  return p;
}

bool near(const Rgb& a, const Rgb& b, int tolerance = 2) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(int{a[k]} - int{b[k]}) > tolerance) return false;
  }
  return true;
}

struct Pixel {
  int column, row;
};

std::vector<Pixel> pixelsOf(const RgbImage& image, const Rgb& colour, int tolerance = 2) {
  std::vector<Pixel> found;
  for (int r = 0; r < image.height; ++r) {
    for (int c = 0; c < image.width; ++c) {
      if (near(image.at(c, r), colour, tolerance)) found.push_back({c, r});
    }
  }
  return found;
}

bool insidePlot(const PicturePixelMap& map, const Pixel& p) {
  return p.column >= map.plot_left && p.column < map.plot_right && p.row >= map.plot_top &&
         p.row < map.plot_bottom;
}

// Distance in pixels from a pixel's centre to the segment a–b (pixel coordinates).
double distanceToSegment(const Pixel& p, std::array<double, 2> a, std::array<double, 2> b) {
  const double px = p.column + 0.5, py = p.row + 0.5;
  const double dx = b[0] - a[0], dy = b[1] - a[1];
  const double len2 = dx * dx + dy * dy;
  double t = len2 > 0 ? ((px - a[0]) * dx + (py - a[1]) * dy) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return std::hypot(px - (a[0] + t * dx), py - (a[1] + t * dy));
}

class Pictures : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("fdem_test_pictures_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  // FDEM_KEEP_PICTURES=1 keeps the PNGs for a look (the path is printed).
  void TearDown() override {
    if (std::getenv("FDEM_KEEP_PICTURES") != nullptr) {
      std::cout << "pictures kept in " << dir_ << "\n";
    } else {
      fs::remove_all(dir_);
    }
  }
  fs::path dir_;
};

// Renders `p`, then checks every class's pixels inside the plot against its cracks and returns
// the pixels of each class there.
std::vector<std::vector<Pixel>> checkCracks(const CrackPicture& p, const RgbImage& image,
                                            const PicturePixelMap& map) {
  std::vector<std::vector<Pixel>> by_class(p.class_names.size());
  for (std::size_t c = 0; c < p.class_names.size(); ++c) {
    for (const Pixel& px : pixelsOf(image, crackClassColour(static_cast<int>(c)))) {
      if (insidePlot(map, px)) by_class[c].push_back(px);
    }
    for (const Pixel& px : by_class[c]) {
      double nearest = HUGE_VAL;
      for (const auto& crack : p.cracks) {
        if (crack.crack_class != static_cast<int>(c)) continue;
        nearest =
            std::min(nearest, distanceToSegment(px, map.toPixel(crack.a), map.toPixel(crack.b)));
      }
      // Half of the 3 px line, plus the rasteriser's rounding.
      EXPECT_LE(nearest, 3.0) << "class " << c << " pixel at " << px.column << "," << px.row;
    }
  }
  return by_class;
}

std::array<int, 2> extent(const std::vector<Pixel>& pixels, bool columns) {
  int lo = 1 << 30, hi = -1;
  for (const Pixel& p : pixels) {
    const int v = columns ? p.column : p.row;
    lo = std::min(lo, v), hi = std::max(hi, v);
  }
  return {lo, hi};
}

TEST_F(Pictures, WholeLaminateCracksWhereTheyAreInTrueAspect) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  const CrackPicture p = picture();
  const int width = 1000, height = 500;
  const fs::path png = dir_ / "whole.png";
  const auto start = std::chrono::steady_clock::now();
  renderCrackPattern(p, png, width, height);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 5.0);

  const RgbImage image = readPng(png);
  EXPECT_EQ(image.width, width);
  EXPECT_EQ(image.height, height);
  const PicturePixelMap map = crackPicturePixelMap(p, width, height);
  // The whole mesh is in the plot: its corners map inside the plot rectangle.
  for (const auto& corner : {std::array<double, 2>{0, 0}, std::array<double, 2>{kLength, 8e-3}}) {
    const auto px = map.toPixel(corner);
    EXPECT_GE(px[0], map.plot_left);
    EXPECT_LE(px[0], map.plot_right);
    EXPECT_GE(px[1], map.plot_top);
    EXPECT_LE(px[1], map.plot_bottom);
  }

  const auto by_class = checkCracks(p, image, map);
  const double crack_pixels = kCrackLength * map.scale;
  ASSERT_GT(crack_pixels, 20.0);
  ASSERT_GE(by_class[0].size(), static_cast<std::size_t>(2 * crack_pixels));
  ASSERT_GE(by_class[1].size(), static_cast<std::size_t>(2 * crack_pixels));
  EXPECT_TRUE(by_class[2].empty());
  // Same world length, same pixel length: the horizontal crack's columns, the vertical's rows
  // (a line end adds up to half a line width each side).
  const auto h = extent(by_class[0], true), v = extent(by_class[1], false);
  EXPECT_NEAR(h[1] - h[0] + 1, crack_pixels, 4.0);
  EXPECT_NEAR(v[1] - v[0] + 1, crack_pixels, 4.0);
  const auto h_start = map.toPixel(kHorizontalStart);
  EXPECT_NEAR(h[0], h_start[0], 3.0);

  // Fills: glass above the interface, interlayer below, grey impactor, away from the cracks and
  // at the centroids of triangles (the edges are drawn: elements are large in this picture).
  auto colourAt = [&](std::array<double, 2> world) {
    const auto px = map.toPixel(world);
    return image.at(static_cast<int>(px[0]), static_cast<int>(px[1]));
  };
  EXPECT_TRUE(near(colourAt({20.5e-3, 4.75e-3}), kGlassColour));
  EXPECT_TRUE(near(colourAt({20.5e-3, 1.0e-3}), kInterlayerColour));
  EXPECT_TRUE(near(colourAt({30e-3, 7.5e-3}), kRigidColour));
  // Outside the laminate, inside the plot: white.
  EXPECT_TRUE(near(colourAt({5e-3, 7.5e-3}), Rgb{255, 255, 255}));

  // The legend shows the two classes present (a swatch outside the plot), not the absent one.
  for (int c = 0; c < 2; ++c) {
    const auto all = pixelsOf(image, crackClassColour(c));
    EXPECT_TRUE(
        std::any_of(all.begin(), all.end(), [&](const Pixel& px) { return !insidePlot(map, px); }))
        << "no legend entry for class " << c;
  }
  EXPECT_TRUE(pixelsOf(image, crackClassColour(2)).empty());
  // The title band holds dark text.
  int dark = 0;
  for (int r = 0; r < map.plot_top; ++r) {
    for (int c = 0; c < width; ++c) dark += image.at(c, r)[0] < 100 ? 1 : 0;
  }
  EXPECT_GT(dark, 50);
}

TEST_F(Pictures, ZoomShowsTheWindowAtItsScale) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  CrackPicture p = picture();
  p.window = {8e-3, 16e-3, 2e-3, 6e-3};
  const fs::path png = dir_ / "zoom.png";
  renderCrackPattern(p, png, 800, 450);
  const RgbImage image = readPng(png);
  EXPECT_EQ(image.width, 800);
  EXPECT_EQ(image.height, 450);
  const PicturePixelMap map = crackPicturePixelMap(p, 800, 450);
  // The window fills the plot along its limiting direction, at one scale.
  const double plot_w = map.plot_right - map.plot_left, plot_h = map.plot_bottom - map.plot_top;
  EXPECT_NEAR(plot_w / map.scale, 8e-3, 1.0 / map.scale);
  EXPECT_NEAR(plot_h / map.scale, 4e-3, 1.0 / map.scale);

  const auto by_class = checkCracks(p, image, map);
  const auto h = extent(by_class[0], true);
  EXPECT_NEAR(h[1] - h[0] + 1, kCrackLength * map.scale, 4.0);
  // The vertical crack is outside the window: its class is neither drawn nor in the legend.
  EXPECT_TRUE(pixelsOf(image, crackClassColour(1)).empty());
  // Elements are large here: their edges are drawn, so the glass is not one flat colour.
  const auto glass = pixelsOf(image, kGlassColour);
  EXPECT_GT(glass.size(), 1000u);
  bool edge_seen = false;
  for (int c = map.plot_left; c < map.plot_right && !edge_seen; ++c) {
    const auto px = map.toPixel({0, 5.2e-3});
    const Rgb v = image.at(c, static_cast<int>(px[1]));
    edge_seen = !near(v, kGlassColour) && v[0] < kGlassColour[0];
  }
  EXPECT_TRUE(edge_seen);
}

// A solver-sized mesh (a 300 mm × 10 mm laminate of 400 000 triangles): one poly data, so the
// render stays well inside the test's time; elements are below a pixel, so no edges are drawn and
// the glass is one flat colour.
TEST_F(Pictures, LargeMeshRendersQuicklyWithoutEdges) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  constexpr int kNx = 2000, kNy = 100;
  constexpr double kSpan = 0.3, kThick = 0.01;
  CrackPicture p;
  p.mesh.ply_is_glass = {true, false};
  for (int j = 0; j <= kNy; ++j) {
    for (int i = 0; i <= kNx; ++i) p.mesh.points.push_back({i * kSpan / kNx, j * kThick / kNy});
  }
  for (int j = 0; j < kNy; ++j) {
    for (int i = 0; i < kNx; ++i) {
      const int a = j * (kNx + 1) + i, b = a + 1, c = a + kNx + 2, d = a + kNx + 1;
      p.mesh.triangles.push_back({a, b, c});
      p.mesh.triangles.push_back({a, c, d});
      const int ply = j >= kNy / 2 ? 0 : 1;
      p.mesh.ply.push_back(ply);
      p.mesh.ply.push_back(ply);
    }
  }
  p.class_names = {"median"};
  p.cracks.push_back({{0.15, 0.0}, {0.15, kThick}, 0});
  const auto start = std::chrono::steady_clock::now();
  renderCrackPattern(p, dir_ / "large.png");
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "400 000 triangles rendered in " << seconds << " s\n";
  EXPECT_LT(seconds, 8.0);
  const RgbImage image = readPng(dir_ / "large.png");
  EXPECT_EQ(image.width, 1600);
  EXPECT_EQ(image.height, 900);
  const PicturePixelMap map = crackPicturePixelMap(p, 1600, 900);
  // Along the middle of the glass, away from the crack, every pixel is the glass colour.
  const int row = static_cast<int>(map.toPixel({0.0, 0.75 * kThick})[1]);
  int not_glass = 0;
  for (double x = 0.01; x < 0.14; x += 0.001) {
    const int column = static_cast<int>(map.toPixel({x, 0.0})[0]);
    not_glass += near(image.at(column, row), kGlassColour) ? 0 : 1;
  }
  EXPECT_EQ(not_glass, 0);
  EXPECT_FALSE(pixelsOf(image, crackClassColour(0)).empty());
}

TEST_F(Pictures, BarChartHasItsColourAndTitle) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  Chart chart;
  chart.title = "Fragment sizes";
  chart.x_label = "equivalent diameter (mm)";
  chart.y_label = "count";
  chart.kind = Chart::Kind::kBars;
  ChartSeries s{"fragments", {1, 2, 3, 4, 5, 6}, {3, 8, 12, 7, 4, 1}};
  chart.series.push_back(s);
  const fs::path png = dir_ / "bars.png", untitled_png = dir_ / "untitled.png";
  plotChart(chart, png, 900, 600);
  const RgbImage image = readPng(png);
  chart.title.clear();
  plotChart(chart, untitled_png, 900, 600);
  const RgbImage untitled = readPng(untitled_png);
  EXPECT_EQ(image.width, 900);
  EXPECT_EQ(image.height, 600);
  const auto bars = pixelsOf(image, chartSeriesColour(0));
  // Six bars of 85 % of a sixth of the plot width, the tallest most of its height: far more
  // than a few thousand pixels.
  EXPECT_GT(bars.size(), 5000u);
  // The title: in the top tenth, dark pixels where the same chart without a title has white.
  int title_pixels = 0;
  for (int r = 0; r < image.height / 10; ++r) {
    for (int c = 0; c < image.width; ++c) {
      title_pixels += image.at(c, r)[0] < 128 && untitled.at(c, r)[0] > 250 ? 1 : 0;
    }
  }
  EXPECT_GT(title_pixels, 100) << "the title area is empty";
  EXPECT_GT(pixelsOf(untitled, chartSeriesColour(0)).size(), 5000u);
}

TEST_F(Pictures, LineChartDrawsEverySeries) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  Chart chart;
  chart.title = "Energy";
  chart.x_label = "time (s)";
  chart.y_label = "J/m";
  chart.log_x = true;
  ChartSeries kinetic{"kinetic", {}, {}}, strain{"strain", {}, {}};
  for (int i = 0; i < 50; ++i) {
    const double t = 1e-6 * std::pow(10.0, i / 16.0);
    kinetic.x.push_back(t), kinetic.y.push_back(1.0 / (1.0 + i));
    strain.x.push_back(t), strain.y.push_back(0.02 * i);
  }
  chart.series = {kinetic, strain};
  const fs::path png = dir_ / "lines.png";
  plotChart(chart, png);
  const RgbImage image = readPng(png);
  EXPECT_EQ(image.width, 1200);
  EXPECT_EQ(image.height, 800);
  EXPECT_GT(pixelsOf(image, chartSeriesColour(0), 30).size(), 200u);
  EXPECT_GT(pixelsOf(image, chartSeriesColour(1), 30).size(), 200u);
}

// Errors spanning decades: on a log y axis a line from 1e-4 to 1 rises through the whole plot, so
// its pixels reach both the lower and the upper part of the image.
TEST_F(Pictures, LogYAxisSpreadsDecades) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  Chart chart;
  chart.x_label = "x";
  chart.y_label = "error";
  chart.log_y = true;
  ChartSeries s{"error", {}, {}};
  for (int i = 0; i <= 4; ++i) s.x.push_back(i), s.y.push_back(std::pow(10.0, i - 4.0));
  chart.series = {s};
  const fs::path log_png = dir_ / "log_y.png", linear_png = dir_ / "linear_y.png";
  plotChart(chart, log_png, 800, 600);
  chart.log_y = false;
  plotChart(chart, linear_png, 800, 600);
  // Rows holding line pixels left of the image's middle: on a linear axis the first points
  // (1e-4 … 1e-2) all sit on the floor, on a log axis they climb half the plot.
  auto rowsLeft = [&](const RgbImage& image) {
    std::set<int> rows;
    for (const Pixel& px : pixelsOf(image, chartSeriesColour(0), 30))
      if (px.column < image.width / 2) rows.insert(px.row);
    return rows.size();
  };
  const RgbImage log_image = readPng(log_png), linear_image = readPng(linear_png);
  EXPECT_GT(rowsLeft(log_image), 3 * rowsLeft(linear_image));
}

TEST_F(Pictures, UnwritableFileIsARuntimeErrorNamingIt) {
  HeadlessDisplay display;
  if (!display.available()) GTEST_SKIP() << display.reason();
  const fs::path png = dir_ / "no_such_dir" / "x.png";
  try {
    renderCrackPattern(picture(), png, 400, 300);
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(png.string()), std::string::npos) << e.what();
  }
  Chart chart;
  chart.series.push_back({"a", {1, 2}, {1, 2}});
  EXPECT_THROW(plotChart(chart, png, 400, 300), std::runtime_error);
}

TEST(PictureInputs, BadInputsAreInvalidArguments) {
  const fs::path png = fs::temp_directory_path() / "fdem_never_written.png";
  auto rejects = [&](CrackPicture p) {
    EXPECT_THROW(renderCrackPattern(p, png, 400, 300), std::invalid_argument);
  };
  CrackPicture p = picture();
  p.mesh.ply.pop_back();
  rejects(p);
  p = picture();
  p.mesh.triangles[3][1] = static_cast<int>(p.mesh.points.size());
  rejects(p);
  p = picture();
  p.mesh.ply[0] = 2;  // only two plies
  rejects(p);
  p = picture();
  p.cracks[0].crack_class = 3;
  rejects(p);
  p = picture();
  p.window = {1e-3, 0.0, 0.0, 1e-3};
  rejects(p);
  p = picture();
  p.mesh.points[0][1] = std::nan("");
  rejects(p);
  rejects(CrackPicture{});  // nothing to show and no window
  EXPECT_THROW(renderCrackPattern(picture(), png, 0, 300), std::invalid_argument);

  Chart chart;
  EXPECT_THROW(plotChart(chart, png), std::invalid_argument);  // no series
  chart.series.push_back({"a", {1, 2, 3}, {1, 2}});
  EXPECT_THROW(plotChart(chart, png), std::invalid_argument);
  chart.series[0] = {"a", {}, {}};
  EXPECT_THROW(plotChart(chart, png), std::invalid_argument);
  chart.series[0] = {"a", {0, 1}, {1, 2}};
  chart.log_x = true;
  EXPECT_THROW(plotChart(chart, png), std::invalid_argument);
  chart.log_x = false;
  chart.log_y = true;
  chart.series[0] = {"a", {1, 2}, {1e-3, 0}};  // an error of 0 has no place on a log axis
  EXPECT_THROW(plotChart(chart, png), std::invalid_argument);
  EXPECT_FALSE(fs::exists(png));
}

bool processExists(pid_t pid) {
  return ::kill(pid, 0) == 0 || errno != ESRCH;
}

// Xvfb processes whose parent is this process (a zombie counts: it was not reaped).
int xvfbChildren() {
  int count = 0;
  for (const auto& entry : fs::directory_iterator("/proc")) {
    std::ifstream stat(entry.path() / "stat");
    std::string line;
    if (!stat || !std::getline(stat, line)) continue;
    const auto open = line.find('('), close = line.rfind(')');
    if (open == std::string::npos || close == std::string::npos) continue;
    const std::string comm = line.substr(open + 1, close - open - 1);
    std::istringstream rest(line.substr(close + 2));
    std::string state;
    long ppid = 0;
    rest >> state >> ppid;
    if (comm == "Xvfb" && ppid == ::getpid()) ++count;
  }
  return count;
}

TEST(HeadlessDisplay, StartsAndStopsItsOwnXvfbWithoutDisplay) {
  EnvGuard keep_display("DISPLAY");
  ::unsetenv("DISPLAY");
  pid_t server = -1;
  {
    const auto start = std::chrono::steady_clock::now();
    HeadlessDisplay display;
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (!display.available()) GTEST_SKIP() << display.reason();
    EXPECT_LT(seconds, 6.0);
    EXPECT_TRUE(display.reason().empty());
    server = display.serverPid();
    ASSERT_GT(server, 0);
    EXPECT_TRUE(processExists(server));
    EXPECT_EQ(xvfbChildren(), 1);
    ASSERT_NE(std::getenv("DISPLAY"), nullptr);
    EXPECT_EQ(display.display(), std::getenv("DISPLAY"));
    EXPECT_TRUE(xDisplayAnswers());
    // A second one finds the first's display answering and starts nothing.
    HeadlessDisplay nested;
    EXPECT_TRUE(nested.available());
    EXPECT_EQ(nested.serverPid(), -1);
    EXPECT_EQ(nested.display(), display.display());
  }
  EXPECT_FALSE(processExists(server));
  EXPECT_EQ(xvfbChildren(), 0);
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);  // as it was before
}

TEST(HeadlessDisplay, NoServerLeftByAnExceptionOrACrash) {
  EnvGuard keep_display("DISPLAY");
  ::unsetenv("DISPLAY");
  try {
    HeadlessDisplay display;
    if (!display.available()) GTEST_SKIP() << display.reason();
    renderCrackPattern(picture(), "/nonexistent_dir/x.png", 400, 300);
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(xvfbChildren(), 0);

  // A process that dies without running the destructor (as on a crash in VTK): its Xvfb gets
  // SIGTERM from the kernel. As a subreaper, this process inherits the orphan and can see it end.
  ASSERT_EQ(::prctl(PR_SET_CHILD_SUBREAPER, 1), 0);
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    ::close(fds[0]);
    auto* display = new HeadlessDisplay;  // never deleted: the crash
    const int pid = display->available() ? display->serverPid() : -1;
    (void)!::write(fds[1], &pid, sizeof pid);
    ::_exit(0);
  }
  ::close(fds[1]);
  int server = -1;
  const bool got = ::read(fds[0], &server, sizeof server) == static_cast<ssize_t>(sizeof server);
  ::close(fds[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  bool reaped = false;
  if (got && server > 0) {
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
    while (!reaped && std::chrono::steady_clock::now() < deadline) {
      reaped = ::waitpid(server, &status, WNOHANG) == server;
      if (!reaped) std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!reaped) {
      ::kill(server, SIGKILL);
      ::waitpid(server, &status, 0);
    }
  }
  ::prctl(PR_SET_CHILD_SUBREAPER, 0);
  ASSERT_TRUE(got && server > 0) << "the child had no Xvfb of its own";
  EXPECT_TRUE(reaped) << "Xvfb " << server << " outlived its parent by 3 s";
}

TEST(HeadlessDisplay, ReplacesADeadDisplayAndPutsItBack) {
  EnvGuard keep_display("DISPLAY");
  ::setenv("DISPLAY", ":9876", 1);  // no server there
  ASSERT_FALSE(xDisplayAnswers());
  {
    HeadlessDisplay display;
    if (!display.available()) GTEST_SKIP() << display.reason();
    EXPECT_GT(display.serverPid(), 0);
    EXPECT_NE(display.display(), ":9876");
    EXPECT_TRUE(xDisplayAnswers());
  }
  ASSERT_NE(std::getenv("DISPLAY"), nullptr);
  EXPECT_STREQ(std::getenv("DISPLAY"), ":9876");
  EXPECT_EQ(xvfbChildren(), 0);
}

TEST(HeadlessDisplay, SaysWhyWhenXvfbIsMissing) {
  EnvGuard keep_display("DISPLAY");
  EnvGuard keep_path("PATH");
  ::unsetenv("DISPLAY");
  ::setenv("PATH", "/nonexistent", 1);
  HeadlessDisplay display;
  EXPECT_FALSE(display.available());
  EXPECT_NE(display.reason().find("Xvfb is not installed"), std::string::npos) << display.reason();
  EXPECT_EQ(display.serverPid(), -1);
  EXPECT_EQ(std::getenv("DISPLAY"), nullptr);
  // Without a display, rendering is a runtime_error, not a crash.
  EXPECT_THROW(renderCrackPattern(picture(), fs::temp_directory_path() / "fdem_no.png", 400, 300),
               std::runtime_error);
}

}  // namespace
}  // namespace fdem::postprocess
