#include "fill_repair.hpp"

#include <algorithm>
#include <array>
#include <tuple>

#include "adjacency.hpp"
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

// The spots of one round: the tets within `layers` node layers of a poor tet, grouped by faces.
std::vector<Spot> find_spots(const FilledHole& filled, std::size_t nodes, const std::vector<double>& badness,
                             int layers) {
  const std::size_t count = filled.num_tets();
  const Csr node_tets = node_to_tets(filled.tets, nodes);
  std::vector<char> in_spot(count, 0), node_seen(nodes, 0);
  std::vector<std::int32_t> frontier;
  for (std::size_t t = 0; t < count; ++t)
    if (badness[t] > 1)
      for (int k = 0; k < 4; ++k)
        if (const auto n = filled.tets[4 * t + k]; !node_seen[n]) node_seen[n] = 1, frontier.push_back(n);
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
    spot.worst = std::max(spot.worst, badness[static_cast<std::size_t>(t)]);
  }
  for (std::size_t i = 0; i < faces.size(); ++i) {
    const bool shared = (i > 0 && faces[i].key == faces[i - 1].key) ||
                        (i + 1 < faces.size() && faces[i].key == faces[i + 1].key);
    if (!shared)
      spots[static_cast<std::size_t>(spot_of[connected.find(static_cast<std::size_t>(faces[i].tet))])].faces.push_back(
          faces[i]);
  }
  std::stable_sort(spots.begin(), spots.end(), [](const Spot& a, const Spot& b) { return a.worst > b.worst; });
  if (spots.size() > kMaxSpots) spots.resize(kMaxSpots);
  return spots;
}

}  // namespace

SpotRepairReport repair_poor_spots(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                                   const FillOptions& options, const SpotFiller& fill_spot) {
  SpotRepairReport report;
  const auto limit = static_cast<std::int32_t>(points.size());
  // The hole's wall triangles: a spot's boundary face that is one of them is a wall of the spot.
  std::vector<Corners> walls;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    if (boundary.across[t] < 0)
      walls.push_back(sorted_corners({boundary.triangles[3 * t], boundary.triangles[3 * t + 1], boundary.triangles[3 * t + 2]}));
  std::sort(walls.begin(), walls.end());
  bool changed = false;
  for (int round = 0; round < kRounds; ++round) {
    auto point = [&](std::int32_t i) -> const Point& { return i < limit ? points[i] : filled.new_points[i - limit]; };
    std::vector<double> tet_badness(filled.num_tets());
    bool any_poor = false;
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      const auto* v = &filled.tets[4 * t];
      const Point &a = point(v[0]), &b = point(v[1]), &c = point(v[2]), &d = point(v[3]);
      tet_badness[t] = std::max(sliver(a, b, c, d) / options.max_sliver, skewness(a, b, c, d) / options.max_skewness);
      any_poor = any_poor || tet_badness[t] > 1;
    }
    if (!any_poor) break;
    const auto spots = find_spots(filled, points.size() + filled.new_points.size(), tet_badness, round + 1);
    std::vector<char> removed(filled.num_tets(), 0);
    std::vector<std::int32_t> added;
    std::vector<Point> added_points;
    const auto first_added = static_cast<std::int32_t>(points.size() + filled.new_points.size());
    for (const auto& spot : spots) {
      HoleBoundary sub;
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
      std::vector<Point> sub_points;
      sub_points.reserve(sub.nodes.size());
      for (auto n : sub.nodes) sub_points.push_back(point(static_cast<std::int32_t>(n)));
      find_shells(sub, sub_points);
      if (!boundary_defect(sub, sub_points).empty()) continue;  // pinched where layers touch
      ++report.spots;
      FilledHole mended;
      try {
        mended = fill_spot(sub, sub_points, round);
      } catch (const FillFailure&) {
        continue;
      }
      if (!(badness(mended, options) < spot.worst)) continue;
      ++report.mended;
      for (auto t : spot.tets) removed[static_cast<std::size_t>(t)] = 1;
      const auto own = static_cast<std::int32_t>(sub.nodes.size());
      const auto base = first_added + static_cast<std::int32_t>(added_points.size());
      for (auto n : mended.tets) added.push_back(n < own ? static_cast<std::int32_t>(sub.nodes[n]) : base + n - own);
      added_points.insert(added_points.end(), mended.new_points.begin(), mended.new_points.end());
    }
    if (added.empty()) break;
    changed = true;
    std::vector<std::int32_t> tets;
    tets.reserve(filled.tets.size() + added.size());
    for (std::size_t t = 0; t < filled.num_tets(); ++t)
      if (!removed[t]) tets.insert(tets.end(), filled.tets.begin() + 4 * t, filled.tets.begin() + 4 * t + 4);
    tets.insert(tets.end(), added.begin(), added.end());
    // New nodes inside a mended spot are no corner of anything now: they go.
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
  if (changed) measure_fill(filled, boundary, points);
  return report;
}

}  // namespace remesh
