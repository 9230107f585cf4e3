#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <set>

#include "fill_gmsh.hpp"
#include "fill_repair.hpp"
#include "quality.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

using TetAt = std::array<Point, 4>;

// The fill's tets by their corners' coordinates (sorted), which renumbering does not change.
std::set<TetAt> tets_at(const FilledHole& filled, const std::vector<Point>& points) {
  const auto limit = static_cast<std::int32_t>(points.size());
  std::set<TetAt> tets;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    TetAt at;
    for (int k = 0; k < 4; ++k) {
      const auto n = filled.tets[4 * t + k];
      at[k] = n < limit ? points[n] : filled.new_points[n - limit];
    }
    std::sort(at.begin(), at.end());
    tets.insert(at);
  }
  return tets;
}

// How many of the tets `before` are still in `after`, bit for bit.
std::size_t still_there(const std::set<TetAt>& before, const std::set<TetAt>& after) {
  std::size_t kept = 0;
  for (const auto& t : before) kept += after.count(t);
  return kept;
}

// Whether every new node of the fill is a corner of one of its tets.
bool every_new_node_used(const FilledHole& filled, std::size_t boundary_nodes) {
  std::vector<bool> used(filled.new_points.size(), false);
  for (auto n : filled.tets)
    if (n >= static_cast<std::int32_t>(boundary_nodes)) used[static_cast<std::size_t>(n) - boundary_nodes] = true;
  return std::all_of(used.begin(), used.end(), [](bool u) { return u; });
}

// A Delaunay fill of a ball with one new node pushed towards the opposite face of one of its
// tets, until that tet is a sliver (every tet still positive).
FilledHole fill_with_a_sliver(const test::CutHole& c, const GmshFiller& filler, const SizeAt& size);

struct SliverCase {
  test::CutHole c = test::cut_hole(8, 0.0, 0.42, Comm());
  FillOptions options = [] {
    FillOptions o;
    o.algorithm = FillAlgorithm::Delaunay;
    return o;
  }();
  GmshFiller filler{options};
  SizeAt size = [](const Point&) { return 0.08; };
  FilledHole filled = fill_with_a_sliver(c, filler, size);
};

FilledHole fill_with_a_sliver(const test::CutHole& c, const GmshFiller& filler, const SizeAt& size) {
  auto filled = filler.fill(c.boundary, c.points, size);
  REQUIRE(!filled.new_points.empty());
  const auto limit = static_cast<std::int32_t>(c.points.size());
  auto point = [&](std::int32_t i) { return i < limit ? c.points[i] : filled.new_points[i - limit]; };
  auto all_positive = [&] {
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      const auto* v = &filled.tets[4 * t];
      if (orientation(point(v[0]), point(v[1]), point(v[2]), point(v[3])) <= 0) return false;
    }
    return true;
  };
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    const int k = static_cast<int>(std::max_element(v, v + 4) - v);
    if (v[k] < limit) continue;
    Point& moved = filled.new_points[static_cast<std::size_t>(v[k] - limit)];
    const Point start = moved;
    Point centroid{0, 0, 0};
    for (int i = 0; i < 3; ++i)
      for (int d = 0; d < 3; ++d) centroid[d] += point(v[kTetFaces[k][i]])[d] / 3;
    for (double towards : {0.8, 0.9, 0.95, 0.98}) {
      for (int d = 0; d < 3; ++d) moved[d] = start[d] + towards * (centroid[d] - start[d]);
      const Point a = point(v[0]), b = point(v[1]), cc = point(v[2]), e = point(v[3]);
      if (all_positive() && sliver(a, b, cc, e) > 20) {
        measure_fill(filled, c.boundary, c.points);
        return filled;
      }
    }
    moved = start;
  }
  FAIL("no new node could be moved to make a sliver");
  return filled;
}

}  // namespace

TEST_CASE("a fill's poor spot is filled again in place, the rest of the fill kept", "[fill_repair]") {
  const Comm comm;
  if (comm.size() > 1) return;
  SliverCase sliver;
  const auto& [c, options, filler, size, _] = sliver;
  auto& filled = sliver.filled;
  REQUIRE(filled.max_sliver > 20);
  const auto before = tets_at(filled, c.points);

  int calls = 0;
  const auto report = repair_poor_spots(filled, c.boundary, c.points, options,
                                        [&](const HoleBoundary& spot, std::span<const Point> at, int) {
                                          ++calls;
                                          CHECK(boundary_defect(spot, at).empty());
                                          return filler.fill(spot, at, size);
                                        });
  CHECK(report.spots >= 1);
  CHECK(report.mended >= 1);
  CHECK(calls == report.spots);
  CHECK(fill_defect(c.boundary, c.points, filled).empty());
  CHECK(within_limits(filled, options));
  // What the spot fills made (at most three node layers around the sliver) is all that
  // changed: most tets are still there, bit for bit.
  const auto kept = still_there(before, tets_at(filled, c.points));
  CHECK(kept > before.size() * 8 / 10);
  CHECK(kept < before.size());
  // No new node is left that no tet uses.
  CHECK(every_new_node_used(filled, c.points.size()));
}

TEST_CASE("a spot that cannot be filled leaves the fill exactly as it was", "[fill_repair]") {
  const Comm comm;
  if (comm.size() > 1) return;
  SliverCase sliver;
  auto& filled = sliver.filled;
  const auto tets = filled.tets;
  const auto new_points = filled.new_points;
  const auto report = repair_poor_spots(filled, sliver.c.boundary, sliver.c.points, sliver.options,
                                        [](const HoleBoundary&, std::span<const Point>, int) -> FilledHole {
                                          throw FillFailure("no fill here");
                                        });
  CHECK(report.spots >= 1);
  CHECK(report.mended == 0);
  CHECK(filled.tets == tets);
  CHECK(filled.new_points == new_points);
}

namespace {

// The fill without the tets around its new nodes `gone` (their stars): gaps in the fill. Returns
// the tets it took out.
std::vector<std::array<std::int32_t, 4>> cut_stars(FilledHole& filled, const std::vector<std::int32_t>& gone) {
  std::vector<std::int32_t> kept;
  std::vector<std::array<std::int32_t, 4>> cut;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    if (std::any_of(v, v + 4, [&](std::int32_t n) { return std::count(gone.begin(), gone.end(), n) > 0; }))
      cut.push_back({v[0], v[1], v[2], v[3]});
    else
      kept.insert(kept.end(), v, v + 4);
  }
  filled.tets = std::move(kept);
  return cut;
}

// New nodes of the fill none of whose tets touches the hole's boundary nor the other's tets.
std::vector<std::int32_t> inner_new_nodes(const FilledHole& filled, std::size_t boundary_nodes, std::size_t wanted) {
  const auto limit = static_cast<std::int32_t>(boundary_nodes);
  std::vector<char> blocked(boundary_nodes + filled.new_points.size(), 0);
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    if (std::any_of(v, v + 4, [&](std::int32_t n) { return n < limit; }))
      for (int k = 0; k < 4; ++k) blocked[v[k]] = 1;
  }
  std::vector<std::int32_t> picked;
  for (auto n = limit; n < static_cast<std::int32_t>(blocked.size()) && picked.size() < wanted; ++n) {
    if (blocked[n]) continue;
    picked.push_back(n);
    // Its star and the star's neighbours are off limits to the next one.
    std::vector<std::int32_t> near;
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      const auto* v = &filled.tets[4 * t];
      if (std::find(v, v + 4, n) != v + 4) near.insert(near.end(), v, v + 4);
    }
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      const auto* v = &filled.tets[4 * t];
      if (std::any_of(v, v + 4, [&](std::int32_t m) { return std::count(near.begin(), near.end(), m) > 0; }))
        for (int k = 0; k < 4; ++k) blocked[v[k]] = 1;
    }
  }
  return picked;
}

}  // namespace

TEST_CASE("gaps a mesher left in a fill are found and closed, the rest of the fill kept", "[fill_repair]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = test::cut_hole(8, 0.0, 0.42, comm);
  FillOptions options;
  const GmshFiller filler(options);
  const SizeAt size = [](const Point&) { return 0.07; };
  auto filled = filler.fill(c.boundary, c.points, size);
  REQUIRE(fill_defect(c.boundary, c.points, filled).empty());
  CHECK(gap_faces(c.boundary, filled).empty());
  CHECK(volume_mismatch(c.boundary, c.points, filled) <= kSameVolume);
  const auto gone = inner_new_nodes(filled, c.points.size(), 2);
  REQUIRE(gone.size() == 2);
  const auto limit = static_cast<std::int32_t>(c.points.size());
  auto point = [&](std::int32_t i) { return i < limit ? c.points[i] : filled.new_points[i - limit]; };
  const auto cut = cut_stars(filled, gone);
  const auto before = tets_at(filled, c.points);
  CHECK(fill_defect(c.boundary, c.points, filled) == "the fill's outer faces are not the hole's boundary triangles");
  CHECK(volume_mismatch(c.boundary, c.points, filled) > kSameVolume);

  // Each gap face is a face of one kept tet and of one cut tet, and faces into the gap: the
  // cut tet's fourth corner lies on its side of positive orientation (a kept tet's own faces,
  // as kTetFaces orders them, see their tet's fourth corner on the other side).
  const auto gaps = gap_faces(c.boundary, filled);
  CHECK(gaps.size() >= 8);
  for (const auto& g : gaps) {
    int cut_tets = 0;
    for (const auto& v : cut) {
      if (std::any_of(g.begin(), g.end(), [&](std::int32_t n) { return std::count(v.begin(), v.end(), n) == 0; }))
        continue;
      ++cut_tets;
      const auto inside =
          *std::find_if(v.begin(), v.end(), [&](std::int32_t n) { return std::count(g.begin(), g.end(), n) == 0; });
      CHECK(orientation(point(g[0]), point(g[1]), point(g[2]), point(inside)) > 0);
    }
    CHECK(cut_tets == 1);
  }

  std::vector<std::size_t> spot_sizes;
  const auto refill = [&](const HoleBoundary& spot, std::span<const Point> at, int round) {
    CHECK(round == 0);
    CHECK(boundary_defect(spot, at).empty());
    spot_sizes.push_back(spot.num_triangles());
    return filler.fill(spot, at, size);
  };
  const int closed = close_gaps(filled, c.boundary, c.points, refill);
  CHECK(closed >= 1);  // the two gaps' spots may touch, and be one
  CHECK(spot_sizes.size() == static_cast<std::size_t>(closed));
  CHECK(fill_defect(c.boundary, c.points, filled).empty());
  CHECK(gap_faces(c.boundary, filled).empty());
  CHECK(volume_mismatch(c.boundary, c.points, filled) <= kSameVolume);
  // Only the spots around the two gaps changed.
  const auto kept = still_there(before, tets_at(filled, c.points));
  CHECK(kept > before.size() * 7 / 10);
  CHECK(kept < before.size());
  CHECK(every_new_node_used(filled, c.points.size()));
}

TEST_CASE("a gap that cannot be filled stays, and fill_defect still names it", "[fill_repair]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = test::cut_hole(8, 0.0, 0.42, comm);
  const GmshFiller filler(FillOptions{});
  const SizeAt size = [](const Point&) { return 0.07; };
  auto filled = filler.fill(c.boundary, c.points, size);
  const auto gone = inner_new_nodes(filled, c.points.size(), 1);
  REQUIRE(gone.size() == 1);
  cut_stars(filled, gone);
  const auto tets = filled.tets;
  int calls = 0;
  const auto failing = [&](const HoleBoundary&, std::span<const Point>, int) -> FilledHole {
    ++calls;
    throw FillFailure("no fill here");
  };
  const int closed = close_gaps(filled, c.boundary, c.points, failing);
  CHECK(closed == 0);
  CHECK(calls >= 1);
  CHECK(filled.tets == tets);
  CHECK(!fill_defect(c.boundary, c.points, filled).empty());
}
