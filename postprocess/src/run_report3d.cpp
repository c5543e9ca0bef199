// The analysis of a 3D results directory (see run_report3d.hpp). analyseRun checks the folder,
// run.json and the scene for both dimensions and hands a 3D run to analyseRun3dFrom.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>

#include "crack_arrays.hpp"
#include "fdem/common/error.hpp"
#include "fdem/postprocess/results_dir.hpp"
#include "fdem/postprocess/run_report.hpp"
#include "force_pulse.hpp"
#include "run_report3d_detail.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;

std::vector<Point3> triples(const std::vector<double>& flat) {
  std::vector<Point3> out(flat.size() / 3);
  for (std::size_t i = 0; i < out.size(); ++i)
    out[i] = {flat[3 * i], flat[3 * i + 1], flat[3 * i + 2]};
  return out;
}

// A frame of tetrahedra; `fragment` is optional (an elastic run has none).
TetMesh readTetFrame(const fs::path& path) {
  const VtuFile vtu(path);
  for (int type : vtu.cellTypes())
    if (type != kVtkTetra)
      throw InputError(path.string(),
                       fmt::format("has cells of VTK type {}, not tetrahedra (a 3D frame)", type));
  TetMesh mesh;
  const auto points = vtu.points();
  const auto displacement = vtu.pointArrayDouble("displacement", 3);
  mesh.velocity = triples(vtu.pointArrayDouble("velocity", 3));
  mesh.points.resize(points.size());
  mesh.reference_points.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t k = 0; k < 3; ++k) {
      mesh.points[i][k] = points[i][k];
      mesh.reference_points[i][k] = points[i][k] - displacement[3 * i + k];
    }
  const CellConnectivity cells = vtu.cells();
  mesh.tets.resize(vtu.cellCount());
  for (std::size_t c = 0; c < mesh.tets.size(); ++c) {
    if (cells.offsets[c + 1] - cells.offsets[c] != 4)
      throw InputError(path.string(), fmt::format("cell {} does not have four points", c));
    for (std::size_t v = 0; v < 4; ++v) {
      const auto node = cells.connectivity[static_cast<std::size_t>(cells.offsets[c]) + v];
      if (node < 0 || static_cast<std::size_t>(node) >= points.size())
        throw InputError(path.string(),
                         fmt::format("cell {} names point {} of {}", c, node, points.size()));
      mesh.tets[c][v] = node;
    }
  }
  mesh.ply = vtu.cellArrayInt("ply");
  mesh.body = vtu.cellArrayInt("body");
  mesh.density = vtu.cellArrayDouble("density");
  mesh.fragment = vtu.hasCellArray("fragment") ? vtu.cellArrayInt("fragment")
                                               : std::vector<int>(mesh.tets.size(), 0);
  return mesh;
}

std::vector<CrackTriangle> readCrackTriangles(const fs::path& path) {
  const VtuFile vtu(path);
  std::vector<CrackTriangle> out;
  if (vtu.cellCount() == 0) return out;
  for (int type : vtu.cellTypes())
    if (type != kVtkTriangle)
      throw InputError(path.string(),
                       fmt::format("has cells of VTK type {}, not triangles (3D cracks)", type));
  const auto points = vtu.points();
  const auto cells = vtu.cells();
  const CrackArrays arrays = readCrackArrays(vtu);
  // The classes are measured against the undeformed pane: without `displacement` there is no
  // reference configuration to measure in.
  if (!arrays.has_displacement)
    throw InputError(path.string(),
                     "has no point array 'displacement' (3 components): the 3D report measures "
                     "cracks in the reference configuration");
  const auto& [break_time, damage, dissipated, mode, kind, layer, broken, has_displacement,
               displacement] = arrays;
  out.resize(vtu.cellCount());
  for (std::size_t c = 0; c < out.size(); ++c) {
    if (cells.offsets[c + 1] - cells.offsets[c] != 3)
      throw InputError(path.string(), fmt::format("triangle {} does not have three points", c));
    CrackTriangle& t = out[c];
    for (std::size_t v = 0; v < 3; ++v) {
      const auto node = cells.connectivity[static_cast<std::size_t>(cells.offsets[c]) + v];
      if (node < 0 || static_cast<std::size_t>(node) >= points.size())
        throw InputError(path.string(),
                         fmt::format("cell {} names point {} of {}", c, node, points.size()));
      const auto n = static_cast<std::size_t>(node);
      for (std::size_t k = 0; k < 3; ++k) {
        t.current[v][k] = points[n][k];
        t.reference[v][k] = points[n][k] - displacement[3 * n + k];
      }
    }
    t.broken = broken[c];
    t.break_time = break_time[c];
    t.damage = damage[c];
    t.mode = mode[c];
    t.kind = kind[c];
    t.layer = layer[c];
    t.dissipated = dissipated[c];
  }
  return out;
}

double lastOf(const CsvTable& table, const char* column) {
  if (!table.hasColumn(column)) return 0.0;
  const auto values = table.column(column);
  return values.empty() || !std::isfinite(values.back()) ? 0.0 : values.back();
}

void analyseImpactor(RunAnalysis3d& a, const CsvTable& impactor, const TetMesh& first) {
  const auto time = impactor.column("time");
  if (time.empty()) throw InputError(impactor.path.string(), "has no samples");
  std::array<std::vector<double>, 3> velocity;
  const char* velocity_columns[3] = {"velocity_x", "velocity_y", "velocity_z"};
  for (std::size_t k = 0; k < 3; ++k) velocity[k] = impactor.column(velocity_columns[k]);
  for (std::size_t k = 0; k < 3; ++k) {
    a.initial_velocity[k] = velocity[k].front();
    a.final_velocity[k] = velocity[k].back();
  }
  a.force_known = impactor.hasColumn("force_x") && impactor.hasColumn("force_y") &&
                  impactor.hasColumn("force_z");
  if (a.force_known) {
    const auto fx = impactor.column("force_x"), fy = impactor.column("force_y"),
               fz = impactor.column("force_z");
    a.force.label = "contact force";
    a.force.time = time;
    for (std::size_t i = 0; i < time.size(); ++i)
      a.force.value.push_back(std::sqrt(fx[i] * fx[i] + fy[i] * fy[i] + fz[i] * fz[i]));
    const ForcePulse pulse = forcePulse(time, a.force.value);
    a.peak_force = pulse.peak;
    a.peak_time = pulse.peak_time;
    a.contact_start = pulse.start;
    a.contact_end = pulse.end;
    a.contact_ongoing_at_end = pulse.ongoing_at_end;
  }
  // The impactor is the last body and lies outside the laminate (docs/output.md, `body`).
  int impactor_body = 0;
  for (std::size_t c = 0; c < first.tets.size(); ++c)
    if (first.ply[c] < 0) impactor_body = std::max(impactor_body, first.body[c]);
  if (impactor_body > 0)
    for (std::size_t c = 0; c < first.tets.size(); ++c)
      if (first.body[c] == impactor_body) a.impactor_mass += first.density[c] * tetVolume(first, c);
  auto kinetic = [&](const std::array<double, 3>& v) {
    return 0.5 * a.impactor_mass * (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]);
  };
  a.impactor_energy_initial = kinetic(a.initial_velocity);
  a.impactor_energy_final = kinetic(a.final_velocity);
}

void analyseEnergy(RunAnalysis3d& a, const CsvTable& energy) {
  a.ledger_fracture = lastOf(energy, "fracture");
  a.joint_friction = lastOf(energy, "joint_friction");
  a.contact_friction = lastOf(energy, "friction");
  a.material_dissipation = lastOf(energy, "dissipated");
  if (energy.hasColumn("balance_error")) {
    const auto balance = energy.column("balance_error");
    for (double b : balance)
      if (std::isfinite(b)) a.max_balance_error = std::max(a.max_balance_error, std::abs(b));
    if (!balance.empty() && std::isfinite(balance.back())) a.final_balance_error = balance.back();
  }
  const auto time = energy.column("time");
  for (const auto& name : energy.header) {
    if (name == "time" || name == "balance_error") continue;
    a.energy_history.push_back({name, time, energy.column(name)});
  }
}

// The bottom face of the last ply (reference z within tolerance of its bottom): the largest
// downward displacement of its nodes.
void addDeflection(RunAnalysis3d& a, const TetMesh& frame, double time) {
  const double bottom = a.plies.back().z_bottom;
  const double tolerance = 1e-6 * (a.plies.front().z_top - bottom);
  std::vector<bool> on_laminate(frame.points.size(), false);
  for (std::size_t c = 0; c < frame.tets.size(); ++c)
    if (frame.ply[c] >= 0)
      for (auto n : frame.tets[c]) on_laminate[static_cast<std::size_t>(n)] = true;
  double largest = 0;
  std::array<double, 2> at{};
  for (std::size_t i = 0; i < frame.points.size(); ++i) {
    if (!on_laminate[i] || std::abs(frame.reference_points[i][2] - bottom) > tolerance) continue;
    const double down = frame.reference_points[i][2] - frame.points[i][2];
    if (down > largest) {
      largest = down;
      at = {frame.reference_points[i][0], frame.reference_points[i][1]};
    }
  }
  a.deflection.time.push_back(time);
  a.deflection.value.push_back(largest);
  a.final_deflection = largest;
  if (largest > a.max_deflection) {
    a.max_deflection = largest;
    a.max_deflection_time = time;
    a.max_deflection_at = at;
  }
}

PaneSymmetry paneSymmetry(Symmetry s) {
  return s == Symmetry::Quarter ? PaneSymmetry::kQuarter
         : s == Symmetry::Half  ? PaneSymmetry::kHalf
                                : PaneSymmetry::kNone;
}

// Every triangle is classified and its dissipated energy booked to its class (a damaged joint
// has released energy too); the crack pattern (areas, radial cracks, rings, the cone) is that of
// the broken ones, as the 2D network is of the broken joints: a damaged facet has not opened.
void analyseCracks(RunAnalysis3d& a) {
  a.classes.reserve(a.triangles.size());
  std::vector<std::vector<CrackTriangle>> radial(a.plies.size()), rings(a.plies.size());
  std::vector<CrackTriangle> cone;
  for (const CrackTriangle& t : a.triangles) {
    const CrackClass3d c = classifyCrackTriangle(t, a.axis);
    a.classes.push_back(c);
    const auto k = static_cast<std::size_t>(c);
    const bool broken = t.broken >= 1;
    const double area = broken ? measureTriangle(t, a.axis).area : 0.0;
    const double dissipated = std::isfinite(t.dissipated) ? t.dissipated : 0.0;
    a.area_by_class[k] += area;
    a.dissipated_by_class[k] += dissipated;
    if (broken) ++a.broken_triangles;
    if (t.kind == kJointKindInterface)
      a.interface_debonding += dissipated;
    else if (t.kind == kJointKindTear)
      a.interlayer_tearing += dissipated;
    else
      a.glass_fracture += dissipated;
    if (t.layer < 0 || static_cast<std::size_t>(t.layer) >= a.plies.size()) continue;
    const auto p = static_cast<std::size_t>(t.layer);
    Ply3d& ply = a.plies[p];
    ply.area_by_class[k] += area;
    ply.dissipated_by_class[k] += dissipated;
    if (!broken) continue;
    if (t.kind == kJointKindCrack && t.break_time >= 0 &&
        (ply.first_crack_time < 0 || t.break_time < ply.first_crack_time))
      ply.first_crack_time = t.break_time;
    if (c == CrackClass3d::kRadial) radial[p].push_back(t);
    if (c == CrackClass3d::kCircumferential) rings[p].push_back(t);
    if (c == CrackClass3d::kCone) cone.push_back(t);
  }
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    a.plies[p].radial = countRadialCracks(radial[p], a.axis);
    a.plies[p].circumferential = findCircumferentialCracks(rings[p], a.axis);
  }
  a.cone = fitCone3d(cone, a.axis);
}

void analyseFragments(RunAnalysis3d& a, const TetMesh& last, double first_mass) {
  std::vector<CrackTriangle> broken;
  for (const CrackTriangle& t : a.triangles)
    if (t.broken >= 1) broken.push_back(t);
  std::vector<bool> glass;
  for (const Ply3d& ply : a.plies) glass.push_back(ply.glass);
  a.fragments = labelPieces3d(last, broken, glass, a.axis);
  a.mass = checkMassConservation(a.fragments.total_mass, first_mass);
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    Ply3d& ply = a.plies[p];
    if (!ply.glass) continue;
    std::vector<Piece3d> of_ply;
    for (const Piece3d& piece : a.fragments.pieces)
      if (piece.ply == static_cast<int>(p) && piece.equivalent_diameter > 0) {
        ply.sizes.push_back(piece.equivalent_diameter);
        if (piece.cells >= 2)
          ply.resolved_sizes.push_back(piece.equivalent_diameter);
        else
          ++ply.single_element_pieces;
        of_ply.push_back(piece);
      }
    ply.histogram = sizeHistogram(ply.sizes, a.histogram_bins);
    ply.weibull = fitWeibull(ply.resolved_sizes);
    ply.power_law = fitPowerLaw(ply.resolved_sizes);
    ply.en12150 = en12150Count(of_ply, a.pane, a.axis);
  }
}

}  // namespace

bool isThreeDimensionalResults(const fs::path& results) {
  std::ifstream in(results / "run.json");
  if (!in) return false;
  const nlohmann::json run = nlohmann::json::parse(in, nullptr, false);
  return run.is_object() && run.contains("dimension") && run["dimension"].is_number() &&
         run["dimension"].get<double>() == 3.0;
}

RunAnalysis3d analyseRun3d(const fs::path& results) {
  RunAnalysis analysis = analyseRun(results);
  if (!analysis.three_d)
    throw InputError((results / "run.json").string(),
                     "does not say \"dimension\": 3: not the results of a 3D run");
  return *analysis.three_d;
}

RunAnalysis3d analyseRun3dFrom(const fs::path& results, const std::vector<PvdEntry>& entries,
                               const std::optional<Scene>& scene, const RunHeader3d& header) {
  RunAnalysis3d a;
  a.results = results;
  a.run_status = header.status;
  a.stop_reason = header.stop_reason;
  a.run_warnings = header.warnings;
  a.frame_count = entries.size();
  a.first_time = entries.front().time;
  a.last_time = entries.back().time;

  const TetMesh first = readTetFrame(entries.front().file);
  int ply_count = 0;
  for (int p : first.ply) ply_count = std::max(ply_count, p + 1);
  if (ply_count == 0)
    throw InputError(entries.front().file.string(), "array 'ply' marks no cell of the laminate");
  a.plies.resize(static_cast<std::size_t>(ply_count));
  for (Ply3d& ply : a.plies) {
    ply.z_bottom = std::numeric_limits<double>::max();
    ply.z_top = std::numeric_limits<double>::lowest();
  }
  a.model_bounds = {std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest(),
                    std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
  double first_mass = 0;
  for (std::size_t c = 0; c < first.tets.size(); ++c) {
    first_mass += first.density[c] * tetVolume(first, c);
    const int p = first.ply[c];
    if (p < 0) continue;
    Ply3d& ply = a.plies[static_cast<std::size_t>(p)];
    for (auto n : first.tets[c]) {
      const Point3& r = first.reference_points[static_cast<std::size_t>(n)];
      ply.z_bottom = std::min(ply.z_bottom, r[2]);
      ply.z_top = std::max(ply.z_top, r[2]);
      a.model_bounds[0] = std::min(a.model_bounds[0], r[0]);
      a.model_bounds[1] = std::max(a.model_bounds[1], r[0]);
      a.model_bounds[2] = std::min(a.model_bounds[2], r[1]);
      a.model_bounds[3] = std::max(a.model_bounds[3], r[1]);
    }
    ply.density = first.density[c];
  }
  a.scene_used = scene && scene->geometry.plies.size() == a.plies.size();
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    Ply3d& ply = a.plies[p];
    identifyPly(ply, p, scene, a.scene_used);
    a.axis.plies.push_back({ply.z_bottom, ply.z_top});
  }
  a.axis.z_top = a.plies.front().z_top;
  if (scene) {
    a.cone_reference_deg = scene->post.cone_reference_angle > 0
                               ? scene->post.cone_reference_angle * 180.0 / std::numbers::pi
                               : a.cone_reference_deg;
    if (scene->post.histogram_bins > 0) a.histogram_bins = scene->post.histogram_bins;
    a.render = scene->post.render;
  }

  const CsvTable impactor = readCsv(results / "impactor.csv");
  const CsvTable energy = readCsv(results / "energy.csv");
  analyseImpactor(a, impactor, first);
  // The impact axis: the scene's impact point; without the scene, the impactor's first position
  // (a full model's ball is centred on it).
  if (scene) {
    a.axis.x0 = scene->impactor.impact_point[0];
    a.axis.y0 = scene->impactor.impact_point[1];
    a.axis.symmetry = paneSymmetry(scene->geometry.symmetry);
  } else {
    a.axis.x0 = impactor.column("position_x").front();
    a.axis.y0 = impactor.column("position_y").front();
  }
  // The full pane: the scene's span × width, else the model mirrored about its planes.
  const auto& mb = a.model_bounds;
  const bool quarter = a.axis.symmetry == PaneSymmetry::kQuarter;
  const bool mirrored_x = a.axis.symmetry != PaneSymmetry::kNone;
  a.pane = {mirrored_x ? 2 * a.axis.x0 - mb[1] : mb[0], mb[1],
            quarter ? 2 * a.axis.y0 - mb[3] : mb[2], mb[3]};
  if (scene && scene->geometry.span > 0 && scene->geometry.width > 0) {
    const double cx = mirrored_x ? a.axis.x0 : 0.5 * (mb[0] + mb[1]);
    const double cy = quarter ? a.axis.y0 : 0.5 * (mb[2] + mb[3]);
    a.pane = {cx - 0.5 * scene->geometry.span, cx + 0.5 * scene->geometry.span,
              cy - 0.5 * scene->geometry.width, cy + 0.5 * scene->geometry.width};
  }

  // One pass over the frames: the back face's deflection; the last frame kept.
  TetMesh last;
  for (std::size_t f = 0; f < entries.size(); ++f) {
    TetMesh frame = f == 0 ? first : readTetFrame(entries[f].file);
    addDeflection(a, frame, entries[f].time);
    if (f + 1 == entries.size()) last = std::move(frame);
  }
  a.deflection.label = "back-face deflection";
  if (last.tets.size() != first.tets.size())
    throw InputError(
        entries.back().file.string(),
        fmt::format("has {} cells, the first frame {}", last.tets.size(), first.tets.size()));

  if (fs::exists(results / "cracks.vtu")) {
    a.cracks_file = results / "cracks.vtu";
  } else if (fs::exists(results / "cracks.pvd")) {
    const auto crack_entries = readPvd(results / "cracks.pvd");
    if (!crack_entries.empty()) a.cracks_file = crack_entries.back().file;
  }
  if (!a.cracks_file.empty()) a.triangles = readCrackTriangles(a.cracks_file);
  analyseCracks(a);
  analyseEnergy(a, energy);
  analyseFragments(a, last, first_mass);
  return a;
}

}  // namespace fdem::postprocess
