// The run driver around the time loop: output times, progress, stop conditions, checkpoints and
// restarts, run.json.
#include <fmt/format.h>
#include <omp.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <optional>

#include "fdem/common/error.hpp"
#include "fdem/common/log.hpp"
#include "fdem/common/units.hpp"
#include "fdem/solver/checkpoint.hpp"
#include "fdem/solver/simulation.hpp"

namespace fdem::solver {

namespace {

// The longest a run without a terminal goes without a progress line.
constexpr double kProgressLineSeconds = 30.0;

void drawProgress(double t, double end, std::int64_t steps, double eta, double rate, double error) {
  const double fraction = std::clamp(t / end, 0.0, 1.0);
  constexpr int kWidth = 30;
  const int filled = static_cast<int>(fraction * kWidth);
  std::fprintf(stderr, "\r[%s%s] %5.1f%% t=%s step %lld ETA %.0fs %.3g el-steps/s balance %.1e ",
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), '.').c_str(), 100 * fraction,
               formatQuantity(t, dim::kTime).c_str(), static_cast<long long>(steps), eta, rate,
               error);
}

}  // namespace

RunSummary runSimulation(const Scene& scene, SolverModel model, const RunOptions& options) {
  const std::size_t elements = model.elements.count();
  StableStep limit;
  const SimulationSettings settings = settingsFor(scene, model, &limit);
  Simulation sim(std::move(model), settings);
  const CheckpointIdentity identity{FDEM_VERSION, options.scene_hash, options.mesh_hash};
  const std::filesystem::path checkpoint_file = options.out_dir / kCheckpointFileName;
  // What the loop keeps besides the simulation: a checkpoint holds it with the simulation.
  RunDriverState driver;
  std::optional<CheckpointInfo> restarted;
  if (options.restart) {
    // Read and checked whole before anything in the folder changes: a bad checkpoint leaves the
    // killed run's outputs as they are.
    restarted = readCheckpoint(checkpoint_file, identity, sim, &driver);
    if (restarted->identity.fdem_version != FDEM_VERSION)
      spdlog::warn(
          "{} was written by fdem {}, this is {}: the run goes on, but is not bitwise the "
          "one fdem {} would have run to the end",
          checkpoint_file.string(), restarted->identity.fdem_version, FDEM_VERSION,
          restarted->identity.fdem_version);
    if (sim.time() > settings.end_time + 0.5 * settings.dt)
      throw InputError(checkpoint_file.string(),
                       fmt::format("is at t = {}, past the end time {}: --end-time extends a run, "
                                   "it cannot shorten one",
                                   formatQuantity(sim.time(), dim::kTime),
                                   formatQuantity(settings.end_time, dim::kTime)));
    spdlog::info("restarting from {}: t = {}, step {}, {} nodes, {} joints, {} contact couples",
                 checkpoint_file.string(), formatQuantity(sim.time(), dim::kTime), sim.steps(),
                 sim.model().nodes.count(), sim.model().joints.count(), sim.couples());
  }
  const double checkpoint_every =
      options.checkpoint_every > 0.0 ? options.checkpoint_every : driver.checkpoint_every;
  driver.checkpoint_every = checkpoint_every;
  ResultsWriter writer = options.restart
                             ? ResultsWriter(options.out_dir, driver.frames, driver.cracks)
                             : ResultsWriter(options.out_dir);
  const nlohmann::json provenance = {
      {"fdem_version", FDEM_VERSION},
      {"scene", {{"file", options.scene_file}, {"sha256", options.scene_hash}}},
      {"mesh", {{"file", options.mesh_file}, {"sha256", options.mesh_hash}}}};
  {
    nlohmann::json started = provenance;
    started["status"] = "running";
    started["dt"] = settings.dt;
    started["end_time"] = settings.end_time;
    writer.writeRunJson(started);
  }
  std::vector<EnergySample>& energy = driver.energy;
  std::vector<ImpactorSample>& impactor = driver.impactor;
  spdlog::info("{} elements, {} nodes, dt = {} (stable limit {}, safety {}), {} steps to {}",
               elements, sim.model().nodes.count(), formatQuantity(settings.dt, dim::kTime),
               formatQuantity(limit.dt, dim::kTime), scene.solver.time_step_safety,
               static_cast<long long>(std::ceil(settings.end_time / settings.dt)),
               formatQuantity(settings.end_time, dim::kTime));
  spdlog::info("contact penalty factor {:.3g}{}", sim.model().contact_penalty_factor,
               sim.model().contact_penalty_automatic
                   ? " (automatic: its bound no shorter than the elements')"
                   : "");

  std::vector<double> contact_force;
  const bool has_impactor = !sim.model().impactor_nodes.empty();
  if (restarted) {
    // The samples as they were at the checkpoint: rows the killed run wrote after it go.
    writer.writeEnergy(energy);
    if (has_impactor) writer.writeImpactor(impactor);
  } else {
    sim.contactForce(contact_force);
    writer.writeFrame(0.0, sim.model(), contact_force);
    energy.push_back({0.0, sim.ledger()});
    if (has_impactor) impactor.push_back(sim.impactorSample());
    driver.next_output = settings.output_interval;
  }
  const auto sample_every = std::max<std::int64_t>(
      1, static_cast<std::int64_t>(settings.output_interval / 50.0 / settings.dt));

  RunSummary summary;
  summary.dt = settings.dt;
  summary.restart_steps = restarted ? restarted->steps : -1;
  const auto start = std::chrono::steady_clock::now();
  auto last_progress = start;
  auto last_checkpoint = start;
  std::size_t checkpoints = 0;
  const double start_time = sim.time();
  const std::int64_t start_steps = sim.steps();
  const auto checkpoint = [&] {
    driver.frames = writer.frames();
    driver.cracks = writer.cracks();
    const double before = driver.wall_seconds;
    driver.wall_seconds +=
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    ++driver.segments;
    writeCheckpoint(checkpoint_file, identity, sim, &driver);
    driver.wall_seconds = before;
    --driver.segments;
    ++checkpoints;
    spdlog::debug("checkpoint at t = {}, step {}", formatQuantity(sim.time(), dim::kTime),
                  sim.steps());
  };
  double& next_output = driver.next_output;
  const bool terminal = options.progress && log::isTerminal();
  int& logged_decile = driver.logged_decile;
  while (sim.time() < settings.end_time - 0.5 * settings.dt) {
    if (auto stop = sim.step()) {
      summary.stopped = stop;
      break;
    }
    if (has_impactor && sim.steps() % sample_every == 0)
      impactor.push_back(sim.takeImpactorSample());
    if (sim.time() >= next_output - 0.5 * settings.dt) {
      sim.contactForce(contact_force);
      writer.writeFrame(sim.time(), sim.model(), contact_force);
      energy.push_back({sim.time(), sim.ledger()});
      writer.writeEnergy(energy);
      if (has_impactor) writer.writeImpactor(impactor);
      next_output += settings.output_interval;
    }
    const auto now = std::chrono::steady_clock::now();
    const double wall = std::chrono::duration<double>(now - start).count();
    if (checkpoint_every > 0.0 &&
        std::chrono::duration<double>(now - last_checkpoint).count() >= checkpoint_every) {
      checkpoint();
      last_checkpoint = std::chrono::steady_clock::now();
    }
    // This segment's share of what is left, for the ETA of a restarted run.
    const double done = std::clamp(
        (sim.time() - start_time) / std::max(settings.end_time - start_time, settings.dt), 0.0,
        1.0);
    const double eta = done > 0 ? wall * (1.0 - done) / done : 0.0;
    const double rate =
        static_cast<double>(elements) * static_cast<double>(sim.steps() - start_steps) / wall;
    if (terminal && std::chrono::duration<double>(now - last_progress).count() > 0.5) {
      drawProgress(sim.time(), settings.end_time, sim.steps(), eta, rate,
                   sim.ledger().balanceError());
      last_progress = now;
    } else if (!terminal && options.progress) {
      // A line at each tenth of the run, and at least every kProgressLineSeconds of wall time, so
      // that a log (fdem run's, a batch job's) shows a long run is alive and what it will take.
      const int decile = static_cast<int>(10.0 * sim.time() / settings.end_time);
      if (decile > logged_decile ||
          std::chrono::duration<double>(now - last_progress).count() > kProgressLineSeconds) {
        logged_decile = std::max(logged_decile, decile);
        last_progress = now;
        const double fraction = std::clamp(sim.time() / settings.end_time, 0.0, 1.0);
        spdlog::info("{:.1f}% t = {} step {} ETA {:.0f} s balance {:.2e}", 100.0 * fraction,
                     formatQuantity(sim.time(), dim::kTime), sim.steps(), eta,
                     sim.ledger().balanceError());
      }
    }
  }
  if (terminal) std::fputs("\n", stderr);
  // Before the end's own sample: a run extended from here (--restart --end-time) then goes on
  // exactly as a longer run would have.
  if (checkpoint_every > 0.0 && !summary.stopped) checkpoint();
  summary.wall_seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  summary.steps = sim.steps();
  summary.element_steps_per_second = summary.wall_seconds > 0
                                         ? static_cast<double>(elements) *
                                               static_cast<double>(summary.steps - start_steps) /
                                               summary.wall_seconds
                                         : 0.0;
  summary.energy_balance_error = sim.ledger().balanceError();
  if (energy.back().time < sim.time()) energy.push_back({sim.time(), sim.ledger()});
  writer.writeEnergy(energy);
  if (has_impactor) writer.writeImpactor(impactor);
  summary.frames = writer.frameCount();

  // Broken joints by ply (of side A) and kind, for the report and the user's first look.
  const SolverModel& final_model = sim.model();
  const nlohmann::json broken_by = brokenJointsByPly(
      scene, final_model.joints.broken, final_model.joints.elements, final_model.elements.ply,
      final_model.joints.material, final_model.joint_materials);
  nlohmann::json phases = nlohmann::json::object();
  for (const auto& [label, e] : sim.timers().entries())
    phases[label] = {{"seconds", e.seconds}, {"launches", e.launches}};
  nlohmann::json run = {{"fdem_version", provenance["fdem_version"]},
                        {"scene", provenance["scene"]},
                        {"mesh", provenance["mesh"]},
                        {"status", summary.stopped ? "stopped" : "completed"},
                        {"stop_reason", summary.stopped ? summary.stopped->message : ""},
                        {"dt", settings.dt},
                        {"stable_dt", limit.dt},
                        {"elastic_stable_dt", limit.elastic_dt},
                        {"steps", summary.steps},
                        {"simulated_time", sim.time()},
                        {"elements", elements},
                        {"nodes", sim.model().nodes.count()},
                        {"threads", omp_get_max_threads()},
                        {"wall_seconds", driver.wall_seconds + summary.wall_seconds},
                        {"element_steps_per_second", summary.element_steps_per_second},
                        {"energy_balance_error", summary.energy_balance_error},
                        {"frames", summary.frames},
                        {"contact",
                         {{"detections", sim.detections()},
                          {"couples", sim.couples()},
                          {"penalty_factor", sim.model().contact_penalty_factor},
                          {"penalty_automatic", sim.model().contact_penalty_automatic},
                          {"buffer", settings.contact_buffer}}},
                        {"fracture",
                         {{"joints", sim.model().joints.count()},
                          {"broken_joints", sim.brokenJoints()},
                          {"broken_by_ply", broken_by}}},
                        {"checkpoint",
                         {{"every", checkpoint_every},
                          {"written", checkpoints},
                          {"segments", driver.segments + 1},
                          {"restarted_from_time",
                           restarted ? nlohmann::json(restarted->time) : nlohmann::json(nullptr)},
                          {"restarted_from_step", restarted ? nlohmann::json(restarted->steps)
                                                            : nlohmann::json(nullptr)}}},
                        {"phases", phases},
                        {"warnings", nlohmann::json::array()}};
  writer.writeRunJson(run);
  return summary;
}

}  // namespace fdem::solver
