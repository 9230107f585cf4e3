#include "fill.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <cstdio>
#include <tuple>

#include "gmsh_session.hpp"
#include "quality.hpp"

namespace remesh {

namespace {

constexpr int kGmshTriangle = 2;
constexpr int kGmshTetrahedron = 4;
constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // as tet_face: outward

// A face as its sorted corners and whether its orientation is an even permutation of them.
std::tuple<std::int32_t, std::int32_t, std::int32_t, bool> face_key(std::int32_t a, std::int32_t b, std::int32_t c) {
  bool even = true;
  if (a > b) std::swap(a, b), even = !even;
  if (b > c) std::swap(b, c), even = !even;
  if (a > b) std::swap(a, b), even = !even;
  return {a, b, c, even};
}

// Throws the model away whatever happens, so a failed attempt leaves nothing behind.
struct ModelScope {
  ModelScope() { gmsh::model::add("hole"); }
  ~ModelScope() {
    try {
      gmsh::model::mesh::removeSizeCallback();
      gmsh::clear();
    } catch (...) {
    }
  }
};

}  // namespace

std::string fill_defect(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled) {
  const std::size_t boundary_nodes = boundary.nodes.size();
  auto point = [&](std::int32_t i) -> const Point& {
    return i < static_cast<std::int32_t>(boundary_nodes) ? points[i] : filled.new_points[i - boundary_nodes];
  };
  const auto limit = static_cast<std::int32_t>(boundary_nodes + filled.new_points.size());
  if (filled.tets.empty()) return "no tets";
  double volume = 0;
  std::vector<std::tuple<std::int32_t, std::int32_t, std::int32_t, bool>> faces;
  faces.reserve(filled.tets.size());
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    for (int k = 0; k < 4; ++k)
      if (v[k] < 0 || v[k] >= limit) return "a tet refers to a node that does not exist";
    if (orientation(point(v[0]), point(v[1]), point(v[2]), point(v[3])) <= 0)
      return "tet " + std::to_string(t) + " of the fill is not positive";
    volume += signed_volume(point(v[0]), point(v[1]), point(v[2]), point(v[3]));
    for (const auto& f : kFaces) faces.push_back(face_key(v[f[0]], v[f[1]], v[f[2]]));
  }
  std::sort(faces.begin(), faces.end());
  std::vector<std::tuple<std::int32_t, std::int32_t, std::int32_t, bool>> open;
  for (std::size_t k = 0; k < faces.size();) {
    const auto [a, b, c, even] = faces[k];
    std::size_t end = k + 1;
    while (end < faces.size() && std::get<0>(faces[end]) == a && std::get<1>(faces[end]) == b &&
           std::get<2>(faces[end]) == c)
      ++end;
    if (end - k == 1)
      open.push_back(faces[k]);
    else if (end - k != 2 || std::get<3>(faces[k]) == std::get<3>(faces[k + 1]))
      return "a face of the fill is not shared by exactly two tets of opposite orientation";
    k = end;
  }
  std::vector<std::tuple<std::int32_t, std::int32_t, std::int32_t, bool>> expected;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    expected.push_back(face_key(boundary.triangles[3 * t], boundary.triangles[3 * t + 1], boundary.triangles[3 * t + 2]));
  std::sort(expected.begin(), expected.end());
  if (open != expected) return "the fill's outer faces are not the hole's boundary triangles";
  const double hole = boundary.volume();
  if (!(std::abs(volume - hole) <= 1e-9 * std::abs(hole)))
    return "the fill's volume differs from the hole's by " + std::to_string(std::abs(volume - hole) / hole) +
           " relative";
  return "";
}

HoleFiller::HoleFiller(FillOptions options) : options_(options), session_(std::make_unique<GmshSession>()) {
  gmsh::option::setNumber("Mesh.Optimize", 1);
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 1);
}

HoleFiller::~HoleFiller() = default;

namespace {

// The fill's worst dihedral angle, sliver value and skewness.
void measure(FilledHole& filled, std::span<const Point> points) {
  const auto boundary_nodes = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& {
    return i < boundary_nodes ? points[i] : filled.new_points[i - boundary_nodes];
  };
  filled.min_dihedral = 180;
  filled.max_sliver = filled.max_skewness = 1;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    const Point &a = point(v[0]), &b = point(v[1]), &c = point(v[2]), &d = point(v[3]);
    filled.min_dihedral = std::min(filled.min_dihedral, dihedral_angles(a, b, c, d).min);
    filled.max_sliver = std::max(filled.max_sliver, sliver(a, b, c, d));
    filled.max_skewness = std::max(filled.max_skewness, skewness(a, b, c, d));
  }
}

// The volume mesh Gmsh holds now, in the boundary's numbering, with its quality.
FilledHole extract(const HoleBoundary& boundary, std::span<const Point> points) {
  std::vector<std::size_t> tet_tags, tet_node_tags, node_tags;
  std::vector<double> xyz, parametric;
  gmsh::model::mesh::getElementsByType(kGmshTetrahedron, tet_tags, tet_node_tags, -1);
  gmsh::model::mesh::getNodes(node_tags, xyz, parametric, -1, -1, false, false);
  if (tet_tags.empty()) {
    const auto last = GmshSession::last_error();
    throw FillFailure("Gmsh made no tets" + (last.empty() ? std::string() : ": " + last));
  }
  // Gmsh may renumber nodes: boundary nodes are recognised by their coordinates, bitwise.
  const std::size_t boundary_nodes = boundary.nodes.size();
  std::vector<std::int32_t> by_position(boundary_nodes);
  for (std::size_t i = 0; i < boundary_nodes; ++i) by_position[i] = static_cast<std::int32_t>(i);
  std::sort(by_position.begin(), by_position.end(), [&](auto a, auto b) { return points[a] < points[b]; });
  FilledHole filled;
  std::size_t max_tag = 0;
  for (auto tag : node_tags) max_tag = std::max(max_tag, tag);
  std::vector<std::int32_t> index_of_tag(max_tag + 1, -1);
  for (std::size_t k = 0; k < node_tags.size(); ++k) {
    const Point p{xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
    const auto it = std::lower_bound(by_position.begin(), by_position.end(), p,
                                     [&](std::int32_t i, const Point& q) { return points[i] < q; });
    if (it != by_position.end() && points[*it] == p) {
      index_of_tag[node_tags[k]] = *it;
    } else {
      index_of_tag[node_tags[k]] = static_cast<std::int32_t>(boundary_nodes + filled.new_points.size());
      filled.new_points.push_back(p);
    }
  }
  filled.tets.reserve(tet_node_tags.size());
  for (auto tag : tet_node_tags) {
    if (tag > max_tag || index_of_tag[tag] < 0) throw FillFailure("Gmsh returned a tet on an unknown node");
    filled.tets.push_back(index_of_tag[tag]);
  }
  auto point = [&](std::int32_t i) -> const Point& {
    return i < static_cast<std::int32_t>(boundary_nodes) ? points[i] : filled.new_points[i - boundary_nodes];
  };
  // Gmsh's tets all have one orientation; make it ours.
  if (orientation(point(filled.tets[0]), point(filled.tets[1]), point(filled.tets[2]), point(filled.tets[3])) < 0)
    for (std::size_t t = 0; t < filled.num_tets(); ++t) std::swap(filled.tets[4 * t + 2], filled.tets[4 * t + 3]);
  measure(filled, points);
  return filled;
}

// The worst sliver value of the tets around each new node of a poor tet is lowered by moving
// that node towards the centroid of its neighbours or towards the apex of the regular tet on
// the poor tet's opposite face, where every tet around it stays positive (exact). Measured on
// the demo: what Gmsh's optimisers leave are mostly tets with three corners on the boundary
// and a new node too close to it.
void relax_poor_nodes(FilledHole& filled, std::span<const Point> points, double max_sliver, double max_skewness) {
  const auto boundary_nodes = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& {
    return i < boundary_nodes ? points[i] : filled.new_points[i - boundary_nodes];
  };
  const std::size_t nodes = points.size() + filled.new_points.size();
  std::vector<std::vector<std::int32_t>> around(nodes);
  for (std::size_t t = 0; t < filled.num_tets(); ++t)
    for (int v = 0; v < 4; ++v) around[filled.tets[4 * t + v]].push_back(static_cast<std::int32_t>(t));
  auto tet_points = [&](std::size_t t) {
    const auto* v = &filled.tets[4 * t];
    return std::array<Point, 4>{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
  };
  auto badness = [&](std::size_t t) {
    const auto p = tet_points(t);
    return std::max(sliver(p[0], p[1], p[2], p[3]), skewness(p[0], p[1], p[2], p[3]) * max_sliver / max_skewness);
  };
  auto worst_around = [&](std::int32_t n) {
    double worst = 0;
    for (auto t : around[n]) {
      const auto p = tet_points(static_cast<std::size_t>(t));
      if (orientation(p[0], p[1], p[2], p[3]) <= 0) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, badness(static_cast<std::size_t>(t)));
    }
    return worst;
  };
  for (int pass = 0; pass < 4; ++pass) {
    bool moved = false;
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      if (badness(t) <= max_sliver) continue;
      for (int v = 0; v < 4; ++v) {
        const std::int32_t n = filled.tets[4 * t + v];
        if (n < boundary_nodes) continue;
        Point centroid{0, 0, 0};
        std::size_t count = 0;
        for (auto u : around[n])
          for (int w = 0; w < 4; ++w)
            if (const auto m = filled.tets[4 * static_cast<std::size_t>(u) + w]; m != n) {
              for (int k = 0; k < 3; ++k) centroid[k] += point(m)[k];
              ++count;
            }
        for (auto& c : centroid) c /= static_cast<double>(count);
        // Targets: the centroid, and the apex of the regular tet on the face opposite n.
        std::array<Point, 2> targets{centroid, centroid};
        {
          const auto q = tet_points(t);
          const Point &a = q[(v + 1) % 4], &b = q[(v + 2) % 4], &c = q[(v + 3) % 4];
          const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
          double normal[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
          const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
          const Point& here = q[v];
          const double side = normal[0] * (here[0] - a[0]) + normal[1] * (here[1] - a[1]) + normal[2] * (here[2] - a[2]);
          const double edge = (std::hypot(u[0], u[1], u[2]) + std::hypot(w[0], w[1], w[2]) +
                               std::hypot(c[0] - b[0], c[1] - b[1], c[2] - b[2])) / 3;
          if (length > 0)
            for (int k = 0; k < 3; ++k)
              targets[1][k] = (a[k] + b[k] + c[k]) / 3 + (side < 0 ? -1 : 1) * normal[k] / length * edge * std::sqrt(2.0 / 3.0);
        }
        Point& p = filled.new_points[static_cast<std::size_t>(n - boundary_nodes)];
        const Point start = p;
        double best = worst_around(n);
        Point best_at = start;
        for (const auto& target : targets)
          for (double step : {1.0, 0.5, 0.25, 0.1}) {
            for (int k = 0; k < 3; ++k) p[k] = start[k] + step * (target[k] - start[k]);
            if (const double worst = worst_around(n); worst < best) best = worst, best_at = p;
          }
        moved = moved || best_at != start;
        p = best_at;
      }
    }
    if (!moved) break;
  }
  measure(filled, points);
}

// Gmsh's optimiser threshold (its quality measure) for the second, slower pass.
constexpr double kThoroughThreshold = 0.5;

}  // namespace

FilledHole HoleFiller::fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size) const {
  try {
    return attempt(boundary, points, size, options_.algorithm);
  } catch (const FillFailure& e) {
    // HXT's fills vary from run to run and Delaunay's differ from them: a hole whose HXT fill
    // was poor often fills well by Delaunay (measured on the demo), cheaper than enlarging.
    if (options_.algorithm != FillAlgorithm::Hxt || std::string(e.what()).rfind("quality", 0) != 0) throw;
    return attempt(boundary, points, size, FillAlgorithm::Delaunay);
  }
}

FilledHole HoleFiller::attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                               FillAlgorithm algorithm) const {
  const std::size_t boundary_nodes = boundary.nodes.size();
  gmsh::option::setNumber("Mesh.Algorithm3D", algorithm == FillAlgorithm::Hxt ? 10 : 1);
  FilledHole filled;
  auto poor = [&](const FilledHole& f) {
    return f.max_sliver > options_.max_sliver || f.max_skewness > options_.max_skewness;
  };
  {
    ModelScope model;
    try {
      // Each shell its own discrete surface and surface loop, the outer one first: with all
      // shells in one loop Gmsh's Delaunay meshes the inside of an inner body. A node goes to
      // the first shell that uses it; triangles of other shells may refer to it.
      std::vector<int> owner(boundary_nodes, -1), loops;
      for (std::size_t s = 0; s < boundary.num_shells(); ++s) {
        const int surface = static_cast<int>(s) + 1;
        gmsh::model::addDiscreteEntity(2, surface);
        std::vector<std::size_t> tags, triangle_nodes;
        std::vector<double> coord;
        for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
          if (boundary.shell[t] != static_cast<std::int32_t>(s)) continue;
          for (int k = 0; k < 3; ++k) {
            const auto n = boundary.triangles[3 * t + k];
            triangle_nodes.push_back(static_cast<std::size_t>(n) + 1);
            if (owner[n] >= 0) continue;
            owner[n] = surface;
            tags.push_back(static_cast<std::size_t>(n) + 1);
            coord.insert(coord.end(), points[n].begin(), points[n].end());
          }
        }
        gmsh::model::mesh::addNodes(2, surface, tags, coord);
        gmsh::model::mesh::addElementsByType(surface, kGmshTriangle, {}, triangle_nodes);
        loops.push_back(gmsh::model::geo::addSurfaceLoop({surface}));
      }
      gmsh::model::geo::addVolume(loops);
      gmsh::model::geo::synchronize();
      const double factor = options_.size_factor;
      gmsh::model::mesh::setSizeCallback(
          [&size, factor](int, int, double x, double y, double z) { return factor * size(Point{x, y, z}); });
      gmsh::model::mesh::generate(3);
      filled = extract(boundary, points);
      // Poor tets left by the default optimisation (measured: slivers where the target size is
      // much finer than the boundary): first relocate nodes (cheap), then optimise with a
      // higher threshold (about ten times slower, so only where needed).
      if (poor(filled)) {
        gmsh::model::mesh::optimize("Relocate3D");
        filled = extract(boundary, points);
      }
      if (poor(filled)) {
        double threshold = 0;
        gmsh::option::getNumber("Mesh.OptimizeThreshold", threshold);
        gmsh::option::setNumber("Mesh.OptimizeThreshold", kThoroughThreshold);
        gmsh::model::mesh::optimize("");
        gmsh::option::setNumber("Mesh.OptimizeThreshold", threshold);
        filled = extract(boundary, points);
      }
    } catch (const std::string& e) {
      throw FillFailure("Gmsh: " + e);
    } catch (const std::exception& e) {
      throw FillFailure(std::string("Gmsh: ") + e.what());
    }
  }
  filled.algorithm = algorithm;
  if (poor(filled)) relax_poor_nodes(filled, points, options_.max_sliver, options_.max_skewness);
  if (const auto defect = fill_defect(boundary, points, filled); !defect.empty())
    throw FillFailure("verification: " + defect);
  if (poor(filled)) {
    std::vector<std::int32_t> near;
    std::vector<PoorSpot> spots;
    const auto limit = static_cast<std::int32_t>(boundary_nodes);
    auto point = [&](std::int32_t i) -> const Point& { return i < limit ? points[i] : filled.new_points[i - limit]; };
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      const auto* v = &filled.tets[4 * t];
      const std::array<Point, 4> p{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
      if (sliver(p[0], p[1], p[2], p[3]) <= options_.max_sliver && skewness(p[0], p[1], p[2], p[3]) <= options_.max_skewness)
        continue;
      int on_boundary = 0;
      for (int k = 0; k < 4; ++k)
        if (v[k] < limit) near.push_back(v[k]), ++on_boundary;
      if (on_boundary < 4) continue;
      PoorSpot spot;
      for (int i = 0; i < 4; ++i) {
        for (int k = 0; k < 3; ++k) spot.at[k] += p[i][k] / 4;
        for (int j = i + 1; j < 4; ++j)
          spot.edge += std::hypot(p[i][0] - p[j][0], p[i][1] - p[j][1], p[i][2] - p[j][2]) / 6;
      }
      spots.push_back(spot);
    }
    char text[160];
    std::snprintf(text, sizeof text, "quality: worst tet of the fill has lambda %.3g, kappa %.3g (limits %g, %g)",
                  filled.max_sliver, filled.max_skewness, options_.max_sliver, options_.max_skewness);
    throw FillFailure(text, std::move(near), std::move(spots));
  }
  return filled;
}

}  // namespace remesh
