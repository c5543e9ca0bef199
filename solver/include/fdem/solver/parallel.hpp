// The one parallel-for of the solver (OpenMP now, another backend later without touching physics
// code), with a timer per labelled launch so the per-phase profile comes for free.
#pragma once

#include <omp.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <map>
#include <string>
#include <string_view>

namespace fdem::solver {

// Accumulated wall time and launch count per phase label.
class PhaseTimers {
 public:
  struct Entry {
    double seconds = 0.0;
    std::size_t launches = 0;
  };
  void add(const char* label, double seconds) {
    // Heterogeneous lookup: a string is built only the first time a label is seen, so timing a
    // launch allocates nothing in the step loop.
    auto it = entries_.find(std::string_view(label));
    if (it == entries_.end()) it = entries_.emplace(label, Entry{}).first;
    it->second.seconds += seconds;
    it->second.launches += 1;
  }
  const std::map<std::string, Entry, std::less<>>& entries() const { return entries_; }
  void clear() { entries_.clear(); }

 private:
  std::map<std::string, Entry, std::less<>> entries_;
};

// Times a scope into a PhaseTimers entry (timers may be null).
class ScopedPhase {
 public:
  ScopedPhase(PhaseTimers* timers, const char* label)
      : timers_(timers), label_(label), start_(std::chrono::steady_clock::now()) {}
  ~ScopedPhase() {
    if (timers_)
      timers_->add(
          label_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  }
  ScopedPhase(const ScopedPhase&) = delete;
  ScopedPhase& operator=(const ScopedPhase&) = delete;

 private:
  PhaseTimers* timers_;
  const char* label_;
  std::chrono::steady_clock::time_point start_;
};

// Calls body(i) for i in [0, n), statically scheduled: each index is done by exactly one thread
// and no two indices write the same memory (the kernels' contract), so results do not depend on
// the thread count.
// Loops shorter than this run on the calling thread: waking the team costs more than they do.
inline constexpr std::size_t kParallelThreshold = 2048;

template <class Body>
void parallelFor(PhaseTimers* timers, const char* label, std::size_t n, Body&& body) {
  ScopedPhase phase(timers, label);
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) if (n >= kParallelThreshold)
  for (std::ptrdiff_t i = 0; i < count; ++i) body(static_cast<std::size_t>(i));
}

// The fixed blocks the kernels cut an index range [0, n) into, block b being
// [n b / kFixedBlocks, n (b + 1) / kFixedBlocks): sums and lists made per block, then joined in
// block order, are the same bits whatever the thread count. Blocks go to whichever thread is free
// (a block's work depends on its index only): the costly entries of a scene (touching couples,
// stressed facets, viscoelastic elements) sit together in readMesh's order, so equal shares of
// blocks are not equal work. body(b, lo, hi) for each block.
inline constexpr std::ptrdiff_t kFixedBlocks = 64;

template <class Body>
void forEachBlock(std::size_t n, Body&& body) {
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(dynamic, 1) if (n >= kParallelThreshold)
  for (std::ptrdiff_t b = 0; b < kFixedBlocks; ++b)
    body(static_cast<std::size_t>(b), count * b / kFixedBlocks, count * (b + 1) / kFixedBlocks);
}

// Sum of term(i) for i in [0, n) in a fixed association (each block summed in order, then the
// blocks in order: forEachBlock), and no allocation.
template <class Term>
double parallelSum(std::size_t n, Term&& term) {
  std::array<double, kFixedBlocks> partial{};
  forEachBlock(n, [&](std::size_t b, std::ptrdiff_t lo, std::ptrdiff_t hi) {
    double s = 0.0;
    for (std::ptrdiff_t i = lo; i < hi; ++i) s += term(static_cast<std::size_t>(i));
    partial[b] = s;
  });
  double total = 0.0;
  for (double s : partial) total += s;
  return total;
}

}  // namespace fdem::solver
