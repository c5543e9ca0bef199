// The explicit FEM-DEM time loop: one step is a short list of verbs (detect contact, element
// forces, joints, contact forces, advance the nodes, check the energy), each a call into the file
// of its phase (solver/src/step/).
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/output.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/step/contact_phase.hpp"
#include "fdem/solver/step/fracture_phase.hpp"
#include "fdem/solver/step/integration.hpp"
#include "fdem/solver/time_step.hpp"

namespace fdem::solver {

struct SimulationSettings {
  double dt = 0.0;         // s, the step used
  double stable_dt = 0.0;  // s, the stable limit it was chosen under (0: not known)
  double end_time = 0.0;
  double output_interval = 0.0;
  double energy_tolerance = 0.05;
  double contact_buffer = 0.0;  // m
  double tangential_penalty_ratio = 1.0;
  // The contact half-width is measured about the symmetry axis x = 0 of a half model (whose half
  // impactor's centre lies off it), else about the impactor's centre of mass.
  bool contact_about_axis = false;
};

// Chooses dt from the scene (safety x computed limit, or the user's dt, refused above the limit
// unless forced) and the other settings; InputError for a refused dt.
SimulationSettings settingsFor(const Scene& scene, const SolverModel& model,
                               StableStep* limit = nullptr);

// Why a run stopped early; empty when it ran to the end.
struct StopReason {
  std::string message;
};

class Simulation {
 public:
  Simulation(SolverModel model, SimulationSettings settings);

  // Advances one step of dt. Returns a stop reason when the state went bad (NaN, inverted
  // element, runaway energy, a node faster than the contact search resolves). After an inverted
  // element nothing has moved; after a non-finite force or velocity the step is undone (positions
  // exactly, velocities to round-off); after a runaway energy the state is that of the step.
  std::optional<StopReason> step();

  double time() const { return time_; }
  std::int64_t steps() const { return steps_; }
  const SolverModel& model() const { return model_; }
  SolverModel& model() { return model_; }
  const EnergyLedger& ledger() const { return ledger_; }
  const SimulationSettings& settings() const { return settings_; }
  // The impactor's state now (the means are those of the samples so far, zero at the start).
  ImpactorSample impactorSample() const;
  // The same, with the means over the steps since the last call; starts the next average.
  ImpactorSample takeImpactorSample();
  // Contact force (normal + friction) on each node at the last step, N/m, x and y.
  void contactForce(std::vector<double>& out) const;
  const PhaseTimers& timers() const { return timers_; }
  std::size_t couples() const { return contact_.couples(); }
  std::int64_t detections() const { return contact_.detections(); }
  std::size_t brokenJoints() const { return fracture_.brokenJoints(); }
  // After changing model().facet_strength (the activation reads it once, at the start).
  void facetStrengthsChanged() { fracture_.facetStrengthsChanged(model_); }
  // Bytes held by the model's and the loop's arrays (capacities), for the memory-per-element
  // figure: in all, and by part (nodes, elements, incidence, contact couples, contact detection,
  // contact other, facets, joints, fracture phase, integrator), in that order.
  std::size_t memoryBytes() const;
  std::vector<std::pair<std::string, std::size_t>> memoryParts() const;

  // The whole state a later step reads, in sections (checkpoint.hpp; the same code saves and
  // loads). The settings are the scene's and the mesh's: checked, not loaded, but for the end
  // time, which a restart may extend. The phase timers are wall-clock figures, not state: a
  // restarted run's run.json times its own segment.
  template <class Archive>
  void serializeState(Archive& ar) {
    ar.section("model", [&](auto& a) { model_.serializeState(a); });
    ar.section("contact", [&](auto& a) { contact_.serializeState(a); });
    ar.section("fracture", [&](auto& a) { fracture_.serializeState(a, model_); });
    ar.section("integrator", [&](auto& a) { integrator_.serializeState(a); });
    ar.section("simulation", [&](auto& a) {
      a.check(settings_.dt, "the time step (s)");
      a.check(settings_.stable_dt, "the stable time step (s)");
      a.check(settings_.output_interval, "solver.output_interval (s)");
      a.check(settings_.contact_buffer, "the contact buffer (m)");
      a.io(time_, steps_, ledger_, last_means_, redetect_, first_step_);
    });
  }

 private:
  std::optional<StopReason> energyRunaway() const;
  // The fastest node outran the contact search this step (run_guards.hpp).
  std::optional<StopReason> motionBeyondSearch() const;

  SolverModel model_;
  SimulationSettings settings_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  EnergyLedger ledger_;
  PhaseTimers timers_;

  // The phases of a step, each with the state it keeps from step to step.
  ContactPhase contact_;
  FracturePhase fracture_;
  NodeIntegrator integrator_;
  ImpactorSample last_means_;
  bool redetect_ = false;  // a joint was released: its two sides may pair now
  bool first_step_ = true;
};

struct RunOptions {
  std::filesystem::path out_dir;
  std::string scene_file, scene_hash, mesh_file, mesh_hash;
  bool progress = true;
  // s of wall time between checkpoints (out_dir/checkpoint.fdem), and one at the end of a run that
  // completes; 0: none (a restart keeps its checkpoint's interval).
  double checkpoint_every = 0.0;
  // Continue the run whose folder out_dir is from its checkpoint (same scene and mesh files, by
  // their hashes) to the scene's end time, instead of starting at t = 0.
  bool restart = false;
};

struct RunSummary {
  std::int64_t steps = 0;           // in all, from t = 0
  std::int64_t restart_steps = -1;  // the checkpoint's step count a restart began at, -1: none
  double dt = 0.0;
  double wall_seconds = 0.0;  // this run's (a restart's segment only)
  double element_steps_per_second = 0.0;
  double energy_balance_error = 0.0;
  std::size_t frames = 0;
  std::optional<StopReason> stopped;
};

// Runs a scene's simulation to its end time, writing frames, energy.csv, impactor.csv, run.json
// (and checkpoints, options.checkpoint_every). A restart's bad checkpoint is an InputError before
// anything in out_dir is changed.
RunSummary runSimulation(const Scene& scene, SolverModel model, const RunOptions& options);

}  // namespace fdem::solver
