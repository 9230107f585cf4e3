#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "error.hpp"
#include "gmsh_session.hpp"
#include "vector3.hpp"

namespace remesh {

using vec::closest_on_segment;
using vec::distance;

namespace {

// A .geo file is a script: it may set any option, and the hole fills rely on theirs (sizes from
// the callback only, no terminal output). These are put back after reading.
constexpr const char* kKeptOptions[] = {
    "General.Terminal",           "General.Verbosity",
    "General.NumThreads",         "Mesh.Algorithm",
    "Mesh.Algorithm3D",           "Mesh.Optimize",
    "Mesh.OptimizeThreshold",     "Mesh.MeshSizeFromPoints",
    "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary",
    "Mesh.MeshSizeMin",           "Mesh.MeshSizeMax",
    "Mesh.MeshSizeFactor",        "Mesh.MeshOnlyVisible",
    "Mesh.MeshOnlyEmpty",
};

// Puts Gmsh's options back as they were when the scope began.
class KeptOptions {
 public:
  explicit KeptOptions(std::span<const char* const> names) : names_(names) {
    for (const char* name : names_) {
      double value = 0;
      gmsh::option::getNumber(name, value);
      values_.push_back(value);
    }
  }
  ~KeptOptions() {
    try {
      for (std::size_t k = 0; k < names_.size(); ++k) gmsh::option::setNumber(names_[k], values_[k]);
    } catch (...) {
    }
  }
  KeptOptions(const KeptOptions&) = delete;
  KeptOptions& operator=(const KeptOptions&) = delete;

 private:
  std::span<const char* const> names_;
  std::vector<double> values_;
};

// Makes the geometry's model current for its scope, the one before it again afterwards.
class CurrentModel {
 public:
  explicit CurrentModel(const std::string& name) {
    gmsh::model::getCurrent(previous_);
    gmsh::model::setCurrent(name);
  }
  ~CurrentModel() {
    try {
      gmsh::model::setCurrent(previous_);
    } catch (...) {
    }
  }

 private:
  std::string previous_;
};

// The fine triangulation: this many elements per 2 pi of curvature radius, a chord error of
// about 2e-3 of the radius.
constexpr double kElementsPerTurn = 48;
// An exact projection is taken if it is this near the triangulation's point, as a multiple of
// the triangle's longest edge (its chord error is ~1/60 of it at 48 per turn); farther, it is
// one OpenCASCADE did not find (it logs "projection failed" and returns another point, seen
// at the store's nose pole), and the triangulation's point stays.
constexpr double kExactWithin = 0.25;

}  // namespace

Geometry::Geometry(const std::filesystem::path& file)
    : file_(file), model_("geometry"), session_(std::make_unique<GmshSession>()) {
  if (!std::filesystem::is_regular_file(file)) throw Error(file.string() + ": no such file");
  std::string previous;
  gmsh::model::getCurrent(previous);
  gmsh::model::add(model_);
  GmshSession::clear_log();
  std::string failure;
  {
    const KeptOptions kept(kKeptOptions);
    try {
      gmsh::option::setNumber("General.Verbosity", 1);
      gmsh::open(file.string());
    } catch (const std::string& e) {
      failure = e;
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (failure.empty()) failure = GmshSession::first_error();
  }
  // gmsh::open reads into the current model, which it may have replaced: find ours again.
  std::string current;
  gmsh::model::getCurrent(current);
  model_ = current;
  if (failure.empty()) {
    Point lo{}, hi{};
    gmsh::model::getBoundingBox(-1, -1, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    size_ = distance(lo, hi);
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups, 2);
    for (const auto& [dim, tag] : groups) {
      Patch p;
      p.id = tag;
      gmsh::model::getEntitiesForPhysicalGroup(2, tag, p.surfaces);
      for (int s : p.surfaces) {
        std::vector<int> up, down;
        gmsh::model::getAdjacencies(2, s, up, down);
        for (auto& c : down) c = std::abs(c);
        p.curves.push_back(down);
      }
      patches_.push_back(std::move(p));
    }
    std::sort(patches_.begin(), patches_.end(), [](const Patch& a, const Patch& b) { return a.id < b.id; });
    if (patches_.empty()) failure = "it has no physical surface (the mesh's Patch ids name physical surfaces)";
  }
  if (!previous.empty() && previous != model_) gmsh::model::setCurrent(previous);
  if (!failure.empty()) {
    try {
      CurrentModel scope(model_);
      gmsh::model::remove();
    } catch (...) {
    }
    throw Error(file.string() + ": cannot be read as geometry: " + failure);
  }
  GmshSession::keep_model(true);
}

Geometry::~Geometry() {
  GmshSession::keep_model(false);
  try {
    gmsh::model::setCurrent(model_);
    gmsh::model::remove();
  } catch (...) {
  }
}

void Geometry::check_patches(std::span<const std::int32_t> patches) const {
  for (auto id : patches)
    if (!std::binary_search(patches_.begin(), patches_.end(), Patch{id, {}, {}},
                            [](const Patch& a, const Patch& b) { return a.id < b.id; })) {
      std::string known;
      for (const auto& p : patches_) known += (known.empty() ? "" : ", ") + std::to_string(p.id);
      throw Error(file_.string() + ": no physical surface " + std::to_string(id) + " for the mesh's Patch " +
                  std::to_string(id) + " (its physical surfaces: " + known + ")");
    }
}

const Geometry::Patch& Geometry::patch(std::int32_t id) const {
  const auto it = std::lower_bound(patches_.begin(), patches_.end(), id,
                                   [](const Patch& a, std::int32_t key) { return a.id < key; });
  if (it == patches_.end() || it->id != id) throw Error(file_.string() + ": no physical surface " + std::to_string(id));
  return *it;
}

void Geometry::triangulate() const {
  if (triangulated_) return;
  CurrentModel scope(model_);
  constexpr const char* kSizing[] = {"Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeMin", "Mesh.MeshSizeFromPoints",
                                     "Mesh.MeshSizeExtendFromBoundary", "Mesh.Algorithm"};
  std::string failure;
  {
    const KeptOptions kept(kSizing);
    gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", kElementsPerTurn);
    gmsh::option::setNumber("Mesh.MeshSizeMin", 0);
    // Sizes from the curvature (and the file's own fields), not spread from its points inwards:
    // a plane's triangles may be as large as the plane, it is exact.
    gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
    gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
    gmsh::option::setNumber("Mesh.Algorithm", 6);
    GmshSession::clear_log();
    try {
      gmsh::model::mesh::generate(2);
    } catch (const std::string& e) {
      failure = e;
    }
  }
  if (failure.empty()) failure = GmshSession::first_error();
  if (!failure.empty()) throw Error(file_.string() + ": Gmsh cannot triangulate its surfaces: " + failure);
  auto node_points = [](int dim, int tag) {
    std::vector<std::size_t> tags;
    std::vector<double> xyz, parametric;
    gmsh::model::mesh::getNodes(tags, xyz, parametric, dim, tag, true, false);
    std::map<std::size_t, Point> at;
    for (std::size_t k = 0; k < tags.size(); ++k) at[tags[k]] = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
    return at;
  };
  for (const auto& p : patches_) {
    std::vector<std::array<Point, 3>> triangles;
    Reference reference;
    for (int s : p.surfaces) {
      const auto at = node_points(2, s);
      std::vector<std::size_t> element_tags, element_nodes;
      gmsh::model::mesh::getElementsByType(2, element_tags, element_nodes, s);
      for (std::size_t k = 0; k + 2 < element_nodes.size(); k += 3) {
        triangles.push_back({at.at(element_nodes[k]), at.at(element_nodes[k + 1]), at.at(element_nodes[k + 2])});
        reference.face.push_back(s);
      }
    }
    if (triangles.empty())
      throw Error(file_.string() + ": physical surface " + std::to_string(p.id) + " has no surface to mesh");
    reference.triangles = std::make_unique<SurfaceDistance>(std::move(triangles));
    surfaces_[p.id] = std::move(reference);
    for (const auto& curves : p.curves)
      for (int c : curves) {
        if (curves_.count(c)) continue;
        const auto at = node_points(1, c);
        std::vector<std::size_t> element_tags, element_nodes;
        gmsh::model::mesh::getElementsByType(1, element_tags, element_nodes, c);
        auto& ends = curves_[c];
        for (auto n : element_nodes) ends.push_back(at.at(n));
      }
  }
  triangulated_ = true;
}

Point Geometry::exact(int dim, int tag, const Point& p, const Point& near, double within) const {
  CurrentModel scope(model_);
  std::vector<double> closest, parametric;
  try {
    gmsh::model::getClosestPoint(dim, tag, {p[0], p[1], p[2]}, closest, parametric);
  } catch (...) {
    return near;
  }
  if (closest.size() != 3 || !std::isfinite(closest[0]) || !std::isfinite(closest[1]) || !std::isfinite(closest[2]))
    return near;
  const Point q{closest[0], closest[1], closest[2]};
  return distance(q, near) <= within ? q : near;
}

Point Geometry::on_surface(std::int32_t id, const Point& p, bool exact_point) const {
  triangulate();
  patch(id);  // an Error naming the file for a patch it lacks
  const auto& reference = surfaces_.at(id);
  const auto found = reference.triangles->nearest(p, std::numeric_limits<double>::infinity());
  if (!exact_point || found.triangle < 0) return found.at;
  const auto& t = reference.triangles->triangle(static_cast<std::size_t>(found.triangle));
  const double edge = std::max({distance(t[0], t[1]), distance(t[1], t[2]), distance(t[2], t[0])});
  return exact(2, reference.face[static_cast<std::size_t>(found.triangle)], p, found.at, kExactWithin * edge);
}

std::optional<Point> Geometry::on_curve(std::int32_t id, std::int32_t other, const Point& p, bool exact_point) const {
  triangulate();
  int best_curve = -1;
  OnCurve best{std::numeric_limits<double>::infinity(), {}, 0};
  for (int c : shared_curves(id, other)) {
    const auto found = nearest_on_curve(c, p);
    if (found.distance < best.distance) best = found, best_curve = c;
  }
  if (best_curve < 0) return std::nullopt;
  return exact_point ? exact(1, best_curve, p, best.at, kExactWithin * best.segment) : best.at;
}

const std::vector<int>& Geometry::shared_curves(std::int32_t id, std::int32_t other) const {
  const Patch& a = patch(id);
  const Patch& b = patch(other);
  const auto [it, added] = shared_curves_.try_emplace({id, other});
  if (!added) return it->second;
  for (std::size_t i = 0; i < a.surfaces.size(); ++i)
    for (std::size_t j = 0; j < b.surfaces.size(); ++j) {
      if (id == other && i == j) continue;
      for (int c : a.curves[i])
        if (std::find(b.curves[j].begin(), b.curves[j].end(), c) != b.curves[j].end() &&
            std::find(it->second.begin(), it->second.end(), c) == it->second.end())
          it->second.push_back(c);
    }
  return it->second;
}

Geometry::OnCurve Geometry::nearest_on_curve(int curve, const Point& p) const {
  const auto& ends = curves_.at(curve);
  OnCurve best{std::numeric_limits<double>::infinity(), p, 0};
  for (std::size_t k = 0; k + 1 < ends.size(); k += 2) {
    const Point q = closest_on_segment(p, ends[k], ends[k + 1]);
    if (const double d = distance(p, q); d < best.distance) best = {d, q, distance(ends[k], ends[k + 1])};
  }
  return best;
}

bool Geometry::along_curve(const Point& a, const Point& b) const {
  triangulate();
  const double length = distance(a, b);
  // Mesh nodes on a curve are on it to the mesher's precision; a tenth of the edge allows for
  // the chord of a curved one at the midpoint.
  const double on = 1e-6 * size_;
  const Point mid{(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2};
  for (const auto& [curve, ends] : curves_) {
    if (nearest_on_curve(curve, a).distance > on || nearest_on_curve(curve, b).distance > on) continue;
    if (nearest_on_curve(curve, mid).distance <= 0.1 * length) return true;
  }
  return false;
}

}  // namespace remesh
