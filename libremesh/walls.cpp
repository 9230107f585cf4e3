#include "walls.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "adjacency.hpp"
#include "geometry.hpp"
#include "intersect.hpp"
#include "plane_triangulation.hpp"
#include "quality.hpp"
#include "sizing.hpp"
#include "surface_distance.hpp"
#include "union_find.hpp"
#include "vector3.hpp"

namespace remesh {

namespace {

using namespace vec;
Point midpoint(const Point& a, const Point& b) { return {(a[0] + b[0]) / 2, (a[1] + b[1]) / 2, (a[2] + b[2]) / 2}; }
double cosine(const V& a, const V& b) {
  const double n = norm(a) * norm(b);
  return n > 0 ? dot(a, b) / n : -1;
}

// The split and collapse thresholds of isotropic remeshing (Botsch and Kobbelt): edges end up
// within [4/5, 4/3] of the target, well inside the size criterion's [1 / sigma, sigma].
constexpr double kLongEdge = 4.0 / 3.0;
constexpr double kShortEdge = 4.0 / 5.0;
// A change may turn a triangle's normal by at most this much (cosine of 60 degrees: at 30 the
// store's nose tip, where the demo's walls turn 80 degrees from one triangle to the next, was
// never coarsened back to its spec), and two triangles are flipped only when they are this flat
// together (cosine of 30 degrees; at 10 the nose's slivers stayed): the shape of the wall is the
// surface's, not what the operations make of it.
constexpr double kMaxTurn = 0.5;
constexpr double kFlatForFlip = 0.866;
// A new wall node may lie this far (relative to the target size there) from its surface. On
// the old walls and on the CAD (geometry.hpp projects to convergence) nodes are on it to
// rounding; one whose projection onto the CAD failed stays on the old walls, within their
// chord error of the CAD.
constexpr double kOnSurface = 1e-2;
// A feature node is on a curve or a chord of it, far nearer than half the target size.
constexpr double kOffCurve = 0.5;
// Nodes this near one plane (relative to the extent of their patch part) are in it: a plane's
// mesh nodes lie on it to the mesher's rounding, or to a motion's sliding in it.
constexpr double kPlanar = 1e-9;
// Around a fold on a curved wall: the rings of triangles laid flat with it, and the steepest a
// triangle there may stand to the piece's plane (the cosine of 60 degrees).
constexpr int kFoldRings = 2;
constexpr double kSteepest = 0.5;

enum class Kind : std::uint8_t { Free, Curve, Fixed };  // Fixed: on a kept edge, or a corner

struct Segment {
  Point a, b;
};

// The surface being re-triangulated, with the old one to project onto.
class WallMesh {
 public:
  WallMesh(const HoleBoundary& boundary, std::span<const Point> points, std::span<const std::int32_t> remeshed_patch,
           const SizeAt& size, const Geometry* geometry, const WallOptions& options, std::span<const char> folded);

  // Triangulates afresh the chosen triangles of a patch with a folded one: the local operations
  // keep every orientation and cannot untangle a fold. A planar part is laid flat whole and its
  // nodes projected onto its plane from then on; on a curved part each fold with a few rings of
  // triangles around it is laid flat over its own plane, the rest kept, and its nodes go onto
  // the old wall triangles as elsewhere. Throws WallFailure where an outline crosses itself in
  // its plane or the wall is too curved around a fold to be a graph over one.
  void unfold();
  struct Outline {
    std::vector<std::array<std::int32_t, 2>> edges;  // as the triangles run along them
    V area{0, 0, 0};                                 // twice the vector area (Newell)
  };
  // The edges of the triangles no other one of them runs back along.
  Outline outline(const std::vector<std::size_t>& tris) const;
  // Replaces the triangles by the constrained Delaunay triangulation of their outline in the
  // plane normal to n (throws WallFailure, after `where`, if that fails).
  void lay_flat(const std::vector<std::size_t>& tris, const Outline& outline, const V& n, const std::string& where);
  void run();
  void check(WallReport& report) const;
  // The boundary with the new walls, and the coordinates of its nodes.
  HoleBoundary result(const HoleBoundary& boundary, std::span<const Point> points, std::vector<Point>& coords,
                      WallReport& report) const;

 private:
  struct Adjacency {
    std::vector<std::vector<std::int32_t>> node_tris;
    std::unordered_map<std::uint64_t, std::array<std::int32_t, 2>> edge_tris;  // -1: none
  };
  Adjacency adjacency() const;
  V normal(std::int32_t t) const;
  V normal_with(std::int32_t t, std::int32_t node, const Point& at) const;
  double min_angle_with(std::int32_t t, std::int32_t node, const Point& at) const;
  // The target, but near a kept rim coarser than it no finer than the rim's edges less
  // kRimGrading times the distance to them, up to kRimCoarsest times the target: a rim four
  // times the target (a source added where the walls were coarse) otherwise leaves slivers
  // along it (on the store's nose, triangles of a few degrees and tets of lambda past 100 on
  // them); the cap keeps the graded triangles within sigma. What is still coarse is marked
  // again next cycle, when the rim has moved out.
  double target(const Point& p) const;
  // Where a node near p goes: onto the plane of a patch unfolded in it; on the CAD if it covers
  // the patch (at every step, so that a fine wall follows the CAD where the old wall was a
  // coarse facet of it); else on the old wall triangles and feature polylines.
  Point on_surface(std::int32_t patch, const Point& p) const;
  Point on_curve(std::int32_t curve, const Point& p) const;
  bool on_cad(std::int32_t patch) const { return geometry_ && geometry_->covers(patch); }
  std::int32_t curve_of(std::int32_t a, std::int32_t b) const;
  // The nodes joined to u by a curve edge, in the order its triangles meet them.
  std::vector<std::int32_t> curve_neighbours(std::int32_t u, const Adjacency& adj) const;
  std::int32_t third(std::int32_t t, std::int32_t a, std::int32_t b) const;
  std::int32_t add_node(const Point& p, Kind kind);

  // The edges with two triangles (on curves only, if asked) whose length over the target at
  // their midpoint passes `keep`, as (ratio, edge), sorted by `first` then by edge.
  template <class Keep, class First>
  std::vector<std::pair<double, std::uint64_t>> edges_by_ratio(const Adjacency& adj, bool curves_only, Keep keep,
                                                               First first) const;
  bool split(bool curves_only);
  bool collapse(bool curves_only);
  bool flip();
  void smooth(bool curves_only);
  bool try_collapse(std::int32_t u, std::int32_t w, const Adjacency& adj);

  const SizeAt& size_;
  const Geometry* geometry_;
  WallOptions options_;
  std::vector<Point> pos_;
  std::vector<std::int32_t> origin_;  // the boundary node it was, or -1
  std::vector<Kind> kind_;
  std::vector<std::array<std::int32_t, 3>> tri_;
  std::vector<std::int32_t> patch_;
  std::vector<char> alive_;
  std::unordered_map<std::uint64_t, std::int32_t> curve_;   // feature edge -> its curve
  std::vector<std::array<std::int32_t, 2>> curve_patches_;  // the patches on either side
  std::vector<std::optional<std::array<int, 2>>> curve_faces_;  // a junction's two CAD faces
  std::vector<std::vector<Segment>> old_curves_;
  std::map<std::int32_t, std::unique_ptr<SurfaceDistance>> old_surfaces_;  // per patch
  std::vector<std::int32_t> replaced_;                                     // boundary triangles
  std::vector<std::pair<Point, double>> rim_;  // kept nodes, the mean length of their kept edges
  mutable std::int64_t cad_fallbacks_ = 0;     // projections onto the CAD that failed
  struct Plane {
    Point at;
    V normal;
  };
  std::map<std::int32_t, Plane> planes_;  // patches unfolded in their plane, projected onto it
  std::vector<char> folded_;              // per triangle as chosen: remesh-mark found it folded
};

// Only creases sharper than this are looked at as junctions of two solids: flatter, the solids
// are about tangent (no intersection line to go to), and the test, a few projections, would
// run on every edge of a smooth face.
constexpr double kJunctionAngle = 5;

// How fast the target may fall away from a coarser kept rim (size per distance), and how far
// above the target it may stay.
constexpr double kRimGrading = 1.2;
constexpr double kRimCoarsest = 1.5;

double WallMesh::target(const Point& p) const {
  const double spec = size_(p);
  double h = spec;
  for (const auto& [at, edge] : rim_) h = std::max(h, edge - kRimGrading * distance(p, at));
  return std::min(h, kRimCoarsest * spec);
}

WallMesh::WallMesh(const HoleBoundary& boundary, std::span<const Point> points,
                   std::span<const std::int32_t> remeshed_patch, const SizeAt& size, const Geometry* geometry,
                   const WallOptions& options, std::span<const char> folded)
    : size_(size), geometry_(geometry), options_(options) {
  std::unordered_map<std::int32_t, std::int32_t> local;
  auto node = [&](std::int32_t b) {
    const auto [it, added] = local.try_emplace(b, static_cast<std::int32_t>(pos_.size()));
    if (added) {
      pos_.push_back(points[static_cast<std::size_t>(b)]);
      origin_.push_back(b);
      kind_.push_back(Kind::Free);
    }
    return it->second;
  };
  std::map<std::int32_t, std::vector<std::array<Point, 3>>> by_patch;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
    if (remeshed_patch[t] <= 0) continue;
    if (boundary.across[t] >= 0) throw Error("an interface triangle of the hole was chosen for wall remeshing");
    const auto* v = &boundary.triangles[3 * t];
    tri_.push_back({node(v[0]), node(v[1]), node(v[2])});
    patch_.push_back(remeshed_patch[t]);
    alive_.push_back(1);
    replaced_.push_back(static_cast<std::int32_t>(t));
    folded_.push_back(!folded.empty() && folded[t]);
    by_patch[remeshed_patch[t]].push_back({points[v[0]], points[v[1]], points[v[2]]});
  }
  for (auto& [patch, triangles] : by_patch)
    old_surfaces_[patch] = std::make_unique<SurfaceDistance>(std::move(triangles));
  unfold();

  // Kept edges (one wall triangle here: the other side stays) fix their nodes; edges between
  // patches are features, and those along a CAD curve or where two CAD solids meet, or without
  // a CAD those at a sharp angle.
  const auto adj = adjacency();
  const double sharp = std::cos(options_.feature_angle * M_PI / 180);
  const double crease = std::cos(kJunctionAngle * M_PI / 180);
  std::vector<int> kept_edges(pos_.size(), 0), feature_edges(pos_.size(), 0);
  std::vector<double> kept_length(pos_.size(), 0.0);
  std::vector<std::uint64_t> features;
  std::unordered_map<std::uint64_t, std::array<int, 2>> junctions;
  // The CAD faces a node lies on (to a thousandth of its shortest edge), asked once per node
  // and patch, and only at creases.
  std::vector<double> shortest(pos_.size(), std::numeric_limits<double>::infinity());
  for (const auto& [k, tris] : adj.edge_tris) {
    const auto [a, b] = edge_ends(k);
    shortest[a] = std::min(shortest[a], distance(pos_[a], pos_[b]));
    shortest[b] = std::min(shortest[b], distance(pos_[a], pos_[b]));
  }
  std::map<std::pair<std::int32_t, std::int32_t>, std::vector<int>> faces_at;
  auto faces_of = [&](std::int32_t n, const std::array<std::int32_t, 2>& sides) {
    std::vector<int> out;
    for (auto patch : std::set<std::int32_t>(sides.begin(), sides.end())) {
      const auto [it, added] = faces_at.try_emplace({n, patch});
      if (added) it->second = geometry_->faces_at(patch, pos_[n], 1e-3 * shortest[n]);
      out.insert(out.end(), it->second.begin(), it->second.end());
    }
    return out;
  };
  for (const auto& [k, tris] : adj.edge_tris) {
    const auto [a, b] = edge_ends(k);
    if (tris[1] < 0) {
      ++kept_edges[a], ++kept_edges[b];
      kept_length[a] += distance(pos_[a], pos_[b]);
      kept_length[b] += distance(pos_[a], pos_[b]);
      continue;
    }
    const auto sides = std::array{patch_[tris[0]], patch_[tris[1]]};
    const bool cad = on_cad(sides[0]) && on_cad(sides[1]);
    const double angle = cosine(normal(tris[0]), normal(tris[1]));
    const bool same = sides[0] == sides[1];
    // Along a CAD curve: asked where it decides a feature, or whether to look for a junction.
    const bool along = cad && (same || angle < crease) && geometry_->along_curve(pos_[a], pos_[b]);
    bool feature = !same || (cad ? along : angle < sharp);
    if (cad && !along && angle < crease)
      if (const auto faces = geometry_->junction(faces_of(a, sides), faces_of(b, sides), pos_[a], pos_[b])) {
        junctions[k] = *faces;
        feature = true;
      }
    if (feature) {
      ++feature_edges[a], ++feature_edges[b];
      features.push_back(k);
    }
  }
  for (std::size_t n = 0; n < pos_.size(); ++n) {
    if (kept_edges[n] > 0) {
      kind_[n] = Kind::Fixed;
      rim_.emplace_back(pos_[n], kept_length[n] / kept_edges[n]);
    } else if (feature_edges[n] == 2) {
      kind_[n] = Kind::Curve;
    } else if (feature_edges[n] > 0) {
      kind_[n] = Kind::Fixed;  // where curves meet or end
    }
  }
  // A curve node where its curve turns sharply is a corner too.
  std::vector<std::vector<std::int32_t>> along(pos_.size());
  for (auto k : features) {
    const auto [a, b] = edge_ends(k);
    along[a].push_back(b);
    along[b].push_back(a);
  }
  for (std::size_t n = 0; n < pos_.size(); ++n)
    if (kind_[n] == Kind::Curve && cosine(sub(pos_[n], pos_[along[n][0]]), sub(pos_[along[n][1]], pos_[n])) < sharp)
      kind_[n] = Kind::Fixed;
  // Curves: features joined at their curve nodes.
  std::sort(features.begin(), features.end());
  UnionFind chains(features.size());
  std::vector<std::int32_t> first_at(pos_.size(), -1);
  for (std::size_t e = 0; e < features.size(); ++e) {
    const auto [a, b] = edge_ends(features[e]);
    for (auto n : {a, b}) {
      if (kind_[n] != Kind::Curve) continue;
      if (first_at[n] < 0)
        first_at[n] = static_cast<std::int32_t>(e);
      else
        chains.join(static_cast<std::size_t>(first_at[n]), e);
    }
  }
  std::vector<std::int32_t> curve_of_root(features.size(), -1);
  for (std::size_t e = 0; e < features.size(); ++e) {
    const auto root = chains.find(e);
    if (curve_of_root[root] < 0) {
      curve_of_root[root] = static_cast<std::int32_t>(old_curves_.size());
      const auto& tris = adj.edge_tris.at(features[e]);
      curve_patches_.push_back({patch_[tris[0]], patch_[tris[1]]});
      const auto junction = junctions.find(features[e]);
      curve_faces_.push_back(junction == junctions.end() ? std::nullopt : std::optional(junction->second));
      old_curves_.emplace_back();
    }
    const auto c = curve_of_root[root];
    curve_[features[e]] = c;
    const auto [a, b] = edge_ends(features[e]);
    old_curves_[static_cast<std::size_t>(c)].push_back({pos_[a], pos_[b]});
  }
}

WallMesh::Outline WallMesh::outline(const std::vector<std::size_t>& tris) const {
  std::set<std::pair<std::int32_t, std::int32_t>> directed;
  for (auto t : tris)
    for (int k = 0; k < 3; ++k) directed.insert({tri_[t][k], tri_[t][(k + 1) % 3]});
  Outline out;
  for (const auto& [a, b] : directed)
    if (!directed.count({b, a})) {
      out.edges.push_back({a, b});
      const V c = cross(pos_[a], pos_[b]);
      for (int k = 0; k < 3; ++k) out.area[k] += c[k];
    }
  return out;
}

void WallMesh::lay_flat(const std::vector<std::size_t>& tris, const Outline& outline, const V& n,
                        const std::string& where) {
  // In-plane coordinates (e1, e2, n right-handed): the outline turns counter-clockwise.
  const int least = std::abs(n[0]) <= std::abs(n[1]) && std::abs(n[0]) <= std::abs(n[2]) ? 0
                    : std::abs(n[1]) <= std::abs(n[2])                                   ? 1
                                                                                         : 2;
  V axis{0, 0, 0};
  axis[least] = 1;
  V e1 = cross(n, axis);
  const double length = norm(e1);
  for (auto& x : e1) x /= length;
  const V e2 = cross(n, e1);
  const Point at = pos_[outline.edges.front()[0]];
  std::map<std::int32_t, std::int32_t> local;
  std::vector<std::int32_t> node;
  std::vector<std::array<double, 2>> points;
  auto index = [&](std::int32_t v) {
    const auto [it, added] = local.try_emplace(v, static_cast<std::int32_t>(node.size()));
    if (added) {
      node.push_back(v);
      points.push_back({dot(sub(pos_[v], at), e1), dot(sub(pos_[v], at), e2)});
    }
    return it->second;
  };
  std::vector<std::array<std::int32_t, 2>> edges;
  for (const auto& [a, b] : outline.edges) edges.push_back({index(a), index(b)});
  std::vector<std::array<std::int32_t, 3>> fresh;
  try {
    fresh = triangulate_plane_region(points, edges);
  } catch (const Error& e) {
    throw WallFailure(where + e.what());
  }
  const std::int32_t patch = patch_[tris.front()];
  for (auto t : tris) alive_[t] = 0;
  for (const auto& t : fresh) {
    tri_.push_back({node[static_cast<std::size_t>(t[0])], node[static_cast<std::size_t>(t[1])],
                    node[static_cast<std::size_t>(t[2])]});
    patch_.push_back(patch);
    alive_.push_back(1);
    folded_.push_back(0);
  }
}

void WallMesh::unfold() {
  std::map<std::int32_t, std::vector<std::size_t>> by_patch;
  for (std::size_t t = 0; t < tri_.size(); ++t)
    if (alive_[t]) by_patch[patch_[t]].push_back(t);
  for (const auto& [patch, tris] : by_patch) {
    const auto folded = std::find_if(tris.begin(), tris.end(), [&](std::size_t t) { return folded_[t] != 0; });
    if (folded == tris.end()) continue;
    char text[200];
    const auto& f = tri_[*folded];
    std::snprintf(text, sizeof text, "a wall triangle of patch %d near (%.6g, %.6g, %.6g) is folded: ", patch,
                  (pos_[f[0]][0] + pos_[f[1]][0] + pos_[f[2]][0]) / 3,
                  (pos_[f[0]][1] + pos_[f[1]][1] + pos_[f[2]][1]) / 3,
                  (pos_[f[0]][2] + pos_[f[1]][2] + pos_[f[2]][2]) / 3);
    const std::string where = text;
    const auto whole = outline(tris);
    if (const double twice = norm(whole.area); twice > 0) {  // a closed part is no plane
      const V n{whole.area[0] / twice, whole.area[1] / twice, whole.area[2] / twice};
      const Point at = pos_[whole.edges.front()[0]];
      Point lo = at, hi = at;
      double off = 0;
      for (auto t : tris)
        for (auto v : tri_[t]) {
          off = std::max(off, std::abs(dot(sub(pos_[v], at), n)));
          for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], pos_[v][k]), hi[k] = std::max(hi[k], pos_[v][k]);
        }
      if (off <= kPlanar * distance(lo, hi)) {
        lay_flat(tris, whole, n, where);
        planes_[patch] = {at, n};
        continue;
      }
    }
    // A curved wall: each fold with kFoldRings rings of triangles around it is laid flat over
    // its own plane, where the wall is a graph over it; the rest of the part stays.
    std::vector<char> near(tri_.size(), 0);
    for (auto t : tris) near[t] = folded_[t];
    for (int ring = 0; ring < kFoldRings; ++ring) {
      std::unordered_set<std::int32_t> nodes;
      for (auto t : tris)
        if (near[t]) nodes.insert(tri_[t].begin(), tri_[t].end());
      for (auto t : tris)
        for (auto v : tri_[t])
          if (nodes.count(v)) near[t] = 1;
    }
    std::vector<std::size_t> pieces;
    for (auto t : tris)
      if (near[t]) pieces.push_back(t);
    UnionFind joined(pieces.size());
    std::map<std::uint64_t, std::size_t> first_at_edge;
    for (std::size_t i = 0; i < pieces.size(); ++i)
      for (int k = 0; k < 3; ++k) {
        const auto key = edge_key(tri_[pieces[i]][k], tri_[pieces[i]][(k + 1) % 3]);
        const auto [it, added] = first_at_edge.try_emplace(key, i);
        if (!added) joined.join(it->second, i);
      }
    std::map<std::size_t, std::vector<std::size_t>> by_piece;
    for (std::size_t i = 0; i < pieces.size(); ++i) by_piece[joined.find(i)].push_back(pieces[i]);
    for (const auto& [root, piece] : by_piece) {
      const auto around = outline(piece);
      const double piece_area = norm(around.area);
      if (!(piece_area > 0)) throw WallFailure(where + "its outline encloses no area");
      const V m{around.area[0] / piece_area, around.area[1] / piece_area, around.area[2] / piece_area};
      for (auto t : piece) {
        const V normal_t = normal(static_cast<std::int32_t>(t));
        if (!folded_[t] && dot(normal_t, m) < kSteepest * norm(normal_t))
          throw WallFailure(where + "its patch is too curved there to be laid flat");
      }
      lay_flat(piece, around, m, where);
    }
  }
}

WallMesh::Adjacency WallMesh::adjacency() const {
  Adjacency adj;
  adj.node_tris.resize(pos_.size());
  adj.edge_tris.reserve(3 * tri_.size() / 2 + 1);
  for (std::size_t t = 0; t < tri_.size(); ++t) {
    if (!alive_[t]) continue;
    for (int k = 0; k < 3; ++k) {
      adj.node_tris[tri_[t][k]].push_back(static_cast<std::int32_t>(t));
      auto [it, added] =
          adj.edge_tris.try_emplace(edge_key(tri_[t][k], tri_[t][(k + 1) % 3]), std::array<std::int32_t, 2>{-1, -1});
      auto& tris = it->second;
      if (tris[0] < 0)
        tris[0] = static_cast<std::int32_t>(t);
      else if (tris[1] < 0)
        tris[1] = static_cast<std::int32_t>(t);
      else
        throw Error("the walls to remesh are not a manifold surface (an edge of three wall triangles)");
    }
  }
  return adj;
}

V WallMesh::normal(std::int32_t t) const {
  const auto& v = tri_[static_cast<std::size_t>(t)];
  return cross(sub(pos_[v[1]], pos_[v[0]]), sub(pos_[v[2]], pos_[v[0]]));
}

V WallMesh::normal_with(std::int32_t t, std::int32_t node, const Point& at) const {
  const auto& v = tri_[static_cast<std::size_t>(t)];
  auto p = [&](int k) -> const Point& { return v[k] == node ? at : pos_[v[k]]; };
  return cross(sub(p(1), p(0)), sub(p(2), p(0)));
}

double WallMesh::min_angle_with(std::int32_t t, std::int32_t node, const Point& at) const {
  const auto& v = tri_[static_cast<std::size_t>(t)];
  auto p = [&](int k) -> const Point& { return v[k] == node ? at : pos_[v[k]]; };
  return triangle_min_angle(p(0), p(1), p(2));
}

Point WallMesh::on_surface(std::int32_t patch, const Point& p) const {
  if (const auto plane = planes_.find(patch); plane != planes_.end()) {
    const auto& [at, n] = plane->second;
    const double off = dot(sub(p, at), n);
    return {p[0] - off * n[0], p[1] - off * n[1], p[2] - off * n[2]};
  }
  if (on_cad(patch)) {
    if (const auto q = geometry_->on_surface(patch, p)) return *q;
    ++cad_fallbacks_;
  }
  return old_surfaces_.at(patch)->closest(p);
}

Point WallMesh::on_curve(std::int32_t curve, const Point& p) const {
  const auto& sides = curve_patches_[static_cast<std::size_t>(curve)];
  if (const auto& faces = curve_faces_[static_cast<std::size_t>(curve)]) {
    if (const auto q = geometry_->on_junction(*faces, p); q && distance(*q, p) <= kOffCurve * target(p)) return *q;
  } else if (on_cad(sides[0]) && on_cad(sides[1])) {
    // The nearest of the CAD curves between the two patches, unless it is another curve than
    // the one the node is on (a junction of two solids is no CAD curve of either).
    if (const auto q = geometry_->on_curve(sides[0], sides[1], p); q && distance(*q, p) <= kOffCurve * target(p))
      return *q;
    // A feature of the mesh that is no CAD curve (a crease of a curved face) stays on the face;
    // between two patches without a common CAD curve (separate solids), on the old polyline.
    if (sides[0] == sides[1]) return on_surface(sides[0], p);
  }
  Point best = p;
  double best_distance = std::numeric_limits<double>::infinity();
  for (const auto& s : old_curves_[static_cast<std::size_t>(curve)]) {
    const Point q = closest_on_segment(p, s.a, s.b);
    const double d = distance(p, q);
    if (d < best_distance) best_distance = d, best = q;
  }
  return best;
}

std::int32_t WallMesh::curve_of(std::int32_t a, std::int32_t b) const {
  const auto it = curve_.find(edge_key(a, b));
  return it == curve_.end() ? -1 : it->second;
}

std::vector<std::int32_t> WallMesh::curve_neighbours(std::int32_t u, const Adjacency& adj) const {
  std::vector<std::int32_t> ends;
  for (auto t : adj.node_tris[static_cast<std::size_t>(u)])
    for (auto m : tri_[static_cast<std::size_t>(t)])
      if (m != u && curve_of(u, m) >= 0 && std::find(ends.begin(), ends.end(), m) == ends.end()) ends.push_back(m);
  return ends;
}

std::int32_t WallMesh::third(std::int32_t t, std::int32_t a, std::int32_t b) const {
  for (auto n : tri_[static_cast<std::size_t>(t)])
    if (n != a && n != b) return n;
  return -1;
}

std::int32_t WallMesh::add_node(const Point& p, Kind kind) {
  pos_.push_back(p);
  origin_.push_back(-1);
  kind_.push_back(kind);
  return static_cast<std::int32_t>(pos_.size() - 1);
}

template <class Keep, class First>
std::vector<std::pair<double, std::uint64_t>> WallMesh::edges_by_ratio(const Adjacency& adj, bool curves_only,
                                                                       Keep keep, First first) const {
  std::vector<std::pair<double, std::uint64_t>> edges;
  for (const auto& [k, tris] : adj.edge_tris) {
    if (tris[1] < 0) continue;  // kept
    if (curves_only && !curve_.count(k)) continue;
    const auto [a, b] = edge_ends(k);
    const double ratio = distance(pos_[a], pos_[b]) / target(midpoint(pos_[a], pos_[b]));
    if (keep(ratio)) edges.emplace_back(ratio, k);
  }
  std::sort(edges.begin(), edges.end(), [&](const auto& x, const auto& y) {
    return x.first != y.first ? first(x.first, y.first) : x.second < y.second;
  });
  return edges;
}

bool WallMesh::split(bool curves_only) {
  const auto adj = adjacency();
  const auto longs = edges_by_ratio(
      adj, curves_only, [](double r) { return r > kLongEdge; }, std::greater<double>());
  std::vector<char> touched(tri_.size(), 0);
  bool changed = false;
  for (const auto& [ratio, edge] : longs) {
    const auto tris = adj.edge_tris.at(edge);
    if (touched[tris[0]] || touched[tris[1]]) continue;
    const auto [a, b] = edge_ends(edge);
    const auto curve = curve_of(a, b);
    const Point mid = midpoint(pos_[a], pos_[b]);
    const auto m = curve >= 0 ? add_node(on_curve(curve, mid), Kind::Curve)
                              : add_node(on_surface(patch_[tris[0]], mid), Kind::Free);
    for (auto t : tris) {
      auto v = tri_[t];
      while (!((v[0] == a && v[1] == b) || (v[0] == b && v[1] == a))) v = {v[1], v[2], v[0]};
      tri_[t] = {v[0], m, v[2]};
      tri_.push_back({m, v[1], v[2]});
      patch_.push_back(patch_[t]);
      alive_.push_back(1);
      touched[t] = 1;
    }
    if (curve >= 0) {
      curve_.erase(edge);
      curve_[edge_key(a, m)] = curve;
      curve_[edge_key(m, b)] = curve;
    }
    changed = true;
  }
  return changed;
}

bool WallMesh::try_collapse(std::int32_t u, std::int32_t w, const Adjacency& adj) {
  if (kind_[u] == Kind::Fixed) return false;
  const auto curve = curve_of(u, w);
  if (kind_[u] == Kind::Curve && curve < 0) return false;  // a curve node moves along its curve only
  const auto& around_u = adj.node_tris[u];
  const auto edge = adj.edge_tris.at(edge_key(u, w));
  // Link condition: u and w have exactly the edge's two opposite nodes as common neighbours.
  std::vector<std::int32_t> ring_u, ring_w;
  for (auto t : around_u)
    for (auto n : tri_[t])
      if (n != u) ring_u.push_back(n);
  for (auto t : adj.node_tris[w])
    for (auto n : tri_[t])
      if (n != w) ring_w.push_back(n);
  std::sort(ring_u.begin(), ring_u.end());
  ring_u.erase(std::unique(ring_u.begin(), ring_u.end()), ring_u.end());
  std::sort(ring_w.begin(), ring_w.end());
  ring_w.erase(std::unique(ring_w.begin(), ring_w.end()), ring_w.end());
  std::vector<std::int32_t> common;
  std::set_intersection(ring_u.begin(), ring_u.end(), ring_w.begin(), ring_w.end(), std::back_inserter(common));
  std::vector<std::int32_t> opposite = {third(edge[0], u, w), third(edge[1], u, w)};
  std::sort(opposite.begin(), opposite.end());
  if (common != opposite) return false;
  // No edge longer than a split would make, no triangle turned or squashed.
  for (auto n : ring_u)
    if (n != w && distance(pos_[w], pos_[n]) > kLongEdge * target(midpoint(pos_[w], pos_[n]))) return false;
  for (auto t : around_u) {
    if (t == edge[0] || t == edge[1]) continue;
    const V before = normal(t), after = normal_with(t, u, pos_[w]);
    if (cosine(before, after) < kMaxTurn) return false;
    if (min_angle_with(t, u, pos_[w]) <
        std::min(10.0, triangle_min_angle(pos_[tri_[t][0]], pos_[tri_[t][1]], pos_[tri_[t][2]])))
      return false;
  }
  // A curve node's other curve edge moves to w.
  std::int32_t further = -1;
  if (curve >= 0)
    for (auto n : ring_u)
      if (n != w && curve_of(u, n) == curve) further = n;
  for (auto t : around_u) {
    if (t == edge[0] || t == edge[1]) {
      alive_[t] = 0;
      continue;
    }
    for (auto& n : tri_[t])
      if (n == u) n = w;
  }
  for (auto n : ring_u) curve_.erase(edge_key(u, n));
  if (further >= 0) curve_[edge_key(w, further)] = curve;
  return true;
}

bool WallMesh::collapse(bool curves_only) {
  const auto adj = adjacency();
  const auto shorts = edges_by_ratio(
      adj, curves_only, [](double r) { return r < kShortEdge; }, std::less<double>());
  std::vector<char> touched(pos_.size(), 0);
  bool changed = false;
  for (const auto& [ratio, edge] : shorts) {
    const auto [a, b] = edge_ends(edge);
    if (touched[a] || touched[b]) continue;
    // Rings of both ends are stale after a collapse next to them: one per neighbourhood and pass.
    auto touch = [&](std::int32_t x) {
      for (auto t : adj.node_tris[x])
        for (auto n : tri_[t]) touched[n] = 1;
    };
    if (try_collapse(a, b, adj) || try_collapse(b, a, adj)) {
      touch(a);
      touch(b);
      changed = true;
    }
  }
  return changed;
}

bool WallMesh::flip() {
  const auto adj = adjacency();
  std::vector<char> touched(tri_.size(), 0);
  bool changed = false;
  std::vector<std::uint64_t> edges;
  edges.reserve(adj.edge_tris.size());
  for (const auto& [k, tris] : adj.edge_tris)
    if (tris[1] >= 0 && !curve_.count(k)) edges.push_back(k);
  std::sort(edges.begin(), edges.end());
  std::unordered_set<std::uint64_t> made;  // edges this pass's flips made: not in `adj`
  for (auto k : edges) {
    const auto tris = adj.edge_tris.at(k);
    if (touched[tris[0]] || touched[tris[1]]) continue;
    // t1 = (a, b, c), t2 = (b, a, d) once rotated: the flip makes (c, a, d) and (c, d, b).
    auto t1 = tri_[tris[0]], t2 = tri_[tris[1]];
    const auto [a0, b0] = edge_ends(k);
    while (!((t1[0] == a0 || t1[0] == b0) && (t1[1] == a0 || t1[1] == b0))) t1 = {t1[1], t1[2], t1[0]};
    const auto a = t1[0], b = t1[1], c = t1[2];
    for (int turn = 0; turn < 3 && !(t2[0] == b && t2[1] == a); ++turn) t2 = {t2[1], t2[2], t2[0]};
    if (!(t2[0] == b && t2[1] == a)) continue;  // not consistently oriented: leave it
    const auto d = t2[2];
    if (c == d || adj.edge_tris.count(edge_key(c, d)) || made.count(edge_key(c, d))) continue;
    const V n1 = normal(tris[0]), n2 = normal(tris[1]);
    if (cosine(n1, n2) < kFlatForFlip) continue;
    const double before =
        std::min(triangle_min_angle(pos_[a], pos_[b], pos_[c]), triangle_min_angle(pos_[b], pos_[a], pos_[d]));
    const double after =
        std::min(triangle_min_angle(pos_[c], pos_[a], pos_[d]), triangle_min_angle(pos_[c], pos_[d], pos_[b]));
    if (after <= before + 1e-9) continue;
    const V m1 = cross(sub(pos_[a], pos_[c]), sub(pos_[d], pos_[c])),
            m2 = cross(sub(pos_[d], pos_[c]), sub(pos_[b], pos_[c]));
    const V sum{n1[0] + n2[0], n1[1] + n2[1], n1[2] + n2[2]};
    if (cosine(m1, sum) < kMaxTurn || cosine(m2, sum) < kMaxTurn) continue;
    tri_[tris[0]] = {c, a, d};
    tri_[tris[1]] = {c, d, b};
    touched[tris[0]] = touched[tris[1]] = 1;
    made.insert(edge_key(c, d));
    changed = true;
  }
  return changed;
}

void WallMesh::smooth(bool curves_only) {
  const auto adj = adjacency();
  for (std::size_t n = 0; n < pos_.size(); ++n) {
    if (kind_[n] == Kind::Fixed || adj.node_tris[n].empty()) continue;
    if (curves_only && kind_[n] != Kind::Curve) continue;
    const auto u = static_cast<std::int32_t>(n);
    Point moved{};
    if (kind_[n] == Kind::Curve) {
      const auto ends = curve_neighbours(u, adj);
      if (ends.size() != 2) continue;
      moved = on_curve(curve_of(u, ends[0]), midpoint(pos_[ends[0]], pos_[ends[1]]));
    } else {
      // The centroid of the ring, in the tangent plane, put back on the old surface.
      V centroid{0, 0, 0}, along{0, 0, 0};
      int count = 0;
      for (auto t : adj.node_tris[n]) {
        const V nt = normal(t);
        for (int k = 0; k < 3; ++k) along[k] += nt[k];
        for (auto m : tri_[t])
          if (m != u) {
            for (int k = 0; k < 3; ++k) centroid[k] += pos_[m][k];
            ++count;
          }
      }
      const double length = norm(along);
      if (count == 0 || !(length > 0)) continue;
      V step{};
      for (int k = 0; k < 3; ++k) step[k] = centroid[k] / count - pos_[n][k];
      const double off = dot(step, along) / (length * length);
      for (int k = 0; k < 3; ++k) moved[k] = pos_[n][k] + step[k] - off * along[k];
      moved = on_surface(patch_[adj.node_tris[n][0]], moved);
    }
    // Taken if no triangle turns and the ring's worst angle gets no worse (or stays above 10
    // degrees): a thin triangle along a kept rim coarser than the target is mended by a move
    // that costs a good triangle some of its angle.
    bool fine = true;
    double worst_before = 180, worst_after = 180;
    for (auto t : adj.node_tris[n]) {
      if (cosine(normal(t), normal_with(t, u, moved)) < kMaxTurn) fine = false;
      worst_before = std::min(worst_before, triangle_min_angle(pos_[tri_[t][0]], pos_[tri_[t][1]], pos_[tri_[t][2]]));
      worst_after = std::min(worst_after, min_angle_with(t, u, moved));
    }
    if (fine && worst_after >= std::min(worst_before, 10.0)) pos_[n] = moved;
  }
}

void WallMesh::run() {
  for (int round = 0; round < options_.curve_rounds; ++round) {
    const bool split_any = split(true);
    const bool collapsed_any = collapse(true);
    smooth(true);
    if (!split_any && !collapsed_any) break;
  }
  for (int round = 0; round < options_.surface_rounds; ++round) {
    const bool split_any = split(false);
    const bool collapsed_any = collapse(false);
    const bool flipped_any = flip();
    smooth(false);
    if (!split_any && !collapsed_any && !flipped_any && round > 0) break;
  }
}

void WallMesh::check(WallReport& report) const {
  const auto adj = adjacency();
  for (std::size_t n = 0; n < pos_.size(); ++n) {
    if (adj.node_tris[n].empty() || kind_[n] == Kind::Fixed) continue;
    const std::int32_t patch = patch_[adj.node_tris[n].front()];
    const double h = size_(pos_[n]);
    const auto& old = *old_surfaces_.at(patch);
    const auto nearest = old.nearest(pos_[n], std::numeric_limits<double>::infinity());
    const double shift = nearest.distance;
    double off = shift;
    if (const auto plane = planes_.find(patch); plane != planes_.end())
      off = std::abs(dot(sub(pos_[n], plane->second.at), plane->second.normal));
    else if (on_cad(patch))
      if (const auto q = geometry_->on_surface(patch, pos_[n])) off = distance(pos_[n], *q);
    report.max_shift = std::max(report.max_shift, shift);
    report.max_distance = std::max(report.max_distance, off);
    if (!(off <= kOnSurface * h))
      throw WallFailure("a new wall node of patch " + std::to_string(patch) + " is " + std::to_string(off) +
                        " off its surface");
    // A facet is never farther from the surface it approximates than it is long: a CAD farther
    // from the walls than that is not where they are (a body that moved since the CAD was drawn).
    const auto& t = old.triangle(static_cast<std::size_t>(nearest.triangle));
    const double facet = std::max({distance(t[0], t[1]), distance(t[1], t[2]), distance(t[2], t[0])});
    if (shift > facet)
      throw WallFailure("the CAD's patch " + std::to_string(patch) + " is " + std::to_string(shift) +
                        " from the walls, farther than their triangles are long (did the body move?)");
  }
}

HoleBoundary WallMesh::result(const HoleBoundary& boundary, std::span<const Point> points, std::vector<Point>& coords,
                              WallReport& report) const {
  HoleBoundary out;
  std::vector<char> replaced(boundary.num_triangles(), 0);
  for (auto t : replaced_) replaced[t] = 1;
  // Old boundary nodes still used keep their mesh node; a node that moved, or is new, is a
  // wall point.
  std::vector<char> used(boundary.num_nodes(), 0);
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    if (!replaced[t])
      for (int k = 0; k < 3; ++k) used[boundary.triangles[3 * t + k]] = 1;
  std::vector<std::int32_t> as_old(pos_.size(), -1);
  for (std::size_t n = 0; n < pos_.size(); ++n)
    if (origin_[n] >= 0 && pos_[n] == points[origin_[n]]) as_old[n] = origin_[n];
  for (std::size_t t = 0; t < tri_.size(); ++t)
    if (alive_[t])
      for (auto n : tri_[t])
        if (as_old[n] >= 0) used[as_old[n]] = 1;
  std::vector<std::int32_t> index(boundary.num_nodes(), -1);
  for (std::size_t i = 0; i < boundary.nodes.size(); ++i)
    if (used[i]) {
      index[i] = static_cast<std::int32_t>(out.nodes.size());
      out.nodes.push_back(boundary.nodes[i]);
      coords.push_back(points[i]);
    }
  const auto first_wall_point = static_cast<std::int32_t>(out.nodes.size());
  std::vector<std::int32_t> new_index(pos_.size(), -1);
  auto index_of = [&](std::int32_t n) {
    if (as_old[n] >= 0) return index[as_old[n]];
    if (new_index[n] < 0) {
      new_index[n] = first_wall_point + static_cast<std::int32_t>(out.wall_points.size());
      out.wall_points.push_back(pos_[n]);
      coords.push_back(pos_[n]);
    }
    return new_index[n];
  };
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
    if (replaced[t]) continue;
    for (int k = 0; k < 3; ++k) out.triangles.push_back(index[boundary.triangles[3 * t + k]]);
    out.across.push_back(boundary.across[t]);
    out.new_wall_patch.push_back(0);
    out.new_wall_accepted_size.push_back(0);
  }
  std::int64_t conforming = 0, made = 0;
  report.min_size_ratio = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < tri_.size(); ++t) {
    if (!alive_[t]) continue;
    for (auto n : tri_[t]) out.triangles.push_back(index_of(n));
    out.across.push_back(-1);
    out.new_wall_patch.push_back(patch_[t]);
    const auto& v = tri_[t];
    // Against the spec, as remesh-mark judges it (not the rim's grading).
    const double ratio = triangle_size_ratio({pos_[v[0]], pos_[v[1]], pos_[v[2]]},
                                             {size_(pos_[v[0]]), size_(pos_[v[1]]), size_(pos_[v[2]])});
    conforming += !off_size(ratio, options_.sigma);
    // Accepted off size only where the remeshing's own target could not be met either (features,
    // curvature): where the rim's grading kept it coarse, the next cycle refines it further.
    const double graded = triangle_size_ratio({pos_[v[0]], pos_[v[1]], pos_[v[2]]},
                                              {target(pos_[v[0]]), target(pos_[v[1]]), target(pos_[v[2]])});
    const bool forced = off_size(ratio, options_.sigma) && off_size(graded, options_.sigma);
    out.new_wall_accepted_size.push_back(forced ? ratio : 0.0);
    report.min_size_ratio = std::min(report.min_size_ratio, ratio);
    report.max_size_ratio = std::max(report.max_size_ratio, ratio);
    ++made;
  }
  report.old_triangles = static_cast<std::int64_t>(replaced_.size());
  report.new_triangles = made;
  report.new_nodes = static_cast<std::int64_t>(out.wall_points.size());
  report.cad_fallbacks = cad_fallbacks_;
  report.unfolded_patches = static_cast<std::int64_t>(planes_.size());
  report.size_conformity = made > 0 ? static_cast<double>(conforming) / static_cast<double>(made) : 1.0;
  if (made == 0) report.min_size_ratio = 0;
  find_shells(out, coords);
  return out;
}

}  // namespace

HoleBoundary remesh_walls(const HoleBoundary& boundary, std::span<const Point> points,
                          std::span<const std::int32_t> remeshed_patch, const SizeAt& size, const Geometry* geometry,
                          const WallOptions& options, WallReport& report, std::span<const char> folded) {
  WallMesh walls(boundary, points, remeshed_patch, size, geometry, options, folded);
  walls.run();
  walls.check(report);
  std::vector<Point> coords;
  auto out = walls.result(boundary, points, coords, report);
  const auto crossing = surface_self_intersections(coords, out.triangles, 1);
  if (!crossing.empty()) throw WallFailure("the new walls intersect the rest of the hole's boundary");
  return out;
}

}  // namespace remesh
