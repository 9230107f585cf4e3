#include <catch2/catch.hpp>

#include <limits>
#include <set>

#include <vtkType.h>

#include <cmath>
#include <map>

#include "check.hpp"
#include "colour.hpp"
#include "global_ids.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "mark.hpp"
#include "merge.hpp"
#include "migrate.hpp"
#include "move.hpp"
#include "partition.hpp"
#include "quality.hpp"
#include "remesh_regions.hpp"
#include "repartition.hpp"
#include "sizing.hpp"
#include "stages.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

double linear(const Point& p) { return 1 + 2 * p[0] - 3 * p[1] + 0.5 * p[2]; }

void add_linear_field(Mesh& mesh) {
  std::vector<double> values(mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) values[n] = linear(mesh.point(static_cast<LocalId>(n)));
  mesh.node_fields.assign("Linear", VTK_DOUBLE, 1, values);
}

// The local node at exactly `p`.
LocalId node_at(const Mesh& mesh, const Point& p) {
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.point(static_cast<LocalId>(n)) == p) return static_cast<LocalId>(n);
  FAIL("no node at the point");
  return -1;
}

// The tets around a node.
std::vector<LocalId> star_of(const Mesh& mesh, LocalId node) {
  std::vector<LocalId> star;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    if (std::find(v.begin(), v.end(), node) != v.end()) star.push_back(static_cast<LocalId>(t));
  }
  return star;
}

void set_regions(Mesh& mesh, const std::vector<LocalId>& tets) {
  std::vector<GlobalId> region(mesh.num_tets(), -1);
  for (auto t : tets) region[t] = 0;
  store_regions(mesh, region);
}

// An owned cell as ids and coordinates, bitwise.
using CellKey = std::vector<double>;
CellKey cell_key(const Mesh& mesh, std::span<const LocalId> nodes) {
  CellKey key;
  for (auto n : nodes) {
    key.push_back(static_cast<double>(mesh.node_gid[n]));
    for (int k = 0; k < 3; ++k) key.push_back(mesh.coords[3 * n + k]);
  }
  return key;
}

std::map<GlobalId, CellKey> owned_tets(const Mesh& mesh) {
  std::map<GlobalId, CellKey> out;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) out[mesh.tet_gid[t]] = cell_key(mesh, mesh.tet(t));
  return out;
}

std::map<GlobalId, CellKey> owned_triangles(const Mesh& mesh) {
  std::map<GlobalId, CellKey> out;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_ghost[s] == kOwned) {
      auto key = cell_key(mesh, mesh.tri(s));
      key.push_back(mesh.tri_patch[s]);
      out[mesh.tri_gid[s]] = key;
    }
  return out;
}

// cube_mesh(n) graded towards its edge x = y = 0: the spacing grows by `growth` per layer away
// from both sides, as a mesh refined towards a sharp edge is; its regions marked: the tets
// around (0.25, 0.25, 0.5) within 0.25.
Mesh graded_cube(int n, double growth, const Comm& comm) {
  Mesh mesh = test::cube_mesh(n, comm);
  const double total = (std::pow(growth, n) - 1) / (growth - 1);
  auto graded = [&](double x) { return (std::pow(growth, x * n) - 1) / (growth - 1) / total; };
  for (std::size_t p = 0; p < mesh.num_nodes(); ++p)
    for (int k = 0; k < 2; ++k) mesh.coords[3 * p + k] = graded(mesh.coords[3 * p + k]);
  mesh.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(mesh.num_tets(), 0));
  mesh.tri_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  set_regions(mesh, test::tets_around(mesh, {0.25, 0.25, 0.5}, 0, 0.25));
  return mesh;
}

}  // namespace

TEST_CASE("without a size spec a fill on a graded mesh keeps the tets it removes, with their edges",
          "[remesh_regions]") {
  // The mesh's own spacing (the mean edge at each node) grades the fill; the count is the
  // removed tets': judged by that spacing alone, this mesh's tets (cube tets, far from regular)
  // came back far fewer.
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = graded_cube(12, 1.25, comm);
  assign_mesh_size(mesh, comm, nullptr);
  const auto reports = remesh_regions(mesh, region_ids(mesh), RemeshOptions{}, nullptr);
  REQUIRE(reports.size() == 1);
  const auto& r = reports[0];
  REQUIRE(r.tets_in >= 1000);
  CHECK(static_cast<double>(r.tets_out) / static_cast<double>(r.tets_in) == Approx(1).margin(0.1));
  // A cube tet's edges come in three lengths (h, h sqrt 2, h sqrt 3), the fill's in one: the
  // percentiles differ more than the mean.
  CHECK(r.created_edges.mean == Approx(r.removed_edges.mean).epsilon(0.1));
  CHECK(r.created_edges.p10 == Approx(r.removed_edges.p10).epsilon(0.2));
  CHECK(r.created_edges.p90 == Approx(r.removed_edges.p90).epsilon(0.2));
  CHECK(merge_filled(mesh, comm).new_cells == r.tets_out);
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("without a size spec fills bring the mesh back to its reference count", "[remesh_regions]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = graded_cube(12, 1.25, comm);
  assign_mesh_size(mesh, comm, nullptr);
  const auto tets = static_cast<std::int64_t>(mesh.num_owned_tets());
  RemeshOptions options;
  options.fill.algorithm = FillAlgorithm::Delaunay;
  HoleFiller filler(options.fill);
  SECTION("the first fill takes the mesh's count as its reference") {
    auto region = region_ids(mesh);  // fill_stage wants remesh-colour's id: the smallest cell id
    GlobalId least = std::numeric_limits<GlobalId>::max();
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (region[t] >= 0) least = std::min(least, mesh.tet_gid[t]);
    for (auto& r : region) r = r >= 0 ? least : r;
    store_regions(mesh, region);
    fill_stage(mesh, comm, options, nullptr, filler);
    CHECK(mesh.reference_tets == tets);
  }
  SECTION("a mesh grown 10% past its reference gets fills 10% below their count") {
    mesh.reference_tets = static_cast<std::int64_t>(static_cast<double>(tets) / 1.1);
    const auto reports = remesh_regions(mesh, region_ids(mesh), [&] {
      RemeshOptions scaled = options;
      scaled.count_scale = static_cast<double>(mesh.reference_tets) / static_cast<double>(tets);
      return scaled;
    }(), nullptr, filler);
    REQUIRE(reports.size() == 1);
    const auto& r = reports[0];
    CHECK(static_cast<double>(r.tets_out) / static_cast<double>(r.tets_in) == Approx(1 / 1.1).margin(0.06));
  }
}

TEST_CASE("with a size spec a fill makes the tets the spec implies for its hole", "[remesh_regions]") {
  // The spec is finer than the mesh there: the fill refines (checked below).
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = graded_cube(12, 1.25, comm);
  const auto spec = SizeSpec::parse(R"({"default": 0.07})", "spec.json");
  assign_mesh_size(mesh, comm, &spec);
  std::vector<LocalId> hole;
  const auto region = region_ids(mesh);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0) hole.push_back(static_cast<LocalId>(t));
  const double implied = implied_tets(test::tets_volume(mesh, hole), 0.07);
  const auto reports = remesh_regions(mesh, region, RemeshOptions{}, &spec);
  REQUIRE(reports.size() == 1);
  const auto& r = reports[0];
  CHECK(r.implied_tets == Approx(implied).epsilon(0.05));  // the fill takes in tets around pinches too
  CHECK(r.tets_out > 1.4 * static_cast<double>(r.tets_in));
  CHECK(static_cast<double>(r.tets_out) / r.implied_tets == Approx(1).margin(0.1));
}

TEST_CASE("a region is cut out and filled: valid, same volume, the rest untouched", "[remesh_regions]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = test::cube_mesh(6, comm);
  add_linear_field(mesh);
  mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_nodes(), 0.08));
  mesh.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, std::vector<double>(3 * mesh.num_nodes(), 0.01));
  mesh.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(mesh.num_tets(), 0));
  mesh.tri_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  const auto ball = test::tets_around_centre(mesh, 0, 0.35);
  set_regions(mesh, ball);
  std::vector<bool> in_ball(mesh.num_tets(), false);
  for (auto t : ball) in_ball[t] = true;
  std::map<GlobalId, CellKey> kept;
  for (const auto& [id, key] : owned_tets(mesh)) kept[id] = key;
  for (auto t : ball) kept.erase(mesh.tet_gid[t]);
  const auto triangles = owned_triangles(mesh);

  const auto reports = remesh_regions(mesh, region_ids(mesh), RemeshOptions{}, nullptr);
  REQUIRE(reports.size() == 1);
  CHECK(reports[0].tets_in == static_cast<std::int64_t>(ball.size()));
  CHECK(reports[0].new_nodes > 0);
  CHECK(reports[0].enlargements == 0);
  const std::size_t old_nodes = mesh.num_nodes() - static_cast<std::size_t>(reports[0].new_nodes);
  std::size_t unnumbered = 0;
  for (auto g : mesh.node_gid) unnumbered += g < 0;
  CHECK(unnumbered == static_cast<std::size_t>(reports[0].new_nodes));

  const auto counts = merge_filled(mesh, comm);
  CHECK(counts.new_nodes == reports[0].new_nodes);
  const auto report = check_mesh(mesh, comm);
  CHECK(report.valid());
  CHECK(report.quality.volume == Approx(1.0).epsilon(1e-12));
  CHECK(report.quality.max_sliver <= 5);
  CHECK(report.quality.max_skewness <= 10);
  // Untouched tets and all triangles bitwise as before.
  const auto after = owned_tets(mesh);
  for (const auto& [id, key] : kept) {
    REQUIRE(after.count(id));
    CHECK(after.at(id) == key);
  }
  CHECK(owned_triangles(mesh) == triangles);
  // The linear field is reproduced on the new nodes, Displacement is zero, marks are cleared.
  const Field* f = mesh.node_fields.find("Linear");
  const Field* d = mesh.node_fields.find(kDisplacement);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    CHECK(f->value(n) == Approx(linear(mesh.point(static_cast<LocalId>(n)))).margin(1e-12));
    for (int k = 0; k < 3; ++k) CHECK(d->value(n, k) == 0.0);
  }
  CHECK(mesh.num_nodes() > old_nodes);
  const auto region = region_ids(mesh);
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    CHECK(region[t] == -1);
    CHECK(marks->value(t) == 0);
  }
}

TEST_CASE("a hole whose boundary crosses itself is repaired by enlargement, or fails cleanly", "[remesh_regions]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = test::cube_mesh(6, comm);
  mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_nodes(), 0.15));
  // The star of the node at the centre; one of its neighbours pushed through to the far side,
  // so the star's boundary crosses itself and the tets around the neighbour turn over.
  const LocalId centre = node_at(mesh, {0.5, 0.5, 0.5});
  const auto star = star_of(mesh, centre);
  LocalId pushed = -1;
  for (auto n : mesh.tet(static_cast<std::size_t>(star.back())))
    if (n != centre) pushed = n;
  for (int k = 0; k < 3; ++k)
    mesh.coords[3 * pushed + k] = 0.5 + 1.6 * (0.5 - mesh.coords[3 * pushed + k]);
  CHECK(count_inverted(mesh, comm) > 0);
  set_regions(mesh, star);
  const Mesh before = mesh;

  RemeshOptions none;
  none.max_enlarge = 0;
  try {
    remesh_regions(mesh, region_ids(mesh), none, nullptr);
    FAIL("a self-intersecting hole was filled without enlargement");
  } catch (const RegionFailure& e) {
    const std::string text = e.what();
    CHECK(text.find("region 0 (") != std::string::npos);
    CHECK(text.find("intersects itself") != std::string::npos);
    CHECK(text.find("box [") != std::string::npos);
  }
  CHECK(mesh.tet_nodes == before.tet_nodes);
  CHECK(mesh.coords == before.coords);

  RemeshOptions one;
  one.max_enlarge = 1;
  const auto reports = remesh_regions(mesh, region_ids(mesh), one, nullptr);
  REQUIRE(reports.size() == 1);
  CHECK(reports[0].enlargements == 1);
  REQUIRE(reports[0].failures.size() == 1);
  CHECK(reports[0].failures[0].find("intersects itself") != std::string::npos);
  // The growth rule of a failed fill with no poor place named: one whole node layer around the
  // hole (remesh_regions.cpp), every tet with a corner on the star (in the mesh before).
  std::set<LocalId> star_nodes;
  for (auto t : star)
    for (auto n : before.tet(static_cast<std::size_t>(t))) star_nodes.insert(n);
  std::int64_t node_layer = 0;
  for (std::size_t t = 0; t < before.num_tets(); ++t) {
    const auto v = before.tet(t);
    node_layer += std::any_of(v.begin(), v.end(), [&](LocalId n) { return star_nodes.count(n) > 0; });
  }
  CHECK(reports[0].tets_in == node_layer);
  merge_filled(mesh, comm);
  const auto report = check_mesh(mesh, comm);
  CHECK(report.valid());
  CHECK(report.quality.volume == Approx(1.0).epsilon(1e-12));
}

namespace {
// Marks the mesh again with the test case's limits (lambda and kappa 1.01), quality only.
const Field* mark_again_at_the_limits(Mesh& mesh, const Comm& comm) {
  MarkOptions marking;
  marking.max_sliver = marking.max_skewness = 1.01;
  marking.size = false;
  marking.grow_loops = 0;
  mark(mesh, comm, marking, nullptr);
  return mesh.tet_fields.find(kRemeshMark);
}
}  // namespace

TEST_CASE("a valid fill past the limits is kept when no worse than the tets it replaces, and recorded",
          "[remesh_regions]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = test::cube_mesh(6, comm);
  mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_nodes(), 0.15));
  // The star of the centre node; the node pushed most of the way to its +x neighbour, so that
  // the tets on that side are flat but positive.
  const LocalId centre = node_at(mesh, {0.5, 0.5, 0.5});
  const auto star = star_of(mesh, centre);
  set_regions(mesh, star);
  RemeshOptions options;
  options.fill.algorithm = FillAlgorithm::Delaunay;
  options.fill.max_sliver = options.fill.max_skewness = 1.01;  // no fill meets these
  options.max_enlarge = 1;

  SECTION("no worse: kept") {
    mesh.coords[3 * centre] += 0.9 / 6;
    REQUIRE(count_inverted(mesh, comm) == 0);
    double worst = 1;
    for (auto t : star) {
      const auto v = mesh.tet(static_cast<std::size_t>(t));
      worst = std::max(worst, sliver(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])));
    }
    REQUIRE(worst > 10);
    const GlobalId first_new_cell = first_free_ids(mesh, comm).cell;
    const auto reports = remesh_regions(mesh, region_ids(mesh), options, nullptr);
    REQUIRE(reports.size() == 1);
    const auto& r = reports[0];
    CHECK(r.acceptance == Acceptance::NoWorse);
    CHECK(r.replaced.max_sliver == Approx(worst));
    CHECK(r.max_sliver <= r.replaced.max_sliver);
    CHECK(r.failures.size() == 2);  // both attempts were past the limits
    merge_filled(mesh, comm);
    CHECK(check_mesh(mesh, comm).valid());
    // Every new tet past these limits has its quality recorded.
    const Field* accepted = mesh.tet_fields.find(kAcceptedQuality);
    REQUIRE(accepted != nullptr);
    std::size_t recorded = 0;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      const auto v = mesh.tet(t);
      const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]), d = mesh.point(v[3]);
      if (mesh.tet_gid[t] < first_new_cell) {
        CHECK(accepted->value(t, 0) == 0);
        continue;
      }
      if (sliver(a, b, c, d) <= 1.01 && skewness(a, b, c, d) <= 1.01) {
        CHECK(accepted->value(t, 0) == 0);
        continue;
      }
      CHECK(accepted->value(t, 0) == sliver(a, b, c, d));
      CHECK(accepted->value(t, 1) == skewness(a, b, c, d));
      ++recorded;
    }
    CHECK(recorded > static_cast<std::size_t>(r.tets_out) / 2);
    // The next mark with the same limits leaves what the fill accepted alone.
    const Field* marks = mark_again_at_the_limits(mesh, comm);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (mesh.tet_gid[t] >= first_new_cell) CHECK((static_cast<int>(marks->value(t)) & kMarkQuality) == 0);
  }

  SECTION("no worse, in a hole larger than enlargements are worth: kept at the first attempt") {
    mesh.coords[3 * centre] += 0.9 / 6;
    options.fill.escalate_up_to = 1;
    const auto reports = remesh_regions(mesh, region_ids(mesh), options, nullptr);
    REQUIRE(reports.size() == 1);
    CHECK(reports[0].acceptance == Acceptance::NoWorse);
    CHECK(reports[0].failures.size() == 1);
    CHECK(reports[0].enlargements == 0);
  }

  SECTION("worse than what it replaces, all valid: the region stays as it was, recorded") {
    const Mesh before = mesh;
    const auto reports = remesh_regions(mesh, region_ids(mesh), options, nullptr);
    REQUIRE(reports.size() == 1);
    const auto& r = reports[0];
    CHECK(r.acceptance == Acceptance::KeptAsItWas);
    CHECK(r.tets_in == r.tets_out);
    CHECK(r.tets_in >= static_cast<std::int64_t>(star.size()));
    CHECK(r.failures.size() == 2);
    CHECK(r.max_sliver > 1.01);
    CHECK(mesh.tet_nodes == before.tet_nodes);
    CHECK(mesh.coords == before.coords);
    const Field* accepted = mesh.tet_fields.find(kAcceptedQuality);
    REQUIRE(accepted != nullptr);
    for (auto t : star) {
      const auto v = mesh.tet(static_cast<std::size_t>(t));
      CHECK(accepted->value(static_cast<std::size_t>(t), 0) ==
            sliver(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])));
    }
    for (auto id : region_ids(mesh)) CHECK(id == -1);
    const Field* marks = mark_again_at_the_limits(mesh, comm);
    for (auto t : star) CHECK((static_cast<int>(marks->value(static_cast<std::size_t>(t))) & kMarkQuality) == 0);
  }

  SECTION("worse than what it replaces, one tet overlapping another: the region fails, the mesh unchanged") {
    std::vector<std::uint8_t> bits(mesh.num_tets(), 0);
    for (auto t : star) bits[t] = kMarkQuality;
    bits[star.front()] = kMarkMotion;
    mesh.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, bits);
    const Mesh before = mesh;
    try {
      remesh_regions(mesh, region_ids(mesh), options, nullptr);
      FAIL("a fill worse than the tets it replaces was accepted");
    } catch (const RegionFailure& e) {
      CHECK_THAT(e.what(), Catch::Contains("region 0 (") && Catch::Contains("no worse than the tets it replaces") &&
                               Catch::Contains("after 1 enlargements"));
    }
    CHECK(mesh.tet_nodes == before.tet_nodes);
    CHECK(mesh.coords == before.coords);
  }
}

TEST_CASE("the tangled demo case comes out valid on any rank count", "[Parallel][remesh_regions]") {
  Comm comm;
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  move_patch(mesh, RigidMotion{3, {0, 0, -0.12}, 6.0, {0, 1, 0}, {1.5, 0, 0}, 0.0, {}}, comm);
  REQUIRE(count_inverted(mesh, comm) > 0);
  const double input_volume = check_mesh(mesh, comm).quality.volume;
  add_linear_field(mesh);
  MarkOptions marking;
  marking.motion = true;
  const auto marks = mark(mesh, comm, marking, nullptr);
  REQUIRE(marks.motion > 0);
  store_regions(mesh, colour_regions(mesh, marked_tets(mesh), comm).region);
  const RemeshOptions options;  // the tools' defaults: up to 3 enlargements, a margin of 3
  const auto plan = plan_repartition(mesh, regions_with_margin(mesh, region_ids(mesh), 3, comm), comm);
  migrate(mesh, plan.part, comm);
  const auto region = region_ids(mesh);
  std::map<GlobalId, CellKey> outside;
  std::int64_t marked = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      if (region[t] < 0)
        outside[mesh.tet_gid[t]] = cell_key(mesh, mesh.tet(t));
      else
        ++marked;
    }
  const auto triangles = owned_triangles(mesh);
  const GlobalId first_new_cell = first_free_ids(mesh, comm).cell;

  const auto reports = remesh_regions(mesh, region, options, nullptr);
  std::int64_t removed = 0;
  for (const auto& r : reports) removed += r.tets_in;
  merge_filled(mesh, comm);
  const auto report = check_mesh(mesh, comm);
  CHECK(report.valid());
  CHECK(std::abs(report.quality.volume - input_volume) <= 1e-9 * std::abs(input_volume));

  // Every tet that survived is bitwise what it was; what is gone is the regions plus their
  // enlargements; triangles all stay.
  std::int64_t survived = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const GlobalId id = mesh.tet_gid[t];
    const auto v = mesh.tet(t);
    const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]), d = mesh.point(v[3]);
    if (id >= first_new_cell) {
      // Within the limits, or recorded as accepted past them.
      const Field* accepted = mesh.tet_fields.find(kAcceptedQuality);
      REQUIRE(accepted != nullptr);
      if (sliver(a, b, c, d) > 5 || skewness(a, b, c, d) > 10) {
        CHECK(accepted->value(t, 0) == sliver(a, b, c, d));
        CHECK(accepted->value(t, 1) == skewness(a, b, c, d));
      } else {
        CHECK(accepted->value(t, 0) == 0);
      }
      continue;
    }
    REQUIRE(outside.count(id));
    CHECK(outside.at(id) == cell_key(mesh, v));
    ++survived;
  }
  CHECK(comm.sum(survived) + comm.sum(removed) == comm.sum(static_cast<std::int64_t>(outside.size())) + comm.sum(marked));
  CHECK(owned_triangles(mesh) == triangles);
  const Field* f = mesh.node_fields.find("Linear");
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    CHECK(f->value(n) == Approx(linear(mesh.point(static_cast<LocalId>(n)))).margin(1e-12));
}

TEST_CASE("a new tet takes the cell data of the old tet holding its centroid", "[remesh_regions]") {
  // cube_mesh's Zone is 1 where x < 0.5 and 2 beyond: a ball at the centre spans both, one at
  // x = 0.25 lies in zone 1 alone (every new tet takes that record without a lookup).
  const Comm comm;
  if (comm.size() > 1) return;
  for (const Point centre : {Point{0.5, 0.5, 0.5}, Point{0.25, 0.5, 0.5}}) {
    Mesh mesh = test::cube_mesh(8, comm);
    mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_nodes(), 0.08));
    const auto ball = test::tets_around(mesh, centre, 0, centre[0] == 0.5 ? 0.3 : 0.2);
    set_regions(mesh, ball);
    const std::size_t first_new = mesh.num_tets() - ball.size();
    REQUIRE(remesh_regions(mesh, region_ids(mesh), RemeshOptions{}, nullptr).size() == 1);
    const Field* zone = mesh.tet_fields.find("Zone");
    int zones_seen[3] = {0, 0, 0};
    for (std::size_t t = first_new; t < mesh.num_tets(); ++t) {
      REQUIRE(mesh.tet_gid[t] < 0);  // new
      double x = 0;
      for (auto n : mesh.tet(t)) x += mesh.point(n)[0] / 4;
      const auto z = static_cast<int>(zone->value(t));
      ++zones_seen[z];
      if (x < 0.5 - 1e-9) CHECK(z == 1);
      if (x > 0.5 + 1e-9) CHECK(z == 2);
    }
    CHECK(zones_seen[1] > 0);
    CHECK((zones_seen[2] > 0) == (centre[0] == 0.5));
  }
}
