// Test helper: the text of tests/data/small_2d.yaml with its fracture zones switched on (the
// fixture itself solves them as continuum), for the fracturing-impact and hard-case tests.
#pragma once

#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

namespace fdem::testing {

inline std::string smallFracturingSceneText() {
  std::ifstream in(std::string(FDEM_SOURCE_DIR) + "/tests/data/small_2d.yaml");
  std::stringstream ss;
  ss << in.rdbuf();
  std::string text = ss.str();
  const std::string off = "  fracture: false";
  const auto at = text.find(off);
  if (at == std::string::npos) throw std::runtime_error("small_2d.yaml no longer says " + off);
  text.replace(at, off.size(), "  fracture: true");
  return text;
}

}  // namespace fdem::testing
