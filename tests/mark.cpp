#include <catch2/catch.hpp>

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <map>

#include "check.hpp"
#include "intersect.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "mark.hpp"
#include "migrate.hpp"
#include "move.hpp"
#include "partition.hpp"
#include "quality.hpp"
#include "sizing.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

struct IdTet {
  GlobalId gid;
  TetPoints points;
};

void distribute(Mesh& mesh, const Comm& comm) {
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
}

std::vector<std::uint8_t> marks_by_id(const Mesh& mesh, const Comm& comm) {
  const Field* f = mesh.tet_fields.find(kRemeshMark);
  REQUIRE(f != nullptr);
  std::vector<std::uint8_t> out;
  for (const auto& [gid, mark] : test::by_global_id(mesh, comm, [&](std::size_t t) { return static_cast<std::int64_t>(f->value(t)); }))
    out.push_back(static_cast<std::uint8_t>(mark));
  return out;
}

using Tet = std::array<std::array<double, 3>, 4>;
Tet offset(Tet t, double dx) {
  for (auto& p : t) p[0] += dx;
  return t;
}

}  // namespace

TEST_CASE("each criterion marks the tet it is about", "[Parallel][mark]") {
  Comm comm;
  const double h = std::sqrt(3.0) / 2, z = std::sqrt(2.0 / 3.0);
  const Tet regular{{{0, 0, 0}, {1, 0, 0}, {0.5, h, 0}, {0.5, h / 3, z}}};
  const Tet sliver{{{0, 0, 0}, {1, 0, 0.02}, {1, 1, 0}, {0, 1, 0.02}}};
  const Tet needle{{{0, 0, 0}, {0.05, 0, 0}, {0, 0.05, 0}, {0.01, 0.01, 3}}};
  const Tet flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.3, 0.3, 0}}};
  const Tet inverted{{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}, {0, 0, 1}}};
  // tets 0-4 as named, 5: a regular tet far too large for the point source placed on it.
  Mesh mesh = test::loose_tets({offset(regular, 0), offset(sliver, 10), offset(needle, 20), offset(flat, 30),
                                offset(inverted, 40), offset(regular, 50)},
                               comm);
  // Without their wall triangles: the tets stand for tets in free volume (see the next case).
  mesh.keep(std::vector<bool>(mesh.num_tets(), true), std::vector<bool>(mesh.num_tris(), false));
  distribute(mesh, comm);
  const auto spec = SizeSpec::parse(R"({"default": 1.0, "sources": [
      {"type": "point", "at": [50.5, 0.3, 0.3], "size": 0.1, "inner": 2, "outer": 3}]})", "spec.json");
  MarkOptions options;
  options.grow_loops = 0;
  const auto counts = mark(mesh, comm, options, &spec);
  const auto marks = marks_by_id(mesh, comm);
  REQUIRE(marks.size() == 6);
  CHECK(marks[0] == 0);
  CHECK((marks[1] & kMarkQuality) != 0);
  CHECK((marks[2] & kMarkQuality) != 0);
  CHECK(marks[3] == (kMarkInvalid | kMarkSize) - kMarkSize + (marks[3] & kMarkSize));
  CHECK((marks[3] & kMarkInvalid) != 0);
  CHECK((marks[4] & kMarkInvalid) != 0);
  CHECK((marks[4] & kMarkQuality) == 0);
  CHECK(marks[5] == kMarkSize);
  CHECK(counts.invalid == 2);
  CHECK(counts.size >= 1);
  // Every node has its target size.
  const Field* size = mesh.node_fields.find(kMeshSize);
  REQUIRE(size != nullptr);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) CHECK(size->value(n) == Approx(spec.at(mesh.point(static_cast<LocalId>(n)))));
}

TEST_CASE("quality marks spare tets bound by the walls and tets a fill accepted, until they get worse; size marks spare the walls' too",
          "[Parallel][mark]") {
  Comm comm;
  const Tet sliver{{{0, 0, 0}, {1, 0, 0.02}, {1, 1, 0}, {0, 1, 0.02}}};
  // Tet 0 keeps its four faces as wall triangles: every corner is a wall node, so no volume
  // fill can change it. Tets 1 and 2 have no triangles.
  Mesh mesh = test::loose_tets({offset(sliver, 0), offset(sliver, 10), offset(sliver, 20)}, comm);
  {
    std::vector<bool> keep_tri(mesh.num_tris());
    for (std::size_t s = 0; s < mesh.num_tris(); ++s) keep_tri[s] = mesh.point(mesh.tri(s)[0])[0] < 5;
    mesh.keep(std::vector<bool>(mesh.num_tets(), true), keep_tri);
  }
  // Tet 1 was accepted by a fill with its present quality, tet 2 with a better one.
  std::vector<double> accepted(2 * mesh.num_tets(), 0.0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]), d = mesh.point(v[3]);
    const double x = a[0];
    if (x > 5 && x < 15) accepted[2 * t] = remesh::sliver(a, b, c, d), accepted[2 * t + 1] = skewness(a, b, c, d);
    if (x > 15) accepted[2 * t] = remesh::sliver(a, b, c, d) / 2, accepted[2 * t + 1] = skewness(a, b, c, d) / 2;
  }
  mesh.tet_fields.assign(kAcceptedQuality, VTK_DOUBLE, 2, accepted);
  mesh.tri_fields.assign(kAcceptedQuality, VTK_DOUBLE, 2, std::vector<double>(2 * mesh.num_tris(), 0.0));
  distribute(mesh, comm);
  MarkOptions options;
  options.size = false;
  options.grow_loops = 0;
  mark(mesh, comm, options, nullptr);
  CHECK(marks_by_id(mesh, comm) == std::vector<std::uint8_t>{0, 0, kMarkQuality});
  // Nor is the wall-bound tet marked for size: a spacing far finer than all three tets marks
  // only the two in free volume.
  {
    const auto fine = SizeSpec::parse(R"({"default": 0.01})", "fine.json");
    MarkOptions sizing = options;
    sizing.size = true;
    sizing.quality = false;
    Mesh copy = mesh;
    mark(copy, comm, sizing, &fine);
    CHECK(marks_by_id(copy, comm) == std::vector<std::uint8_t>{0, kMarkSize, kMarkSize});
  }
  // Tet 1 flattened further: worse than when it was accepted, so marked again.
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (mesh.coords[3 * n] > 10.5 && mesh.coords[3 * n] < 15 && mesh.coords[3 * n + 2] > 0.01)
      mesh.coords[3 * n + 2] = 0.01;
  mark(mesh, comm, options, nullptr);
  CHECK(marks_by_id(mesh, comm) == std::vector<std::uint8_t>{0, kMarkQuality, kMarkQuality});
}

TEST_CASE("a boundary triangle below the minimum angle marks its tet", "[Parallel][mark]") {
  Comm comm;
  // Face 3 (nodes 0, 2, 1) has angles of about 0.57 degrees; the tet itself is spared by
  // switching the tet measures off.
  Mesh mesh = test::loose_tets({{{{0, 0, 0}, {1, 0, 0}, {0.5, 0.005, 0}, {0.5, 0, 1}}}, {{{5, 0, 0}, {6, 0, 0}, {5, 1, 0}, {5, 0, 1}}}}, comm);
  distribute(mesh, comm);
  MarkOptions options;
  options.max_sliver = options.max_skewness = 1e300;
  options.size = false;
  options.grow_loops = 0;
  mark(mesh, comm, options, nullptr);
  const auto marks = marks_by_id(mesh, comm);
  CHECK(marks == std::vector<std::uint8_t>{kMarkQuality, 0});
}

TEST_CASE("without a spec the mesh's own size is computed, stored and then used", "[Parallel][mark]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  MarkOptions options;
  const auto first = mark(mesh, comm, options, nullptr);
  CHECK(first.marked == 0);  // Kuhn tets match the size they define
  const Field* size = mesh.node_fields.find(kMeshSize);
  REQUIRE(size != nullptr);
  // The mean edge at each node, scaled by one factor: the corner node (0,0,0) has three axis
  // edges, three face diagonals and one cube diagonal, the inner node (2,2,2) six, six and two.
  const double corner_edge = (3 + 3 * std::sqrt(2.0) + std::sqrt(3.0)) / 7 * 0.25;
  const double inner_edge = (6 + 6 * std::sqrt(2.0) + 2 * std::sqrt(3.0)) / 14 * 0.25;
  double corner = 0, inner = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    if (mesh.node_gid[n] == 0) corner = size->value(n);
    if (mesh.node_gid[n] == 2 + 5 * (2 + 5 * 2)) inner = size->value(n);
  }
  corner = comm.max(corner), inner = comm.max(inner);
  CHECK(corner / inner == Approx(corner_edge / inner_edge).epsilon(1e-12));
  // The factor makes the mesh imply its own tet count.
  double implied = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const auto v = mesh.tet(t);
    const double h = (size->value(v[0]) + size->value(v[1]) + size->value(v[2]) + size->value(v[3])) / 4;
    implied += implied_tets(signed_volume(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])), h);
  }
  CHECK(comm.sum(implied) == Approx(6.0 * 4 * 4 * 4).epsilon(1e-6));
  // Halve the stored sizes: now every tet is too large for them... by a factor 2 > 1.9.
  Field* stored = mesh.node_fields.find(kMeshSize);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const double v = stored->value(n) / 2.05;
    std::memcpy(stored->bytes.data() + n * sizeof(double), &v, sizeof v);
  }
  const auto second = mark(mesh, comm, options, nullptr);
  CHECK(second.size > 0);
}

TEST_CASE("growing adds node layers around invalid tets and one face layer around quality and size marks, "
          "the same on any rank count", "[Parallel][mark]") {
  Comm comm;
  // The node at (0.75, 0.75, 0.75) of the 8^3 cube pushed through its neighbours: its tets
  // turn over; two node layers around them stay above 0.375.
  auto tangle = [](Mesh& mesh) {
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      if (mesh.node_gid[n] == 6 + 9 * (6 + 9 * 6)) mesh.coords[3 * n] += 0.2;
  };
  // A point source at the far corner: the tets within 0.26 of it are too large for it.
  const auto spec = SizeSpec::parse(R"({"default": 0.16, "sources": [
      {"type": "point", "at": [0, 0, 0], "size": 0.01, "inner": 0.26, "outer": 0.27}]})", "spec.json");
  auto marked_with = [&](int loops, bool size) {
    Mesh mesh = test::split_cube(8, comm);
    tangle(mesh);
    MarkOptions options;
    options.grow_loops = loops;
    options.size = size;
    options.quality = false;
    const auto counts = mark(mesh, comm, options, &spec);
    // The reference: the same marking of the whole cube on one rank.
    Comm self(MPI_COMM_SELF);
    std::vector<std::uint8_t> reference;
    if (comm.rank() == 0) {
      Mesh whole = test::cube_mesh(8, self);
      tangle(whole);
      mark(whole, self, options, &spec);
      reference = marks_by_id(whole, self);
    }
    const auto here = marks_by_id(mesh, comm);
    if (comm.rank() == 0) CHECK(here == reference);
    return counts;
  };
  std::vector<std::int64_t> marked;
  for (int loops = 0; loops <= 2; ++loops) marked.push_back(marked_with(loops, false).marked);
  CHECK(marked[0] > 0);
  CHECK(marked[0] < marked[1]);
  CHECK(marked[1] < marked[2]);
  // Size marks far from the tangle grow by their face neighbours only, whatever the loops.
  const auto none = marked_with(0, false), sized0 = marked_with(0, true), sized2 = marked_with(2, true);
  CHECK(sized0.size > 0);
  CHECK(sized0.marked - none.marked > sized0.size);
  CHECK(sized2.marked - marked[2] == sized0.marked - none.marked);
}

TEST_CASE("the intersection walk finds every overlap that all pairs find, on any rank count", "[Parallel][mark]") {
  Comm comm;
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  distribute(mesh, comm);
  // Store (patch 3) down by 0.12 and pitched 6 degrees nose down about its middle: more than
  // two of its cell sizes (0.05) at the nose; only its surface nodes move.
  move_patch(mesh, RigidMotion{3, {0, 0, -0.12}, 6.0, {0, 1, 0}, {1.5, 0, 0}, 0.0, {}}, comm);
  CHECK(count_inverted(mesh, comm) > 0);
  MarkCounts counts;
  const auto hit = intersecting_tets(mesh, comm, &counts);
  const auto found = test::flagged_ids(mesh, hit, comm);

  // All pairs, test-only: every owned tet on rank 0, boxes swept along x, then the exact test.
  std::vector<std::vector<IdTet>> send(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      const auto v = mesh.tet(t);
      send[0].push_back({mesh.tet_gid[t], {mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])}});
    }
  auto all = comm.exchange(send).data;
  std::vector<GlobalId> brute;
  if (comm.rank() == 0) {
    auto lo = [](const TetPoints& p) { return std::min({p[0][0], p[1][0], p[2][0], p[3][0]}); };
    auto hi = [](const TetPoints& p) { return std::max({p[0][0], p[1][0], p[2][0], p[3][0]}); };
    std::sort(all.begin(), all.end(), [&](const auto& a, const auto& b) { return lo(a.points) < lo(b.points); });
    for (std::size_t i = 0; i < all.size(); ++i)
      for (std::size_t j = i + 1; j < all.size() && lo(all[j].points) < hi(all[i].points); ++j)
        if (tets_overlap(all[i].points, all[j].points)) {
          brute.push_back(all[i].gid);
          brute.push_back(all[j].gid);
        }
    std::sort(brute.begin(), brute.end());
    brute.erase(std::unique(brute.begin(), brute.end()), brute.end());
    CHECK(brute.size() > 50);
    CHECK(found == brute);
  }
  CHECK(counts.intersecting_pairs > 0);

  // Tet ids past 32 bits (the walk then keeps its pairs unpacked): the same tets, the same pairs.
  constexpr GlobalId kLarge = GlobalId{1} << 33;
  for (auto& gid : mesh.tet_gid) gid += kLarge;
  MarkCounts wide_counts;
  const auto wide_hit = intersecting_tets(mesh, comm, &wide_counts);
  CHECK(wide_hit == hit);
  CHECK(wide_counts.intersecting_pairs == counts.intersecting_pairs);
  CHECK(wide_counts.intersection_tests == counts.intersection_tests);
}

TEST_CASE("a relative volume change past the limit is marked as motion", "[Parallel][mark]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  // Squeeze the side x = 0 inwards by 0.1, fading out over 0.5: the tets there shrink (the
  // four sides along x slide with it).
  move_patch(mesh, RigidMotion{1, {0.1, 0, 0}, 0, {0, 0, 1}, {0, 0, 0}, 0.5, {3, 4, 5, 6}}, comm);
  MarkOptions options;
  options.quality = options.size = false;
  options.grow_loops = 0;
  options.max_volume_change = 0.1;  // the first two layers lose about 20 %
  const auto some = mark(mesh, comm, options, nullptr);
  options.max_volume_change = 0.9;
  const auto none = mark(mesh, comm, options, nullptr);
  CHECK(some.motion > 0);
  CHECK(some.motion == 2 * 6 * 16);  // two layers of 16 cubes of 6 tets
  CHECK(none.motion == 0);
  CHECK(some.invalid == 0);
}

TEST_CASE("with walls judged, a wall triangle off size is marked, on itself and its tet, until a fill accepted it",
          "[Parallel][mark]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);  // wall triangles of legs 0.25: mean edge 0.285
  auto marked_walls = [&](const Mesh& m) {
    const Field* f = m.tri_fields.find(kRemeshMark);
    REQUIRE(f != nullptr);
    std::int64_t count = 0, tets_too = 0;
    const auto behind = triangle_tets(m);
    const Field* tets = m.tet_fields.find(kRemeshMark);
    for (std::size_t s = 0; s < m.num_tris(); ++s) {
      if (m.tri_ghost[s] != kOwned || (static_cast<int>(f->value(s)) & kMarkSize) == 0) continue;
      ++count;
      tets_too += (static_cast<int>(tets->value(static_cast<std::size_t>(behind[s]))) & kMarkSize) != 0;
    }
    CHECK(tets_too == count);
    return comm.sum(count);
  };
  const auto fine = SizeSpec::parse(R"({"default": 0.1})", "fine.json");  // ratio 2.85 > sigma
  MarkOptions options;
  options.grow_loops = 0;
  {
    Mesh copy = mesh;
    mark(copy, comm, options, &fine);
    CHECK(marked_walls(copy) == 0);  // walls are judged only for a fill that remeshes them
  }
  options.walls = true;
  {
    Mesh copy = mesh;
    mark(copy, comm, options, &fine);
    CHECK(marked_walls(copy) == 6 * 32);
  }
  // A fill left them at this ratio (AcceptedSize): not marked again until they are worse.
  std::vector<double> accepted(mesh.num_tris());
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    const auto v = mesh.tri(s);
    accepted[s] = triangle_size_ratio({mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2])}, {0.1, 0.1, 0.1});
  }
  mesh.tri_fields.assign(kAcceptedSize, VTK_DOUBLE, 1, accepted);
  mesh.tet_fields.assign(kAcceptedSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_tets(), 0.0));
  {
    Mesh copy = mesh;
    mark(copy, comm, options, &fine);
    CHECK(marked_walls(copy) == 0);
  }
  const auto finer = SizeSpec::parse(R"({"default": 0.09})", "finer.json");  // ratio 3.17: worse by 11%
  mark(mesh, comm, options, &finer);
  CHECK(marked_walls(mesh) == 6 * 32);
}

TEST_CASE("a wall the motion turned over is marked folded; a body's own turned triangles are not",
          "[Parallel][mark]") {
  Comm comm;
  MarkOptions options;
  options.quality = options.size = false;
  options.grow_loops = 0;
  auto folded_patches = [&](const Mesh& mesh) {
    const Field* marks = mesh.tri_fields.find(kRemeshMark);
    REQUIRE(marks != nullptr);
    std::map<int, std::int64_t> count;
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (mesh.tri_ghost[s] == kOwned && (static_cast<int>(marks->value(s)) & kMarkFoldedWall))
        ++count[mesh.tri_patch[s]];
    std::map<int, std::int64_t> total;
    for (int patch = 1; patch <= 6; ++patch) total[patch] = comm.sum(count[patch]);
    return total;
  };
  // The floor's inner node at (0.25, 0.25, 0) dragged within the floor past its neighbours.
  Mesh dragged = test::split_cube(4, comm);
  std::vector<double> displacement(dragged.coords.size(), 0.0);
  for (std::size_t n = 0; n < dragged.num_nodes(); ++n)
    if (dragged.point(static_cast<LocalId>(n)) == Point{0.25, 0.25, 0}) {
      displacement[3 * n] = 0.45;
      dragged.coords[3 * n] += 0.45;
    }
  dragged.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, displacement);
  const auto counts = mark(dragged, comm, options, nullptr);
  const auto on = folded_patches(dragged);
  CHECK(counts.folded_walls > 0);
  CHECK(on.at(5) == counts.folded_walls);  // the floor's, nothing else
  const Field* marks = dragged.tet_fields.find(kRemeshMark);
  std::int64_t tets = 0;
  for (std::size_t t = 0; t < dragged.num_tets(); ++t)
    tets += dragged.tet_ghost[t] == kOwned && (static_cast<int>(marks->value(t)) & kMarkFoldedWall);
  CHECK(comm.sum(tets) > 0);  // the tets behind them

  // The floor turned upside down about the x axis through the cube's middle: its own triangles
  // turn with it (no fold), those of the sides dragged at their bottom corners do fold.
  Mesh turned = test::split_cube(4, comm);
  move_patch(turned, RigidMotion{5, {0, 0, 0}, 180.0, {1, 0, 0}, {0.5, 0.5, 0.5}, 0.0, {}}, comm);
  mark(turned, comm, options, nullptr);
  const auto after = folded_patches(turned);
  CHECK(after.at(5) == 0);
  CHECK(after.at(3) > 0);
}

TEST_CASE("room by need: a moved tet's node layers follow its swept distance in edges", "[mark]") {
  CHECK(room_needed(0, 5.0, 1.0) == 0);             // not marked
  CHECK(room_needed(kMarkQuality, 0.0, 1.0) == 0);  // poor, not moved: the face layer alone
  CHECK(room_needed(kMarkSize, 0.0, 1.0) == 0);
  CHECK(room_needed(kMarkInvalid, 0.0, 1.0) == kMinRoom);  // invalid input, not moved
  CHECK(room_needed(kMarkMotion, 0.3, 1.0) == kMinRoom);   // moved less than an edge
  CHECK(room_needed(kMarkMotion, 1.0, 1.0) == kMinRoom);
  CHECK(room_needed(kMarkInvalid, 1.4, 1.0) == 3);
  CHECK(room_needed(kMarkQuality, 40.0, 1.0) == kMaxRoom);
  CHECK(kMinRoom == 2);
  CHECK(kMaxRoom == 3);
}

TEST_CASE("growth by need: node layers around moved and invalid marks by the motion, the face layer around "
          "the others, the same on any rank count",
          "[Parallel][mark]") {
  Comm comm;
  // The node at (0.75, 0.75, 0.75) of the 8^3 cube (edges 0.125 to 0.217, mean 0.158 per tet)
  // moved by d along x, with the Displacement that says so, or without (an invalid input).
  // Its tets change volume by more than 20%: marked for motion, or invalid. A point source at
  // the far corner marks unmoved tets there for size.
  const GlobalId moved_node = 6 + 9 * (6 + 9 * 6);
  const auto spec = SizeSpec::parse(R"({"default": 0.16, "sources": [
      {"type": "point", "at": [0, 0, 0], "size": 0.01, "inner": 0.26, "outer": 0.27}]})", "spec.json");
  auto marks_after = [&](double d, bool with_displacement) {
    MarkOptions options;
    options.quality = false;
    if (with_displacement) options.max_volume_change = 0.2;
    Mesh mesh = test::split_cube(8, comm);
    std::vector<double> disp(3 * mesh.num_nodes(), 0.0);
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      if (mesh.node_gid[n] == moved_node) mesh.coords[3 * n] += d, disp[3 * n] = d;
    if (with_displacement) mesh.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, disp);
    mark(mesh, comm, options, &spec);
    return marks_by_id(mesh, comm);
  };
  // The layers, on the whole cube: tets sharing a face, or a node, with a tet of the set.
  Comm self(MPI_COMM_SELF);
  const Mesh cube = test::cube_mesh(8, self);
  auto node_layer = [&](std::vector<bool> in) {
    std::vector<bool> hit(cube.num_nodes(), false);
    for (std::size_t t = 0; t < in.size(); ++t)
      if (in[t])
        for (auto n : cube.tet(t)) hit[n] = true;
    for (std::size_t t = 0; t < in.size(); ++t)
      for (auto n : cube.tet(t)) in[t] = in[t] || hit[n];
    return in;
  };
  auto face_layer = [&](std::vector<bool> in) {
    std::map<std::array<LocalId, 3>, std::vector<std::size_t>> by_face;
    for (std::size_t t = 0; t < in.size(); ++t)
      for (int f = 0; f < 4; ++f) by_face[sorted(tet_face(cube, t, f))].push_back(t);
    auto out = in;
    for (const auto& [face, tets] : by_face)
      if (tets.size() == 2 && (in[tets[0]] || in[tets[1]])) out[tets[0]] = out[tets[1]] = true;
    return out;
  };
  auto check = [&](double d, bool with_displacement, int node_layers) {
    const auto marks = marks_after(d, with_displacement);
    if (comm.rank() != 0) return;
    REQUIRE(marks.size() == cube.num_tets());
    std::vector<bool> moved_core(marks.size()), sized(marks.size()), marked(marks.size());
    for (std::size_t t = 0; t < marks.size(); ++t) {
      moved_core[t] = (marks[t] & (kMarkMotion | kMarkInvalid)) != 0;
      sized[t] = marks[t] == kMarkSize;
      marked[t] = marks[t] != 0;
    }
    CHECK(std::count(moved_core.begin(), moved_core.end(), true) > 0);
    CHECK(std::count(sized.begin(), sized.end(), true) > 0);
    auto expected = moved_core;
    for (int layer = 0; layer < node_layers; ++layer) expected = node_layer(expected);
    const auto around_sized = face_layer(sized);
    for (std::size_t t = 0; t < expected.size(); ++t) expected[t] = expected[t] || around_sized[t];
    CHECK(marked == expected);
  };
  check(0.05, true, 2);   // 0.32 of the mean edge: two node layers
  check(0.2, true, 3);    // 1.27 edges: three
  check(0.6, true, 3);    // 3.8 edges: three, the most
  check(0.2, false, 2);   // the same tets, not moved (invalid): two
}
