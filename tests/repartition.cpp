#include <catch2/catch.hpp>

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <set>

#include "check.hpp"
#include "colour.hpp"
#include "mark.hpp"
#include "migrate.hpp"
#include "repartition.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

std::map<GlobalId, std::int64_t> region_map(const Mesh& mesh, const Comm& comm) {
  const auto region = region_ids(mesh);
  return test::by_global_id(mesh, comm, [&](std::size_t t) { return region[t]; });
}

Mesh coloured_cube(int n, const std::string& spec_text, const Comm& comm) {
  Mesh mesh = test::split_cube(n, comm);
  const auto spec = SizeSpec::parse(spec_text, "spec.json");
  MarkOptions options;
  options.grow_loops = 0;
  mark(mesh, comm, options, &spec);
  store_regions(mesh, colour_regions(mesh, marked_tets(mesh), comm).region);
  return mesh;
}

// Small off-size spots at 27 points spread through the cube: many small regions.
std::string many_spots() {
  std::string s = R"({"default": 0.13, "sources": [)";  // 0.13: the mean edge of cube_mesh(10)
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (int k = 0; k < 3; ++k)
        s += std::string(i + j + k ? ", " : "") + R"({"type": "point", "at": [)" + std::to_string(0.2 + 0.3 * i) + ", " +
             std::to_string(0.2 + 0.3 * j) + ", " + std::to_string(0.2 + 0.3 * k) +
             R"(], "size": 0.01, "inner": 0.12, "outer": 0.13})";
  return s + "]}";
}

// Every tet to the rank `rank_of` gives its centroid's x.
template <class RankOf>
void migrate_to_slabs(Mesh& mesh, const Comm& comm, RankOf&& rank_of) {
  std::vector<int> slab(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    double x = 0;
    for (auto n : mesh.tet(t)) x += mesh.coords[3 * n] / 4;
    slab[t] = std::clamp(rank_of(x), 0, comm.size() - 1);
  }
  migrate(mesh, slab, comm);
}

// The tets within `radius` of `centre` made one region in `region`, its id the smallest cell
// id in it (remesh-colour's); returns their local indices.
std::vector<LocalId> add_ball_region(const Mesh& mesh, const Point& centre, double radius, std::vector<GlobalId>& region,
                                     const Comm& comm) {
  const auto ball = test::tets_around(mesh, centre, 0, radius);
  GlobalId least = std::numeric_limits<GlobalId>::max();
  for (auto t : ball) least = std::min(least, mesh.tet_gid[t]);
  least = comm.min(least);
  for (auto t : ball) region[t] = least;
  return ball;
}

// A kept plan within the default tolerance that, applied, leaves every region of `region` on
// one rank and the mesh valid.
void check_kept_plan_applies(Mesh& mesh, const RepartitionPlan& plan, const std::vector<GlobalId>& region,
                             const Comm& comm) {
  CHECK(plan.method == "kept");
  CHECK(plan.tet_imbalance <= 1.05);
  CHECK(plan.node_imbalance <= 1.05);
  store_regions(mesh, region);
  migrate(mesh, plan.part, comm);
  CHECK_NOTHROW(verify_regions_local(mesh, region_ids(mesh), comm));
  CHECK(check_mesh(mesh, comm).valid());
}

}  // namespace

TEST_CASE("after repartitioning every region is on one rank and nothing else changed", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = coloured_cube(10, many_spots(), comm);
  const auto digest = content_digest(mesh, comm);
  const auto regions_before = region_map(mesh, comm);
  const auto plan = plan_repartition(mesh, region_ids(mesh), comm);
  migrate(mesh, plan.part, comm);
  CHECK_NOTHROW(verify_regions_local(mesh, region_ids(mesh), comm));
  CHECK(content_digest(mesh, comm) == digest);  // every array travelled with its cells
  CHECK(region_map(mesh, comm) == regions_before);
  CHECK(check_mesh(mesh, comm).valid());
  CHECK(plan.tet_imbalance < 1.1);
  CHECK(plan.node_imbalance < 1.15);
  if (comm.size() > 1) CHECK(plan.work_imbalance < 1.3);
  std::int64_t regions = 0;
  for (const auto& [tet, r] : regions_before) regions += r == tet;
  CHECK(regions >= 20);
}

TEST_CASE("a region split across every piece is gathered on one rank", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = coloured_cube(6, R"({"default": 0.3, "sources": [
      {"type": "box", "min": [0.3, -1, -1], "max": [0.7, 2, 2], "size": 0.01, "inner": 0.02, "outer": 0.03}]})", comm);
  const auto plan = plan_repartition(mesh, region_ids(mesh), comm);
  if (comm.size() > 1) CHECK(plan.oversized.size() == 1);  // one region: all the work on one rank
  migrate(mesh, plan.part, comm);
  CHECK_NOTHROW(verify_regions_local(mesh, region_ids(mesh), comm));
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("a split region is caught by the verification", "[Parallel][repartition]") {
  Comm comm;
  if (comm.size() == 1) return;
  Mesh mesh = coloured_cube(6, R"({"default": 0.3, "sources": [
      {"type": "box", "min": [0.3, -1, -1], "max": [0.7, 2, 2], "size": 0.01, "inner": 0.02, "outer": 0.03}]})", comm);
  // Deal the tets out by id: the slab is all over the ranks.
  std::vector<int> scatter(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) scatter[t] = static_cast<int>(mesh.tet_gid[t] % comm.size());
  migrate(mesh, scatter, comm);
  CHECK_THROWS_WITH(verify_regions_local(mesh, region_ids(mesh), comm), Catch::Contains("is split between ranks"));
}

TEST_CASE("a region id that remesh-colour did not give is refused", "[repartition]") {
  Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = coloured_cube(6, many_spots(), comm);
  auto region = region_ids(mesh);
  CHECK_NOTHROW(verify_regions_local(mesh, region, comm));
  GlobalId renamed = -1;
  for (auto& r : region)
    if (r >= 0 && (renamed < 0 || r == renamed)) renamed = r, r += 1;
  CHECK_THROWS_WITH(verify_regions_local(mesh, region, comm), Catch::Contains("is not a region remesh-colour made"));
}

TEST_CASE("planning for more parts than ranks", "[Parallel][repartition]") {
  Comm comm;
  const Mesh mesh = coloured_cube(10, many_spots(), comm);
  RepartitionOptions options;
  options.parts = 8;
  const auto plan = plan_repartition(mesh, region_ids(mesh), comm, options);
  REQUIRE(plan.tets.size() == 8);
  for (auto t : plan.tets) CHECK(t > 0);
  CHECK(plan.tet_imbalance < 1.15);
  CHECK(plan.work_imbalance < 1.6);
}

TEST_CASE("a mesh whose regions are each on one rank and whose ranks are balanced is planned in place", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = coloured_cube(10, many_spots(), comm);
  migrate(mesh, plan_repartition(mesh, region_ids(mesh), comm).part, comm);
  RepartitionOptions loose;  // the first plan's balance, whatever it reached, is good enough
  loose.tolerance = 2.0;
  const auto again = plan_repartition(mesh, region_ids(mesh), comm, loose);
  CHECK(again.method == "kept");
  CHECK(again.moving == 0);
}

TEST_CASE("an overloaded rank passes layers of unmarked tets to its neighbours, a region stays whole", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = test::split_cube(10, comm);
  // Slabs in x: rank 0 takes 60% of the cube, the others share the rest in order.
  migrate_to_slabs(mesh, comm, [&](double x) {
    return x < 0.6 || comm.size() == 1 ? 0 : 1 + static_cast<int>((x - 0.6) / 0.4 * (comm.size() - 1));
  });
  // One region across the first interface.
  std::vector<GlobalId> region(mesh.num_tets(), -1);
  std::int64_t region_tets = 0;
  for (auto t : add_ball_region(mesh, {0.6, 0.5, 0.5}, 0.15, region, comm)) region_tets += mesh.tet_ghost[t] == kOwned;
  region_tets = comm.sum(region_tets);

  std::int64_t surplus = 0;
  const auto before = comm.allgather(static_cast<std::int64_t>(mesh.num_owned_tets()));
  const std::int64_t total = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  for (auto tets : before) surplus += std::max<std::int64_t>(0, tets - total / comm.size());
  const auto plan = plan_repartition(mesh, region, comm);
  CHECK(plan.moving <= 2 * surplus + region_tets);
  if (comm.size() == 1) CHECK(plan.moving == 0);
  check_kept_plan_applies(mesh, plan, region, comm);
}

TEST_CASE("regions one rank holds, each about a fair share of the work, are spread by the kept plan", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = test::split_cube(10, comm);
  // Slabs in x, one per rank; two balls in rank 0's slab, as a split leaves the parts of a
  // region its keeper held.
  const double width = 1.0 / comm.size();
  migrate_to_slabs(mesh, comm, [&](double x) { return static_cast<int>(x / width); });
  std::vector<GlobalId> region(mesh.num_tets(), -1);
  for (const double y : {0.25, 0.75}) add_ball_region(mesh, {width / 2, y, 0.5}, 0.2, region, comm);
  const auto plan = plan_repartition(mesh, region, comm);
  std::vector<std::int64_t> busy(comm.size(), 0);
  for (int p = 0; p < comm.size(); ++p) busy[p] = plan.work[p] > 0;
  CHECK(std::accumulate(busy.begin(), busy.end(), std::int64_t{0}) == std::min(2, comm.size()));
  check_kept_plan_applies(mesh, plan, region, comm);
}

TEST_CASE("tets an overloaded rank passes on through a thin neighbour reach the rank beyond it", "[Parallel][repartition]") {
  Comm comm;
  Mesh mesh = test::split_cube(20, comm);
  // Slabs in x: rank 0 takes 70% of the cube, rank 1 a slab of 5% (too few tets of its own to
  // pass on what it receives), the last rank the rest.
  const std::vector<double> ends = comm.size() == 3 ? std::vector<double>{0.7, 0.75} : std::vector<double>{0.7};
  migrate_to_slabs(mesh, comm, [&](double x) { return static_cast<int>(std::upper_bound(ends.begin(), ends.end(), x) - ends.begin()); });
  const std::vector<GlobalId> no_region(mesh.num_tets(), -1);
  check_kept_plan_applies(mesh, plan_repartition(mesh, no_region, comm), no_region, comm);
}

namespace {

// Two balls 0.06 apart in a cube of 0.1 cells, both on rank 0: three node layers around each
// reach the other.
struct TwoBalls {
  Mesh mesh;
  std::vector<GlobalId> region;
};

TwoBalls two_balls_close_together(const Comm& comm) {
  TwoBalls out{test::split_cube(10, comm), {}};
  migrate_to_slabs(out.mesh, comm, [](double) { return 0; });
  out.region.assign(out.mesh.num_tets(), -1);
  for (const double x : {0.35, 0.65}) add_ball_region(out.mesh, {x, 0.5, 0.5}, 0.12, out.region, comm);
  return out;
}

}  // namespace

TEST_CASE("regions close together keep margins of their own, the same on any rank count, and spread",
          "[Parallel][repartition]") {
  Comm comm;
  Comm self(MPI_COMM_SELF);
  auto balls = two_balls_close_together(comm);
  const auto& mesh = balls.mesh;
  const auto joined = regions_with_margin(mesh, balls.region, 3, comm);
  const auto own = regions_with_own_margins(mesh, balls.region, 3, comm);
  std::set<GlobalId> joined_ids, own_ids;
  std::int64_t reached_differently = 0, off_its_region = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    if (own[t] >= 0) own_ids.insert(own[t]);
    if (joined[t] >= 0) joined_ids.insert(joined[t]);
    reached_differently += (own[t] >= 0) != (joined[t] >= 0);
    off_its_region += balls.region[t] >= 0 && own[t] != balls.region[t];
  }
  CHECK(comm.max(static_cast<std::int64_t>(joined_ids.size())) == 1);  // the margins touch: one planned region
  CHECK(comm.max(static_cast<std::int64_t>(own_ids.size())) == 2);
  CHECK(comm.sum(reached_differently) == 0);  // the same tets, shared out
  CHECK(comm.sum(off_its_region) == 0);
  const auto here = test::by_global_id(mesh, comm, [&](std::size_t t) { return own[t]; });
  if (comm.rank() == 0) {
    const auto alone = two_balls_close_together(self);
    const auto alone_own = regions_with_own_margins(alone.mesh, alone.region, 3, self);
    CHECK(test::by_global_id(alone.mesh, self, [&](std::size_t t) { return alone_own[t]; }) == here);
  }
  // Each on a rank of its own, where there are two.
  const auto plan = plan_repartition(mesh, own, comm);
  std::int64_t busy = 0;
  for (int p = 0; p < comm.size(); ++p) busy += plan.work[p] > 0;
  CHECK(busy == std::min(2, comm.size()));
}
