#include <catch2/catch.hpp>

#include <cmath>

#include "fill.hpp"
#include "fill_cgal.hpp"
#include "quality.hpp"
#include "sizing.hpp"
#include "support.hpp"

using namespace remesh;

using test::cut_hole;

TEST_CASE("verification catches a fill that is not exact", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut_hole(6, 0, 0.35, comm);
  const HoleFiller filler(FillOptions{});
  const auto good = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
  REQUIRE(fill_defect(c.boundary, c.points, good).empty());
  auto missing = good;
  missing.tets.resize(missing.tets.size() - 4);
  CHECK_FALSE(fill_defect(c.boundary, c.points, missing).empty());
  auto flipped = good;
  std::swap(flipped.tets[0], flipped.tets[1]);
  CHECK(fill_defect(c.boundary, c.points, flipped).find("not positive") != std::string::npos);
  auto moved = good;
  if (!moved.new_points.empty()) {
    moved.new_points[0][0] += 10;  // far outside: its tets turn over
    CHECK_FALSE(fill_defect(c.boundary, c.points, moved).empty());
  }
}

TEST_CASE("a valid fill past the quality limits comes back, its poor places named", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut_hole(6, 0, 0.35, comm);
  FillOptions options;
  options.max_sliver = 1.0001;
  const HoleFiller filler(options);
  const auto filled = filler.fill(c.boundary, c.points, [](const Point&) { return 0.1; });
  CHECK(fill_defect(c.boundary, c.points, filled).empty());
  CHECK_FALSE(within_limits(filled, options));
  CHECK(badness(filled, options) > 1);
  CHECK_FALSE(filled.poor_near.empty());
  for (auto n : filled.poor_near) CHECK(n < static_cast<std::int32_t>(c.points.size()));
  REQUIRE_FALSE(filled.poor_tets.empty());
  for (auto t : filled.poor_tets) {
    std::array<Point, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = filled.point(filled.tets[4 * t + k], c.points);
    CHECK(sliver(p[0], p[1], p[2], p[3]) > options.max_sliver);
  }
  // No wall in this hole: every tet counts off the walls.
  CHECK(filled.max_sliver_off_walls == filled.max_sliver);
  CHECK(within_limits(filled, FillOptions{}));
}

TEST_CASE("a part of a split region makes its share of the region's count and lets poor tets at the cut be", "[fill]") {
  FilledHole filled;
  filled.implied_tets = 1000;
  filled.tets.resize(4 * 1100);
  ReplacedQuality replaced;
  replaced.removed_tets = 700;
  replaced.count_scale = 1.05;
  CHECK(target_tets(filled, replaced) == Approx(1.05 * 700));
  replaced.removed_per_implied = 0.9;  // the region's: its parts differ from it by spacing alone
  replaced.removed_implied = 800;      // over the tets it removes, not over the fill's own
  CHECK(target_tets(filled, replaced) == Approx(1.05 * 0.9 * 800));
  CHECK(count_error(filled, replaced) == Approx(1100 / (1.05 * 720.0) - 1));

  // Two tets on one boundary triangle (0 1 2): a good one and a flat one, the one past the
  // limits (as finish_fill lists it). Poor only near the cut when a corner of the flat one, or
  // of a tet beside it, is on the cut.
  const std::vector<Point> boundary{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 0.8}, {5, 5, 0}};
  FilledHole two;
  two.tets = {0, 1, 2, 3, 1, 0, 2, 4};
  two.poor_tets = {1};
  CHECK_FALSE(poor_only_near(two, boundary, {}));
  CHECK_FALSE(poor_only_near(two, boundary, {false, false, false, false, false}));
  CHECK(poor_only_near(two, boundary, {false, false, false, false, true}));
  CHECK(poor_only_near(two, boundary, {false, false, false, true, false}));  // beside it
  two.tets.resize(4);  // the good tet alone: nothing past the limits
  two.poor_tets.clear();
  CHECK(poor_only_near(two, boundary, {}));
}

TEST_CASE("tets with all four corners on the walls are measured apart", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  // A hole of one flat tet whose four faces are walls: the only fill is that tet.
  FilledHole filled;
  filled.tets = {0, 1, 2, 3};
  const std::vector<Point> flat{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 0.01}};
  HoleBoundary one;
  one.nodes = {0, 1, 2, 3};
  one.triangles = {1, 2, 3, 0, 3, 2, 0, 1, 3, 0, 2, 1};
  one.shell = {0, 0, 0, 0};
  one.across = {-1, -1, -1, -1};
  measure_fill(filled, one, flat);
  CHECK(filled.max_sliver > 20);
  CHECK(filled.max_sliver_off_walls == 1);
  one.across[0] = 7;  // one face towards a tet that stays: its corners are still wall nodes
  measure_fill(filled, one, flat);
  CHECK(filled.max_sliver_off_walls == 1);
}

TEST_CASE("a fill whose worst tet its wall triangles force is not tried again", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  // A hole of one tet: its face 0 1 2 a wall triangle with a 170 degree angle, the other faces
  // towards tets that stay; the apex first where the best tet on that triangle has it (found by
  // a scan), then far above it.
  const Point a{0, 0, 0}, b{1, 0, 0}, c{0.5, 0.5 * std::tan(5 * M_PI / 180), 0};
  FillOptions options;
  auto badness_at = [&](const Point& apex) {
    return std::max(sliver(a, b, c, apex) / options.max_sliver, skewness(a, b, c, apex) / options.max_skewness);
  };
  Point best_apex{0.5, 0, 0.1};
  for (double x = 0; x <= 1; x += 0.01)
    for (double y = -0.5; y <= 0.5; y += 0.01)
      for (double z = 0.01; z <= 1; z += 0.01)
        if (badness_at({x, y, z}) < badness_at(best_apex)) best_apex = {x, y, z};
  HoleBoundary hole;
  hole.nodes = {0, 1, 2, 3};
  hole.triangles = {0, 2, 1, 0, 1, 3, 1, 2, 3, 2, 0, 3};  // normals out of the hole
  hole.shell = {0, 0, 0, 0};
  hole.across = {-1, 7, 8, 9};
  FilledHole filled;
  filled.tets = {0, 1, 2, 3};
  CHECK(badness_at(best_apex) > 1);
  CHECK(worst_forced_by_walls(filled, hole, std::vector<Point>{a, b, c, best_apex}, options));
  CHECK_FALSE(worst_forced_by_walls(filled, hole, std::vector<Point>{a, b, c, {0.5, 0, 2.0}}, options));
  // A second tet beyond face 1 2 3, past the limits too and free to change: no worse than the
  // forced one, the fill is taken; worse, it is not.
  const Point m{(b[0] + c[0] + best_apex[0]) / 3, (b[1] + c[1] + best_apex[1]) / 3, (b[2] + c[2] + best_apex[2]) / 3};
  const Point away{m[0] - a[0], m[1] - a[1], m[2] - a[2]};
  auto beyond = [&](double t) { return Point{m[0] + t * away[0], m[1] + t * away[1], m[2] + t * away[2]}; };
  auto second_badness = [&](double t) {
    return std::max(sliver(b, c, best_apex, beyond(t)) / options.max_sliver,
                    skewness(b, c, best_apex, beyond(t)) / options.max_skewness);
  };
  double t_milder = 0, t_worse = 0;
  for (double t = 0.001; t < 2; t *= 1.05) {
    const double badness = second_badness(t);
    if (badness > badness_at(best_apex) * 1.5) t_worse = t;
    if (badness > 1 && badness < badness_at(best_apex) && t_milder == 0) t_milder = t;
  }
  REQUIRE(t_worse > 0);
  REQUIRE(t_milder > 0);
  hole.triangles = {0, 2, 1, 0, 1, 3, 2, 0, 3, 1, 2, 4, 2, 3, 4, 3, 1, 4};
  hole.shell = {0, 0, 0, 0, 0, 0};
  hole.across = {-1, 7, 9, 10, 11, 12};
  hole.nodes = {0, 1, 2, 3, 4};
  filled.tets = {0, 1, 2, 3, 1, 2, 3, 4};
  CHECK(worst_forced_by_walls(filled, hole, std::vector<Point>{a, b, c, best_apex, beyond(t_milder)}, options));
  CHECK_FALSE(worst_forced_by_walls(filled, hole, std::vector<Point>{a, b, c, best_apex, beyond(t_worse)}, options));
  // The poor triangle no wall (a face towards a tet that stays): an enlargement can change it.
  hole.across[0] = 6;
  CHECK_FALSE(worst_forced_by_walls(filled, hole, std::vector<Point>{a, b, c, best_apex, beyond(t_milder)}, options));
}

TEST_CASE("a fill's sizes are judged by the marker's own size criterion", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const auto c = cut_hole(6, 0, 0.35, comm);
  const HoleFiller filler(FillOptions{});
  const SizeAt size = [](const Point&) { return 0.1; };
  const auto filled = filler.fill(c.boundary, c.points, size);
  const auto limit = static_cast<std::int32_t>(c.points.size());
  auto point = [&](std::int32_t i) { return i < limit ? c.points[i] : filled.new_points[i - limit]; };
  std::size_t conforming = 0, with_new_corner = 0;
  double ratios = 0;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    const double ratio = size_ratio({point(v[0]), point(v[1]), point(v[2]), point(v[3])}, {0.1, 0.1, 0.1, 0.1});
    conforming += !off_size(ratio, 1.9);
    if (v[0] < limit && v[1] < limit && v[2] < limit && v[3] < limit) continue;
    ++with_new_corner;
    ratios += ratio;
  }
  CHECK(filled.size_conformity == Approx(static_cast<double>(conforming) / static_cast<double>(filled.num_tets())));
  REQUIRE(with_new_corner > 0);  // Gmsh puts nodes inside a hole this size asked for a tenth of it
  CHECK(filled.sized_tets == static_cast<std::int64_t>(with_new_corner));
  CHECK(filled.size_ratio_mean == Approx(ratios / static_cast<double>(with_new_corner)));
  CHECK(filled.size_ratio_spread >= 0);
  // The tets the target implies: the hole's volume over the volume a tet has at that spacing.
  CHECK(filled.implied_tets == Approx(implied_tets(c.boundary.volume(), 0.1)).epsilon(1e-9));
  auto judged = filled;
  judge_by_target(judged, c.points, [](const Point&) { return 0.05; }, 1.9);
  CHECK(judged.implied_tets == Approx(8 * filled.implied_tets).epsilon(1e-9));
  if (filled.new_edges > 0) {
    CHECK(filled.edge_ratio_mean > 0.3);
    CHECK(filled.edge_ratio_mean < 3);
    CHECK(filled.edge_ratio_spread >= 0);
  }
}

TEST_CASE("the filler says which backend filled a hole and why", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  FillOptions options;
  options.filler = Filler::Cgal;
  // The choice is under test, not the quality: CGAL's fill of this jagged ball reaches lambda 9
  // (measured), which the default limits would send to Gmsh.
  options.max_sliver = options.max_skewness = 1e6;
  const HoleFiller filler(options);
  const SizeAt size = [](const Point&) { return 0.06; };
  const auto c = test::demo_hole({1.5, 0, -0.6}, 0, 0.25);  // free volume: see fill_cgal
  const auto ball = filler.fill(c.boundary, c.points, size);
  CHECK(fill_defect(c.boundary, c.points, ball).empty());
  CHECK(ball.filler == Filler::Cgal);
  CHECK(ball.why == "chosen");
  const auto grid = cut_hole(8, 0.0, 0.42, comm);  // co-spherical points: see fill_cgal
  const auto fallback = filler.fill(grid.boundary, grid.points, size);
  CHECK(fill_defect(grid.boundary, grid.points, fallback).empty());
  CHECK(fallback.filler == Filler::Gmsh);
  CHECK(fallback.why.rfind("cgal: ", 0) == 0);  // the fallback names CGAL's failure
  // Where an enlargement may follow, lost interface triangles are a failure naming their
  // corners, for the enlargement to take in the tets around them.
  try {
    filler.fill(grid.boundary, grid.points, size, {}, true);
    FAIL("lost interface triangles did not fail the fill");
  } catch (const FillFailure& e) {
    CHECK(std::string(e.what()).rfind("cgal: ", 0) == 0);
    CHECK_FALSE(e.near.empty());
  }
  // No tetrahedralisation of the Schönhardt prism lacks an inner point: CGAL cannot keep its
  // boundary, Gmsh can.
  const auto prism = test::schonhardt_prism();
  // Its triangles are walls (no tet behind them): no enlargement helps, Gmsh fills it anyway.
  const auto filled = filler.fill(prism.boundary, prism.points, [](const Point&) { return 0.5; }, {}, true);
  CHECK(filled.filler == Filler::Gmsh);
  CHECK(filled.why.find("flips do not recover") != std::string::npos);
  CHECK(fill_defect(prism.boundary, prism.points, filled).empty());
  CHECK_FALSE(filled.new_points.empty());
}

TEST_CASE("a hole neither of Gmsh's algorithms fills goes to CGAL, and the failure names all three", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  auto overlapping = cut_hole(8, 0.0, 0.42, comm);
  overlapping.points[0] = overlapping.points[1];  // overlapping facets, rejected by all three cleanly
  const HoleFiller filler(FillOptions{});
  try {
    filler.fill(overlapping.boundary, overlapping.points, [](const Point&) { return 0.1; }, {}, true);
    FAIL("an overlapping boundary was filled");
  } catch (const FillFailure& e) {
    const std::string what = e.what();
    CHECK(what.rfind("Gmsh: ", 0) == 0);
    CHECK_THAT(what, Catch::Contains("by Delaunay: ") && Catch::Contains("; cgal: "));
  }
}

namespace {
// The tets cut out of the cube as a fill of their own hole, the inner nodes new points moved
// by a fixed pattern (a fraction of the cube's spacing `h`) so that the tets' quality varies.
FilledHole cut_tets_as_fill(const test::CutHole& c, double r_out, double h) {
  FilledHole filled;
  std::vector<std::int32_t> index(c.mesh.num_nodes(), -1);
  for (std::size_t i = 0; i < c.boundary.nodes.size(); ++i)
    index[static_cast<std::size_t>(c.boundary.nodes[i])] = static_cast<std::int32_t>(i);
  std::size_t moved = 0;
  for (auto t : test::tets_around_centre(c.mesh, 0, r_out))
    for (auto n : c.mesh.tet(static_cast<std::size_t>(t))) {
      auto& i = index[static_cast<std::size_t>(n)];
      if (i < 0) {
        Point p = c.mesh.point(n);
        for (int k = 0; k < 3; ++k) p[k] += 0.2 * h * std::sin(1.7 * static_cast<double>(3 * moved + k));
        ++moved;
        filled.new_points.push_back(p);
        i = static_cast<std::int32_t>(c.points.size() + filled.new_points.size() - 1);
      }
      filled.tets.push_back(i);
    }
  return filled;
}
}  // namespace

TEST_CASE("a large fill is measured, verified and judged the same on any number of threads", "[fill]") {
  const Comm comm;
  if (comm.size() > 1) return;
  constexpr int n = 36;
  const auto c = cut_hole(n, 0, 0.35, comm);
  const auto filled = cut_tets_as_fill(c, 0.35, 1.0 / n);
  REQUIRE(filled.num_tets() > 2 * kBlock);  // blocks for three threads
  REQUIRE(fill_defect(c.boundary, c.points, filled, 1).empty());
  const SizeAt size = [](const Point& p) { return 0.02 + 0.02 * p[0]; };
  for (int threads : {2, 3}) {
    auto serial = filled, parallel = filled;
    measure_fill(serial, c.boundary, c.points, 1);
    measure_fill(parallel, c.boundary, c.points, threads);
    CHECK(parallel.min_dihedral == serial.min_dihedral);
    CHECK(parallel.max_sliver == serial.max_sliver);
    CHECK(parallel.max_skewness_off_walls == serial.max_skewness_off_walls);
    CHECK(parallel.mean_radius_ratio == serial.mean_radius_ratio);  // the same bits, not nearly
    CHECK(fill_defect(c.boundary, c.points, parallel, threads).empty());
    // The first bad tet is named, wherever its block ran.
    auto flipped = filled;
    const std::size_t late = filled.num_tets() - 5, later = filled.num_tets() - 2;
    std::swap(flipped.tets[4 * later], flipped.tets[4 * later + 1]);
    std::swap(flipped.tets[4 * late], flipped.tets[4 * late + 1]);
    CHECK(fill_defect(c.boundary, c.points, flipped, threads) == fill_defect(c.boundary, c.points, flipped, 1));
    CHECK(fill_defect(c.boundary, c.points, flipped, threads).find(std::to_string(late)) != std::string::npos);
    auto missing = filled;
    missing.tets.resize(missing.tets.size() - 4);
    CHECK(fill_defect(c.boundary, c.points, missing, threads) == fill_defect(c.boundary, c.points, missing, 1));
    CHECK(gap_faces(c.boundary, missing, threads) == gap_faces(c.boundary, missing, 1));
    CHECK_FALSE(gap_faces(c.boundary, missing, threads).empty());
  }
  // Sizes judged and poor places named alike, limits tight enough that the relaxation of poor
  // nodes runs and leaves some poor.
  auto measured = filled;
  measure_fill(measured, c.boundary, c.points, 1);
  FillOptions tight;
  tight.max_sliver = 1.6;
  tight.max_skewness = 1e6;
  FillOptions tight_parallel = tight;
  tight_parallel.threads = 3;
  auto judged = measured, judged_parallel = measured;
  finish_fill(judged, c.boundary, c.points, size, tight);
  finish_fill(judged_parallel, c.boundary, c.points, size, tight_parallel);
  REQUIRE(judged.new_points != filled.new_points);
  REQUIRE_FALSE(judged.poor_near.empty());
  CHECK(judged_parallel.new_points == judged.new_points);  // the relaxation moved the same nodes
  CHECK(judged_parallel.max_sliver == judged.max_sliver);
  CHECK(judged_parallel.poor_near == judged.poor_near);
  CHECK(judged_parallel.size_ratio_mean == judged.size_ratio_mean);
  CHECK(judged_parallel.inner_sized_tets == judged.inner_sized_tets);
  CHECK(judged_parallel.implied_tets == Approx(judged.implied_tets).epsilon(1e-12));
  CHECK(judged_parallel.size_conformity == judged.size_conformity);
  CHECK(judged_parallel.new_edges == judged.new_edges);
  CHECK(judged_parallel.edge_ratio_mean == judged.edge_ratio_mean);
}
