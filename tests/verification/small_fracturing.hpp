// Test helper: the text of tests/data/small_2d.yaml with its fracture zones switched on (the
// fixture itself solves them as continuum), for the fracturing-impact and hard-case tests, with
// the joints pre-inserted (what those tests were calibrated on) unless `insertion` says on_demand.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fdem::testing {

inline std::string smallFracturingSceneText(const std::string& insertion = "intrinsic") {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string off = "  fracture: false";
  const auto at = text.find(off);
  if (at == std::string::npos) throw std::runtime_error("small_2d.yaml no longer says " + off);
  text.replace(at, off.size(), "  fracture: true\n  fracture_insertion: " + insertion);
  return text;
}

}  // namespace fdem::testing
