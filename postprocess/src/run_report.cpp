// The analysis of a results directory and the report files written from it (see run_report.hpp).
// Everything comes from the files through the VTK readers and the CSV/JSON parsers; the scene is
// used, when run.json names one that still loads, only for names and reference values.
#include "fdem/postprocess/run_report.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <numbers>
#include <optional>
#include <tuple>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/common/scene.hpp"
#include "fdem/postprocess/vtu_reader.hpp"
#include "force_pulse.hpp"
#include "run_report3d_detail.hpp"

namespace fdem::postprocess {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// The scene the results came from, when run.json names it and it still loads.
std::optional<Scene> sceneOfRun(const json& run, const fs::path& results) {
  if (!run.contains("scene") || !run["scene"].is_object() || !run["scene"].contains("file") ||
      !run["scene"]["file"].is_string())
    return std::nullopt;
  const fs::path file = run["scene"]["file"].get<std::string>();
  for (const fs::path& candidate :
       {file, results / file, results.parent_path() / file.filename()}) {
    std::error_code ec;
    if (!fs::is_regular_file(candidate, ec)) continue;
    try {
      return loadScene(candidate.string());
    } catch (const std::exception& e) {
      spdlog::warn("the scene {} does not load ({}); going on without it", candidate.string(),
                   e.what());
      return std::nullopt;
    }
  }
  return std::nullopt;
}

// Densities by ply and by body from the scene: body 0 the laminate, then the rubber strips in
// scene order, then the impactor (docs/output.md, `body`).
DensityFallback densitiesOfScene(const Scene& scene) {
  DensityFallback fallback;
  for (const Ply& ply : scene.geometry.plies)
    fallback.by_ply.push_back(scene.material(ply.material).density);
  fallback.by_body.push_back(0.0);
  for (const Support& s : scene.geometry.supports)
    if (s.type == SupportType::RubberStrip)
      fallback.by_body.push_back(scene.material(s.material).density);
  if (scene.impactor.present)
    fallback.by_body.push_back(scene.material(scene.impactor.material).density);
  return fallback;
}

// Seconds since the last call (the first: since construction).
class PhaseClock {
 public:
  double lap() {
    const auto now = std::chrono::steady_clock::now();
    const double seconds = std::chrono::duration<double>(now - last_).count();
    last_ = now;
    return seconds;
  }

 private:
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

double finiteOr(double value, double fallback) {
  return std::isfinite(value) ? value : fallback;
}

void analyseImpact(RunAnalysis& a, const CsvTable& impactor, const ResultsFrame& first) {
  const auto time = impactor.column("time");
  const auto force_x = impactor.column("force_x");
  const auto force_y = impactor.column("force_y");
  const auto velocity_x = impactor.column("velocity_x");
  const auto velocity_y = impactor.column("velocity_y");
  if (time.empty()) throw InputError(impactor.path.string(), "has no samples");
  ImpactSummary& s = a.impact_summary;
  s.force_averaged = impactor.hasColumn("mean_force_x") && impactor.hasColumn("mean_force_y");
  const auto mean_x = s.force_averaged ? impactor.column("mean_force_x") : force_x;
  const auto mean_y = s.force_averaged ? impactor.column("mean_force_y") : force_y;
  s.force.label = "contact force";
  s.force.time = time;
  for (std::size_t i = 0; i < time.size(); ++i)
    s.force.value.push_back(std::hypot(mean_x[i], mean_y[i]));
  const ForcePulse pulse = forcePulse(time, s.force.value);
  s.peak_force = pulse.peak;
  s.peak_time = pulse.peak_time;
  s.contact_start = pulse.start;
  s.contact_end = pulse.end;
  s.contact_ongoing_at_end = pulse.ongoing_at_end;
  s.initial_velocity = {velocity_x.front(), velocity_y.front()};
  s.final_velocity = {velocity_x.back(), velocity_y.back()};
  // The impactor is the last body and lies outside the laminate (docs/output.md, `body`).
  int impactor_body = 0;
  for (std::size_t c = 0; c < first.body.size(); ++c)
    if (first.mesh.ply[c] < 0) impactor_body = std::max(impactor_body, first.body[c]);
  if (impactor_body > 0)
    for (std::size_t c = 0; c < first.body.size(); ++c)
      if (first.body[c] == impactor_body) s.impactor_mass += first.mesh.cell_mass[c];
  auto kinetic = [&](const Point2& v) {
    return 0.5 * s.impactor_mass * (v[0] * v[0] + v[1] * v[1]);
  };
  s.impactor_energy_initial = kinetic(s.initial_velocity);
  s.impactor_energy_final = kinetic(s.final_velocity);
}

ContactPeak contactPeakOfSamples(const CsvTable& impactor, double window) {
  ContactPeak best;
  if (!impactor.hasColumn("mean_force_x") || !impactor.hasColumn("contact_half_width")) return best;
  const auto time = impactor.column("time");
  const auto fx = impactor.column("mean_force_x");
  const auto fy = impactor.column("mean_force_y");
  const auto half_width = impactor.column("contact_half_width");
  // The first sample holds no steps (t = 0).
  std::size_t lo = 1, hi = 1;
  for (std::size_t i = 1; i < time.size(); ++i) {
    while (time[lo] < time[i] - 0.5 * window) ++lo;
    while (hi + 1 < time.size() && time[hi + 1] <= time[i] + 0.5 * window) ++hi;
    double sx = 0, sy = 0, weight = 0, moment = 0;
    for (std::size_t j = lo; j <= hi; ++j) {
      sx += fx[j];
      sy += fy[j];
      const double w = std::hypot(fx[j], fy[j]);
      weight += w;
      moment += w * half_width[j] * half_width[j];
    }
    const double count = static_cast<double>(hi - lo + 1);
    const double force = std::hypot(sx, sy) / count;
    if (weight > 0 && force > best.force) {
      best.found = true;
      best.time = time[i];
      best.window = time[hi] - time[lo];
      best.force = force;
      best.half_width = std::sqrt(moment / weight);
    }
  }
  return best;
}

void analyseEnergy(RunAnalysis& a, const CsvTable& energy) {
  EnergySplit& e = a.energy;
  auto last = [&](const char* column) {
    if (!energy.hasColumn(column)) return 0.0;
    const auto values = energy.column(column);
    return values.empty() ? 0.0 : finiteOr(values.back(), 0.0);
  };
  e.ledger_fracture = last("fracture");
  e.joint_friction = last("joint_friction");
  e.contact_friction = last("friction");
  e.material_dissipation = last("dissipated");
  e.absorbed_by_target =
      a.impact_summary.impactor_energy_initial - a.impact_summary.impactor_energy_final;
  for (const auto& j : a.joints) {
    const double w = finiteOr(j.dissipated, 0.0);
    if (j.segment.kind == kJointKindInterface) {
      e.interface_debonding += w;
    } else if (j.segment.kind == kJointKindTear) {
      e.interlayer_tearing += w;
    } else {
      e.glass_fracture += w;
      const int p = j.segment.layer;
      if (p >= 0 && static_cast<std::size_t>(p) < a.plies.size()) {
        PlyInfo& ply = a.plies[static_cast<std::size_t>(p)];
        ply.fracture_energy += w;
        const int mode = j.segment.mode;
        ply.fracture_energy_by_mode[mode >= 0 && mode < 4 ? mode : 0] += w;
      }
    }
  }
  if (energy.hasColumn("balance_error")) {
    const auto balance = energy.column("balance_error");
    for (double b : balance)
      if (std::isfinite(b)) a.max_balance_error = std::max(a.max_balance_error, std::abs(b));
    if (!balance.empty()) a.final_balance_error = finiteOr(balance.back(), 0.0);
  }
  const auto time = energy.column("time");
  for (const auto& name : energy.header) {
    if (name == "time" || name == "balance_error") continue;
    e.history.push_back({name, time, energy.column(name)});
  }
}

// Contact radius: the contact nodes' largest distance from the axis in the frame nearest the
// peak force.
double contactRadius(const ResultsFrame& frame, double x_impact) {
  if (frame.contact_force.empty()) return 0.0;
  std::vector<bool> on_laminate(frame.mesh.points.size(), false);
  for (std::size_t c = 0; c < frame.mesh.triangles.size(); ++c)
    if (frame.mesh.ply[c] >= 0)
      for (auto node : frame.mesh.triangles[c]) on_laminate[static_cast<std::size_t>(node)] = true;
  double radius = 0.0;
  for (std::size_t i = 0; i < frame.mesh.points.size(); ++i)
    if (on_laminate[i] && std::hypot(frame.contact_force[i][0], frame.contact_force[i][1]) > 0)
      radius = std::max(radius, std::abs(frame.mesh.points[i][0] - x_impact));
  return radius;
}

// The laminate nodes that carry a contact force in one frame: node, distance from the impact
// axis, force.
struct FrameContacts {
  double time = 0;
  std::vector<std::tuple<std::size_t, double, Point2>> nodes;
};

FrameContacts contactsOfFrame(const ResultsFrame& frame, double x_impact, double time) {
  FrameContacts out;
  out.time = time;
  if (frame.contact_force.empty()) return out;
  std::vector<bool> on_laminate(frame.mesh.points.size(), false);
  for (std::size_t cell = 0; cell < frame.mesh.triangles.size(); ++cell)
    if (frame.mesh.ply[cell] >= 0)
      for (auto node : frame.mesh.triangles[cell])
        on_laminate[static_cast<std::size_t>(node)] = true;
  for (std::size_t i = 0; i < frame.mesh.points.size(); ++i) {
    const Point2& f = frame.contact_force[i];
    if (on_laminate[i] && std::hypot(f[0], f[1]) > 0)
      out.nodes.emplace_back(i, frame.mesh.points[i][0] - x_impact, f);
  }
  return out;
}

// The contact at the peak of the force pulse. A penalty contact rings at its own high frequency
// and a frame is a snapshot of that ringing (a few nodes may carry most of the force), so each
// frame's nodal forces are averaged over kContactWindowFrames frames centred on it; the frame
// whose average total is largest is the peak, and its force and half-width come from the same
// average.
constexpr std::size_t kContactWindowFrames = 5;

ContactPeakFrame contactPeak(const std::vector<FrameContacts>& frames) {
  ContactPeakFrame best;
  const std::size_t half = kContactWindowFrames / 2;
  for (std::size_t f = 0; f < frames.size(); ++f) {
    const std::size_t lo = f >= half ? f - half : 0;
    const std::size_t hi = std::min(frames.size() - 1, f + half);
    std::map<std::size_t, std::pair<double, Point2>> mean;  // node -> distance, force sum
    for (std::size_t g = lo; g <= hi; ++g)
      for (const auto& [node, x, force] : frames[g].nodes) {
        auto& m = mean[node];
        m.first = x;
        m.second[0] += force[0];
        m.second[1] += force[1];
      }
    const double count = static_cast<double>(hi - lo + 1);
    double fx = 0, fy = 0, weight = 0, moment2 = 0, extent = 0;
    for (const auto& [node, m] : mean) {
      const double gx = m.second[0] / count, gy = m.second[1] / count;
      const double magnitude = std::hypot(gx, gy);
      fx += gx;
      fy += gy;
      weight += magnitude;
      moment2 += magnitude * m.first * m.first;
      extent = std::max(extent, std::abs(m.first));
    }
    const double force = std::hypot(fx, fy);
    if (weight > 0 && force > best.force) {
      best.found = true;
      best.time = frames[f].time;
      best.force = force;
      best.half_width = 2.0 * std::sqrt(moment2 / weight);
      best.extent = extent;
      best.window = frames[hi].time - frames[lo].time;
    }
  }
  return best;
}

// Per ply, the largest principal stretch of its elements: sqrt of the largest eigenvalue of
// C = F^T F, F mapping the cell's reference edges onto its current ones (1 where a ply has no
// cell).
std::vector<double> largestStretchPerPly(const ResultsFrame& frame, std::size_t plies) {
  std::vector<double> largest(plies, 1.0);
  const FragmentMesh& m = frame.mesh;
  for (std::size_t c = 0; c < m.triangles.size(); ++c) {
    const int p = m.ply[c];
    if (p < 0 || static_cast<std::size_t>(p) >= plies) continue;
    const auto& t = m.triangles[c];
    const auto at = [&](int k) { return static_cast<std::size_t>(t[static_cast<std::size_t>(k)]); };
    const Point2& r0 = frame.reference_points[at(0)];
    const double X[4] = {
        frame.reference_points[at(1)][0] - r0[0], frame.reference_points[at(2)][0] - r0[0],
        frame.reference_points[at(1)][1] - r0[1], frame.reference_points[at(2)][1] - r0[1]};
    const auto& x0 = m.points[at(0)];
    const double x[4] = {m.points[at(1)][0] - x0[0], m.points[at(2)][0] - x0[0],
                         m.points[at(1)][1] - x0[1], m.points[at(2)][1] - x0[1]};
    const double det = X[0] * X[3] - X[1] * X[2];
    if (!(std::abs(det) > 0.0)) continue;
    // F = x X^-1 (both with the edges as columns).
    const double inv[4] = {X[3] / det, -X[1] / det, -X[2] / det, X[0] / det};
    const double F[4] = {x[0] * inv[0] + x[1] * inv[2], x[0] * inv[1] + x[1] * inv[3],
                         x[2] * inv[0] + x[3] * inv[2], x[2] * inv[1] + x[3] * inv[3]};
    const double c11 = F[0] * F[0] + F[2] * F[2], c22 = F[1] * F[1] + F[3] * F[3];
    const double c12 = F[0] * F[1] + F[2] * F[3];
    const double mean = 0.5 * (c11 + c22);
    const double radius = std::sqrt(0.25 * (c11 - c22) * (c11 - c22) + c12 * c12);
    const double stretch = std::sqrt(mean + radius);
    if (std::isfinite(stretch))
      largest[static_cast<std::size_t>(p)] =
          std::max(largest[static_cast<std::size_t>(p)], stretch);
  }
  return largest;
}

// One pass over the frames (each read once): the back face's deflection (the plate's, on the
// bottom of the last ply, found on each frame's reference positions), the contact radius in the
// frame nearest the peak force, and the last frame kept.
void analyseFrames(RunAnalysis& a, const std::vector<PvdEntry>& entries, const ResultsFrame& first,
                   const DensityFallback* fallback) {
  const PlyBounds& back = a.plies.back().bounds;
  const double tolerance = 1e-6 * (a.plies.front().bounds.y_top - back.y_bottom);
  std::vector<double> ply_bottoms;
  for (const PlyInfo& ply : a.plies) ply_bottoms.push_back(ply.bounds.y_bottom);
  const std::size_t first_points = first.reference_points.size();
  std::size_t nearest_peak = 0;
  for (std::size_t i = 0; i < entries.size(); ++i)
    if (std::abs(entries[i].time - a.impact_summary.peak_time) <
        std::abs(entries[nearest_peak].time - a.impact_summary.peak_time))
      nearest_peak = i;
  Deflection& d = a.deflection;
  d.history.label = "back-face deflection";
  std::vector<FrameContacts> contacts;
  contacts.reserve(entries.size());
  for (std::size_t f = 0; f < entries.size(); ++f) {
    // The first frame is already read: use it in place rather than copy it.
    ResultsFrame read;
    if (f > 0) read = readResultsFrame(entries[f].file, fallback);
    const ResultsFrame& frame = f == 0 ? first : read;
    if (frame.displacement.size() < first_points ||
        frame.reference_points.size() != frame.displacement.size())
      throw InputError(entries[f].file.string(),
                       fmt::format("has {} points, fewer than the first frame's {} (cracks only "
                                   "add points)",
                                   frame.displacement.size(), first_points));
    const BackFaceDeflection back_face = plateBackFaceDeflection(frame, ply_bottoms, tolerance);
    const double largest = back_face.deflection, where = back_face.x;
    d.history.time.push_back(entries[f].time);
    d.history.value.push_back(largest);
    if (frame.strain_energy.size() == frame.mesh.triangles.size()) {
      std::vector<double> per_ply(a.plies.size(), 0.0);
      for (std::size_t c = 0; c < frame.strain_energy.size(); ++c) {
        const int p = frame.mesh.ply[c];
        if (p >= 0 && static_cast<std::size_t>(p) < per_ply.size())
          per_ply[static_cast<std::size_t>(p)] += frame.strain_energy[c];
      }
      for (std::size_t p = 0; p < a.plies.size(); ++p) {
        PlyInfo& ply = a.plies[p];
        ply.strain_energy.label = ply.name;
        ply.strain_energy.time.push_back(entries[f].time);
        ply.strain_energy.value.push_back(per_ply[p]);
        ply.strain_energy_max = std::max(ply.strain_energy_max, per_ply[p]);
      }
    }
    const std::vector<double> stretch = largestStretchPerPly(frame, a.plies.size());
    for (std::size_t p = 0; p < a.plies.size(); ++p) {
      PlyInfo& ply = a.plies[p];
      ply.max_stretch.label = ply.name;
      ply.max_stretch.time.push_back(entries[f].time);
      ply.max_stretch.value.push_back(stretch[p]);
      if (stretch[p] > ply.max_stretch_overall) {
        ply.max_stretch_overall = stretch[p];
        ply.max_stretch_time = entries[f].time;
      }
    }
    if (largest > d.max_deflection) {
      d.max_deflection = largest;
      d.time = entries[f].time;
      d.x = where;
    }
    if (f == nearest_peak) a.impact.contact_radius = contactRadius(frame, a.impact.x_impact);
    contacts.push_back(contactsOfFrame(frame, a.impact.x_impact, entries[f].time));
    if (f + 1 == entries.size()) a.last_frame = f == 0 ? first : std::move(read);
  }
  a.contact_peak_frame = contactPeak(contacts);
}

void analyseCracks(RunAnalysis& a, const RunAnalysisParams& params) {
  for (const auto& j : a.joints)
    if (j.broken) a.broken.push_back(a.cracks_in_reference ? j.reference : j.segment);
  a.network = buildCrackNetwork(a.broken);
  const ConeTrace trace = traceConeFlanks(a.network, a.impact, params.cone);
  a.cone = trace.fit;
  a.classes = classifyNetwork(a.network, a.impact, trace.polylines(), params.classification);
  a.polyline_speed.reserve(a.network.polylines.size());
  for (const auto& line : a.network.polylines) {
    const CrackFront front = crackFront(line, a.broken);
    a.polyline_speed.push_back(front.valid ? front.speed : 0.0);
  }
  for (const auto& [layer_kind, length] : a.network.length_by_layer_kind)
    if (layer_kind.second == kJointKindCrack && layer_kind.first >= 0 &&
        static_cast<std::size_t>(layer_kind.first) < a.plies.size())
      a.plies[static_cast<std::size_t>(layer_kind.first)].crack_length += length;
  // How far the cracks reached: the farthest broken crack joint from the impact point, in
  // break-time order (an extent, not a speed: it mixes disconnected cracks).
  std::vector<std::vector<std::pair<double, double>>> by_ply(a.plies.size());
  for (const auto& s : a.broken) {
    if (s.kind != kJointKindCrack || s.layer < 0 ||
        static_cast<std::size_t>(s.layer) >= a.plies.size() || s.break_time < 0)
      continue;
    const double mx = 0.5 * (s.a[0] + s.b[0]) - a.impact.x_impact;
    const double my = 0.5 * (s.a[1] + s.b[1]) - a.y_top;
    by_ply[static_cast<std::size_t>(s.layer)].emplace_back(s.break_time, std::hypot(mx, my));
  }
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    auto& samples = by_ply[p];
    std::sort(samples.begin(), samples.end());
    PlyInfo& ply = a.plies[p];
    double farthest = -1;
    for (const auto& [t, r] : samples)
      if (r > farthest) {
        farthest = r;
        ply.front_time.push_back(t);
        ply.front_radius.push_back(r);
      }
    if (!samples.empty()) ply.first_crack_time = samples.front().first;
  }
  // Speeds along connected crack paths only (crack_speed.hpp): a crack that nucleates far away
  // is another crack, not a fast front. The ply's Rayleigh speed separates the paths that could
  // be a running crack from those that cannot.
  a.path_min_joints = params.crack_paths.min_joints;
  for (std::size_t p = 0; p < a.plies.size(); ++p)
    measurePlyCrackSpeeds(a.plies[p], static_cast<int>(p), a.network, a.broken, params.crack_paths);
}

// The ply's wave speeds from its scene material, for the run's formulation.
void plyWaveSpeeds(PlyInfo& ply, const Material& m, Formulation formulation) {
  if (m.model == MaterialModel::Rigid) {
    ply.rayleigh_note = fmt::format("material {} is rigid: no Rayleigh speed", m.name);
    return;
  }
  const double mu = m.mu(), lambda = m.lambda();
  // ν from the Lamé constants, so that a viscoelastic material's instantaneous moduli count.
  double nu = lambda / (2.0 * (lambda + mu));
  if (formulation == Formulation::PlaneStress) nu = planeStressPoissonRatio(nu);
  ply.shear_speed = shearWaveSpeed(mu, m.density);
  ply.rayleigh_speed = rayleighSpeed(mu, nu, m.density);
  if (!(ply.rayleigh_speed > 0))
    ply.rayleigh_note = fmt::format(
        "material {} (shear modulus {} Pa, Poisson ratio {}, density {} kg/m³) has no Rayleigh "
        "speed",
        m.name, mu, nu, m.density);
}

void analyseFragmentsOf(RunAnalysis& a, const ResultsFrame& first) {
  std::vector<bool> glass;
  for (const auto& p : a.plies) glass.push_back(p.glass);
  // Cut edges are found where the broken joints lie, in the configuration of the joint lines.
  FragmentMesh cut_mesh = a.last_frame.mesh;
  if (a.cracks_in_reference) cut_mesh.points = a.last_frame.reference_points;
  const PieceLabels labels = labelPiecesFromCracks(cut_mesh, a.broken, glass);
  a.fragments = analyseFragments(a.last_frame.mesh, glass, &labels);
  const FragmentSummary reference = analyseFragments(first.mesh, glass);
  a.mass = checkMassConservation(a.fragments.total_mass, reference.total_mass);
  for (const auto& piece : a.fragments.pieces)
    if (piece.brittle && piece.equivalent_diameter > 0) {
      a.glass_sizes.push_back(piece.equivalent_diameter);
      if (piece.cell_count >= 2) {
        a.resolved_glass_sizes.push_back(piece.equivalent_diameter);
      } else {
        ++a.single_element_pieces;
        a.single_element_mass += piece.mass;
      }
    }
  a.histogram = sizeHistogram(a.glass_sizes, a.histogram_bins);
  a.weibull = fitWeibull(a.resolved_glass_sizes);
  a.power_law = fitPowerLaw(a.resolved_glass_sizes);
}

}  // namespace

BackFaceDeflection plateBackFaceDeflection(const ResultsFrame& frame,
                                           std::span<const double> ply_bottoms, double tolerance) {
  const FragmentMesh& mesh = frame.mesh;
  const auto& ref = frame.reference_points;
  const auto plies = static_cast<int>(ply_bottoms.size());
  if (plies == 0) return {};
  // The plate: the laminate's piece of largest reference area. On demand, cracks add node copies
  // as they open, so each frame has its own nodes (the first frame's keep their indices).
  std::vector<double> area;
  for (std::size_t c = 0; c < mesh.triangles.size(); ++c) {
    if (mesh.ply[c] < 0) continue;
    const auto id = static_cast<std::size_t>(std::max(mesh.fragment[c], 0));
    if (area.size() <= id) area.resize(id + 1, 0.0);
    const auto& t = mesh.triangles[c];
    const auto& a = ref[static_cast<std::size_t>(t[0])];
    const auto& b = ref[static_cast<std::size_t>(t[1])];
    const auto& d = ref[static_cast<std::size_t>(t[2])];
    area[id] += 0.5 * std::abs((b[0] - a[0]) * (d[1] - a[1]) - (d[0] - a[0]) * (b[1] - a[1]));
  }
  if (area.empty()) return {};
  const auto plate = static_cast<int>(std::max_element(area.begin(), area.end()) - area.begin());
  auto ofPlate = [&](std::size_t c) {
    return mesh.ply[c] >= 0 && mesh.ply[c] < plies && std::max(mesh.fragment[c], 0) == plate;
  };
  // The reference x-spans of each ply's bottom face that the plate still has (its cells' edges
  // on that face), merged below each ply: a node of a ply's bottom inside one is covered by the
  // plate's material underneath, not its back face. Plies are indexed top to bottom, so a
  // higher index lies below. A ply whose lower part spalled keeps no bottom edge there, and the
  // ply above then shows through: the back face is never lost.
  std::vector<std::vector<std::pair<double, double>>> spans(static_cast<std::size_t>(plies));
  for (std::size_t c = 0; c < mesh.triangles.size(); ++c) {
    if (!ofPlate(c)) continue;
    const double bottom = ply_bottoms[static_cast<std::size_t>(mesh.ply[c])];
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    int on_face = 0;
    for (auto node : mesh.triangles[c]) {
      const auto& r = ref[static_cast<std::size_t>(node)];
      if (std::abs(r[1] - bottom) > tolerance) continue;
      ++on_face;
      lo = std::min(lo, r[0]);
      hi = std::max(hi, r[0]);
    }
    if (on_face >= 2) spans[static_cast<std::size_t>(mesh.ply[c])].emplace_back(lo, hi);
  }
  std::vector<std::vector<std::pair<double, double>>> below(static_cast<std::size_t>(plies));
  for (int p = plies - 2; p >= 0; --p) {
    auto& merged = below[static_cast<std::size_t>(p)];
    merged = below[static_cast<std::size_t>(p + 1)];
    const auto& next = spans[static_cast<std::size_t>(p + 1)];
    merged.insert(merged.end(), next.begin(), next.end());
    std::sort(merged.begin(), merged.end());
    std::vector<std::pair<double, double>> joined;
    for (const auto& s : merged) {
      if (!joined.empty() && s.first <= joined.back().second + tolerance)
        joined.back().second = std::max(joined.back().second, s.second);
      else
        joined.push_back(s);
    }
    merged = std::move(joined);
  }
  auto covered = [&](int p, double x) {
    const auto& merged = below[static_cast<std::size_t>(p)];
    auto it = std::upper_bound(merged.begin(), merged.end(), std::pair{x + tolerance, 0.0},
                               [](const auto& a, const auto& b) { return a.first < b.first; });
    return it != merged.begin() && x <= std::prev(it)->second + tolerance;
  };
  BackFaceDeflection out;
  for (std::size_t c = 0; c < mesh.triangles.size(); ++c) {
    if (!ofPlate(c)) continue;
    const int p = mesh.ply[c];
    for (auto node : mesh.triangles[c]) {
      const auto n = static_cast<std::size_t>(node);
      if (std::abs(ref[n][1] - ply_bottoms[static_cast<std::size_t>(p)]) > tolerance) continue;
      if (p + 1 < plies && covered(p, ref[n][0])) continue;
      if (-frame.displacement[n][1] > out.deflection) {
        out.deflection = -frame.displacement[n][1];
        out.x = ref[n][0];
      }
    }
  }
  return out;
}

void measurePlyCrackSpeeds(PlyInfo& ply, int layer, const CrackNetwork& network,
                           std::span<const CrackSegment> segments, const CrackPathParams& params) {
  CrackPathParams path_params = params;
  if (ply.rayleigh_speed > 0) path_params.speed_limit = ply.rayleigh_speed;
  ply.connected_cracks = ply.measured_paths = ply.paths_above_rayleigh = 0;
  ply.fastest_path = ply.fastest_path_below_rayleigh = CrackPath{};
  for (const ConnectedCrack& crack : connectedCrackSpeeds(network, segments, layer, path_params)) {
    ++ply.connected_cracks;
    ply.measured_paths += crack.paths;
    ply.paths_above_rayleigh += crack.paths_above_limit;
    if (crack.fastest.valid &&
        (!ply.fastest_path.valid || crack.fastest.speed > ply.fastest_path.speed))
      ply.fastest_path = crack.fastest;
    if (crack.fastest_within_limit.valid &&
        (!ply.fastest_path_below_rayleigh.valid ||
         crack.fastest_within_limit.speed > ply.fastest_path_below_rayleigh.speed))
      ply.fastest_path_below_rayleigh = crack.fastest_within_limit;
  }
  // Without a Rayleigh speed nothing is above it: the "below" path would be the fastest one
  // under another name, so it stays empty.
  if (!(ply.rayleigh_speed > 0)) ply.fastest_path_below_rayleigh = CrackPath{};
}

bool coneReferenceApplies2d(double reference_deg) {
  // The scene's default is the 3D value; only a reference other than it is a 2D one.
  return reference_deg > 0 && std::abs(reference_deg - kHertzCone3dDeg) > 1e-6;
}

RunAnalysis analyseRun(const fs::path& results, const RunAnalysisParams& params) {
  std::error_code ec;
  if (!fs::is_directory(results, ec))
    throw InputError(results.string(), "is not a directory (the results of `fdem solve`)");
  if (fs::is_empty(results, ec))
    throw InputError(results.string(), "is empty: no frames.pvd (run `fdem solve` first)");
  const fs::path pvd = results / "frames.pvd";
  if (!fs::exists(pvd))
    throw InputError(pvd.string(), "is missing (the collection of frames `fdem solve` writes)");
  const auto entries = readPvd(pvd);
  if (entries.empty()) throw InputError(pvd.string(), "lists no frames");
  for (const auto& entry : entries)
    if (!fs::is_regular_file(entry.file))
      throw InputError(pvd.string(),
                       fmt::format("lists {}, which is missing", entry.file.string()));

  PhaseClock clock;
  RunAnalysis a;
  a.results = results;
  a.frame_count = entries.size();
  a.first_time = entries.front().time;
  a.last_time = entries.back().time;

  // run.json is written last by a solve that ends (replacing the one of status `running` it
  // wrote first): without it, or still `running`, the frames are those of a killed solve, or of
  // one still writing, and no report of them would say so.
  json run = json::object();
  const fs::path run_file = results / "run.json";
  if (!fs::exists(run_file, ec))
    throw InputError(results.string(),
                     "no run.json: the solve did not finish (killed, or still running); run "
                     "`fdem solve` again");
  try {
    run = json::parse(readFileBytes(run_file));
  } catch (const json::exception& e) {
    throw InputError(run_file.string(), fmt::format("is not valid JSON: {}", e.what()));
  }
  if (!run.is_object() || !run.contains("status") || !run["status"].is_string())
    throw InputError(run_file.string(), "has no `status`: not the run.json of `fdem solve`");
  a.run_status = run["status"].get<std::string>();
  if (run.contains("stop_reason") && run["stop_reason"].is_string())
    a.stop_reason = run["stop_reason"].get<std::string>();
  if (a.run_status == "running")
    throw InputError(run_file.string(),
                     "says status `running`: the solve did not finish (killed, or still "
                     "running); run `fdem solve` again");
  if (a.run_status != "completed")
    a.run_warnings.push_back(fmt::format(
        "the solve did not complete (run.json status `{}`{}): this report covers its {} frames "
        "to t = {:.6g} s only",
        a.run_status, a.stop_reason.empty() ? "" : ": " + a.stop_reason, a.frame_count,
        a.last_time));
  const std::optional<Scene> scene = sceneOfRun(run, results);
  // Tetrahedra: the 3D analysis (run_report3d.cpp), after the same checks of folder and run.json.
  if (run.contains("dimension") && run["dimension"].is_number() &&
      run["dimension"].get<double>() == 3.0) {
    auto three_d = std::make_shared<RunAnalysis3d>(
        analyseRun3dFrom(results, entries, scene, {a.run_status, a.stop_reason, a.run_warnings}));
    a.render = three_d->render;
    a.scene_used = three_d->scene_used;
    a.three_d = std::move(three_d);
    a.seconds.emplace_back("analysis", clock.lap());
    return a;
  }
  std::optional<DensityFallback> fallback;
  if (scene) fallback = densitiesOfScene(*scene);
  const DensityFallback* density_fallback = fallback ? &*fallback : nullptr;

  const ResultsFrame first = readResultsFrame(entries.front().file, density_fallback);
  int ply_count = 0;
  for (int p : first.mesh.ply) ply_count = std::max(ply_count, p + 1);
  if (ply_count == 0)
    throw InputError(entries.front().file.string(), "array 'ply' marks no cell of the laminate");
  a.plies.resize(static_cast<std::size_t>(ply_count));
  for (auto& p : a.plies)
    p.bounds = {std::numeric_limits<double>::max(), std::numeric_limits<double>::lowest()};
  for (std::size_t c = 0; c < first.mesh.triangles.size(); ++c) {
    const int p = first.mesh.ply[c];
    if (p < 0) continue;
    PlyInfo& ply = a.plies[static_cast<std::size_t>(p)];
    for (auto node : first.mesh.triangles[c]) {
      const double y = first.reference_points[static_cast<std::size_t>(node)][1];
      ply.bounds.y_bottom = std::min(ply.bounds.y_bottom, y);
      ply.bounds.y_top = std::max(ply.bounds.y_top, y);
    }
    ply.density = first.mesh.density[c];
  }
  a.scene_used = scene && scene->geometry.plies.size() == a.plies.size();
  for (std::size_t p = 0; p < a.plies.size(); ++p) {
    PlyInfo& ply = a.plies[p];
    identifyPly(ply, p, scene, a.scene_used);
    a.impact.plies.push_back(ply.bounds);
  }
  if (scene) {
    switch (scene->geometry.formulation) {
      case Formulation::PlaneStrain:
        a.formulation = "plane_strain";
        break;
      case Formulation::PlaneStress:
        a.formulation = "plane_stress";
        break;
      case Formulation::Solid:
        a.formulation = "solid";
        break;
    }
  }
  for (PlyInfo& ply : a.plies) {
    if (a.scene_used)
      plyWaveSpeeds(ply, scene->material(ply.material), scene->geometry.formulation);
    else
      // The results hold densities only; E and ν are the scene's.
      ply.rayleigh_note =
          scene ? "the scene's plies do not match the results', so the ply's material (E, ν) is "
                  "unknown: no Rayleigh speed, crack speeds not compared with it"
                : "the ply's material (E, ν) is not in the results and no scene was found: no "
                  "Rayleigh speed, crack speeds not compared with it";
  }
  a.cone_reference_deg = scene && scene->post.cone_reference_angle > 0
                             ? scene->post.cone_reference_angle * 180.0 / std::numbers::pi
                             : params.cone_reference_deg;
  a.cone_reference_applies = coneReferenceApplies2d(a.cone_reference_deg);
  a.histogram_bins =
      scene && scene->post.histogram_bins > 0 ? scene->post.histogram_bins : params.histogram_bins;
  a.render = !scene || scene->post.render;

  const CsvTable impactor = readCsv(results / "impactor.csv");
  const CsvTable energy = readCsv(results / "energy.csv");
  analyseImpact(a, impactor, first);
  // One frame interval: the shortest spacing of the frames (the last may be a partial one).
  double frame_interval = std::numeric_limits<double>::infinity();
  for (std::size_t i = 1; i < entries.size(); ++i)
    frame_interval = std::min(frame_interval, entries[i].time - entries[i - 1].time);
  if (std::isfinite(frame_interval) && frame_interval > 0)
    a.contact_peak = contactPeakOfSamples(impactor, frame_interval);
  // The impact point: the impactor's initial x (it moves along y) on the top face of ply 0.
  a.impact.x_impact = impactor.column("position_x").front();
  // A half model's impactor is a half body whose centroid lies off the axis: the impact point is
  // the symmetry axis (the scene requires the impact there).
  if (scene && scene->geometry.symmetry == Symmetry::Half) a.impact.x_impact = 0.0;
  a.y_top = a.plies.front().bounds.y_top;

  analyseFrames(a, entries, first, density_fallback);
  if (a.last_frame.mesh.triangles.size() != first.mesh.triangles.size())
    throw InputError(entries.back().file.string(),
                     fmt::format("has {} cells, the first frame {}",
                                 a.last_frame.mesh.triangles.size(), first.mesh.triangles.size()));

  a.seconds.emplace_back("frames", clock.lap());

  // The last cracks: cracks.vtu, else the last file of cracks.pvd, else none (no fracture zone).
  if (fs::exists(results / "cracks.vtu")) {
    a.cracks_file = results / "cracks.vtu";
  } else if (fs::exists(results / "cracks.pvd")) {
    const auto crack_entries = readPvd(results / "cracks.pvd");
    if (!crack_entries.empty()) a.cracks_file = crack_entries.back().file;
  }
  if (!a.cracks_file.empty()) {
    CrackJoints cracks = readCrackJoints(a.cracks_file);
    a.joints = std::move(cracks.joints);
    a.cracks_in_reference = cracks.has_reference;
  }
  analyseCracks(a, params);
  analyseEnergy(a, energy);
  a.seconds.emplace_back("cracks", clock.lap());
  analyseFragmentsOf(a, first);
  a.seconds.emplace_back("fragments", clock.lap());
  return a;
}

}  // namespace fdem::postprocess
