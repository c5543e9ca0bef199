// The explicit FEM-DEM time loop: one step is a short list of verbs (detect contact, element
// forces, contact forces, advance the nodes: gather, book energy, integrate), each a call into
// its kernel.
#pragma once

#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fdem/common/scene.hpp"
#include "fdem/solver/contact/detection.hpp"
#include "fdem/solver/contact/forces.hpp"
#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/output.hpp"
#include "fdem/solver/parallel.hpp"
#include "fdem/solver/time_step.hpp"

namespace fdem::solver {

struct SimulationSettings {
  double dt = 0.0;  // s, the step used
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
  // element, runaway energy). After an inverted element nothing has moved; after a non-finite
  // force or velocity the step is undone (positions exactly, velocities to round-off); after a
  // runaway energy the state is that of the step.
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
  std::size_t couples() const { return couples_.size(); }
  std::int64_t detections() const { return detections_; }
  std::size_t brokenJoints() const { return broken_joints_; }
  // Bytes held by the model's and the loop's arrays (capacities), for the memory-per-element
  // figure.
  std::size_t memoryBytes() const;

 private:
  void detectContactIfNeeded();
  std::optional<StopReason> computeInternalForces();
  void computeContact();
  void assignContactSlots();
  // Adds the work of the couples' forces of the last pass over the step from x_prev_ to x (half
  // of the trapezoid: called with the old forces, then with the new).
  void bookContactWork();
  void advanceNodes();
  void moveRigidImpactor();
  void releaseJoints();
  // Adds this step's contact force on the impactor and the moments of its target's nodal forces
  // to the running sample.
  void accumulateImpactContact();
  // The impactor couples' forces on their target's nodes (f_on_target_), after the scatter.
  void scatterImpactContact();
  StopReason undoNonFiniteStep();

  SolverModel model_;
  SimulationSettings settings_;
  double time_ = 0.0;
  std::int64_t steps_ = 0;
  EnergyLedger ledger_;
  PhaseTimers timers_;

  // Positions at the last step (the kernels book the work of their forces over the step from
  // there), and the rigid impactor's velocities (the velocity update needs no copy otherwise).
  std::vector<double> x_prev_;
  std::vector<double> impactor_v_prev_;  // rigid impactor: 2 per node
  std::size_t non_finite_dofs_ = 0;      // in the last node pass
  // Contact forces (normal + friction) of the last pass on the nodes of the current couples only:
  // a slot per node (-1 without contact, rebuilt at each detection) and 2 values per slot. The
  // contact work is booked per couple, so no per-node history of these forces is kept.
  std::vector<std::int32_t> contact_slot_;
  std::vector<std::int32_t> contact_nodes_;  // the node of each slot
  std::vector<double> f_contact_;
  // A rigid impactor: velocity of its centre of mass and spin (rad/s).
  bool rigid_impactor_ = false;
  std::vector<std::uint8_t> rigid_node_;  // 1 for the rigid impactor's nodes
  double max_speed_ = 0.0;                // m/s, over all nodes after the last step
  double rigid_velocity_[2] = {0.0, 0.0};
  double rigid_spin_ = 0.0;
  // The impactor's contact, summed over the steps since the last sample: force, and the target
  // nodes' force magnitudes (moment 0) and their second moment about the impactor's centre.
  std::vector<std::uint8_t> impactor_element_;  // 1 for the impactor's elements
  std::vector<double> f_on_target_;             // per contact slot, from impactor couples
  std::vector<std::int32_t> target_slots_;      // the slots f_on_target_ holds a force in
  std::vector<std::uint8_t> target_listed_;     // per slot, 1 when in target_slots_
  double impactor_mass_ = 0.0;
  struct ImpactWindow {
    std::int64_t steps = 0;
    double force[2] = {0, 0};
    double moment0 = 0, moment2 = 0;
  } impact_window_;
  ImpactorSample last_means_;

  // Contact.
  NbsDetector detector_;
  std::vector<Couple> couples_, new_couples_;
  std::vector<CoupleHistory> history_, new_history_;
  std::vector<CoupleForces> couple_forces_;
  bool redetect_ = false;  // a joint was released: its two sides may pair now
  std::size_t broken_joints_ = 0;
  double motion_since_detection_ = 0.0;
  std::int64_t detections_ = 0;
  bool first_step_ = true;
};

struct RunOptions {
  std::filesystem::path out_dir;
  std::string scene_file, scene_hash, mesh_file, mesh_hash;
  bool progress = true;
};

struct RunSummary {
  std::int64_t steps = 0;
  double dt = 0.0;
  double wall_seconds = 0.0;
  double element_steps_per_second = 0.0;
  double energy_balance_error = 0.0;
  std::size_t frames = 0;
  std::optional<StopReason> stopped;
};

// Runs a scene's simulation to its end time, writing frames, energy.csv, impactor.csv, run.json.
RunSummary runSimulation(const Scene& scene, SolverModel model, const RunOptions& options);

}  // namespace fdem::solver
