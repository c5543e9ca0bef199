// PNG pictures for `fdem post` reports, rendered with VTK without a screen: the crack pattern on
// the deformed laminate, and line/bar charts of histories and histograms.
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace fdem::postprocess {

// Makes an X display available to VTK for the life of the object: uses $DISPLAY when it is set and
// answers; otherwise starts `Xvfb` on a free display (`-displayfd` tells the number, so two
// processes cannot pick the same one), sets DISPLAY for this process, and stops the server in the
// destructor (SIGTERM, then SIGKILL after 2 s). The start times out after 5 s; the server is
// also killed by the kernel if this thread dies without running the destructor (a crash).
// The constructor never throws: a failure is reported by available()/reason().
// Create it before any VTK window and destroy every window first: Xlib ends the process when its
// server goes away. It changes the environment (setenv), so create it before starting threads.
class HeadlessDisplay {
 public:
  HeadlessDisplay();
  ~HeadlessDisplay();
  HeadlessDisplay(const HeadlessDisplay&) = delete;
  HeadlessDisplay& operator=(const HeadlessDisplay&) = delete;

  bool available() const { return available_; }
  // Why not, when !available(); empty otherwise.
  const std::string& reason() const { return reason_; }
  // The display in use (e.g. ":0"); empty when !available().
  const std::string& display() const { return display_; }
  // The Xvfb this object started, or -1 when it uses an existing display.
  int serverPid() const { return server_pid_; }

 private:
  void startXvfb();
  void stopXvfb() noexcept;

  bool available_ = false;
  // An X connection held open: an X server resets when its last client leaves, refusing
  // connections meanwhile, which made VTK's next window fail. (Opaque: no Xlib in this header.)
  std::shared_ptr<void> connection_;
  std::string reason_;
  std::string display_;
  int server_pid_ = -1;                          // a pid_t (int on Linux); no POSIX header here
  std::optional<std::string> previous_display_;  // DISPLAY before we set it; nullopt: unset
  bool display_changed_ = false;
};

// True when $DISPLAY is set and an X server answers on it (XOpenDisplay succeeds).
bool xDisplayAnswers();

// Runs draw under a HeadlessDisplay. Pictures are part of a report whose numbers stand without
// them: returns "" when draw ran, else why it could not ("<what> were not rendered: <reason>."),
// the display missing or draw throwing.
std::string drawHeadless(const std::function<void()>& draw, const std::string& what = "Pictures");

struct PictureMesh {
  std::vector<std::array<double, 2>> points;  // current positions, m
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> ply;            // per triangle; -1: impactor/support (drawn grey)
  std::vector<bool> ply_is_glass;  // per ply index: glass light blue-grey, interlayer amber
};
struct PictureCrack {
  std::array<double, 2> a, b;  // a broken joint, current positions
  int crack_class = 0;         // index into CrackPicture::class_names
};
struct CrackPicture {
  PictureMesh mesh;
  std::vector<PictureCrack> cracks;
  std::vector<std::string> class_names;  // legend entries, one distinct colour each
  std::array<double, 4> window{};        // x_min, x_max, y_min, y_max to show; all zero: whole mesh
  std::string title;
  std::optional<std::array<double, 2>> impact_point;  // a small marker
};

using Rgb = std::array<std::uint8_t, 3>;

// The fill colours of the crack picture (drawn unlit, so these are the pixels' exact colours).
inline constexpr Rgb kGlassColour{205, 222, 234};
inline constexpr Rgb kInterlayerColour{240, 180, 70};
inline constexpr Rgb kRigidColour{150, 150, 150};
// The colour of crack class i (of chart series i): a fixed palette, then distinct hues.
Rgb crackClassColour(int crack_class);
Rgb chartSeriesColour(int series);

// Where the world lands in a crack picture: pixel column = x_offset + scale * x, row (from the
// top, as in the PNG) = y_offset - scale * y. The shown window fills exactly the plot rectangle
// [plot_left, plot_right) × [plot_top, plot_bottom) (pixels); the same scale on both axes.
struct PicturePixelMap {
  double scale = 0.0;  // pixels per metre
  double x_offset = 0.0, y_offset = 0.0;
  int plot_left = 0, plot_right = 0, plot_top = 0, plot_bottom = 0;
  std::array<double, 4> window{};  // the world window shown (after "all zero: whole mesh")

  std::array<double, 2> toPixel(const std::array<double, 2>& world) const {
    return {x_offset + scale * world[0], y_offset - scale * world[1]};
  }
};
// The map renderCrackPattern uses for this picture and image size (throws as it does).
PicturePixelMap crackPicturePixelMap(const CrackPicture& picture, int width = 1600,
                                     int height = 900);

// Throws std::runtime_error (with the file name) when it cannot write, or when no X display
// answers (create a HeadlessDisplay first); std::invalid_argument for inconsistent input.
void renderCrackPattern(const CrackPicture& picture, const std::filesystem::path& png,
                        int width = 1600, int height = 900);

struct ChartSeries {
  std::string label;
  std::vector<double> x, y;
};
struct Chart {
  enum class Kind { kLines, kBars };
  std::string title, x_label, y_label;
  std::vector<ChartSeries> series;
  Kind kind = Kind::kLines;
  bool log_x = false;
  bool log_y = false;  // every y must then be > 0 (errors spanning decades)
};
// Series i is drawn in chartSeriesColour(i); a legend when there are two or more series.
void plotChart(const Chart& chart, const std::filesystem::path& png, int width = 1200,
               int height = 800);

// A PNG read back (for tests and checks): 8-bit RGB, rows from the top.
struct RgbImage {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;  // width * height * 3

  Rgb at(int column, int row) const {
    const std::size_t i = (static_cast<std::size_t>(row) * width + column) * 3;
    return {rgb[i], rgb[i + 1], rgb[i + 2]};
  }
};
// Throws std::runtime_error naming the file when it cannot be read as a PNG.
RgbImage readPng(const std::filesystem::path& png);

}  // namespace fdem::postprocess
