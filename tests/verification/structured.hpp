// Test helpers: a structured triangle mesh of a rectangle as the solver's MeshModel (no gmsh), and
// a one-ply scene around it, so verification cases control their mesh exactly.
#pragma once

#include <cmath>
#include <random>
#include <string>

#include "fdem/common/scene.hpp"
#include "fdem/solver/mesh_reader.hpp"

namespace fdem::testing {

// [0, length] x [0, height] split into nx x ny rectangles, each cut into two triangles with
// alternating diagonals; node sets "left", "right", "bottom", "top". `distortion` moves interior
// nodes randomly by up to that fraction of the cell size (seeded, reproducible).
inline solver::MeshModel structuredStrip(double length, double height, int nx, int ny,
                                         double distortion = 0.0, unsigned seed = 1) {
  solver::MeshModel m;
  m.file = "structured";
  m.dimension = 2;
  m.nodes_per_cell = 3;
  const double dx = length / nx, dy = height / ny;
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  auto id = [&](int i, int j) { return static_cast<std::int32_t>(j * (nx + 1) + i); };
  for (int j = 0; j <= ny; ++j) {
    for (int i = 0; i <= nx; ++i) {
      double x = i * dx, y = j * dy;
      if (distortion > 0 && i > 0 && i < nx && j > 0 && j < ny) {
        x += distortion * dx * u(rng);
        y += distortion * dy * u(rng);
      }
      m.x.push_back(x);
      m.x.push_back(y);
      m.node_tags.push_back(m.node_tags.size() + 1);
      if (i == 0) m.node_sets["left"].push_back(id(i, j));
      if (i == nx) m.node_sets["right"].push_back(id(i, j));
      if (j == 0) m.node_sets["bottom"].push_back(id(i, j));
      if (j == ny) m.node_sets["top"].push_back(id(i, j));
    }
  }
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const std::int32_t a = id(i, j), b = id(i + 1, j), c = id(i + 1, j + 1), d = id(i, j + 1);
      const bool flip = (i + j) % 2 == 1;
      const std::int32_t tris[2][3] = {{a, b, flip ? d : c}, {flip ? b : a, c, d}};
      for (const auto& t : tris) {
        m.cell_nodes.insert(m.cell_nodes.end(), t, t + 3);
        m.cell_tags.push_back(m.cell_tags.size() + 1);
        m.cell_ply.push_back(0);
        m.cell_body.push_back(0);
        m.cell_fracture.push_back(0);
      }
    }
  }
  m.ply_names = {"bar"};
  m.body_names = {"laminate"};
  return m;
}

// A one-ply scene for a strip mesh; `extra` is appended (e.g. a solver section).
inline Scene stripScene(
    double length, double height, const std::string& formulation, const std::string& extra = "",
    const std::string& material = "{E: 70 GPa, nu: 0.22, density: 2500 kg/m3}") {
  std::string text =
      "name: strip\ngeometry:\n  dimension: 2d\n  formulation: " + formulation + "\n";
  if (formulation == "plane_stress") text += "  depth: 1 m\n";
  text += "  span: " + std::to_string(length) +
          "\n  plies: [{name: bar, material: glass, thickness: " + std::to_string(height) +
          "}]\nmesh: {element_size: " + std::to_string(height) +
          ", min_elements_through_ply: 1}\nmaterials:\n  glass: " + material + "\n" + extra;
  return parseScene(InputDocument::fromString(text, "strip.yaml"));
}

}  // namespace fdem::testing
