#include "fill_repair.hpp"

#include <algorithm>
#include <array>
#include <optional>
#include <tuple>

#include "adjacency.hpp"
#include "cores.hpp"
#include "quality.hpp"
#include "union_find.hpp"

namespace remesh {

namespace {

constexpr int kRounds = 3;
// Spots tried per round, the worst first: a fill poor in more places than this is poor as a
// whole, and the filler's other remedies (the other algorithm, enlargement) are for that.
constexpr std::size_t kMaxSpots = 64;

using Corners = std::array<std::int32_t, 3>;

Corners sorted_corners(Corners c) {
  std::sort(c.begin(), c.end());
  return c;
}

struct FaceUse {
  Corners key;  // sorted
  std::int32_t tet;
  int face;
  bool operator<(const FaceUse& o) const { return std::tie(key, tet) < std::tie(o.key, o.tet); }
};

// A group of face-connected spot tets, the faces that bound it, and its worst tet.
struct Spot {
  std::vector<std::int32_t> tets;
  std::vector<FaceUse> faces;
  double worst = 0;
};

// The tets within `layers` node layers of the seed nodes, grouped by faces into spots; a
// spot's faces are those no other spot tet shares, less the `excluded` ones (sorted).
std::vector<Spot> find_spots(const FilledHole& filled, std::size_t nodes, std::vector<std::int32_t> frontier,
                             int layers, const std::vector<double>& badness, const std::vector<Corners>& excluded) {
  const std::size_t count = filled.num_tets();
  const Csr node_tets = node_to_tets(filled.tets, nodes);
  std::vector<char> in_spot(count, 0), node_seen(nodes, 0);
  for (auto n : frontier) node_seen[static_cast<std::size_t>(n)] = 1;
  std::vector<std::int32_t> members;
  for (int layer = 0; layer < layers && !frontier.empty(); ++layer) {
    std::vector<std::int32_t> next;
    for (auto n : frontier)
      for (auto t : node_tets.row(static_cast<std::size_t>(n))) {
        if (in_spot[t]) continue;
        in_spot[t] = 1;
        members.push_back(t);
        for (int k = 0; k < 4; ++k)
          if (const auto m = filled.tets[4 * static_cast<std::size_t>(t) + k]; !node_seen[m])
            node_seen[m] = 1, next.push_back(m);
      }
    frontier = std::move(next);
  }
  std::vector<FaceUse> faces;
  faces.reserve(4 * members.size());
  for (auto t : members)
    for (int f = 0; f < 4; ++f) {
      const auto* v = &filled.tets[4 * static_cast<std::size_t>(t)];
      faces.push_back({sorted_corners({v[kTetFaces[f][0]], v[kTetFaces[f][1]], v[kTetFaces[f][2]]}), t, f});
    }
  std::sort(faces.begin(), faces.end());
  UnionFind connected(count);
  for (std::size_t i = 1; i < faces.size(); ++i)
    if (faces[i].key == faces[i - 1].key)
      connected.join(static_cast<std::size_t>(faces[i].tet), static_cast<std::size_t>(faces[i - 1].tet));
  std::vector<std::int32_t> spot_of(count, -1);
  std::vector<Spot> spots;
  for (auto t : members) {
    const auto root = connected.find(static_cast<std::size_t>(t));
    if (spot_of[root] < 0) spot_of[root] = static_cast<std::int32_t>(spots.size()), spots.emplace_back();
    Spot& spot = spots[static_cast<std::size_t>(spot_of[root])];
    spot.tets.push_back(t);
    spot.worst = std::max(spot.worst, badness.empty() ? 0.0 : badness[static_cast<std::size_t>(t)]);
  }
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const bool shared = (i > 0 && faces[i].key == faces[i - 1].key) ||
                        (i + 1 < faces.size() && faces[i].key == faces[i + 1].key);
    if (!shared && !std::binary_search(excluded.begin(), excluded.end(), faces[i].key))
      spots[static_cast<std::size_t>(spot_of[connected.find(static_cast<std::size_t>(faces[i].tet))])].faces.push_back(
          faces[i]);
  }
  std::stable_sort(spots.begin(), spots.end(), [](const Spot& a, const Spot& b) { return a.worst > b.worst; });
  if (spots.size() > kMaxSpots) spots.resize(kMaxSpots);
  return spots;
}

// The hole's wall triangles, sorted: a spot's boundary face that is one of them is a wall of the spot.
std::vector<Corners> wall_faces(const HoleBoundary& boundary) {
  std::vector<Corners> walls;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    if (boundary.across[t] < 0)
      walls.push_back(
          sorted_corners({boundary.triangles[3 * t], boundary.triangles[3 * t + 1], boundary.triangles[3 * t + 2]}));
  std::sort(walls.begin(), walls.end());
  return walls;
}

// A spot as a hole of its own: its boundary, in its own node numbering (`nodes` are the fill's
// nodes), and its points; nullopt where it cannot be filled as it is (pinched where layers touch).
struct SpotHole {
  HoleBoundary boundary;
  std::vector<Point> points;
};
template <class PointOf>
std::optional<SpotHole> spot_hole(const Spot& spot, const FilledHole& filled, const std::vector<Corners>& walls,
                                  const PointOf& point) {
  SpotHole hole;
  HoleBoundary& sub = hole.boundary;
  for (const auto& f : spot.faces) {
    const auto* v = &filled.tets[4 * static_cast<std::size_t>(f.tet)];
    for (int k = 0; k < 3; ++k) sub.triangles.push_back(v[kTetFaces[f.face][k]]);
    // Only whether it is a wall matters to the spot's fill (its off-wall figures).
    sub.across.push_back(std::binary_search(walls.begin(), walls.end(), f.key) ? -1 : 0);
  }
  sub.nodes.assign(sub.triangles.begin(), sub.triangles.end());
  std::sort(sub.nodes.begin(), sub.nodes.end());
  sub.nodes.erase(std::unique(sub.nodes.begin(), sub.nodes.end()), sub.nodes.end());
  for (auto& n : sub.triangles)
    n = static_cast<std::int32_t>(std::lower_bound(sub.nodes.begin(), sub.nodes.end(), n) - sub.nodes.begin());
  hole.points.reserve(sub.nodes.size());
  for (auto n : sub.nodes) hole.points.push_back(point(static_cast<std::int32_t>(n)));
  find_shells(sub, hole.points);
  if (!boundary_defect(sub, hole.points).empty()) return std::nullopt;
  return hole;
}

// New tets for the fill: spots' tets to remove and what replaces them, their new nodes numbered
// from `first_added` on.
struct Replacement {
  std::vector<char> removed;
  std::vector<std::int32_t> added;
  std::vector<Point> added_points;
  std::int32_t first_added;
  Replacement(const FilledHole& filled, std::size_t boundary_nodes)
      : removed(filled.num_tets(), 0),
        first_added(static_cast<std::int32_t>(boundary_nodes + filled.new_points.size())) {}
  void put(const Spot& spot, const SpotHole& hole, const FilledHole& spot_fill) {
    for (auto t : spot.tets) removed[static_cast<std::size_t>(t)] = 1;
    const auto own = static_cast<std::int32_t>(hole.boundary.nodes.size());
    const auto base = first_added + static_cast<std::int32_t>(added_points.size());
    for (auto n : spot_fill.tets)
      added.push_back(n < own ? static_cast<std::int32_t>(hole.boundary.nodes[n]) : base + n - own);
    added_points.insert(added_points.end(), spot_fill.new_points.begin(), spot_fill.new_points.end());
  }
  // Replaces the removed tets in `filled`; new nodes inside a spot are no corner of anything now: they go.
  void apply(FilledHole& filled, std::int32_t limit) && {
    std::vector<std::int32_t> tets;
    tets.reserve(filled.tets.size() + added.size());
    for (std::size_t t = 0; t < filled.num_tets(); ++t)
      if (!removed[t]) tets.insert(tets.end(), filled.tets.begin() + 4 * t, filled.tets.begin() + 4 * t + 4);
    tets.insert(tets.end(), added.begin(), added.end());
    std::vector<Point> all_new = std::move(filled.new_points);
    all_new.insert(all_new.end(), added_points.begin(), added_points.end());
    std::vector<std::int32_t> renumber(all_new.size(), -1);
    for (auto n : tets)
      if (n >= limit) renumber[static_cast<std::size_t>(n - limit)] = 0;
    filled.new_points.clear();
    for (std::size_t i = 0; i < all_new.size(); ++i)
      if (renumber[i] == 0) {
        renumber[i] = limit + static_cast<std::int32_t>(filled.new_points.size());
        filled.new_points.push_back(all_new[i]);
      }
    for (auto& n : tets)
      if (n >= limit) n = renumber[static_cast<std::size_t>(n - limit)];
    filled.tets = std::move(tets);
  }
};

}  // namespace

SpotRepairReport repair_poor_spots(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                                   const FillOptions& options, const SpotFiller& fill_spot) {
  SpotRepairReport report;
  const auto limit = static_cast<std::int32_t>(points.size());
  const auto walls = wall_faces(boundary);
  bool changed = false;
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  auto tet_badness_of = [&](std::size_t t) {
    const auto* v = &filled.tets[4 * t];
    const Point &a = point(v[0]), &b = point(v[1]), &c = point(v[2]), &d = point(v[3]);
    return std::max(sliver(a, b, c, d) / options.max_sliver, skewness(a, b, c, d) / options.max_skewness);
  };
  // Each tet's badness, carried from round to round for the tets no spot replaced (the rounds
  // change a few hundred of a large fill's millions).
  std::vector<double> tet_badness(filled.num_tets());
  parallel_for(options.threads, filled.num_tets(), [&](std::size_t begin, std::size_t end, std::size_t) {
    for (std::size_t t = begin; t < end; ++t) tet_badness[t] = tet_badness_of(t);
  });
  for (int round = 0; round < kRounds; ++round) {
    const std::size_t nodes = points.size() + filled.new_points.size();
    std::vector<char> seen(nodes, 0);
    std::vector<std::int32_t> poor_corners;
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      if (!(tet_badness[t] > 1)) continue;
      const auto* v = &filled.tets[4 * t];
      for (int k = 0; k < 4; ++k)
        if (!seen[v[k]]) seen[v[k]] = 1, poor_corners.push_back(v[k]);
    }
    if (poor_corners.empty()) break;
    const auto spots = find_spots(filled, nodes, std::move(poor_corners), round + 1, tet_badness, {});
    Replacement replacement(filled, points.size());
    for (const auto& spot : spots) {
      const auto hole = spot_hole(spot, filled, walls, point);
      if (!hole) continue;
      ++report.spots;
      FilledHole mended;
      try {
        mended = fill_spot(hole->boundary, hole->points, round);
      } catch (const FillFailure&) {
        continue;
      }
      if (!(badness(mended, options) < spot.worst)) continue;
      ++report.mended;
      replacement.put(spot, *hole, mended);
    }
    if (replacement.added.empty()) break;
    changed = true;
    std::vector<double> kept_badness;
    kept_badness.reserve(tet_badness.size());
    for (std::size_t t = 0; t < tet_badness.size(); ++t)
      if (!replacement.removed[t]) kept_badness.push_back(tet_badness[t]);
    std::move(replacement).apply(filled, limit);
    tet_badness = std::move(kept_badness);
    for (std::size_t t = tet_badness.size(); t < filled.num_tets(); ++t) tet_badness.push_back(tet_badness_of(t));
  }
  if (changed) measure_fill(filled, boundary, points, options.threads);
  return report;
}

int close_gaps(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
               const SpotFiller& fill_spot, int threads) {
  const auto limit = static_cast<std::int32_t>(points.size());
  const auto walls = wall_faces(boundary);
  int closed = 0;
  for (int layers = 1; layers <= kRounds; ++layers) {
    const auto gaps = gap_faces(boundary, filled, threads);
    if (gaps.empty()) break;
    auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
    std::vector<Corners> gap_keys;
    std::vector<std::int32_t> corners;
    for (const auto& g : gaps) {
      gap_keys.push_back(sorted_corners(g));
      corners.insert(corners.end(), g.begin(), g.end());
    }
    std::sort(gap_keys.begin(), gap_keys.end());
    std::sort(corners.begin(), corners.end());
    corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
    const auto spots =
        find_spots(filled, points.size() + filled.new_points.size(), std::move(corners), layers, {}, gap_keys);
    Replacement replacement(filled, points.size());
    for (const auto& spot : spots) {
      const auto hole = spot_hole(spot, filled, walls, point);
      if (!hole) continue;  // tried again with a layer more
      try {
        replacement.put(spot, *hole, fill_spot(hole->boundary, hole->points, 0));
        ++closed;
      } catch (const FillFailure&) {
      }
    }
    if (!replacement.added.empty()) std::move(replacement).apply(filled, limit);
  }
  if (closed > 0) measure_fill(filled, boundary, points, threads);
  return closed;
}

}  // namespace remesh
