// fdem: FEM-DEM simulation of laminated glass under hard-body impact.
#include <unistd.h>

#include <cstdlib>

#include "fdem/workflows/cli.hpp"

namespace {

// OpenMP threads that wait by spinning take the cores that a shared machine's other work needs,
// and then wait for each other: on busy cores a 2-thread run was 2.5-15x slower than 1 thread
// (docs/performance.md, "OpenMP wait policy"). Threads that sleep while waiting cost a wake-up
// per parallel region instead. libgomp reads its environment when it is loaded, before main, so
// the policy is set by running this executable again with it; a user's own OMP_WAIT_POLICY or
// GOMP_SPINCOUNT is kept.
void preferPassiveWaiting(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("GOMP_SPINCOUNT")) return;
  if (setenv("OMP_WAIT_POLICY", "PASSIVE", 1) != 0) return;
  if (setenv("FDEM_WAIT_POLICY_SET", "1", 1) != 0) return;
  execv("/proc/self/exe", argv);
  // The exec failed (no /proc): carry on with the runtime's default policy.
  unsetenv("OMP_WAIT_POLICY");
  unsetenv("FDEM_WAIT_POLICY_SET");
}

}  // namespace

int main(int argc, char** argv) {
  preferPassiveWaiting(argv);
  return fdem::workflows::runCli(argc, argv);
}
