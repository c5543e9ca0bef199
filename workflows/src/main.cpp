// fdem: FEM-DEM simulation of laminated glass under hard-body impact.
#include "fdem/workflows/cli.hpp"

int main(int argc, char** argv) {
  return fdem::workflows::runCli(argc, argv);
}
