#include <catch2/catch.hpp>
#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <tuple>
#include <nlohmann/json.hpp>

#include "adjacency.hpp"
#include "check.hpp"
#include "colour.hpp"
#include "fill.hpp"
#include "mark.hpp"
#include "migrate.hpp"
#include "move.hpp"
#include "partition.hpp"
#include "predicates.hpp"
#include "repartition.hpp"
#include "sizing.hpp"
#include "split.hpp"
#include "stages.hpp"
#include "support.hpp"
#include "topology.hpp"
#include "vtu_read.hpp"

using namespace remesh;

namespace {

// The cube mesh with one region: the tets within 0.45 of the centre of its z- side, so the
// region lies on a wall.
Mesh cube_with_one_region(const Comm& comm) {
  Mesh mesh = test::split_cube(16, comm);
  std::vector<std::uint8_t> marks(mesh.num_tets(), 0);
  for (auto t : test::tets_around(mesh, {0.5, 0.5, 0.0}, 0.0, 0.45)) marks[t] = kMarkSize;
  mesh.tet_fields.assign(kRemeshMark, 3, 1, marks);
  mesh.tri_fields.assign(kRemeshMark, 3, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  assign_mesh_size(mesh, comm, nullptr);
  colour_stage(mesh, comm);
  return mesh;
}

constexpr int kCubeCells = 16;

// The same after a disc of its z- wall (radius 0.3 about the side's centre) turned in its plane
// by up to 1.5 radians, less towards the rim (as a body spinning on the wall would), and the
// nodes over the disc's middle up to 0.19 high pushed 0.09 (more than a cell) along x: the
// tets there are tangled, and the inverted ones are marked invalid. Displacement holds the
// motion.
Mesh cube_with_tangled_region(const Comm& comm) {
  Mesh mesh = test::split_cube(kCubeCells, comm);
  std::vector<double> displacement(3 * mesh.num_nodes(), 0.0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const double x = mesh.coords[3 * n] - 0.5, y = mesh.coords[3 * n + 1] - 0.5, z = mesh.coords[3 * n + 2];
    const double r = std::hypot(x, y);
    if (z == 0.0 && r < 0.3) {
      const double angle = 1.5 * (1 - r / 0.3), c = std::cos(angle), s = std::sin(angle);
      displacement[3 * n] = c * x - s * y - x;
      displacement[3 * n + 1] = s * x + c * y - y;
    } else if (z > 0 && z < 0.19 && r < 0.25) {
      displacement[3 * n] = 0.09;
    }
    for (int k = 0; k < 3; ++k) mesh.coords[3 * n + k] += displacement[3 * n + k];
  }
  mesh.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, displacement);
  std::vector<std::uint8_t> marks(mesh.num_tets(), 0);
  for (auto t : test::tets_around(mesh, {0.5, 0.5, 0.0}, 0.0, 0.45)) marks[t] = kMarkSize;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    if (orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) <= 0) marks[t] |= kMarkInvalid;
  }
  mesh.tet_fields.assign(kRemeshMark, 3, 1, marks);
  mesh.tri_fields.assign(kRemeshMark, 3, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  assign_mesh_size(mesh, comm, nullptr);
  colour_stage(mesh, comm);
  return mesh;
}

std::int64_t invalid_tets(const Mesh& mesh, const Comm& comm) {
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  std::int64_t count = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    count += mesh.tet_ghost[t] == kOwned && (static_cast<int>(marks->value(t)) & kMarkInvalid);
  return comm.sum(count);
}

// Nodes whose point less Displacement is off the cube's grid: the last valid mesh moved.
std::int64_t nodes_off_grid(const Mesh& mesh, const Comm& comm) {
  const Field* displacement = mesh.node_fields.find(kDisplacement);
  std::int64_t count = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    for (int k = 0; k < 3; ++k) {
      const double before = (mesh.coords[3 * n + k] - displacement->value(n, k)) * kCubeCells;
      count += std::abs(before - std::round(before)) > 1e-9;
    }
  return comm.sum(count);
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

// What split_oversized_regions made of every tet and cut node, by global id, on rank 0.
struct SplitByIds {
  struct Tet {
    GlobalId gid, region, planned;
    double removed_per_implied;
  };
  struct CutNode {
    GlobalId gid;
    Point at;
  };
  std::vector<Tet> tets;
  std::vector<CutNode> cut_nodes;
};

SplitByIds split_by_ids(const Mesh& mesh, const SplitResult& split, const Comm& comm) {
  std::vector<std::vector<SplitByIds::Tet>> tets(comm.size());
  std::vector<std::vector<SplitByIds::CutNode>> nodes(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      tets[0].push_back({mesh.tet_gid[t], split.region[t], split.planned[t], split.removed_per_implied[t]});
  std::map<LocalId, Point> moved(split.moved.begin(), split.moved.end());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (split.cut_node[n] > 0) {
      const auto it = moved.find(static_cast<LocalId>(n));
      nodes[0].push_back({mesh.node_gid[n], it != moved.end() ? it->second : mesh.point(static_cast<LocalId>(n))});
    }
  SplitByIds out{comm.exchange(tets).data, comm.exchange(nodes).data};
  std::sort(out.tets.begin(), out.tets.end(), [](const auto& a, const auto& b) { return a.gid < b.gid; });
  // Every rank holding a cut node sends it: copies that disagree stay apart.
  std::sort(out.cut_nodes.begin(), out.cut_nodes.end(),
            [](const auto& a, const auto& b) { return std::tie(a.gid, a.at) < std::tie(b.gid, b.at); });
  out.cut_nodes.erase(std::unique(out.cut_nodes.begin(), out.cut_nodes.end(),
                                  [](const auto& a, const auto& b) { return a.gid == b.gid && a.at == b.at; }),
                      out.cut_nodes.end());
  return out;
}

bool operator==(const SplitByIds::Tet& a, const SplitByIds::Tet& b) {
  return a.gid == b.gid && a.region == b.region && a.planned == b.planned && a.removed_per_implied == b.removed_per_implied;
}
bool operator==(const SplitByIds::CutNode& a, const SplitByIds::CutNode& b) { return a.gid == b.gid && a.at == b.at; }

// The tangled cube's region with a margin of two layers, split into three parts.
SplitByIds split_in_three(const Comm& comm, std::int64_t* margin_tets_moved = nullptr) {
  Mesh mesh = cube_with_tangled_region(comm);
  Topology topology(mesh, comm);
  const auto region = region_ids(mesh);
  const auto planned = regions_with_margin(mesh, region, 2, comm, &topology);
  SplitOptions options;
  options.split_above = 1.2;
  options.min_tets = 0;
  const auto split = split_oversized_regions(mesh, region, planned, 3, options, comm, topology);
  if (margin_tets_moved) {
    // Margin tets whose part is not the first part's: the margin was spread, not left whole.
    std::int64_t moved = 0;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      moved += mesh.tet_ghost[t] == kOwned && region[t] < 0 && planned[t] >= 0 && split.planned[t] != planned[t];
    *margin_tets_moved = comm.sum(moved);
  }
  return split_by_ids(mesh, split, comm);
}

// The demo's store dropped one step (as tests/cycle.cpp's drop), marked and coloured, its
// regions with the default margin (which joins them) cut into four parts: Scotch's first cut
// fails the checks there, and 19 tets become unsafe.
SplitByIds demo_split_in_four(const Comm& comm, int* tries) {
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  move_patch(mesh, RigidMotion{3, {0, 0, -0.05}, 1.5, {0, 1, 0}, {1.5, 0, 0}, 0.0, {}}, comm);
  MarkOptions mark;
  mark.motion = true;
  mark_stage(mesh, comm, mark, nullptr);
  colour_stage(mesh, comm);
  Topology topology(mesh, comm);
  const auto region = region_ids(mesh);
  const auto planned = regions_with_margin(mesh, region, 3, comm, &topology);  // the default margin
  SplitOptions options;
  options.min_tets = 0;
  const auto split = split_oversized_regions(mesh, region, planned, 4, options, comm, topology);
  REQUIRE(split.regions_cut() == 1);
  const auto& cut = *std::find_if(split.splits.begin(), split.splits.end(), [](const auto& s) { return s.parts > 1; });
  CHECK(cut.parts == 4);
  *tries = cut.tries;
  return split_by_ids(mesh, split, comm);
}

RemeshOptions delaunay_fill() {
  RemeshOptions options;
  options.fill.algorithm = FillAlgorithm::Delaunay;  // HXT differs from run to run
  return options;
}

}  // namespace

TEST_CASE("a region over the threshold is cut into one part per rank, through its tangle, filled in parts, and the "
          "cut remeshed again",
          "[Parallel][split]") {
  Comm comm;
  Mesh mesh = cube_with_tangled_region(comm);
  REQUIRE(invalid_tets(mesh, comm) > 0);
  const auto walls = walls_on_rank0(mesh, comm);
  std::int64_t region_tets = 0;
  const auto region = region_ids(mesh);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) region_tets += mesh.tet_ghost[t] == kOwned && region[t] >= 0;
  region_tets = comm.sum(region_tets);
  RepartitionStageOptions options;
  options.margin = 1;
  options.split.split_above = 1.2;
  options.split.min_tets = 0;  // the region is far smaller than what is worth splitting
  options.split.min_parts = 2;  // and two parts are cut too, to run this at two ranks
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

  // The cut runs through the tangle: what stays together around tangled tets is a small part
  // of the region. The cut nodes it moved keep the last valid mesh where it was.
  CHECK(splits[0]["largest_cluster"].get<std::int64_t>() < region_tets / 10);
  CHECK(nodes_off_grid(mesh, comm) == 0);
  // Every part's tets carry the region's count per implied tet, and no other tet does.
  const Field* share = mesh.tet_fields.find(kCountPerImplied);
  REQUIRE(share);
  const auto parts = region_ids(mesh);
  std::int64_t without = 0, stray = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    without += parts[t] >= 0 && !(share->value(t) > 0.5 && share->value(t) < 2);
    stray += parts[t] < 0 && share->value(t) != 0;
  }
  CHECK(comm.sum(without) == 0);
  CHECK(comm.sum(stray) == 0);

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

TEST_CASE("a region's parts share the work of its fill, not its tets, where its target spacing varies", "[Parallel][split]") {
  Comm comm;
  Mesh mesh = cube_with_one_region(comm);
  // The target spacing from half the cells' at x = 0 to 1.5 times at x = 1: the fill makes
  // about 20 times as many tets per tet it removes at one end as at the other.
  Field* size = mesh.node_fields.find(kMeshSize);
  REQUIRE(size);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) size->set(n, 0, size->value(n) * (0.5 + mesh.coords[3 * n]));
  Topology topology(mesh, comm);
  const auto region = region_ids(mesh);
  SplitOptions options;
  options.min_tets = 0;
  const auto split = split_oversized_regions(mesh, region, region, 3, options, comm, topology);
  REQUIRE(split.regions_cut() == 1);
  // Per part: the tets it removes, and those its fill is to make (its tets' implied count times
  // the region's removed tets per implied tet).
  std::map<GlobalId, std::pair<double, double>> parts;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned || split.region[t] < 0) continue;
    std::array<Point, 4> corners;
    std::array<double, 4> sizes;
    const auto v = mesh.tet(t);
    for (int k = 0; k < 4; ++k) corners[k] = mesh.point(v[k]), sizes[k] = size->value(static_cast<std::size_t>(v[k]));
    auto& [removed, made] = parts[split.planned[t]];
    removed += 1;
    made += implied_tets(corners, sizes) * split.removed_per_implied[t];
  }
  std::vector<double> removed(3, 0.0), work(3, 0.0);
  std::vector<std::vector<double>> send(comm.size());
  for (const auto& [id, counts] : parts) send[0].insert(send[0].end(), {static_cast<double>(id), counts.first, counts.second});
  const auto all = comm.exchange(send).data;
  if (comm.rank() != 0) return;
  std::map<GlobalId, std::pair<double, double>> totals;
  for (std::size_t k = 0; k + 3 <= all.size(); k += 3) {
    auto& [r, m] = totals[static_cast<GlobalId>(all[k])];
    r += all[k + 1], m += all[k + 2];
  }
  REQUIRE(totals.size() == 3);
  std::size_t i = 0;
  for (const auto& [id, counts] : totals) removed[i] = counts.first, work[i++] = counts.first + counts.second;
  const auto spread = [](const std::vector<double>& v) {
    return *std::max_element(v.begin(), v.end()) / (std::accumulate(v.begin(), v.end(), 0.0) / 3);
  };
  CHECK(spread(work) < 1.1);
  // Parts of equal tets would not have shared it: theirs differ.
  CHECK(spread(removed) > 1.1);
}

TEST_CASE("regions below the threshold, the size floor or the parts floor are not split", "[Parallel][split]") {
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

  // Over the threshold and large enough, but in two parts, which would not pay for the cut:
  // whole, and said why. Asked for, two parts are cut.
  Mesh pair = cube_with_one_region(comm);
  Topology topology(pair, comm);
  const auto region = region_ids(pair);
  SplitOptions defaults;
  defaults.min_tets = 0;
  const auto whole = split_oversized_regions(pair, region, region, 2, defaults, comm, topology);
  REQUIRE(whole.splits.size() == 1);
  CHECK(whole.regions_cut() == 0);
  CHECK(whole.splits[0].why.find("2 parts would not pay") != std::string::npos);
  SplitOptions two = defaults;
  two.min_parts = 2;
  const auto cut = split_oversized_regions(pair, region, region, 2, two, comm, topology);
  CHECK(cut.regions_cut() == 1);
  CHECK(cut.splits[0].parts == 2);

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

TEST_CASE("a region's parts, its margin's and its cut nodes are the same on any rank count", "[Parallel][split]") {
  Comm comm;
  Comm self(MPI_COMM_SELF);
  std::int64_t margin_moved = 0;
  const auto here = split_in_three(comm, &margin_moved);
  CHECK(margin_moved > 0);
  if (comm.rank() != 0) return;
  std::set<GlobalId> parts;
  for (const auto& t : here.tets)
    if (t.region >= 0) parts.insert(t.planned);
  CHECK(parts.size() == 3);
  CHECK_FALSE(here.cut_nodes.empty());
  const auto alone = split_in_three(self);
  CHECK(here.tets == alone.tets);
  CHECK(here.cut_nodes == alone.cut_nodes);
}

TEST_CASE("a cut that failed its checks is made again from its parts, the same on any rank count", "[Parallel][split]") {
  Comm comm;
  Comm self(MPI_COMM_SELF);
  int tries = 0, tries_alone = 0;
  const auto here = demo_split_in_four(comm, &tries);
  CHECK(tries >= 2);
  if (comm.rank() != 0) return;
  const auto alone = demo_split_in_four(self, &tries_alone);
  CHECK(tries_alone == tries);
  CHECK(here.tets == alone.tets);
  CHECK(here.cut_nodes == alone.cut_nodes);
}
