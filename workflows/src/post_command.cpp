// `fdem post`: a results directory (read with the VTK readers only) -> report.json, report.md,
// fragments.csv, cracks.csv, and a short summary on the terminal. 2D results.
#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "fdem/common/error.hpp"
#include "fdem/common/files.hpp"
#include "fdem/postprocess/pictures.hpp"
#include "fdem/postprocess/run_report.hpp"
#include "fdem/postprocess/run_report3d.hpp"
#include "fdem/workflows/cli.hpp"

namespace fdem::workflows {
namespace {

namespace fs = std::filesystem;
namespace pp = fdem::postprocess;

std::string num(double v) {
  return fmt::format("{:.6g}", v);
}

// The staging directory of a report, removed unless moved into place: every way out of
// postCommand (a bad frame found late, a failed render or write) leaves nothing half-written.
class Staging {
 public:
  explicit Staging(fs::path dir) : dir_(std::move(dir)) {}
  ~Staging() {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  Staging(const Staging&) = delete;
  Staging& operator=(const Staging&) = delete;
  const fs::path& dir() const { return dir_; }

 private:
  fs::path dir_;
};

}  // namespace

int postCommand(const PostOptions& options) {
  // Without a trailing '/', or the staging directory would be REPORT_DIR/.tmp-post.
  fs::path out = fs::path(options.out).lexically_normal();
  if (!out.has_filename() && out.has_parent_path()) out = out.parent_path();
  fs::path staging_dir = out;
  staging_dir += ".tmp-post";
  // Both where the report goes and where it is staged (beside it), before the frames are read.
  requireWritableOutput(options.out);
  requireWritableOutput(staging_dir.string());
  pp::RunAnalysis analysis = pp::analyseRun(options.results);
  for (const std::string& warning : analysis.run_warnings) spdlog::warn("post: {}", warning);

  // Everything is written to a temporary directory beside REPORT_DIR, then moved into place, so
  // a failure leaves nothing half-written.
  fs::remove_all(staging_dir);
  const Staging guard(staging_dir);
  const fs::path& staging = guard.dir();
  fs::create_directories(staging);

  // Pictures are part of the report, but the numbers stand without them: a machine without X or
  // Xvfb still gets its report, which says why the pictures are missing.
  std::vector<pp::ReportPicture> pictures;
  std::string pictures_note;
  if (!analysis.render || options.no_pictures) {
    pictures_note = options.no_pictures ? "Pictures were not rendered (--no-pictures)."
                                        : "Pictures were not rendered (the scene sets "
                                          "post.render: false).";
  } else {
    const auto start = std::chrono::steady_clock::now();
    pictures_note =
        pp::drawHeadless([&] { pictures = pp::renderReportPictures(analysis, staging); });
    if (pictures_note.empty())
      analysis.seconds.emplace_back(
          "pictures",
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    else
      pictures.clear();
    if (!pictures_note.empty()) spdlog::warn("post: {}", pictures_note);
  }
  std::vector<std::string> files{"report.json", "fragments.csv", "cracks.csv", "report.md"};
  writeFileAtomically(staging / "report.json", pp::reportJson(analysis, pictures, pictures_note));
  writeFileAtomically(staging / "fragments.csv", pp::fragmentsCsv(analysis));
  writeFileAtomically(staging / "cracks.csv", pp::cracksCsv(analysis));
  writeFileAtomically(staging / "report.md", pp::reportMarkdown(analysis, pictures, pictures_note));
  for (const auto& p : pictures) files.push_back(p.file);
  if (fs::exists(out)) {
    for (const auto& name : files) fs::rename(staging / name, out / name);
  } else {
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    fs::rename(staging, out);
  }

  std::string timing;
  for (const auto& [phase, seconds] : analysis.seconds)
    timing += fmt::format("{}{} {:.2f} s", timing.empty() ? "" : ", ", phase, seconds);
  spdlog::debug("post: {}", timing);
  if (const auto& three = analysis.three_d) {
    // The 3D report's first look: radial cracks per glass ply (in the full pane), the cone, the
    // pieces (docs/output.md "3D report").
    std::string radial;
    for (const auto& ply : three->plies)
      if (ply.glass)
        radial += fmt::format("{}{} {}", radial.empty() ? "" : ", ", ply.name,
                              ply.radial.full_pane_count);
    spdlog::info("post: {} crack facets ({} broken), radial cracks in the full pane: {}; {}; {} "
                 "pieces; peak force {} N; report in {}",
                 three->triangles.size(), three->broken_triangles, radial,
                 three->cone.found ? fmt::format("cone {}°", num(three->cone.angle_deg))
                                   : "no cone",
                 three->fragments.pieces.size(), num(three->peak_force), out.string());
    return kExitSuccess;
  }
  std::string per_ply;
  for (const auto& ply : analysis.plies)
    per_ply +=
        fmt::format("{}{} {} m", per_ply.empty() ? "" : ", ", ply.name, num(ply.crack_length));
  spdlog::info("post: {} cracks ({} m total; {}), {} glass pieces ({} free), {}, peak force {} N/m",
               analysis.network.polylines.size(), num(analysis.network.total_length), per_ply,
               analysis.fragments.glass_pieces, analysis.fragments.free_glass_pieces,
               analysis.cone.found() ? fmt::format("cone {}°", num(analysis.cone.meanAngleDeg()))
                                     : "no cone",
               num(analysis.impact_summary.peak_force));
  spdlog::info(
      "post: back-face deflection {} mm, target absorbed {} J/m; mass {} (relative "
      "error {:.2e}); report in {}",
      num(1e3 * analysis.deflection.max_deflection), num(analysis.energy.absorbed_by_target),
      analysis.mass.conserved ? "conserved" : "NOT conserved", analysis.mass.relative_error,
      out.string());
  return kExitSuccess;
}

}  // namespace fdem::workflows
