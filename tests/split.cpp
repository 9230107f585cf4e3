#include <catch2/catch.hpp>

#include <algorithm>
#include <nlohmann/json.hpp>

#include "adjacency.hpp"
#include "check.hpp"
#include "colour.hpp"
#include "fill.hpp"
#include "mark.hpp"
#include "split.hpp"
#include "stages.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

// The cube mesh with one region: the tets within 0.45 of the centre of its z- side, so the
// region lies on a wall. The tets within 0.08 of that centre are marked for quality too: with
// the three node layers around them that are never cut apart, about a fifth of the region.
Mesh cube_with_one_region(const Comm& comm) {
  Mesh mesh = test::split_cube(16, comm);
  std::vector<std::uint8_t> marks(mesh.num_tets(), 0);
  for (auto t : test::tets_around(mesh, {0.5, 0.5, 0.0}, 0.0, 0.45)) marks[t] = kMarkSize;
  for (auto t : test::tets_around(mesh, {0.5, 0.5, 0.0}, 0.0, 0.08)) marks[t] |= kMarkQuality;
  mesh.tet_fields.assign(kRemeshMark, 3, 1, marks);
  mesh.tri_fields.assign(kRemeshMark, 3, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  assign_mesh_size(mesh, comm, nullptr);
  colour_stage(mesh, comm);
  return mesh;
}

// Every owned boundary triangle as its three corners' coordinates, sorted, on rank 0.
std::vector<std::vector<double>> walls_on_rank0(const Mesh& mesh, const Comm& comm) {
  std::vector<std::vector<double>> send(comm.size());
  for (std::size_t t = 0; t < mesh.num_tris(); ++t) {
    if (mesh.tri_ghost[t] != kOwned) continue;
    std::vector<std::array<double, 3>> corners;
    for (auto n : mesh.tri(t)) corners.push_back(mesh.point(n));
    std::sort(corners.begin(), corners.end());
    for (const auto& c : corners) send[0].insert(send[0].end(), c.begin(), c.end());
  }
  const auto all = comm.exchange(send).data;
  std::vector<std::vector<double>> out;
  for (std::size_t k = 0; k + 9 <= all.size(); k += 9) out.emplace_back(all.begin() + k, all.begin() + k + 9);
  std::sort(out.begin(), out.end());
  return out;
}

RemeshOptions delaunay_fill() {
  RemeshOptions options;
  options.fill.algorithm = FillAlgorithm::Delaunay;  // HXT differs from run to run
  return options;
}

}  // namespace

TEST_CASE("a region over the threshold is cut into one part per rank, filled in parts, and the cut remeshed again",
          "[Parallel][split]") {
  Comm comm;
  Mesh mesh = cube_with_one_region(comm);
  const auto walls = walls_on_rank0(mesh, comm);
  RepartitionStageOptions options;
  options.margin = 1;
  options.split.split_above = 1.2;
  options.split.min_tets = 0;  // the region is far smaller than what is worth splitting
  auto report = repartition_stage(mesh, comm, options);
  const auto stats = nlohmann::json::parse(report.stats.dump());
  const auto& splits = stats["split_regions"];
  if (comm.size() == 1) {
    CHECK(splits.empty());  // one rank: there is no one to share with
    CHECK_FALSE(mesh.node_fields.find(kRegionCut));
    return;
  }
  REQUIRE(splits.size() == 1);
  CHECK(splits[0]["parts"].get<int>() == comm.size());
  CHECK(stats["cut_faces"].get<std::int64_t>() > 0);
  // The marked tets are spread over the ranks: work within 30% of the mean.
  CHECK(stats["work_imbalance"].get<double>() <= 1.3);

  // No cut runs next to a tet marked for quality: its face neighbours share its region.
  Topology topology(mesh, comm);
  const auto& neighbour = topology.face_neighbours();
  const auto region = region_ids(mesh);
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  std::int64_t cut_next_to_poor = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (region[t] < 0 || !(static_cast<int>(marks->value(t)) & kMarkQuality)) continue;
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour[4 * t + f];
      cut_next_to_poor += n >= 0 && region[n] >= 0 && region[n] != region[t];
    }
  }
  CHECK(comm.sum(cut_next_to_poor) == 0);

  const RemeshOptions fill = delaunay_fill();
  HoleFiller filler(fill.fill);
  fill_stage(mesh, comm, fill, nullptr, filler);
  merge_stage(mesh, comm);  // throws if the parts do not meet
  CHECK(walls_on_rank0(mesh, comm) == walls);

  // The second pass takes the tets around the cut and nothing else.
  const std::int64_t owned_before = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  Topology after(mesh, comm);
  auto near = near_cuts_stage(mesh, comm, nullptr, &after);
  const std::int64_t marked = nlohmann::json::parse(near.stats.dump())["marked"].get<std::int64_t>();
  CHECK(marked > 0);
  CHECK(marked < owned_before / 2);
  const Field* cut = mesh.node_fields.find(kRegionCut);
  REQUIRE(cut);
  const auto& node_tets = after.node_tets();
  const Field* near_marks = mesh.tet_fields.find(kRemeshMark);
  std::int64_t far = 0, missed = 0;
  const auto touches_cut = [&](std::size_t t) {
    for (auto n : mesh.tet(t))
      if (cut->value(static_cast<std::size_t>(n)) >= 1) return true;
    return false;
  };
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const bool is_marked = near_marks->value(t) != 0;
    missed += touches_cut(t) && !is_marked;
    if (!is_marked || touches_cut(t)) continue;
    bool beside = false;  // a node shared with a tet that touches the cut
    for (auto n : mesh.tet(t))
      for (auto u : node_tets.row(static_cast<std::size_t>(n))) beside = beside || touches_cut(static_cast<std::size_t>(u));
    far += !beside;
  }
  CHECK(comm.sum(missed) == 0);
  CHECK(comm.sum(far) == 0);

  colour_stage(mesh, comm);
  repartition_stage(mesh, comm, options);
  fill_stage(mesh, comm, fill, nullptr, filler);
  merge_stage(mesh, comm);
  CHECK(walls_on_rank0(mesh, comm) == walls);
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("regions no larger than the threshold are never split", "[Parallel][split]") {
  Comm comm;
  Mesh mesh = cube_with_one_region(comm);
  RepartitionStageOptions options;
  options.split.min_tets = 0;
  options.split.split_above = 0;  // never
  auto report = repartition_stage(mesh, comm, options);
  CHECK(nlohmann::json::parse(report.stats.dump())["split_regions"].empty());
  CHECK_FALSE(mesh.node_fields.find(kRegionCut));

  // Over the threshold but below the size worth splitting: whole.
  Mesh small = cube_with_one_region(comm);
  RepartitionStageOptions high_floor;
  high_floor.split.split_above = 1.2;
  high_floor.split.min_tets = 1000000;
  report = repartition_stage(small, comm, high_floor);
  CHECK(nlohmann::json::parse(report.stats.dump())["split_regions"].empty());

  // Many small regions, each with no margin (with the default's, their margins touch and make
  // one): none is above 1.2 times the mean work.
  Mesh spots = test::split_cube(10, comm);
  std::vector<std::uint8_t> marks(spots.num_tets(), 0);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      for (auto t : test::tets_around(spots, {0.2 + 0.3 * i, 0.2 + 0.3 * j, 0.5}, 0.0, 0.08)) marks[t] = kMarkSize;
  spots.tet_fields.assign(kRemeshMark, 3, 1, marks);
  spots.tri_fields.assign(kRemeshMark, 3, 1, std::vector<std::uint8_t>(spots.num_tris(), 0));
  colour_stage(spots, comm);
  RepartitionStageOptions no_margin;
  no_margin.margin = 0;
  no_margin.split.split_above = 1.2;
  no_margin.split.min_tets = 0;
  report = repartition_stage(spots, comm, no_margin);
  CHECK(nlohmann::json::parse(report.stats.dump())["split_regions"].empty());
  CHECK_FALSE(spots.node_fields.find(kRegionCut));
}
