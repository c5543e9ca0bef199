// What a run writes for ParaView and for postprocess: frames (frame_NNNNN.vtu listed in
// frames.pvd with their times), cracks, energy.csv, impactor.csv and run.json, each written under a
// temporary name and renamed, so a killed run leaves only whole files; and how a restarted run
// takes over the folder of the run it continues.
#pragma once

#include <filesystem>
#include <nlohmann/json.hpp>
#include <span>
#include <string>
#include <vector>

class vtkUnstructuredGrid;

#include "fdem/solver/energy.hpp"
#include "fdem/solver/model.hpp"
#include "fdem/solver/solid3d/tet_fracture.hpp"
#include "fdem/solver/solid3d/tet_model.hpp"

namespace fdem::solver {

struct ImpactorSample {
  double time = 0.0;
  double force[2] = {0, 0};     // N/m (per unit depth) in 2D: the contact force on the impactor
  double position[2] = {0, 0};  // m, centre of mass
  double velocity[2] = {0, 0};  // m/s, of the centre of mass
  // Averages over the steps since the previous sample (a penalty contact rings faster than any
  // sampling of snapshots resolves): the contact force on the impactor, N/m, and the half-width
  // of the contact on its target, m, 2 sqrt(<dx^2>) of the target nodes' force magnitudes about
  // the impactor's centre, or about x = 0 in a half model (for a Hertz pressure this is the
  // half-width a); 0 without contact.
  double mean_force[2] = {0, 0};
  double contact_half_width = 0;
};

// The 3D impactor's history (docs/output.md "3D results"): its mass centre's position and velocity,
// and the contact force on it, N, where the 3D simulation reports one.
struct ImpactorSample3 {
  double time = 0.0;
  double position[3] = {0, 0, 0};  // m
  double velocity[3] = {0, 0, 0};  // m/s
  double force[3] = {0, 0, 0};     // N, written only when the run has it
};

// run.json's fracture.broken_by_ply: per ply of the joint's side A (its name; "other" outside the
// laminate) the broken joints by kind ("crack", "interface", "tear"). Joints [n]: broken state,
// elements (A, B) [2 n] and material; element_ply per element.
nlohmann::json brokenJointsByPly(const Scene& scene, std::span<const std::uint8_t> broken,
                                 std::span<const std::int32_t> joint_elements,
                                 std::span<const std::int32_t> element_ply,
                                 std::span<const std::int32_t> joint_material,
                                 std::span<const JointMaterial> materials);

struct EnergySample {
  double time = 0.0;
  EnergyLedger ledger;
};

class ResultsWriter {
 public:
  // Creates dir, and removes what an earlier run wrote there (run.json first, then its frames,
  // cracks and logs; other files stay), so that a shorter run leaves none of a longer one's.
  explicit ResultsWriter(std::filesystem::path dir);
  // Continues the run in dir from a checkpoint that listed `frames` and `cracks`: removes run.json
  // first, then every frame and cracks file (and temporary) that the killed run wrote after the
  // checkpoint, and rewrites frames.pvd, cracks.pvd and cracks.vtu as they were then. The
  // checkpoint itself stays (it is the restart point until the next one replaces it).
  using FileList = std::vector<std::pair<double, std::string>>;
  ResultsWriter(std::filesystem::path dir, FileList frames, FileList cracks);
  // frame_NNNNN.vtu of the model's current state at `time`, and frames.pvd rewritten; with
  // joints also the cell data damage and fragment, cracks_NNNNN.vtu (damaged and broken joints
  // as lines) listed in cracks.pvd, and cracks.vtu, the latest of them.
  // contact_force: N/m per node (x, y), written as point data when given.
  void writeFrame(double time, const SolverModel& model,
                  std::span<const double> contact_force = {});
  // A 3D frame: frame_NNNNN.vtu of tetrahedra (VTK_TETRA) in the current configuration with
  // point data displacement and velocity, cell data stress (6 components xx yy zz xy yz zx),
  // von_mises, max_principal_stress, material, body, ply, density and strain_energy; frames.pvd
  // rewritten (docs/output.md "3D results").
  // With fracture also the cell data damage and fragment, and with joints cracks_NNNNN.vtu (the
  // damaged and broken facet joints as triangles at their mid-surface) in cracks.pvd, and
  // cracks.vtu, as in 2D.
  void writeFrame(double time, const TetModel& model, const TetFracture* fracture = nullptr);
  void writeEnergy(const std::vector<EnergySample>& samples);
  void writeImpactor(const std::vector<ImpactorSample>& samples);
  // impactor.csv of a 3D run: time, position and velocity (x, y, z), and force_x..z when
  // with_force.
  void writeImpactor(const std::vector<ImpactorSample3>& samples, bool with_force);
  // Written with status `running` when a run starts and replaced when it ends: a folder whose
  // run.json is missing or says `running` is that of a killed run (or of one still going).
  void writeRunJson(const nlohmann::json& run);
  std::size_t frameCount() const { return frames_.size(); }
  // The frames and cracks files written so far, with their times (a checkpoint keeps them).
  const FileList& frames() const { return frames_; }
  const FileList& cracks() const { return cracks_; }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  // cracks_NNNNN.vtu of this frame, listed in cracks.pvd, copied to cracks.vtu.
  void writeCracks(double time, vtkUnstructuredGrid* grid);

  std::filesystem::path dir_;
  FileList frames_;
  FileList cracks_;  // cracks_NNNNN.vtu with joints
};

}  // namespace fdem::solver
