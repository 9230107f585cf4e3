#include "hole.hpp"

#include <algorithm>
#include <cstdio>
#include <numeric>
#include <tuple>

#include "error.hpp"
#include "intersect.hpp"
#include "quality.hpp"
#include "union_find.hpp"

namespace remesh {

double HoleBoundary::volume() const { return std::accumulate(shell_volume.begin(), shell_volume.end(), 0.0); }

namespace {

// A triangle's share of six times the volume a closed surface encloses (divergence theorem),
// taken about a point `o` of the surface: differences stay small, so does the rounding.
double enclosed_volume_times_six(std::span<const Point> points, const std::int32_t* t, const Point& o) {
  const Point &p = points[t[0]], &q = points[t[1]], &r = points[t[2]];
  const double a[3] = {p[0] - o[0], p[1] - o[1], p[2] - o[2]}, b[3] = {q[0] - o[0], q[1] - o[1], q[2] - o[2]},
               c[3] = {r[0] - o[0], r[1] - o[1], r[2] - o[2]};
  return a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0]);
}

// One use of an edge by a boundary triangle; sorted, the uses of each edge are consecutive.
struct EdgeUse {
  std::int32_t low, high;  // boundary node indices
  std::int32_t triangle;
  int direction;  // +1 when the triangle runs low -> high
  bool same_edge(const EdgeUse& o) const { return low == o.low && high == o.high; }
  bool operator<(const EdgeUse& o) const { return std::tie(low, high, triangle) < std::tie(o.low, o.high, o.triangle); }
};

// Sorted by their lower end (sort_by_node, cheaper than std::sort): a hole's boundary is
// looked at this way three times per attempt and again in every clearing round.
std::vector<EdgeUse> edge_uses(const std::vector<std::int32_t>& triangles) {
  std::vector<EdgeUse> uses;
  uses.reserve(triangles.size());
  std::int32_t nodes = 0;
  for (std::size_t t = 0; t < triangles.size() / 3; ++t)
    for (int k = 0; k < 3; ++k) {
      const auto u = triangles[3 * t + k], v = triangles[3 * t + (k + 1) % 3];
      uses.push_back({std::min(u, v), std::max(u, v), static_cast<std::int32_t>(t), u < v ? 1 : -1});
      nodes = std::max(nodes, std::max(u, v) + 1);
    }
  sort_by_node(uses, static_cast<std::size_t>(nodes), [](const EdgeUse& e) { return e.low; });
  return uses;
}

}  // namespace

HoleBoundary hole_boundary(const Mesh& mesh, std::span<const LocalId> hole, const std::vector<bool>& in_hole,
                           const std::vector<LocalId>& face_neighbour) {
  auto b = hole_faces(mesh, hole, in_hole, face_neighbour);
  find_shells(b, boundary_points(mesh, b));
  return b;
}

HoleBoundary hole_faces(const Mesh& mesh, std::span<const LocalId> hole, const std::vector<bool>& in_hole,
                        const std::vector<LocalId>& face_neighbour) {
  HoleBoundary b;
  std::vector<LocalId> corners;
  for (auto t : hole)
    for (int f = 0; f < 4; ++f) {
      const LocalId other = face_neighbour[4 * static_cast<std::size_t>(t) + f];
      if (other == kNonManifold)
        throw Error("tet " + std::to_string(mesh.tet_gid[t]) + " shares a face with two other tets");
      if (other >= 0 && in_hole[other]) continue;
      const auto face = tet_face(mesh, static_cast<std::size_t>(t), f);
      corners.insert(corners.end(), face.begin(), face.end());
      b.across.push_back(other >= 0 ? other : -1);
    }
  b.nodes = corners;
  std::sort(b.nodes.begin(), b.nodes.end());
  b.nodes.erase(std::unique(b.nodes.begin(), b.nodes.end()), b.nodes.end());
  b.triangles.reserve(corners.size());
  for (auto n : corners)
    b.triangles.push_back(static_cast<std::int32_t>(std::lower_bound(b.nodes.begin(), b.nodes.end(), n) - b.nodes.begin()));
  return b;
}

void find_shells(HoleBoundary& b, std::span<const Point> points) {
  // Triangles connected through shared edges.
  const std::size_t count = b.num_triangles();
  UnionFind connected(count);
  const auto edges = edge_uses(b.triangles);
  for (std::size_t e = 1; e < edges.size(); ++e)
    if (edges[e].same_edge(edges[e - 1]))
      connected.join(static_cast<std::size_t>(edges[e].triangle), static_cast<std::size_t>(edges[e - 1].triangle));

  std::vector<std::int32_t> component(count, -1), root_shell(count, -1);
  std::vector<double> volume;
  for (std::size_t t = 0; t < count; ++t) {
    const auto r = connected.find(t);
    if (root_shell[r] < 0) {
      root_shell[r] = static_cast<std::int32_t>(volume.size());
      volume.push_back(0);
    }
    component[t] = root_shell[r];
    volume[component[t]] += enclosed_volume_times_six(points, &b.triangles[3 * t], points.front()) / 6;
  }
  // Outer shell first (the largest enclosed volume), then the cavities; ties by first triangle.
  std::vector<std::int32_t> order(volume.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](auto x, auto y) { return volume[x] > volume[y]; });
  std::vector<std::int32_t> rank(volume.size());
  for (std::size_t k = 0; k < order.size(); ++k) rank[order[k]] = static_cast<std::int32_t>(k);
  b.shell.assign(count, 0);
  b.shell_volume.clear();
  for (std::size_t t = 0; t < count; ++t) b.shell[t] = rank[component[t]];
  for (auto s : order) b.shell_volume.push_back(volume[s]);
}

std::vector<Point> boundary_points(const Mesh& mesh, const HoleBoundary& boundary) {
  std::vector<Point> points;
  points.reserve(boundary.num_nodes());
  for (auto n : boundary.nodes) points.push_back(mesh.point(n));
  points.insert(points.end(), boundary.wall_points.begin(), boundary.wall_points.end());
  return points;
}

std::string boundary_defect(const HoleBoundary& boundary, std::span<const Point> points, bool crossings) {
  const auto edges = edge_uses(boundary.triangles);
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t end = e;
    int balance = 0;
    while (end < edges.size() && edges[end].same_edge(edges[e])) balance += edges[end++].direction;
    if (end - e < 2 || balance != 0) return "the boundary is open or not consistently oriented";
    e = end;
  }
  if (boundary.num_shells() == 0) return "the hole has no boundary";
  if (!(boundary.shell_volume[0] > 0)) return "the boundary encloses no volume (tangled beyond repair here)";
  if (boundary.num_shells() > 1 && boundary.shell_volume[1] > 0)
    return "the boundary has " + std::to_string(boundary.num_shells()) + " shells and more than one is outer";
  if (!crossings) return "";
  const auto crossing = surface_self_intersections(points, boundary.triangles, 1);
  if (!crossing.empty()) {
    const auto [first, second] = crossing.front();
    const auto* t = &boundary.triangles[3 * static_cast<std::size_t>(first)];
    const Point &a = points[t[0]], &b = points[t[1]], &c = points[t[2]];
    // Walls crossing walls are the motion's doing, not a cut of the hole's: say which.
    const int walls = (boundary.across[static_cast<std::size_t>(first)] < 0) +
                      (boundary.across[static_cast<std::size_t>(second)] < 0);
    const char* what = walls == 2   ? "two wall triangles cross each other (a wall the motion folded, or moved into "
                                      "another)"
                       : walls == 1 ? "a wall triangle crosses the hole's cut through the volume"
                                    : "the boundary intersects itself";
    char text[240];
    std::snprintf(text, sizeof text, "%s near (%g, %g, %g)", what, (a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3,
                  (a[2] + b[2] + c[2]) / 3);
    return text;
  }
  return "";
}

std::vector<LocalId> pinch_tets(const Mesh& mesh, const Csr& node_tets, const HoleBoundary& boundary,
                                const std::vector<bool>& in_hole) {
  std::vector<LocalId> pinched_nodes;  // mesh nodes; an edge adds both ends' shared tets below
  std::vector<std::pair<LocalId, LocalId>> pinched_edges;
  const std::size_t count = boundary.num_triangles();
  const auto edges = edge_uses(boundary.triangles);
  for (std::size_t e = 0; e < edges.size();) {
    std::size_t end = e + 1;
    while (end < edges.size() && edges[end].same_edge(edges[e])) ++end;
    if (end - e > 2) pinched_edges.emplace_back(boundary.nodes[edges[e].low], boundary.nodes[edges[e].high]);
    e = end;
  }
  // Fans: the triangles around a node, joined where they share an edge at that node.
  std::vector<std::vector<std::int32_t>> around(boundary.nodes.size());
  for (std::size_t t = 0; t < count; ++t)
    for (int k = 0; k < 3; ++k) around[boundary.triangles[3 * t + k]].push_back(static_cast<std::int32_t>(t));
  for (std::size_t n = 0; n < around.size(); ++n) {
    const auto& tris = around[n];
    UnionFind fan(tris.size());
    for (std::size_t i = 0; i < tris.size(); ++i)
      for (std::size_t j = i + 1; j < tris.size(); ++j) {
        int common = 0;
        for (int a = 0; a < 3; ++a)
          for (int b = 0; b < 3; ++b) common += boundary.triangles[3 * tris[i] + a] == boundary.triangles[3 * tris[j] + b];
        if (common >= 2) fan.join(i, j);
      }
    std::size_t fans = 0;
    for (std::size_t i = 0; i < tris.size(); ++i) fans += fan.find(i) == i;
    if (fans > 1) pinched_nodes.push_back(boundary.nodes[n]);
  }
  auto tets = tets_around_nodes(node_tets, pinched_nodes, in_hole);
  for (const auto& [u, v] : pinched_edges)
    for (auto t : node_tets.row(static_cast<std::size_t>(u))) {
      if (in_hole[t]) continue;
      const auto nodes = mesh.tet(static_cast<std::size_t>(t));
      if (std::find(nodes.begin(), nodes.end(), v) != nodes.end()) tets.push_back(t);
    }
  std::sort(tets.begin(), tets.end());
  tets.erase(std::unique(tets.begin(), tets.end()), tets.end());
  return tets;
}

std::vector<LocalId> tets_behind_thin_faces(const HoleBoundary& boundary, std::span<const Point> points,
                                            double min_angle) {
  std::vector<LocalId> tets;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
    if (boundary.across[t] < 0) continue;
    const auto* v = &boundary.triangles[3 * t];
    if (triangle_min_angle(points[v[0]], points[v[1]], points[v[2]]) < min_angle) tets.push_back(boundary.across[t]);
  }
  std::sort(tets.begin(), tets.end());
  tets.erase(std::unique(tets.begin(), tets.end()), tets.end());
  return tets;
}

std::vector<LocalId> tets_around_nodes(const Csr& node_tets, std::span<const LocalId> nodes,
                                       const std::vector<bool>& in_hole) {
  std::vector<LocalId> tets;
  for (auto n : nodes)
    for (auto t : node_tets.row(static_cast<std::size_t>(n)))
      if (!in_hole[t]) tets.push_back(t);
  std::sort(tets.begin(), tets.end());
  tets.erase(std::unique(tets.begin(), tets.end()), tets.end());
  return tets;
}

std::vector<LocalId> hole_layer(const Mesh& mesh, const Csr& node_tets, std::span<const LocalId> hole,
                                const std::vector<bool>& in_hole) {
  std::vector<LocalId> layer;
  for (auto t : hole)
    for (auto n : mesh.tet(static_cast<std::size_t>(t)))
      for (auto u : node_tets.row(static_cast<std::size_t>(n)))
        if (!in_hole[u]) layer.push_back(u);
  std::sort(layer.begin(), layer.end());
  layer.erase(std::unique(layer.begin(), layer.end()), layer.end());
  return layer;
}

}  // namespace remesh
