// The report's pictures: the crack pattern on the deformed laminate and x–y charts, drawn by
// VTK into an offscreen window on an X display (see HeadlessDisplay) and written as PNG.
#include "fdem/postprocess/pictures.hpp"

#include <vtkActor.h>
#include <vtkActor2D.h>
#include <vtkAxis.h>
#include <vtkCamera.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkChartLegend.h>
#include <vtkChartXY.h>
#include <vtkContextScene.h>
#include <vtkContextView.h>
#include <vtkDataArray.h>
#include <vtkDoubleArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPNGReader.h>
#include <vtkPNGWriter.h>
#include <vtkPen.h>
#include <vtkPlot.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkPolyDataMapper.h>
#include <vtkPolyDataMapper2D.h>
#include <vtkProperty.h>
#include <vtkProperty2D.h>
#include <vtkRect.h>
#include <vtkRenderWindow.h>
#include <vtkRenderer.h>
#include <vtkSmartPointer.h>
#include <vtkTable.h>
#include <vtkTextActor.h>
#include <vtkTextProperty.h>
#include <vtkUnsignedCharArray.h>
#include <vtkWindowToImageFilter.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <stdexcept>
#include <utility>

namespace fdem::postprocess {
namespace {

// Lines 3 px wide stay visible on a 1600 px picture of a 300 mm laminate without hiding the
// mesh around them; the edges of elements are drawn only when elements are this large on screen.
constexpr float kCrackLineWidth = 3.0F;
constexpr double kMinEdgePixels = 8.0;
constexpr double kWholeMeshPadding = 0.02;  // of the larger extent, on every side
constexpr Rgb kEdgeColour{150, 160, 172};
constexpr Rgb kMarkerColour{0, 0, 0};
constexpr Rgb kTextColour{20, 20, 20};

// Colour-blind-safe-ish categorical colours (Okabe–Ito, without the yellow, which vanishes on
// white, plus two dark ones), none close to the glass, interlayer or rigid fills.
constexpr std::array<Rgb, 10> kPalette{{{213, 94, 0},
                                        {0, 114, 178},
                                        {0, 158, 115},
                                        {204, 121, 167},
                                        {86, 180, 233},
                                        {120, 40, 140},
                                        {60, 60, 60},
                                        {160, 30, 30},
                                        // Charts with many series (the energy ledger's nine):
                                        // golden-angle hue 8 would come back near orange.
                                        {0, 0, 0},
                                        {140, 140, 0}}};

Rgb hueColour(int index) {
  // Golden-angle hues: any number of classes stays distinct, at a value dark enough for white.
  const double h = std::fmod(index * 137.508, 360.0) / 60.0;
  const double c = 0.75, x = c * (1.0 - std::abs(std::fmod(h, 2.0) - 1.0)), m = 0.1;
  double r = 0, g = 0, b = 0;
  switch (static_cast<int>(h)) {
    case 0:
      r = c, g = x;
      break;
    case 1:
      r = x, g = c;
      break;
    case 2:
      g = c, b = x;
      break;
    case 3:
      g = x, b = c;
      break;
    case 4:
      r = x, b = c;
      break;
    default:
      r = c, b = x;
      break;
  }
  auto byte = [m](double v) { return static_cast<std::uint8_t>(std::lround((v + m) * 255.0)); };
  return {byte(r), byte(g), byte(b)};
}

void setColour(vtkProperty* property, const Rgb& c) {
  property->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
}
void setColour(vtkProperty2D* property, const Rgb& c) {
  property->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
}
void setColour(vtkTextProperty* property, const Rgb& c) {
  property->SetColor(c[0] / 255.0, c[1] / 255.0, c[2] / 255.0);
}

bool finite2(const std::array<double, 2>& p) {
  return std::isfinite(p[0]) && std::isfinite(p[1]);
}

void checkImageSize(int width, int height, const std::string& what) {
  if (width < 64 || height < 64 || width > 8192 || height > 8192) {
    throw std::invalid_argument(what + ": image size " + std::to_string(width) + "x" +
                                std::to_string(height) + " is outside 64 … 8192 pixels");
  }
}

void validate(const CrackPicture& picture) {
  const PictureMesh& mesh = picture.mesh;
  if (mesh.ply.size() != mesh.triangles.size()) {
    throw std::invalid_argument("renderCrackPattern: " + std::to_string(mesh.triangles.size()) +
                                " triangles but " + std::to_string(mesh.ply.size()) +
                                " ply entries (one per triangle)");
  }
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    if (!finite2(mesh.points[i])) {
      throw std::invalid_argument("renderCrackPattern: point " + std::to_string(i) +
                                  " is not finite");
    }
  }
  const auto n_points = static_cast<long long>(mesh.points.size());
  const auto n_plies = static_cast<int>(mesh.ply_is_glass.size());
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    for (int v : mesh.triangles[t]) {
      if (v < 0 || v >= n_points) {
        throw std::invalid_argument("renderCrackPattern: triangle " + std::to_string(t) +
                                    " has point " + std::to_string(v) + " of " +
                                    std::to_string(n_points));
      }
    }
    if (mesh.ply[t] < -1 || mesh.ply[t] >= n_plies) {
      throw std::invalid_argument("renderCrackPattern: triangle " + std::to_string(t) +
                                  " has ply " + std::to_string(mesh.ply[t]) + " but ply_is_glass" +
                                  " has " + std::to_string(n_plies) + " entries");
    }
  }
  const auto n_classes = static_cast<int>(picture.class_names.size());
  for (std::size_t c = 0; c < picture.cracks.size(); ++c) {
    const PictureCrack& crack = picture.cracks[c];
    if (crack.crack_class < 0 || crack.crack_class >= n_classes) {
      throw std::invalid_argument("renderCrackPattern: crack " + std::to_string(c) + " has class " +
                                  std::to_string(crack.crack_class) + " but there are " +
                                  std::to_string(n_classes) + " class names");
    }
    if (!finite2(crack.a) || !finite2(crack.b)) {
      throw std::invalid_argument("renderCrackPattern: crack " + std::to_string(c) +
                                  " has a point that is not finite");
    }
  }
  if (picture.impact_point && !finite2(*picture.impact_point)) {
    throw std::invalid_argument("renderCrackPattern: the impact point is not finite");
  }
  const auto& w = picture.window;
  const bool whole = w[0] == 0 && w[1] == 0 && w[2] == 0 && w[3] == 0;
  if (!whole && !(w[1] > w[0] && w[3] > w[2] && std::isfinite(w[0]) && std::isfinite(w[1]) &&
                  std::isfinite(w[2]) && std::isfinite(w[3]))) {
    throw std::invalid_argument("renderCrackPattern: window needs x_min < x_max, y_min < y_max");
  }
  if (whole && mesh.points.empty() && picture.cracks.empty()) {
    throw std::invalid_argument("renderCrackPattern: no mesh points and no cracks to show");
  }
}

std::array<double, 4> shownWindow(const CrackPicture& picture) {
  const auto& w = picture.window;
  if (!(w[0] == 0 && w[1] == 0 && w[2] == 0 && w[3] == 0)) return w;
  std::array<double, 4> b{HUGE_VAL, -HUGE_VAL, HUGE_VAL, -HUGE_VAL};
  auto grow = [&b](const std::array<double, 2>& p) {
    b[0] = std::min(b[0], p[0]), b[1] = std::max(b[1], p[0]);
    b[2] = std::min(b[2], p[1]), b[3] = std::max(b[3], p[1]);
  };
  if (!picture.mesh.points.empty()) {
    for (const auto& p : picture.mesh.points) grow(p);
  } else {
    for (const auto& c : picture.cracks) grow(c.a), grow(c.b);
  }
  double pad = kWholeMeshPadding * std::max(b[1] - b[0], b[3] - b[2]);
  if (!(pad > 0)) pad = std::max(1e-3, 1e-3 * std::max(std::abs(b[0]), std::abs(b[2])));
  return {b[0] - pad, b[1] + pad, b[2] - pad, b[3] + pad};
}

// The bands around the plot: the title above; the scale bar and the legend below.
struct Layout {
  int title_font = 0, label_font = 0;
  int margin = 0, title_band = 0, bottom_band = 0;
  int legend_rows = 0, row_height = 0;
  std::vector<std::array<int, 2>> entry_position;  // per legend entry, left/baseline, from bottom
  std::vector<int> legend_classes;
  int scale_bar_width = 0;  // the space the scale bar keeps at the left of the bottom band
};

int textWidth(const std::string& s, int font) {
  // Arial averages about 0.55 em per character; a little extra so entries never touch.
  return static_cast<int>(std::ceil(0.6 * font * static_cast<double>(s.size())));
}

// Whether the segment a–b crosses the window (Liang–Barsky clipping).
bool segmentInWindow(const std::array<double, 2>& a, const std::array<double, 2>& b,
                     const std::array<double, 4>& w) {
  double t0 = 0.0, t1 = 1.0;
  const double d[2] = {b[0] - a[0], b[1] - a[1]};
  for (int axis = 0; axis < 2; ++axis) {
    const double lo = w[2 * axis], hi = w[2 * axis + 1];
    if (d[axis] == 0.0) {
      if (a[axis] < lo || a[axis] > hi) return false;
      continue;
    }
    double ta = (lo - a[axis]) / d[axis], tb = (hi - a[axis]) / d[axis];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta), t1 = std::min(t1, tb);
    if (t0 > t1) return false;
  }
  return true;
}

std::vector<int> classesPresent(const CrackPicture& picture, const std::array<double, 4>& window) {
  std::vector<bool> present(picture.class_names.size(), false);
  for (const auto& c : picture.cracks) {
    if (segmentInWindow(c.a, c.b, window)) present[static_cast<std::size_t>(c.crack_class)] = true;
  }
  std::vector<int> classes;
  for (std::size_t i = 0; i < present.size(); ++i) {
    if (present[i]) classes.push_back(static_cast<int>(i));
  }
  return classes;
}

Layout layoutFor(const CrackPicture& picture, const std::array<double, 4>& window, int width,
                 int height) {
  Layout l;
  l.title_font = std::clamp(static_cast<int>(height * 0.032), 12, 40);
  l.label_font = std::clamp(static_cast<int>(height * 0.022), 10, 28);
  l.margin = std::max(8, static_cast<int>(width * 0.02));
  l.title_band = picture.title.empty() ? l.margin : l.title_font * 2;
  l.row_height = static_cast<int>(l.label_font * 1.6);
  l.scale_bar_width = std::max(120, width / 6);
  // Only the classes with a crack in the window: a legend entry for a class that does not occur
  // in this picture (the zoom often lacks some) would suggest cracks that are not there. Colours
  // still follow the class index, so the whole picture and the zoom agree.
  l.legend_classes = classesPresent(picture, window);
  const int swatch = 2 * l.label_font;
  const int left = l.margin + l.scale_bar_width + l.margin;
  const int right = width - l.margin;
  int x = left, row = 0;
  std::vector<std::array<int, 2>> in_row;  // x, row
  for (int c : l.legend_classes) {
    const int w =
        swatch + l.label_font / 2 + textWidth(picture.class_names[c], l.label_font) + l.label_font;
    if (x + w > right && x > left) x = left, ++row;
    in_row.push_back({x, row});
    x += w;
  }
  l.legend_rows = l.legend_classes.empty() ? 0 : row + 1;
  l.bottom_band = l.margin + std::max(2, l.legend_rows) * l.row_height;
  for (const auto& [ex, er] : in_row) {
    // Rows from the top of the band down; y is the row's middle, from the image bottom.
    l.entry_position.push_back(
        {ex, l.bottom_band - l.margin / 2 - er * l.row_height - l.row_height / 2});
  }
  return l;
}

PicturePixelMap pixelMapFor(const std::array<double, 4>& window, const Layout& l, int width,
                            int height) {
  const int area_w = width - 2 * l.margin;
  const int area_h = height - l.title_band - l.bottom_band;
  if (area_w < 8 || area_h < 8) {
    throw std::invalid_argument("renderCrackPattern: image too small for title and legend");
  }
  const double wx = window[1] - window[0], wy = window[3] - window[2];
  const double s = std::min(area_w / wx, area_h / wy);
  const int pw = std::clamp(static_cast<int>(std::lround(wx * s)), 1, area_w);
  const int ph = std::clamp(static_cast<int>(std::lround(wy * s)), 1, area_h);
  PicturePixelMap m;
  m.scale = s;
  m.plot_left = l.margin + (area_w - pw) / 2;
  m.plot_right = m.plot_left + pw;
  m.plot_top = l.title_band + (area_h - ph) / 2;
  m.plot_bottom = m.plot_top + ph;
  // The window's centre sits at the plot's centre; the rounding to whole pixels shows a fraction
  // of a pixel more or less of the world, never a different scale on one axis.
  const double xc = 0.5 * (window[0] + window[1]), yc = 0.5 * (window[2] + window[3]);
  m.x_offset = 0.5 * (m.plot_left + m.plot_right) - s * xc;
  m.y_offset = 0.5 * (m.plot_top + m.plot_bottom) + s * yc;
  m.window = {xc - 0.5 * pw / s, xc + 0.5 * pw / s, yc - 0.5 * ph / s, yc + 0.5 * ph / s};
  return m;
}

vtkSmartPointer<vtkActor> meshActor(const PictureMesh& mesh, const PicturePixelMap& map) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.points.size()));
  for (std::size_t i = 0; i < mesh.points.size(); ++i) {
    points->SetPoint(static_cast<vtkIdType>(i), mesh.points[i][0], mesh.points[i][1], 0.0);
  }
  vtkNew<vtkCellArray> cells;
  cells->AllocateExact(static_cast<vtkIdType>(mesh.triangles.size()),
                       static_cast<vtkIdType>(3 * mesh.triangles.size()));
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  colours->SetNumberOfTuples(static_cast<vtkIdType>(mesh.triangles.size()));
  std::vector<double> areas;  // of the triangles in the window: do their edges show?
  const auto& w = map.window;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    const vtkIdType ids[3] = {tri[0], tri[1], tri[2]};
    cells->InsertNextCell(3, ids);
    const int ply = mesh.ply[t];
    const Rgb& c = ply < 0                                            ? kRigidColour
                   : mesh.ply_is_glass[static_cast<std::size_t>(ply)] ? kGlassColour
                                                                      : kInterlayerColour;
    colours->SetTypedTuple(static_cast<vtkIdType>(t), c.data());
    const auto& p0 = mesh.points[tri[0]];
    const auto& p1 = mesh.points[tri[1]];
    const auto& p2 = mesh.points[tri[2]];
    const double cx = (p0[0] + p1[0] + p2[0]) / 3, cy = (p0[1] + p1[1] + p2[1]) / 3;
    if (cx >= w[0] && cx <= w[1] && cy >= w[2] && cy <= w[3]) {
      areas.push_back(
          0.5 * std::abs((p1[0] - p0[0]) * (p2[1] - p0[1]) - (p2[0] - p0[0]) * (p1[1] - p0[1])));
    }
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(cells);
  poly->GetCellData()->SetScalars(colours);

  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLighting(false);  // the fills come out as the exact colours above
  if (!areas.empty()) {
    auto mid = areas.begin() + static_cast<std::ptrdiff_t>(areas.size() / 2);
    std::nth_element(areas.begin(), mid, areas.end());
    const double edge_pixels = std::sqrt(2.0 * *mid) * map.scale;  // a right triangle's leg
    if (edge_pixels >= kMinEdgePixels) {
      actor->GetProperty()->EdgeVisibilityOn();
      actor->GetProperty()->SetEdgeColor(kEdgeColour[0] / 255.0, kEdgeColour[1] / 255.0,
                                         kEdgeColour[2] / 255.0);
    }
  }
  return actor;
}

// Depths along the camera's axis (parallel projection, so only the order matters): cracks in
// front of the mesh, the marker in front of the cracks.
constexpr double kCrackZ = 0.1, kMarkerZ = 0.2, kCameraZ = 1.0;

vtkSmartPointer<vtkActor> crackActor(const CrackPicture& picture) {
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> lines;
  vtkNew<vtkUnsignedCharArray> colours;
  colours->SetNumberOfComponents(3);
  for (const auto& crack : picture.cracks) {
    const vtkIdType a = points->InsertNextPoint(crack.a[0], crack.a[1], kCrackZ);
    const vtkIdType b = points->InsertNextPoint(crack.b[0], crack.b[1], kCrackZ);
    const vtkIdType ids[2] = {a, b};
    lines->InsertNextCell(2, ids);
    colours->InsertNextTypedTuple(crackClassColour(crack.crack_class).data());
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(lines);
  poly->GetCellData()->SetScalars(colours);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  mapper->SetScalarModeToUseCellData();
  mapper->SetColorModeToDirectScalars();
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLighting(false);
  actor->GetProperty()->SetLineWidth(kCrackLineWidth);
  return actor;
}

// A ring centred on the impact point: unlike an arrow above it, it stays visible when the zoom's
// window ends at the impacted surface.
vtkSmartPointer<vtkActor> markerActor(const std::array<double, 2>& at, double radius) {
  constexpr int kSegments = 32;
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  vtkNew<vtkCellArray> ring;
  ring->InsertNextCell(kSegments + 1);
  for (int i = 0; i <= kSegments; ++i) {
    const double phi = 2.0 * M_PI * i / kSegments;
    ring->InsertCellPoint(points->InsertNextPoint(at[0] + radius * std::cos(phi),
                                                  at[1] + radius * std::sin(phi), kMarkerZ));
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetLines(ring);
  vtkNew<vtkPolyDataMapper> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor>::New();
  actor->SetMapper(mapper);
  actor->GetProperty()->SetLighting(false);
  actor->GetProperty()->SetLineWidth(2.0F);
  setColour(actor->GetProperty(), kMarkerColour);
  return actor;
}

// A polyline or filled quad in pixels of the full window (VTK's y up).
vtkSmartPointer<vtkActor2D> pixelShape(const std::vector<std::array<double, 2>>& xy, bool fill,
                                       const Rgb& colour, float line_width) {
  vtkNew<vtkPoints> points;
  for (const auto& p : xy) points->InsertNextPoint(p[0], p[1], 0.0);
  vtkNew<vtkCellArray> cell;
  cell->InsertNextCell(static_cast<int>(xy.size()));
  for (std::size_t i = 0; i < xy.size(); ++i) cell->InsertCellPoint(static_cast<vtkIdType>(i));
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  if (fill) {
    poly->SetPolys(cell);
  } else {
    poly->SetLines(cell);
  }
  vtkNew<vtkPolyDataMapper2D> mapper;
  mapper->SetInputData(poly);
  auto actor = vtkSmartPointer<vtkActor2D>::New();
  actor->SetMapper(mapper);
  setColour(actor->GetProperty(), colour);
  actor->GetProperty()->SetLineWidth(line_width);
  return actor;
}

vtkSmartPointer<vtkTextActor> text(const std::string& s, int font, double x, double y, bool centred,
                                   bool bold = false) {
  auto actor = vtkSmartPointer<vtkTextActor>::New();
  actor->SetInput(s.c_str());
  vtkTextProperty* p = actor->GetTextProperty();
  p->SetFontFamilyToArial();
  p->SetFontSize(font);
  p->SetBold(bold);
  setColour(p, kTextColour);
  p->SetVerticalJustificationToCentered();
  if (centred) {
    p->SetJustificationToCentered();
  } else {
    p->SetJustificationToLeft();
  }
  actor->SetDisplayPosition(static_cast<int>(std::lround(x)), static_cast<int>(std::lround(y)));
  return actor;
}

// 1, 2 or 5 × 10^k metres, the largest of these that fits in `max_length`.
double niceLength(double max_length) {
  const double decade = std::pow(10.0, std::floor(std::log10(max_length)));
  for (double f : {5.0, 2.0, 1.0}) {
    if (f * decade <= max_length) return f * decade;
  }
  return decade;
}

std::string millimetres(double metres) {
  const double mm = metres * 1e3;
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g mm", mm);
  return buffer;
}

std::string describe(const std::filesystem::path& p) {
  return "'" + p.string() + "'";
}

void requireDisplay(const char* function, const std::filesystem::path& png) {
  if (!xDisplayAnswers()) {
    throw std::runtime_error(std::string(function) + ": cannot render " + describe(png) +
                             ": no X display answers (DISPLAY unset or dead); create a "
                             "fdem::postprocess::HeadlessDisplay first");
  }
}

// The window's pixels, PNG-encoded in memory and written by us: vtkPNGWriter only prints an
// error when the file cannot be opened, so this is where the failure becomes an exception.
void writePng(vtkRenderWindow* window, const std::filesystem::path& png) {
  vtkNew<vtkWindowToImageFilter> grab;
  grab->SetInput(window);
  grab->SetInputBufferTypeToRGB();
  grab->ReadFrontBufferOff();
  grab->Update();
  vtkNew<vtkPNGWriter> writer;
  writer->SetInputConnection(grab->GetOutputPort());
  writer->WriteToMemoryOn();
  writer->Write();
  vtkUnsignedCharArray* bytes = writer->GetResult();
  if (bytes == nullptr || bytes->GetNumberOfValues() == 0) {
    throw std::runtime_error("cannot encode the picture for " + describe(png));
  }
  std::ofstream out(png, std::ios::binary | std::ios::trunc);
  if (out) {
    out.write(reinterpret_cast<const char*>(bytes->GetPointer(0)), bytes->GetNumberOfValues());
  }
  out.close();
  if (!out) throw std::runtime_error("cannot write the picture " + describe(png));
}

}  // namespace

Rgb crackClassColour(int crack_class) {
  if (crack_class < 0) throw std::invalid_argument("crackClassColour: negative class");
  if (crack_class < static_cast<int>(kPalette.size())) return kPalette[crack_class];
  return hueColour(crack_class);
}

Rgb chartSeriesColour(int series) {
  return crackClassColour(series);
}

PicturePixelMap crackPicturePixelMap(const CrackPicture& picture, int width, int height) {
  checkImageSize(width, height, "renderCrackPattern");
  validate(picture);
  const auto window = shownWindow(picture);
  return pixelMapFor(window, layoutFor(picture, window, width, height), width, height);
}

void renderCrackPattern(const CrackPicture& picture, const std::filesystem::path& png, int width,
                        int height) {
  checkImageSize(width, height, "renderCrackPattern");
  validate(picture);
  const auto shown = shownWindow(picture);
  const Layout layout = layoutFor(picture, shown, width, height);
  const PicturePixelMap map = pixelMapFor(shown, layout, width, height);
  requireDisplay("renderCrackPattern", png);

  vtkNew<vtkRenderWindow> window;
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);  // no blending at edges: the PNG has the exact class colours
  window->SetSize(width, height);

  // The frame (title, scale bar, legend) fills the image; the plot renderer's viewport is
  // exactly the shown window, so the mesh outside it is clipped, not drawn over the legend.
  vtkNew<vtkRenderer> frame;
  frame->SetBackground(1.0, 1.0, 1.0);
  vtkNew<vtkRenderer> plot;
  plot->SetBackground(1.0, 1.0, 1.0);
  const double w = width, h = height;
  plot->SetViewport(map.plot_left / w, (height - map.plot_bottom) / h, map.plot_right / w,
                    (height - map.plot_top) / h);
  window->AddRenderer(frame);
  window->AddRenderer(plot);

  if (!picture.mesh.triangles.empty()) plot->AddActor(meshActor(picture.mesh, map));
  if (!picture.cracks.empty()) plot->AddActor(crackActor(picture));
  if (picture.impact_point) plot->AddActor(markerActor(*picture.impact_point, 9.0 / map.scale));

  vtkCamera* camera = plot->GetActiveCamera();
  camera->ParallelProjectionOn();
  const auto& win = map.window;
  const double xc = 0.5 * (win[0] + win[1]), yc = 0.5 * (win[2] + win[3]);
  camera->SetFocalPoint(xc, yc, 0.0);
  camera->SetPosition(xc, yc, kCameraZ);
  camera->SetViewUp(0.0, 1.0, 0.0);
  camera->SetParallelScale(0.5 * (win[3] - win[2]));
  camera->SetClippingRange(0.5 * kCameraZ, 2.0 * kCameraZ);

  // Frame, in pixels from the image's bottom-left.
  if (!picture.title.empty()) {
    frame->AddActor2D(text(picture.title, layout.title_font, 0.5 * width,
                           h - 0.5 * layout.title_band, true, true));
  }
  {
    const double bar = niceLength(0.8 * layout.scale_bar_width / map.scale);
    const double x0 = layout.margin, x1 = x0 + bar * map.scale;
    const double y = layout.bottom_band - layout.margin / 2.0 - layout.row_height * 0.5;
    const double tick = 0.3 * layout.label_font;
    frame->AddActor2D(
        pixelShape({{x0, y + tick}, {x0, y}, {x1, y}, {x1, y + tick}}, false, kTextColour, 2.0F));
    frame->AddActor2D(text(millimetres(bar), layout.label_font, 0.5 * (x0 + x1),
                           y - 0.8 * layout.label_font, true));
  }
  for (std::size_t i = 0; i < layout.legend_classes.size(); ++i) {
    const int c = layout.legend_classes[i];
    const double x = layout.entry_position[i][0], y = layout.entry_position[i][1];
    const double swatch = 2.0 * layout.label_font;
    frame->AddActor2D(
        pixelShape({{x, y}, {x + swatch, y}}, false, crackClassColour(c), kCrackLineWidth + 1.0F));
    frame->AddActor2D(text(picture.class_names[static_cast<std::size_t>(c)], layout.label_font,
                           x + swatch + 0.5 * layout.label_font, y, false));
  }

  window->Render();
  writePng(window, png);
}

void plotChart(const Chart& chart, const std::filesystem::path& png, int width, int height) {
  checkImageSize(width, height, "plotChart");
  if (chart.series.empty()) throw std::invalid_argument("plotChart: the chart has no series");
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const ChartSeries& series = chart.series[s];
    const std::string name = "plotChart: series " + std::to_string(s) + " ('" + series.label + "')";
    if (series.x.size() != series.y.size()) {
      throw std::invalid_argument(name + " has " + std::to_string(series.x.size()) + " x but " +
                                  std::to_string(series.y.size()) + " y values");
    }
    if (series.x.empty()) throw std::invalid_argument(name + " is empty");
    for (std::size_t i = 0; i < series.x.size(); ++i) {
      if (!std::isfinite(series.x[i]) || !std::isfinite(series.y[i])) {
        throw std::invalid_argument(name + " has a value that is not finite at " +
                                    std::to_string(i));
      }
      if (chart.log_x && series.x[i] <= 0) {
        throw std::invalid_argument(name + " has x <= 0 at " + std::to_string(i) +
                                    " on a logarithmic x axis");
      }
      if (chart.log_y && series.y[i] <= 0) {
        throw std::invalid_argument(name + " has y <= 0 at " + std::to_string(i) +
                                    " on a logarithmic y axis");
      }
    }
  }
  requireDisplay("plotChart", png);

  const int font = std::clamp(static_cast<int>(height * 0.022), 10, 28);
  vtkNew<vtkContextView> view;
  view->GetRenderer()->SetBackground(1.0, 1.0, 1.0);
  vtkRenderWindow* window = view->GetRenderWindow();
  window->SetOffScreenRendering(1);
  window->SetMultiSamples(0);
  window->SetSize(width, height);

  vtkNew<vtkChartXY> xy;
  view->GetScene()->AddItem(xy);
  // VTK 9.1's chart draws its title inside its own rectangle, over the top of the plot (a bar's
  // top or the axis' last label): the chart gets the scene less a band at the top, and the title
  // is a text actor in that band.
  const int title_font = static_cast<int>(font * 1.4);
  const int title_band = chart.title.empty() ? font : 3 * font;
  xy->SetLayoutStrategy(vtkChart::FILL_RECT);
  xy->SetSize(vtkRectf(0.0F, 0.0F, static_cast<float>(width - font),  // room for the last label
                       static_cast<float>(height - title_band)));
  if (!chart.title.empty()) {
    view->GetRenderer()->AddActor2D(
        text(chart.title, title_font, 0.5 * width, height - 0.5 * title_band, true, true));
  }
  struct AxisText {
    int axis;
    const std::string& title;
  };
  for (const AxisText& a :
       {AxisText{vtkAxis::BOTTOM, chart.x_label}, AxisText{vtkAxis::LEFT, chart.y_label}}) {
    vtkAxis* axis = xy->GetAxis(a.axis);
    axis->SetTitle(a.title);
    axis->GetTitleProperties()->SetFontSize(font);
    axis->GetLabelProperties()->SetFontSize(static_cast<int>(font * 0.9));
  }
  if (chart.log_x) xy->GetAxis(vtkAxis::BOTTOM)->SetLogScale(true);
  if (chart.log_y) xy->GetAxis(vtkAxis::LEFT)->SetLogScale(true);
  xy->SetBarWidthFraction(0.85F);

  std::vector<vtkSmartPointer<vtkTable>> tables;  // the plots' inputs, alive until rendered
  for (std::size_t s = 0; s < chart.series.size(); ++s) {
    const ChartSeries& series = chart.series[s];
    auto table = vtkSmartPointer<vtkTable>::New();
    vtkNew<vtkDoubleArray> x, y;
    // Column names must differ between series' tables only for the legend, which uses the label.
    x->SetName("x");
    y->SetName(series.label.empty() ? ("series " + std::to_string(s)).c_str()
                                    : series.label.c_str());
    const auto n = static_cast<vtkIdType>(series.x.size());
    x->SetNumberOfValues(n);
    y->SetNumberOfValues(n);
    for (vtkIdType i = 0; i < n; ++i) {
      x->SetValue(i, series.x[static_cast<std::size_t>(i)]);
      y->SetValue(i, series.y[static_cast<std::size_t>(i)]);
    }
    table->AddColumn(x);
    table->AddColumn(y);
    tables.push_back(table);
    vtkPlot* plot = xy->AddPlot(chart.kind == Chart::Kind::kBars ? vtkChart::BAR : vtkChart::LINE);
    plot->SetInputData(table, 0, 1);
    const Rgb c = chartSeriesColour(static_cast<int>(s));
    plot->SetColor(c[0], c[1], c[2], 255);
    plot->SetWidth(chart.kind == Chart::Kind::kBars ? 1.0F : 2.5F);
    if (!series.label.empty()) plot->SetLabel(series.label);
  }
  if (chart.series.size() > 1) {
    xy->SetShowLegend(true);
    xy->GetLegend()->GetLabelProperties()->SetFontSize(font);
    xy->GetLegend()->SetInline(false);  // beside the plot, never over the curves' ends
  }

  window->Render();
  writePng(window, png);
}

RgbImage readPng(const std::filesystem::path& png) {
  std::error_code ec;
  if (!std::filesystem::is_regular_file(png, ec)) {
    throw std::runtime_error("readPng: no file " + describe(png));
  }
  vtkNew<vtkPNGReader> reader;
  if (reader->CanReadFile(png.string().c_str()) == 0) {
    throw std::runtime_error("readPng: " + describe(png) + " is not a PNG file");
  }
  reader->SetFileName(png.string().c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int dims[3];
  image->GetDimensions(dims);
  vtkDataArray* scalars = image->GetPointData()->GetScalars();
  if (scalars == nullptr || dims[0] <= 0 || dims[1] <= 0 ||
      scalars->GetDataType() != VTK_UNSIGNED_CHAR) {
    throw std::runtime_error("readPng: cannot read " + describe(png) + " as 8-bit pixels");
  }
  const int components = scalars->GetNumberOfComponents();
  auto* data = static_cast<const unsigned char*>(scalars->GetVoidPointer(0));
  RgbImage out;
  out.width = dims[0];
  out.height = dims[1];
  out.rgb.resize(static_cast<std::size_t>(dims[0]) * dims[1] * 3);
  for (int row = 0; row < dims[1]; ++row) {
    const int vtk_row = dims[1] - 1 - row;  // VTK's images start at the bottom
    for (int col = 0; col < dims[0]; ++col) {
      const unsigned char* p =
          data + (static_cast<std::size_t>(vtk_row) * dims[0] + col) * components;
      std::uint8_t* q = &out.rgb[(static_cast<std::size_t>(row) * dims[0] + col) * 3];
      const bool grey = components < 3;
      q[0] = p[0];
      q[1] = grey ? p[0] : p[1];
      q[2] = grey ? p[0] : p[2];
    }
  }
  return out;
}

}  // namespace fdem::postprocess
