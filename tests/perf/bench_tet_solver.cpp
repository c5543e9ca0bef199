// Whole-step benchmark of the 3D solver (issue 16's targets): a clamped glass slab with a smaller
// glass block pressed into it, ~25k, 100k and 250k tetrahedra, 1 and 2 threads, elastic with
// contact acting over a quarter or a 64th of the slab's top (BM_TetStep); and a free glass bar of
// ~250k tetrahedra stretched along its length with every facet fracture-eligible, cracking
// through the timed steps (BM_TetFractureStep). Tetrahedron-steps per second, phase shares and
// heap bytes per tetrahedron. A figure, not a timed test: run it on a Release build.
#include <benchmark/benchmark.h>
#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <map>
#include <memory>
#include <new>
#include <random>
#include <string>
#include <vector>

#include "fdem/solver/fracture/facets.hpp"
#include "fdem/solver/solid3d/tet_simulation.hpp"
#include "fdem/solver/solid3d/tet_time_step.hpp"

// The memory figure: TetSimulation and TetContact keep their work arrays (positions of the last
// step, gathered forces, detector, couples, histories, acting lists, slots) private and report no
// size, so every operator new of this program is counted instead, by malloc_usable_size: what the
// allocator holds for the solver, rounding included, whoever owns the array.
namespace {

std::atomic<std::int64_t> g_live_bytes{0};
std::atomic<std::int64_t> g_peak_bytes{0};

void* counted(void* p) {
  if (p == nullptr) throw std::bad_alloc();
  const auto bytes = static_cast<std::int64_t>(malloc_usable_size(p));
  const std::int64_t now = g_live_bytes.fetch_add(bytes, std::memory_order_relaxed) + bytes;
  std::int64_t peak = g_peak_bytes.load(std::memory_order_relaxed);
  while (now > peak && !g_peak_bytes.compare_exchange_weak(peak, now, std::memory_order_relaxed)) {
  }
  return p;
}

void release(void* p) noexcept {
  if (p == nullptr) return;
  g_live_bytes.fetch_sub(static_cast<std::int64_t>(malloc_usable_size(p)),
                         std::memory_order_relaxed);
  std::free(p);
}

void* countedAligned(std::size_t size, std::align_val_t align) {
  void* p = nullptr;
  const std::size_t alignment = std::max(static_cast<std::size_t>(align), sizeof(void*));
  if (posix_memalign(&p, alignment, size == 0 ? 1 : size) != 0) throw std::bad_alloc();
  return counted(p);
}

}  // namespace

// libstdc++'s nothrow forms call these, so they are counted too.
void* operator new(std::size_t size) {
  return counted(std::malloc(size == 0 ? 1 : size));
}
void* operator new[](std::size_t size) {
  return counted(std::malloc(size == 0 ? 1 : size));
}
void* operator new(std::size_t size, std::align_val_t align) {
  return countedAligned(size, align);
}
void* operator new[](std::size_t size, std::align_val_t align) {
  return countedAligned(size, align);
}
void operator delete(void* p) noexcept {
  release(p);
}
void operator delete[](void* p) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  release(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  release(p);
}
void operator delete(void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept {
  release(p);
}

namespace {

using namespace fdem::solver;

constexpr double kCell = 1e-3;  // m, cell edge of both bodies (6 tetrahedra a cell)
constexpr int kSlabLayers = 4;  // cells through the slab's thickness
constexpr int kBlockLayers = 2;
constexpr double kGap = 5e-7;  // m, block above slab at the start: in contact within a few steps
// m/s, the block's top driven down at the ball examples' impact speed, so that the fastest node
// uses up the contact buffer (and detection runs) about as often as in an impact; held, the block
// stays pressed in instead of bouncing off after a wave's round trip through it.
constexpr double kSpeed = 39.6;
constexpr double kYoung = 70e9, kPoisson = 0.22, kDensity = 2500.0;
// The scene defaults planTetRun steps with: time_step_safety, contact.friction.
constexpr double kSafety = 0.5, kFriction = 0.1;
constexpr int kWarmUpSteps = 20;  // after the first acting couple: the whole footprint touching
constexpr int kMaxStepsToContact = 2000;
constexpr int kTimedSteps = 100;

struct Mesh {
  std::vector<double> x0;
  std::vector<std::int32_t> tets;
  std::vector<std::int32_t> group;    // per tetrahedron: 0 slab, 1 block (its contact group)
  std::vector<std::int32_t> surface;  // ascending
  std::vector<std::int32_t> slab_bottom, block_nodes, block_top;
};

// The tetrahedra with a face no other tetrahedron shares: the bodies' whole surfaces, what a 3D
// run's contact search holds (planTetRun's surface tetrahedra), not only the faces that touch.
std::vector<std::int32_t> surfaceTets(const std::vector<std::int32_t>& tets) {
  struct Face {
    std::array<std::int32_t, 3> n;
    std::int32_t tet;
  };
  const std::size_t count = tets.size() / 4;
  std::vector<Face> faces;
  faces.reserve(tets.size());
  for (std::size_t e = 0; e < count; ++e) {
    for (std::size_t opposite = 0; opposite < 4; ++opposite) {
      Face f{{}, static_cast<std::int32_t>(e)};
      std::size_t m = 0;
      for (std::size_t j = 0; j < 4; ++j)
        if (j != opposite) f.n[m++] = tets[4 * e + j];
      std::sort(f.n.begin(), f.n.end());
      faces.push_back(f);
    }
  }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.n < b.n; });
  std::vector<std::uint8_t> on_surface(count, 0);
  for (std::size_t i = 0; i < faces.size();) {
    std::size_t j = i + 1;
    while (j < faces.size() && faces[j].n == faces[i].n) ++j;
    if (j == i + 1) on_surface[static_cast<std::size_t>(faces[i].tet)] = 1;
    i = j;
  }
  std::vector<std::int32_t> out;
  for (std::size_t e = 0; e < count; ++e)
    if (on_surface[e]) out.push_back(static_cast<std::int32_t>(e));
  return out;
}

// A slab of n x n x 4 cells and, centred above it, a block of m x m x 2, m = n / ratio: 6 (4 n^2
// + 2 m^2) tetrahedra. The block is shifted by a third of a cell so that its nodes do not sit over
// the slab's; both jittered (their faces stay flat) so that the tetrahedra are not all alike.
Mesh slabAndBlock(int n, int ratio) {
  const int m = std::max(1, static_cast<int>(std::lround(static_cast<double>(n) / ratio)));
  const double side = n * kCell, block_side = m * kCell;
  const TetMesh slab =
      structuredBoxMesh({n, n, kSlabLayers}, {side, side, kSlabLayers * kCell}, 0.05, 3);
  const TetMesh block = structuredBoxMesh({m, m, kBlockLayers},
                                          {block_side, block_side, kBlockLayers * kCell}, 0.05, 7);
  Mesh out;
  out.x0 = slab.x0;
  const double shift = 0.5 * (side - block_side) + kCell / 3.0;
  const double lift = kSlabLayers * kCell + kGap;
  for (std::size_t i = 0; i < block.x0.size(); ++i)
    out.x0.push_back(block.x0[i] + (i % 3 == 2 ? lift : shift));
  const auto slab_nodes = static_cast<std::int32_t>(slab.x0.size() / 3);
  const auto total_nodes = static_cast<std::int32_t>(out.x0.size() / 3);
  out.tets = slab.tets;
  for (std::int32_t node : block.tets) out.tets.push_back(node + slab_nodes);
  out.group.assign(slab.tets.size() / 4, 0);
  out.group.resize(out.tets.size() / 4, 1);
  out.surface = surfaceTets(out.tets);
  // structuredBoxMesh numbers node (i, j, k) i + (cells + 1) (j + (cells + 1) k): layer k = 0
  // first, the top layer last.
  const std::int32_t layer = (n + 1) * (n + 1), block_layer = (m + 1) * (m + 1);
  for (std::int32_t k = 0; k < layer; ++k) out.slab_bottom.push_back(k);
  for (std::int32_t k = slab_nodes; k < total_nodes; ++k) out.block_nodes.push_back(k);
  for (std::int32_t k = total_nodes - block_layer; k < total_nodes; ++k) out.block_top.push_back(k);
  return out;
}

std::int64_t liveBytes() {
  return g_live_bytes.load(std::memory_order_relaxed);
}

void BM_TetStep(benchmark::State& state) {
  const auto target = static_cast<double>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int ratio = static_cast<int>(state.range(2));
  const int saved_threads = omp_get_max_threads();
  omp_set_num_threads(threads);
  const double per_cell_row = 6.0 * (4.0 + 2.0 / (ratio * ratio));  // tetrahedra per n^2
  const Mesh mesh =
      slabAndBlock(static_cast<int>(std::lround(std::sqrt(target / per_cell_row))), ratio);
  const std::size_t tet_count = mesh.tets.size() / 4;
  const std::vector<std::int32_t> material(tet_count, 0);

  // Everything allocated from here to the end of the warm-up and still held then is the
  // solver's: the model, the contact settings and the simulation's own arrays. The mesh and the
  // material indices above are input, not counted.
  const std::int64_t base = liveBytes();
  g_peak_bytes.store(base, std::memory_order_relaxed);
  std::unique_ptr<TetSimulation> sim;
  std::int64_t model_bytes = 0;
  double penalty_factor = 0.0;
  {
    TetModel model = buildTetModel(mesh.x0, mesh.tets, material,
                                   {neoHookeanLaw3(kYoung, kPoisson, kDensity)}, mesh.group);
    model_bytes = liveBytes() - base;
    for (std::int32_t k : mesh.slab_bottom) holdNode(model.nodes, static_cast<std::size_t>(k));
    for (std::int32_t k : mesh.block_nodes)
      model.nodes.v[3 * static_cast<std::size_t>(k) + 2] = -kSpeed;
    for (std::int32_t k : mesh.block_top)
      holdNode(model.nodes, static_cast<std::size_t>(k), {0.0, 0.0, -kSpeed});
    // The contact and the step as planTetRun sets them for a scene with the defaults: penalty by
    // the automatic factor on each law's E, default buffer.
    TetContactSettings contact;
    contact.active = mesh.surface;
    contact.contact_group = mesh.group;
    contact.friction = kFriction;
    contact.impactor_nodes = mesh.block_nodes;
    const TetStableStep elastic = tetStableTimeStep(model);
    const std::vector<double> unit_penalty(tet_count, kYoung);
    penalty_factor =
        tetAutomaticContactPenaltyFactor(model, elastic.omega_max, contact.active, unit_penalty);
    contact.penalty.assign(tet_count, penalty_factor * kYoung);
    const double dt =
        kSafety *
        tetStableTimeStepWithContact(model, elastic.omega_max, contact.active, contact.penalty).dt;
    sim = std::make_unique<TetSimulation>(std::move(model), dt, std::move(contact));
  }
  std::int64_t touching_at = -1;
  while (touching_at < 0 || sim->steps() < touching_at + kWarmUpSteps) {
    if (const auto stop = sim->step()) {
      state.SkipWithError(("the warm-up stopped: " + stop->message).c_str());
      omp_set_num_threads(saved_threads);
      return;
    }
    if (touching_at < 0 && sim->contact().actingCouples() > 0) touching_at = sim->steps();
    if (touching_at < 0 && sim->steps() >= kMaxStepsToContact) {
      state.SkipWithError("the block never touched the slab");
      omp_set_num_threads(saved_threads);
      return;
    }
  }
  const std::int64_t held_bytes = liveBytes() - base;
  const std::int64_t peak_bytes = g_peak_bytes.load(std::memory_order_relaxed) - base;

  const auto timers_before = sim->timers().entries();
  const std::int64_t detections_before = sim->contact().detections();
  std::size_t fewest_acting = std::numeric_limits<std::size_t>::max();
  std::int64_t steps = 0;
  for (auto _ : state) {
    for (int s = 0; s < kTimedSteps; ++s) {
      if (const auto stop = sim->step()) {
        state.SkipWithError(("the run stopped: " + stop->message).c_str());
        break;
      }
      ++steps;
      fewest_acting = std::min(fewest_acting, sim->contact().actingCouples());
    }
  }
  omp_set_num_threads(saved_threads);
  if (steps > 0 && fewest_acting == 0)
    state.SkipWithError("contact stopped acting during the timed steps");

  const auto tets = static_cast<double>(tet_count);
  state.counters["threads"] = threads;
  state.counters["tetrahedra"] = tets;
  state.counters["surface_tets"] = static_cast<double>(mesh.surface.size());
  state.counters["tet_steps_per_s"] =
      benchmark::Counter(tets * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["dt_s"] = sim->dt();
  state.counters["penalty_factor"] = penalty_factor;
  state.counters["couples"] = static_cast<double>(sim->contact().couples());
  state.counters["acting_couples"] = static_cast<double>(sim->contact().actingCouples());
  state.counters["acting_couples_min"] = static_cast<double>(fewest_acting);
  state.counters["detections"] =
      static_cast<double>(sim->contact().detections() - detections_before);
  state.counters["contact_force_N"] = sim->impactorContactForce()[2];
  state.counters["bytes_per_tet"] = static_cast<double>(held_bytes) / tets;
  state.counters["bytes_per_tet_model"] = static_cast<double>(model_bytes) / tets;
  state.counters["peak_bytes_per_tet"] = static_cast<double>(peak_bytes) / tets;
  // Shares of the timed steps' phases; detection's own parts (detect.*) are inside
  // contact_detection and left out so that the shares sum to one.
  std::map<std::string, double> phase;
  double total = 0.0;
  for (const auto& [label, entry] : sim->timers().entries()) {
    if (label.starts_with("detect.")) continue;
    const auto before = timers_before.find(label);
    const double s = entry.seconds - (before == timers_before.end() ? 0.0 : before->second.seconds);
    phase[label] = s;
    total += s;
  }
  for (const auto& [label, s] : phase) state.counters["share_" + label] = s / total;
}

// block: the slab's side over the block's. 2: contact over a quarter of the top, its kernel most
// of the step (the worst case of a wide impactor); 8: a 64th, nearer an impact's small contact
// patch. The figure depends on it, so both are run. One iteration of kTimedSteps steps: a 250k
// case's take seconds, and a step's cost needs no iteration count to settle.
BENCHMARK(BM_TetStep)
    ->ArgNames({"tets", "threads", "block"})
    ->ArgsProduct({{25'000, 100'000, 250'000}, {1, 2}, {2, 8}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

// The fracturing case. A free glass bar of 3n x n x n cells (1 mm, 6 tetrahedra a cell), every
// interior facet an on-demand glass crack (f_t 45 MPa, c 90 MPa, G_I = G_II = 8 J/m^2, as
// test_tet_fracture) with a strength factor drawn uniformly in [0.5, 1.5] (a fixed seed: each
// facet opens at its own time), stretched along its length by the velocity field
// v_x = V (2 x / L - 1). Its interior's sigma_xx then rises as M (2 V / L) t (M = lambda + 2 mu,
// until the lateral release waves arrive), V chosen from the step so that it reaches the weakest
// factor's strength after kFractureRampSteps steps: the warm-up runs to the first facet that
// opens, and over the timed steps the interior's stress goes on rising through the factors'
// range (to about (kFractureRampSteps + kFractureTimedSteps) / kFractureRampSteps times the
// weakest's strength, less what the cracks relieve): the facets keep opening through them. The step
// and contact are planTetRun's for a one-body scene that fractures: the lone tetrahedron's omega in
// the step, the automatic penalty factor over the tetrahedra that may crack, crack faces joining
// the contact search as they open (self-contact between the pieces), safety 0.5, friction 0.1, the
// default buffer.
constexpr double kTensile = 45e6, kCohesion = 90e6, kToughness = 8.0;  // Pa, Pa, J/m^2
constexpr double kWeakest = 0.5, kStrongest = 1.5;                     // the strength factors
constexpr int kFractureRampSteps = 150;  // elastic steps before the weakest facets' strength
constexpr int kFractureTimedSteps = 200;
constexpr int kMaxStepsToCrack = 4 * kFractureRampSteps;

void BM_TetFractureStep(benchmark::State& state) {
  const auto target = static_cast<double>(state.range(0));
  const int threads = static_cast<int>(state.range(1));
  const int saved_threads = omp_get_max_threads();
  omp_set_num_threads(threads);
  const int n = std::max(2, static_cast<int>(std::lround(std::cbrt(target / 18.0))));
  const double length = 3 * n * kCell, side = n * kCell;
  const TetMesh mesh = structuredBoxMesh({3 * n, n, n}, {length, side, side}, 0.05, 11);
  const std::size_t tet_count = mesh.tets.size() / 4;
  const std::vector<std::int32_t> material(tet_count, 0);
  const std::vector<std::int32_t> group(tet_count, 0);

  // Counted from here (as BM_TetStep): the model, the facets and the fracture settings, the
  // contact settings and the simulation's arrays, joints and new nodes included.
  const std::int64_t base = liveBytes();
  g_peak_bytes.store(base, std::memory_order_relaxed);
  std::unique_ptr<TetSimulation> sim;
  std::int64_t model_bytes = 0;
  std::size_t facet_count = 0;
  double penalty_factor = 0.0, speed = 0.0, stable_dt = 0.0;
  {
    TetModel model = buildTetModel(mesh.x0, mesh.tets, material,
                                   {neoHookeanLaw3(kYoung, kPoisson, kDensity)}, group);
    model_bytes = liveBytes() - base;
    TetFractureSettings fracture;
    fracture.facets = buildFacets<TetrahedronTraits>(model.nodes.count(), model.tets.nodes);
    facet_count = fracture.facets.count();
    JointMaterial glass;
    glass.name = "glass";
    glass.kind = JointKind::Crack;
    glass.on_demand = true;
    glass.strength = {kTensile, kCohesion, 0.0};
    glass.extrinsic = {kToughness, kToughness, SofteningKind::Linear};
    fracture.materials = {glass};
    fracture.facet_material.assign(facet_count, 0);
    fracture.facet_strength.resize(facet_count);
    std::mt19937_64 random(2026);
    for (double& factor : fracture.facet_strength)
      factor = kWeakest + (kStrongest - kWeakest) * static_cast<double>(random() >> 11) * 0x1p-53;
    fracture.friction = kFriction;
    // planTetRun's plan for a scene of one body that fractures.
    std::vector<std::int32_t> may_crack;
    for (std::size_t k = 0; k < facet_count; ++k) {
      may_crack.push_back(fracture.facets.element_a[k]);
      may_crack.push_back(fracture.facets.element_b[k]);
    }
    std::sort(may_crack.begin(), may_crack.end());
    may_crack.erase(std::unique(may_crack.begin(), may_crack.end()), may_crack.end());
    TetStableStep elastic = tetStableTimeStep(model);
    elastic.omega_max =
        std::max(elastic.omega_max, std::sqrt(freeLoneTetOmegaSquared(model, may_crack)));
    TetContactSettings contact;  // one group: nothing in the search until the facets open
    contact.contact_group = group;
    contact.friction = kFriction;
    const std::vector<double> unit_penalty(tet_count, kYoung);
    penalty_factor =
        tetAutomaticContactPenaltyFactor(model, elastic.omega_max, may_crack, unit_penalty);
    contact.penalty.assign(tet_count, penalty_factor * kYoung);
    stable_dt =
        tetStableTimeStepWithContact(model, elastic.omega_max, may_crack, contact.penalty).dt;
    contact.buffer = defaultTetContactBuffer(model.tets, may_crack);
    const double dt = kSafety * stable_dt;
    const double lambda = kYoung * kPoisson / ((1.0 + kPoisson) * (1.0 - 2.0 * kPoisson));
    const double modulus = lambda + kYoung / (1.0 + kPoisson);  // lambda + 2 mu
    const double strain_rate = kWeakest * kTensile / (modulus * kFractureRampSteps * dt);
    speed = 0.5 * strain_rate * length;
    NodeState& nodes = model.nodes;
    for (std::size_t i = 0; i < nodes.count(); ++i)
      nodes.v[3 * i] = speed * (2.0 * nodes.x0[3 * i] / length - 1.0);
    sim = std::make_unique<TetSimulation>(std::move(model), dt, std::move(contact),
                                          std::move(fracture), stable_dt);
  }
  const std::size_t mesh_nodes = sim->model().nodes.count();
  // Warm-up: the elastic ramp up to the first facet that opens.
  while (sim->fracture().joints().count() == 0) {
    if (const auto stop = sim->step()) {
      state.SkipWithError(("the warm-up stopped: " + stop->message).c_str());
      omp_set_num_threads(saved_threads);
      return;
    }
    if (sim->steps() >= kMaxStepsToCrack) {
      state.SkipWithError("no facet opened in the warm-up");
      omp_set_num_threads(saved_threads);
      return;
    }
  }
  const std::int64_t warm_up_steps = sim->steps();
  const std::size_t joints_before = sim->fracture().joints().count();
  const std::size_t nodes_before = sim->model().nodes.count();

  const auto timers_before = sim->timers().entries();
  const std::int64_t detections_before = sim->contact().detections();
  std::int64_t steps = 0, activating_steps = 0;
  std::size_t most_acting = 0;
  const auto start = std::chrono::steady_clock::now();
  for (auto _ : state) {
    for (int s = 0; s < kFractureTimedSteps; ++s) {
      const std::size_t joints = sim->fracture().joints().count();
      if (const auto stop = sim->step()) {
        state.SkipWithError(("the run stopped: " + stop->message).c_str());
        break;
      }
      ++steps;
      if (sim->fracture().joints().count() > joints) ++activating_steps;
      most_acting = std::max(most_acting, sim->contact().actingCouples());
    }
  }
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  omp_set_num_threads(saved_threads);
  const std::int64_t held_bytes = liveBytes() - base;
  const std::int64_t peak_bytes = g_peak_bytes.load(std::memory_order_relaxed) - base;
  const TetFracture& fracture = sim->fracture();

  const auto tets = static_cast<double>(tet_count);
  state.counters["threads"] = threads;
  state.counters["tetrahedra"] = tets;
  state.counters["facets"] = static_cast<double>(facet_count);
  state.counters["tet_steps_per_s"] =
      benchmark::Counter(tets * static_cast<double>(steps), benchmark::Counter::kIsRate);
  state.counters["steps"] = static_cast<double>(steps);
  state.counters["warm_up_steps"] = static_cast<double>(warm_up_steps);
  state.counters["dt_s"] = sim->dt();
  state.counters["stable_dt_s"] = stable_dt;
  state.counters["pull_speed_m_per_s"] = speed;
  state.counters["penalty_factor"] = penalty_factor;
  state.counters["activating_steps"] = static_cast<double>(activating_steps);
  state.counters["activating_fraction"] =
      steps > 0 ? static_cast<double>(activating_steps) / static_cast<double>(steps) : 0.0;
  state.counters["joints_start"] = static_cast<double>(joints_before);
  state.counters["joints_end"] = static_cast<double>(fracture.joints().count());
  state.counters["joints_end_per_facet"] =
      static_cast<double>(fracture.joints().count()) / static_cast<double>(facet_count);
  state.counters["broken_end"] = static_cast<double>(fracture.brokenJoints());
  state.counters["nodes_mesh"] = static_cast<double>(mesh_nodes);
  state.counters["nodes_start"] = static_cast<double>(nodes_before);
  state.counters["nodes_end"] = static_cast<double>(sim->model().nodes.count());
  state.counters["couples_end"] = static_cast<double>(sim->contact().couples());
  state.counters["acting_couples_max"] = static_cast<double>(most_acting);
  state.counters["detections"] =
      static_cast<double>(sim->contact().detections() - detections_before);
  state.counters["balance_error"] = sim->ledger().balanceError();
  // Memory at the end of the timed steps (the joints and the new nodes at their most): the heap
  // the solver holds (operator new counted: model, fracture, contact, simulation) and, of it, the
  // model as built and TetFracture::memoryBytes() (facets, splitter, joints, partner slots).
  state.counters["bytes_per_tet"] = static_cast<double>(held_bytes) / tets;
  state.counters["bytes_per_tet_model"] = static_cast<double>(model_bytes) / tets;
  state.counters["bytes_per_tet_fracture"] = static_cast<double>(fracture.memoryBytes()) / tets;
  state.counters["peak_bytes_per_tet"] = static_cast<double>(peak_bytes) / tets;
  // Shares of the timed steps' phases, summing to one: detection's parts (detect.*) are inside
  // contact_detection, and the smoothing domains' rebuild (fracture_smoothing) inside
  // fracture_activation, so neither is added to the total; fracture_smoothing's share is then a
  // part of fracture_activation's.
  std::map<std::string, double> phase;
  std::map<std::string, std::size_t> launches;
  double total = 0.0;
  for (const auto& [label, entry] : sim->timers().entries()) {
    if (label.starts_with("detect.")) continue;
    const auto before = timers_before.find(label);
    const bool had = before != timers_before.end();
    const double s = entry.seconds - (had ? before->second.seconds : 0.0);
    phase[label] = s;
    launches[label] = entry.launches - (had ? before->second.launches : 0);
    if (label != "fracture_smoothing") total += s;
  }
  for (const auto& [label, s] : phase) state.counters["share_" + label] = s / total;
  // Per step, and per rebuild of the smoothing domains (one a step that opens facets).
  state.counters["step_ms"] = steps > 0 ? 1e3 * total / static_cast<double>(steps) : 0.0;
  if (launches["fracture_smoothing"] > 0)
    state.counters["smoothing_ms_per_rebuild"] =
        1e3 * phase["fracture_smoothing"] / static_cast<double>(launches["fracture_smoothing"]);
  // What the rate would be with the smoothing domains' rebuilds at no cost (the timed steps' wall
  // time less fracture_smoothing's): how much of the gap to a target they are. Not a measured
  // rate.
  const double without = wall - phase["fracture_smoothing"];
  if (without > 0.0)
    state.counters["tet_steps_per_s_without_rebuild"] = tets * static_cast<double>(steps) / without;
}

// One iteration of kFractureTimedSteps steps, each repetition a new run from the start.
BENCHMARK(BM_TetFractureStep)
    ->ArgNames({"tets", "threads"})
    ->ArgsProduct({{250'000}, {1, 2}})
    ->Iterations(1)
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
