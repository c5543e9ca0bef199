// Reads a scene file into the Scene model and rejects what cannot be meshed or simulated: every
// cross-reference (materials, plies), every contradiction (a sphere in 2D), every impossible size.
#include "fdem/common/scene.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <set>

#include "fdem/common/mesh_estimate.hpp"

namespace fdem {

double Geometry::totalThickness() const {
  double t = 0.0;
  for (const Ply& p : plies) t += p.thickness;
  return t;
}

double Geometry::plyTop(std::size_t i) const {
  double top = totalThickness();
  for (std::size_t k = 0; k < i; ++k) top -= plies[k].thickness;
  return top;
}

double Material::instantaneousShearModulus() const {
  double g = long_term_shear_modulus;
  for (const PronyTerm& t : prony) g += t.shear_modulus;
  return g;
}

double Material::mu() const {
  if (model == MaterialModel::Viscoelastic) return instantaneousShearModulus();
  return youngs_modulus / (2.0 * (1.0 + poisson_ratio));
}

double Material::lambda() const {
  if (model == MaterialModel::Viscoelastic) return bulk_modulus - 2.0 / 3.0 * mu();
  const double e = youngs_modulus, n = poisson_ratio;
  return e * n / ((1.0 + n) * (1.0 - 2.0 * n));
}

double Material::stiffness() const {
  if (model == MaterialModel::Viscoelastic) {
    const double g = mu(), k = bulk_modulus;
    return 9.0 * k * g / (3.0 * k + g);
  }
  return youngs_modulus;
}

double Material::cohesiveZoneLength() const {
  if (!fracture) return 0.0;
  const double ft = fracture->tensile_strength;
  return stiffness() * fracture->fracture_energy_I / (ft * ft);
}

double Material::pWaveSpeed(Formulation f) const {
  double l = lambda();
  const double m = mu();
  if (f == Formulation::PlaneStress) l = 2.0 * m * l / (l + 2.0 * m);
  return std::sqrt((l + 2.0 * m) / density);
}

const Material& Scene::material(const std::string& material_name) const {
  auto it = materials.find(material_name);
  if (it == materials.end()) throw InternalError("scene has no material '" + material_name + "'");
  return it->second;
}

bool Scene::plyMayFracture(std::size_t ply_index) const {
  const std::string& ply_name = geometry.plies.at(ply_index).name;
  for (const FractureZone& z : mesh.fracture_zones) {
    if (z.plies.empty() || std::find(z.plies.begin(), z.plies.end(), ply_name) != z.plies.end())
      return true;
  }
  return false;
}

bool Scene::cellMayFracture(int ply_index, const std::array<double, 2>& centroid) const {
  if (ply_index < 0) return false;
  const std::string& ply_name = geometry.plies.at(static_cast<std::size_t>(ply_index)).name;
  for (const FractureZone& z : mesh.fracture_zones) {
    if (!z.plies.empty() && std::find(z.plies.begin(), z.plies.end(), ply_name) == z.plies.end())
      continue;
    if (!z.radius) return true;
    const double dx = centroid[0] - impactor.impact_point[0];
    const double r = geometry.dimension == SpatialDimension::Three
                         ? std::hypot(dx, centroid[1] - impactor.impact_point[1])
                         : std::abs(dx);
    if (r < *z.radius) return true;
  }
  return false;
}

namespace {

std::string joined(const std::vector<std::string>& names) {
  std::string out;
  for (const std::string& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

// Fails at `key` of `r` when `name` is not one of `known`, suggesting the nearest.
void requireKnown(const SectionReader& r, std::string_view key, const std::string& name,
                  const std::vector<std::string>& known, const std::string& what) {
  if (std::find(known.begin(), known.end(), name) != known.end()) return;
  std::string hint;
  if (auto near = nearestName(name, known)) hint = "did you mean '" + *near + "'?";
  throw InputError(r.locate(key), name, what + " (one of: " + joined(known) + ")", hint);
}

FractureProperties readFracture(const SectionReader& r) {
  FractureProperties f;
  f.tensile_strength = r.quantity("tensile_strength");
  f.shear_strength = r.optionalQuantity("shear_strength").value_or(f.tensile_strength);
  f.internal_friction = r.number("internal_friction");
  f.fracture_energy_I = r.quantity("fracture_energy_I");
  f.fracture_energy_II = r.optionalQuantity("fracture_energy_II").value_or(f.fracture_energy_I);
  f.penalty_factor = r.number("penalty_factor");
  const std::string soft = r.choice("softening");
  f.softening = soft == "linear"        ? Softening::Linear
                : soft == "exponential" ? Softening::Exponential
                                        : Softening::Munjiza;
  f.weibull_modulus = r.optionalNumber("weibull_modulus");
  f.weibull_reference_length = r.optionalQuantity("weibull_reference_length");
  f.weibull_seed = r.integer("weibull_seed");
  f.viscous_opening_rate = r.optionalQuantity("viscous_opening_rate");
  return f;
}

Material readMaterial(const std::string& name, const SectionReader& r) {
  Material m;
  m.name = name;
  const std::string model = r.choice("model");
  m.model = model == "viscoelastic" ? MaterialModel::Viscoelastic
            : model == "rigid"      ? MaterialModel::Rigid
                                    : MaterialModel::NeoHookean;
  m.density = r.quantity("density");
  m.damping_ratio = r.number("damping_ratio");
  if (m.model == MaterialModel::Viscoelastic) {
    for (const char* key : {"E", "nu"}) {
      if (r.has(key))
        r.fail(key,
               "no E or nu for a viscoelastic material: give bulk_modulus, "
               "long_term_shear_modulus and prony");
    }
    if (!r.has("bulk_modulus"))
      r.fail("bulk_modulus", "a stress (Pa) > 0, required by model viscoelastic");
    if (!r.has("long_term_shear_modulus"))
      r.fail("long_term_shear_modulus", "a stress (Pa) > 0, required by model viscoelastic");
    m.bulk_modulus = r.quantity("bulk_modulus");
    m.long_term_shear_modulus = r.quantity("long_term_shear_modulus");
    for (const SectionReader& t : r.list("prony")) {
      m.prony.push_back({t.quantity("shear_modulus"), t.quantity("decay_rate")});
    }
    if (m.prony.empty()) r.fail("prony", "at least one Prony term {shear_modulus, decay_rate}");
  } else {
    for (const char* key : {"bulk_modulus", "long_term_shear_modulus", "prony"}) {
      if (r.has(key))
        r.fail(key,
               "no " + std::string(key) + " for model " + model + " (only for model viscoelastic)");
    }
    if (!r.has("E")) r.fail("E", "a stress (Pa) > 0, required by model " + model);
    m.youngs_modulus = r.quantity("E");
    if (!r.has("nu")) r.fail("nu", "a number in [0, 0.5), required by model " + model);
    m.poisson_ratio = r.number("nu");
  }
  if (r.has("fracture")) {
    if (m.model == MaterialModel::Rigid)
      r.fail("fracture", "no fracture section for a rigid material");
    m.fracture = readFracture(r.section("fracture"));
  }
  return m;
}

Geometry readGeometry(const SectionReader& r) {
  Geometry g;
  g.dimension = r.choice("dimension") == "3d" ? SpatialDimension::Three : SpatialDimension::Two;
  const bool is3d = g.dimension == SpatialDimension::Three;
  const std::string form =
      r.has("formulation") ? r.choice("formulation") : (is3d ? "solid" : "plane_strain");
  if (is3d && form != "solid") r.fail("formulation", "solid for a 3d geometry");
  if (!is3d && form == "solid")
    r.fail("formulation", "plane_strain or plane_stress for a 2d geometry");
  g.formulation = form == "plane_stress" ? Formulation::PlaneStress
                  : form == "solid"      ? Formulation::Solid
                                         : Formulation::PlaneStrain;
  g.shape = r.choice("shape") == "circular" ? PaneShape::Circular : PaneShape::Rectangular;
  if (g.circular()) {
    if (!is3d)
      r.fail("shape",
             "rectangular for a 2d geometry (a 2D section runs along a span; a circular "
             "pane needs dimension: 3d)");
    for (const char* key : {"span", "width"}) {
      if (r.has(key))
        r.fail(key, std::string("no ") + key +
                        " for a circular pane (its size is geometry.diameter; span and width are "
                        "for shape: rectangular)");
    }
    if (!r.has("diameter")) r.fail("diameter", "a length (m) > 0, required for a circular pane");
    g.diameter = r.quantity("diameter");
    g.span = g.diameter;
    g.width = g.diameter;
  } else {
    if (r.has("diameter"))
      r.fail("diameter",
             "no diameter for a rectangular pane (give span and width, or shape: circular)");
    if (!r.has("span")) r.fail("span", "a length (m) > 0, required for a rectangular pane");
    g.span = r.quantity("span");
    if (is3d) {
      if (!r.has("width")) r.fail("width", "a length (m) > 0, required for a 3d geometry");
      g.width = r.quantity("width");
    } else if (r.has("width")) {
      r.fail("width", "no width for a 2d geometry (the model is a cross-section along x)");
    }
  }
  if (r.has("depth")) {
    if (g.formulation != Formulation::PlaneStress)
      r.fail("depth", "depth only for plane_stress (plane strain is per unit depth; 3d has width)");
    g.depth = r.quantity("depth");
  } else if (g.formulation == Formulation::PlaneStress) {
    r.fail("depth", "a length (m) > 0, required for plane_stress");
  }
  const std::string sym = r.choice("symmetry");
  g.symmetry = sym == "half"      ? Symmetry::Half
               : sym == "quarter" ? Symmetry::Quarter
                                  : Symmetry::None;
  if (g.symmetry == Symmetry::Half && is3d)
    r.fail("symmetry", "quarter (or none) for a 3d geometry");
  if (g.symmetry == Symmetry::Quarter && !is3d)
    r.fail("symmetry", "half (or none) for a 2d geometry");

  std::set<std::string> names;
  const auto plies = r.list("plies");
  if (plies.empty()) r.fail("plies", "at least one ply {name, material, thickness}");
  for (const SectionReader& p : plies) {
    Ply ply;
    ply.name = p.text("name");
    if (!names.insert(ply.name).second) p.fail("name", "a ply name not used by another ply");
    ply.material = p.text("material");
    ply.thickness = p.quantity("thickness");
    ply.min_elements = p.optionalInteger32("min_elements").value_or(0);
    g.plies.push_back(ply);
  }
  return g;
}

void readSupports(const SectionReader& r, Geometry& g) {
  std::set<std::string> names;
  const bool is3d = g.dimension == SpatialDimension::Three;
  const double half_span = 0.5 * g.span;
  for (const SectionReader& s : r.list("supports")) {
    Support sup;
    sup.name = s.text("name");
    if (!names.insert(sup.name).second)
      s.fail("name", "a support name not used by another support");
    const std::string type = s.choice("type");
    sup.type = type == "clamped"        ? SupportType::Clamped
               : type == "rubber_strip" ? SupportType::RubberStrip
                                        : SupportType::Simple;
    sup.face = s.choice("face") == "top" ? Face::Top : Face::Bottom;
    if (sup.type == SupportType::Clamped) {
      if (s.has("positions"))
        s.fail("positions", "no positions for a clamped support (give edges)");
      sup.edges = s.textList("edges");
      if (sup.edges.empty())
        s.fail("edges", g.circular() ? std::string("a list of edges: rim (or bottom, top)")
                                     : "a list of edges: x_min, x_max" +
                                           std::string(is3d ? ", y_min, y_max" : ""));
      // A circular pane has one edge, its rim, which no symmetry plane cuts away.
      std::vector<std::string> valid = {"x_min", "x_max", "bottom", "top"};
      if (is3d) valid.insert(valid.end(), {"y_min", "y_max"});
      if (g.circular()) valid = {"rim", "bottom", "top"};
      for (const std::string& e : sup.edges)
        requireKnown(s, "edges", e, valid,
                     g.circular() ? "an edge name of a circular pane" : "an edge name");
      if (g.symmetry != Symmetry::None && !g.circular()) {
        for (const std::string& e : sup.edges) {
          if (e == "x_min" || (e == "y_min" && g.symmetry == Symmetry::Quarter))
            s.fail("edges", "an edge of the modelled part: " + e + " is a symmetry plane here");
        }
      }
    } else {
      if (s.has("edges")) s.fail("edges", "no edges for a " + type + " support (give positions)");
      sup.positions = s.quantityList("positions");
      if (sup.positions.empty()) s.fail("positions", "a list of distances from the plate centre");
      if (g.circular()) {
        // A ring (or an annular strip) around the pane's centre: one radius says it all.
        if (sup.positions.size() != 1)
          s.fail("positions",
                 "[r] on a circular pane: the one radius of the " +
                     std::string(sup.type == SupportType::Simple ? "support ring"
                                                                 : "strip's centre line"));
        if (sup.type == SupportType::Simple &&
            !(sup.positions[0] > 0.0 && sup.positions[0] <= half_span))
          s.fail("positions", fmt::format("a ring radius > 0 and within the pane's radius ({})",
                                          formatQuantity(half_span, dim::kLength)));
      }
      for (double x : sup.positions) {
        if (x > half_span) {
          const std::string limit = formatQuantity(half_span, dim::kLength);
          s.fail("positions", g.circular() ? "a radius within the pane's (" + limit + ")"
                                           : "distances within half the span (" + limit + ")");
        }
      }
    }
    if (sup.type == SupportType::RubberStrip) {
      for (const char* key : {"strip_width", "strip_thickness", "material"}) {
        if (!s.has(key)) s.fail(key, std::string("required for a rubber_strip: ") + key);
      }
      sup.strip_width = s.quantity("strip_width");
      sup.strip_thickness = s.quantity("strip_thickness");
      sup.material = s.text("material");
      if (g.circular()) {
        const double inner = sup.positions.front() - 0.5 * sup.strip_width;
        const double outer = sup.positions.front() + 0.5 * sup.strip_width;
        if (inner <= 0.0 || outer > half_span + 1e-12)
          s.fail("positions",
                 fmt::format("an annulus within the pane: position - strip_width/2 > 0 and "
                             "position + strip_width/2 <= the pane's radius ({}); got {} to {}",
                             formatQuantity(half_span, dim::kLength),
                             formatQuantity(inner, dim::kLength),
                             formatQuantity(outer, dim::kLength)));
      }
      for (double x : sup.positions) {
        if (x + 0.5 * sup.strip_width > half_span + 1e-12 ||
            (g.symmetry != Symmetry::None && x < 0.5 * sup.strip_width && x > 0.0))
          s.fail("positions",
                 "strips that lie within the plate (position +/- strip_width/2 inside the span)");
      }
    } else {
      for (const char* key : {"strip_width", "strip_thickness", "material"}) {
        if (s.has(key)) s.fail(key, std::string("no ") + key + " for a " + type + " support");
      }
    }
    g.supports.push_back(sup);
  }
}

Impactor readImpactor(const SectionReader& r, const Geometry& g) {
  Impactor imp;
  imp.present = true;
  const std::string shape = r.choice("shape");
  imp.shape = shape == "sphere"     ? ImpactorShape::Sphere
              : shape == "cylinder" ? ImpactorShape::Cylinder
                                    : ImpactorShape::Disc;
  const bool is3d = g.dimension == SpatialDimension::Three;
  if (is3d && imp.shape != ImpactorShape::Sphere) r.fail("shape", "sphere for a 3d geometry");
  if (!is3d && imp.shape == ImpactorShape::Sphere)
    r.fail("shape", "disc or cylinder for a 2d geometry (a sphere needs 3d)");
  if (imp.shape == ImpactorShape::Disc && g.formulation == Formulation::PlaneStrain)
    r.fail("shape", "cylinder for plane_strain (a disc is a plane_stress body)");
  if (imp.shape == ImpactorShape::Cylinder && g.formulation == Formulation::PlaneStress)
    r.fail("shape", "disc for plane_stress (a cylinder is a plane_strain body)");
  imp.radius = r.quantity("radius");
  imp.material = r.text("material");
  const std::vector<double> point = r.quantityList("impact_point");
  if (point.size() != (is3d ? 2u : 1u) && !(point.size() == 1 && point[0] == 0.0))
    r.fail("impact_point", is3d ? "[x, y] on the top face" : "[x] on the top face");
  imp.impact_point = {point.empty() ? 0.0 : point[0], point.size() > 1 ? point[1] : 0.0};
  if (g.circular()) {
    if (std::hypot(imp.impact_point[0], imp.impact_point[1]) >= 0.5 * g.diameter)
      r.fail("impact_point", "a point inside the pane (sqrt(x^2 + y^2) < diameter/2)");
  } else if (std::abs(imp.impact_point[0]) >= 0.5 * g.span ||
             (is3d && std::abs(imp.impact_point[1]) >= 0.5 * g.width)) {
    r.fail("impact_point", "a point inside the plate (|x| < span/2, |y| < width/2)");
  }
  if (g.symmetry != Symmetry::None && (imp.impact_point[0] != 0.0 || imp.impact_point[1] != 0.0))
    r.fail("impact_point", "the origin: a symmetric model is hit on its symmetry plane(s)");
  imp.gap = r.quantity("gap");
  imp.speed = r.quantity("velocity");
  imp.angle = r.quantity("angle");
  if (g.symmetry != Symmetry::None && imp.angle != 0.0)
    r.fail("angle", "0 deg: an oblique impact is not symmetric (use symmetry: none)");
  imp.rigid = r.boolean("rigid");
  imp.element_size = r.optionalQuantity("element_size");
  return imp;
}

MeshSpec readMesh(const SectionReader& r, const Geometry& g) {
  MeshSpec m;
  m.element_size = r.quantity("element_size");
  if (r.has("impact_zone")) {
    const SectionReader z = r.section("impact_zone");
    ImpactZone iz;
    iz.radius = z.quantity("radius");
    iz.element_size = z.quantity("element_size");
    iz.transition = z.optionalQuantity("transition").value_or(4.0 * iz.radius);
    iz.around_point = z.choice("shape") == "around_point";
    if (iz.element_size > m.element_size)
      z.fail("element_size", "a size no larger than mesh.element_size (" +
                                 formatQuantity(m.element_size, dim::kLength) + ")");
    m.impact_zone = iz;
  }
  m.min_elements_through_ply = r.integer32("min_elements_through_ply");
  std::vector<std::string> ply_names;
  for (const Ply& p : g.plies) ply_names.push_back(p.name);
  for (const SectionReader& z : r.list("fracture")) {
    FractureZone fz;
    fz.plies = z.textList("plies");
    for (const std::string& p : fz.plies) requireKnown(z, "plies", p, ply_names, "a ply name");
    fz.radius = z.optionalQuantity("radius");
    m.fracture_zones.push_back(fz);
  }
  const std::string algo = r.choice("algorithm");
  m.algorithm = algo;
  m.threads = r.integer32("threads");
  m.max_elements = r.integer("max_elements");
  const SectionReader c = r.section("checks");
  m.checks.min_angle_warning = c.quantity("min_angle_warning");
  m.checks.min_angle_error = c.quantity("min_angle_error");
  if (m.checks.min_angle_error > m.checks.min_angle_warning)
    c.fail("min_angle_error", "an angle no larger than min_angle_warning");
  m.checks.aspect_ratio_warning = c.number("aspect_ratio_warning");
  m.checks.aspect_ratio_error = c.number("aspect_ratio_error");
  if (m.checks.aspect_ratio_error < m.checks.aspect_ratio_warning)
    c.fail("aspect_ratio_error", "a ratio no smaller than aspect_ratio_warning");
  m.checks.size_tolerance = c.number("size_tolerance");
  m.checks.downgrade = c.textList("downgrade");
  return m;
}

SolverSpec readSolver(const SectionReader& r, const Geometry& g) {
  SolverSpec s;
  s.end_time = r.quantity("end_time");
  s.output_interval = r.quantity("output_interval");
  if (s.output_interval > s.end_time)
    r.fail("output_interval", "an interval no longer than end_time");
  s.time_step_safety = r.number("time_step_safety");
  s.time_step = r.optionalQuantity("time_step");
  s.force_time_step = r.boolean("force_time_step");
  s.fracture = r.boolean("fracture");
  s.fracture_insertion = r.choice("fracture_insertion") == "on_demand"
                             ? SolverSpec::Insertion::OnDemand
                             : SolverSpec::Insertion::Intrinsic;
  // Pre-inserted joints are 2D only: the tetrahedra's facets open on demand.
  if (g.dimension == SpatialDimension::Three && s.fracture &&
      s.fracture_insertion == SolverSpec::Insertion::Intrinsic)
    r.fail("fracture_insertion", "on_demand in 3D (pre-inserted joints are 2D only)");
  if (s.force_time_step && !s.time_step)
    r.fail("force_time_step", "true only together with time_step");
  const SectionReader c = r.section("contact");
  s.contact.penalty_factor = c.optionalNumber("penalty_factor").value_or(0.0);
  s.contact.friction = c.number("friction");
  s.contact.buffer = c.optionalQuantity("buffer").value_or(0.0);
  if (r.has("mass_scaling")) {
    const SectionReader m = r.section("mass_scaling");
    if (g.dimension != SpatialDimension::Three)
      r.fail("mass_scaling", "no mass_scaling in 2D (it scales tetrahedra: 3D only)");
    s.mass_scaling.element_step = m.quantity("element_step");
    s.mass_scaling.max_added_mass = m.number("max_added_mass");
  }
  const std::vector<double> grav = r.quantityList("gravity");
  const std::size_t nd = g.dimension == SpatialDimension::Three ? 3 : 2;
  if (!(grav.size() == nd || (grav.size() == 1 && grav[0] == 0.0)))
    r.fail("gravity", nd == 3 ? "[gx, gy, gz] or 0" : "[gx, gy] or 0");
  for (std::size_t i = 0; i < grav.size() && i < 3; ++i) s.gravity[i] = grav[i];
  s.energy_tolerance = r.number("energy_tolerance");
  s.threads = r.integer32("threads");
  s.max_steps = r.integer("max_steps");
  s.max_frames = r.integer("max_frames");
  return s;
}

// The estimated element count (mesh_estimate.hpp) in parts, each tagged with what sets its size:
// the global size (with the impactor), a ply's thickness over its elements through it, the
// impact zone.
struct ElementTerm {
  enum class Source { GlobalSize, Ply, ImpactZone } source = Source::GlobalSize;
  std::size_t ply = 0;  // Source::Ply
  double elements = 0.0;
};

std::vector<ElementTerm> elementTerms(const Scene& sc) {
  const ElementCountEstimate e = estimateMeshedElements(sc);
  std::vector<ElementTerm> terms;
  terms.push_back({ElementTerm::Source::GlobalSize, 0, e.at_global_size + e.impactor});
  for (std::size_t i = 0; i < e.at_ply_size.size(); ++i)
    if (e.at_ply_size[i] > 0.0) terms.push_back({ElementTerm::Source::Ply, i, e.at_ply_size[i]});
  if (e.in_impact_zone > 0.0)
    terms.push_back({ElementTerm::Source::ImpactZone, 0, e.in_impact_zone});
  return terms;
}

// Cross-checks that need the whole scene.
void crossCheck(const Scene& sc, const SectionReader& root) {
  std::vector<std::string> material_names;
  for (const auto& [name, m] : sc.materials) material_names.push_back(name);
  const SectionReader geo = root.section("geometry");
  const auto plies = geo.list("plies");
  for (std::size_t i = 0; i < sc.geometry.plies.size(); ++i) {
    const Ply& p = sc.geometry.plies[i];
    requireKnown(plies[i], "material", p.material, material_names, "a material name");
    if (sc.material(p.material).model == MaterialModel::Rigid)
      plies[i].fail("material", "a deformable material for a ply (" + p.material + " is rigid)");
  }
  const auto supports = geo.list("supports");
  for (std::size_t i = 0; i < sc.geometry.supports.size(); ++i) {
    const Support& s = sc.geometry.supports[i];
    if (s.type == SupportType::RubberStrip)
      requireKnown(supports[i], "material", s.material, material_names, "a material name");
  }
  if (sc.impactor.present) {
    const SectionReader imp = root.section("impactor");
    requireKnown(imp, "material", sc.impactor.material, material_names, "a material name");
  }
  // Fracturing plies need fracture properties.
  const SectionReader mesh = root.section("mesh");
  for (std::size_t i = 0; i < sc.geometry.plies.size(); ++i) {
    if (sc.plyMayFracture(i) && !sc.material(sc.geometry.plies[i].material).fracture) {
      for (const auto& [name, r] : root.map("materials")) {
        if (name == sc.geometry.plies[i].material)
          r.fail("fracture", "a fracture section: ply '" + sc.geometry.plies[i].name +
                                 "' lies in a fracture zone");
      }
    }
  }
  // Interfaces name two known materials.
  const auto ifaces = root.list("interfaces");
  for (std::size_t i = 0; i < sc.interfaces.size(); ++i) {
    for (const std::string& m : sc.interfaces[i].materials)
      requireKnown(ifaces[i], "between", m, material_names, "a material name");
  }
  // A fracturing ply next to a ply of another material gets joints on their common face: the
  // bond between the two materials must be given.
  for (std::size_t i = 0; i + 1 < sc.geometry.plies.size(); ++i) {
    if (!sc.plyMayFracture(i) && !sc.plyMayFracture(i + 1)) continue;
    const std::string& a = sc.geometry.plies[i].material;
    const std::string& b = sc.geometry.plies[i + 1].material;
    if (a == b) continue;
    const bool bonded = std::any_of(sc.interfaces.begin(), sc.interfaces.end(), [&](const auto& f) {
      return (f.materials[0] == a && f.materials[1] == b) ||
             (f.materials[0] == b && f.materials[1] == a);
    });
    if (!bonded)
      throw InputError(InputLocation{sc.file, "interfaces", 0, 0}, "(none for " + a + "/" + b + ")",
                       "an entry `- between: [" + a + ", " + b +
                           "]` with its `bond` (strength, fracture energies): plies '" +
                           sc.geometry.plies[i].name + "' and '" + sc.geometry.plies[i + 1].name +
                           "' meet in a fracture zone" +
                           (sc.mesh.fracture_by_default
                                ? " (every ply with a fracture section may fracture when "
                                  "mesh.fracture is left out; `mesh.fracture: []` turns it off)"
                                : ""));
  }
  // Refinement inside the plate, sizes that can be meshed.
  const Geometry& g = sc.geometry;
  const double half_span = 0.5 * g.span;
  const double x0 = sc.impactor.impact_point[0];
  if (sc.mesh.impact_zone) {
    const ImpactZone& iz = *sc.mesh.impact_zone;
    const double reach = g.circular() ? half_span - std::hypot(x0, sc.impactor.impact_point[1])
                         : g.symmetry == Symmetry::None ? half_span - std::abs(x0)
                                                        : half_span;
    if (iz.radius > reach)
      mesh.section("impact_zone")
          .fail("radius", "a radius that keeps the zone inside the plate (at most " +
                              formatQuantity(reach, dim::kLength) + " from the impact point)");
    if (g.dimension == SpatialDimension::Three && !g.circular() &&
        iz.radius > 0.5 * g.width - std::abs(sc.impactor.impact_point[1]))
      mesh.section("impact_zone")
          .fail("radius", "a radius that keeps the zone inside the plate's width");
  }
  for (std::size_t k = 0; k < sc.mesh.fracture_zones.size(); ++k) {
    const auto& z = sc.mesh.fracture_zones[k];
    if (z.radius && *z.radius > half_span + std::abs(x0))
      mesh.list("fracture")[k].fail("radius", "a radius no larger than the plate");
  }
  if (sc.mesh.element_size > g.span) mesh.fail("element_size", "a size smaller than the span");
  // The estimated element count, refused above max_elements naming the key that makes it large
  // (a 1 nm ply, a fine impact zone), not always the global size.
  const std::vector<ElementTerm> terms = elementTerms(sc);
  double estimate = 0.0;
  const ElementTerm* largest = nullptr;
  for (const ElementTerm& t : terms) {
    estimate += t.elements;
    if (largest == nullptr || t.elements > largest->elements) largest = &t;
  }
  if (largest == nullptr || !(estimate > static_cast<double>(sc.mesh.max_elements))) return;
  const std::string need = fmt::format(
      "sizes that need at most mesh.max_elements = {} elements (these need about "
      "{:.3g}, {:.0f}% of them because ",
      sc.mesh.max_elements, estimate, 100.0 * largest->elements / estimate);
  switch (largest->source) {
    case ElementTerm::Source::Ply: {
      const Ply& p = g.plies[largest->ply];
      const int n = p.min_elements > 0 ? p.min_elements : sc.mesh.min_elements_through_ply;
      const std::string why = fmt::format(
          "ply '{}' is {} thick with {} elements through it ({}), so its elements "
          "are {})",
          p.name, formatQuantity(p.thickness, dim::kLength), n,
          p.min_elements > 0 ? "its min_elements" : "mesh.min_elements_through_ply",
          formatQuantity(p.thickness / n, dim::kLength));
      // With one element through it the ply alone would still be too many: its thickness is the
      // cause (a 1 nm ply). Otherwise the number of elements through it is.
      Scene one_through = sc;
      one_through.geometry.plies = {p};
      one_through.geometry.plies.front().min_elements = 1;
      one_through.mesh.impact_zone.reset();
      if (estimatedElementCount(one_through) > static_cast<double>(sc.mesh.max_elements)) {
        plies[largest->ply].fail("thickness",
                                 need + why + ": a thicker ply or a larger max_elements");
      }
      const std::string through_key =
          p.min_elements > 0 ? "min_elements" : "min_elements_through_ply";
      (p.min_elements > 0 ? plies[largest->ply] : mesh)
          .fail(through_key,
                need + why + ": fewer elements through the ply or a larger max_elements");
    }
    case ElementTerm::Source::ImpactZone:
      mesh.section("impact_zone")
          .fail("element_size",
                need + fmt::format("of the impact zone's {} elements over a radius of {}): a "
                                   "coarser impact zone, a smaller radius, or a larger "
                                   "max_elements",
                                   formatQuantity(sc.mesh.impact_zone->element_size, dim::kLength),
                                   formatQuantity(sc.mesh.impact_zone->radius, dim::kLength)));
    case ElementTerm::Source::GlobalSize:
      break;
  }
  mesh.fail("element_size",
            need + fmt::format("of mesh.element_size = {} over the plies): a coarser mesh or a "
                               "larger max_elements",
                               formatQuantity(sc.mesh.element_size, dim::kLength)));
}

}  // namespace

Scene parseScene(const InputDocument& doc) {
  const SectionReader root(doc, sceneSchema());
  Scene sc;
  sc.file = doc.path();
  sc.name = root.text("name");
  sc.description = root.optionalText("description").value_or("");
  for (const auto& [name, r] : root.map("materials"))
    sc.materials.emplace(name, readMaterial(name, r));
  if (sc.materials.empty()) root.fail("materials", "at least one named material");
  const SectionReader geo = root.section("geometry");
  sc.geometry = readGeometry(geo);
  readSupports(geo, sc.geometry);
  if (root.has("impactor")) sc.impactor = readImpactor(root.section("impactor"), sc.geometry);
  sc.mesh = readMesh(root.section("mesh"), sc.geometry);
  if (!root.section("mesh").has("fracture")) {
    // By default every ply whose material has a fracture section may crack anywhere; `fracture:
    // []` turns fracture off, a list of zones restricts it.
    sc.mesh.fracture_by_default = true;
    FractureZone everywhere;
    // A ply's material name is checked in crossCheck, after this: an unknown one is skipped
    // here so that crossCheck names it (Scene::material would throw an InternalError).
    for (const Ply& p : sc.geometry.plies) {
      const auto m = sc.materials.find(p.material);
      if (m != sc.materials.end() && m->second.fracture) everywhere.plies.push_back(p.name);
    }
    if (!everywhere.plies.empty()) sc.mesh.fracture_zones.push_back(everywhere);
  }
  for (const SectionReader& i : root.list("interfaces")) {
    InterfaceSpec spec;
    const std::vector<std::string> between = i.textList("between");
    if (between.size() != 2) i.fail("between", "exactly two material names");
    spec.materials = {between[0], between[1]};
    spec.bond = readFracture(i.section("bond"));
    sc.interfaces.push_back(spec);
  }
  sc.solver = readSolver(root.section("solver"), sc.geometry);
  const SectionReader post = root.section("post");
  sc.post.cone_reference_angle = post.quantity("cone_reference_angle");
  sc.post.histogram_bins = post.integer32("histogram_bins");
  sc.post.render = post.boolean("render");
  crossCheck(sc, root);
  return sc;
}

double estimatedElementCount(const Scene& scene) {
  double total = 0.0;
  for (const ElementTerm& t : elementTerms(scene)) total += t.elements;
  return total;
}

Scene loadScene(const std::string& path) {
  return parseScene(InputDocument::load(path));
}

}  // namespace fdem
