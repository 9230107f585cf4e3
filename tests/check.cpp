#include <catch2/catch.hpp>

#include <algorithm>

#include "check.hpp"
#include "support.hpp"

using namespace remesh;

namespace {
bool mentions(const CheckReport& report, const std::string& text) {
  for (const auto& line : report.examples)
    if (line.find(text) != std::string::npos) return true;
  return false;
}
}  // namespace

TEST_CASE("a split cube is valid with known quality", "[Parallel][check]") {
  Comm comm;
  const auto report = check_mesh(test::split_cube(3, comm), comm);
  CHECK(report.valid());
  CHECK(report.owned_tets == 6 * 27);
  CHECK(report.quality.non_positive == 0);
  // Kuhn tets: right-angled, dihedral angles 45, 60 and 90 degrees.
  CHECK(report.quality.min_dihedral == Approx(45.0));
  CHECK(report.quality.max_dihedral == Approx(90.0));
  CHECK(report.quality.min_angle == Approx(45.0));
  CHECK(report.quality.poor_sliver == 0);
  std::int64_t histogram_total = 0;
  for (auto c : report.quality.dihedral.counts) histogram_total += c;
  CHECK(histogram_total == report.owned_tets);
}

TEST_CASE("an inverted tet is reported with its id", "[Parallel][check]") {
  Comm comm;
  Mesh mesh = test::split_cube(2, comm);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_gid[t] == 7) std::swap(mesh.tet_nodes[4 * t + 2], mesh.tet_nodes[4 * t + 3]);
  const auto report = check_mesh(mesh, comm);
  CHECK_FALSE(report.valid());
  CHECK(report.quality.non_positive == 1);
  if (comm.rank() == 0) CHECK(mentions(report, "tet 7 "));
  CHECK(count_inverted(mesh, comm) == 1);
  orient_tets(mesh);
  CHECK(count_inverted(mesh, comm) == 0);
  CHECK(check_mesh(mesh, comm).valid());
}

TEST_CASE("a mesh of many blocks is checked as one: every problem counted, the first ones named in order",
          "[check]") {
  Comm comm(MPI_COMM_SELF);
  Mesh mesh = test::cube_mesh(20, comm);  // 48,000 tets: blocks for the threads of cores.hpp
  REQUIRE(mesh.num_tets() > 2 * kBlock);
  const std::size_t first = 5, last = mesh.num_tets() - 5;
  for (auto t : {last, first}) std::swap(mesh.tet_nodes[4 * t + 2], mesh.tet_nodes[4 * t + 3]);
  const auto report = check_mesh(mesh, comm, {}, 1000);
  CHECK(report.quality.non_positive == 2);
  CHECK(report.quality.tets == static_cast<std::int64_t>(mesh.num_tets()));
  std::int64_t histogram_total = 0;
  for (auto c : report.quality.sliver.counts) histogram_total += c;
  CHECK(histogram_total == report.quality.tets);
  // An inverted tet is all that is wrong (its faces still lie between the same points): named
  // in tet order, wherever their blocks ran.
  REQUIRE(report.problems == 2);
  REQUIRE(report.examples.size() == 2);
  CHECK(report.examples[0].rfind("tet " + std::to_string(first) + " (", 0) == 0);
  CHECK(report.examples[1].rfind("tet " + std::to_string(last) + " (", 0) == 0);
}

TEST_CASE("two tets on the same side of the face they share are reported once", "[check]") {
  Comm comm(MPI_COMM_SELF);
  Mesh mesh;
  mesh.coords = {0, 0, 0, 1, 0, 0, 0, 1, 0, 0, 0, 1, 0.2, 0.2, 0.5};
  mesh.node_gid = {0, 1, 2, 3, 4};
  mesh.tet_nodes = {0, 1, 2, 3, 0, 1, 2, 4};  // the apexes 3 and 4 both above the face 0 1 2
  mesh.tet_gid = {0, 1};
  mesh.tet_ghost = {kOwned, kOwned};
  orient_tets(mesh);
  const auto report = check_mesh(mesh, comm);
  CHECK(report.quality.non_positive == 0);
  std::int64_t folded = 0;
  for (const auto& line : report.examples) folded += line.find("do not lie on opposite sides") != std::string::npos;
  CHECK(folded == 1);
}

TEST_CASE("a missing boundary triangle and a missing ghost are found", "[Parallel][check]") {
  Comm comm;
  {
    Mesh mesh = test::split_cube(2, comm);
    std::vector<bool> keep_tet(mesh.num_tets(), true), keep_tri(mesh.num_tris(), true);
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (mesh.tri_gid[s] == 48) keep_tri[s] = false;  // the first triangle (after 48 tets)
    mesh.keep(keep_tet, keep_tri);
    const auto report = check_mesh(mesh, comm);
    CHECK_FALSE(report.valid());
    if (comm.rank() == 0) CHECK(mentions(report, "no neighbour and no boundary triangle"));
  }
  if (comm.size() > 1) {
    Mesh mesh = test::split_cube(2, comm);
    std::vector<bool> keep_tet(mesh.num_tets(), true), keep_tri(mesh.num_tris(), true);
    if (comm.rank() == 1)
      for (std::size_t t = 0; t < mesh.num_tets(); ++t)
        if (mesh.tet_ghost[t] == kGhost) {
          keep_tet[t] = false;
          break;
        }
    for (std::size_t s = 0; s < mesh.num_tris(); ++s) keep_tri[s] = mesh.tri_ghost[s] == kOwned;
    mesh.keep(keep_tet, keep_tri);
    const auto report = check_mesh(mesh, comm);
    CHECK_FALSE(report.valid());
    if (comm.rank() == 0) CHECK(mentions(report, "ghost layer of piece 1"));
  }
}

TEST_CASE("the cycle's check looks at the new tets, the tets around them and the interfaces, the same on every copy",
          "[Parallel][check]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);  // tets 0..383 from the corner (0,0,0) to (1,1,1)
  constexpr GlobalId kFirstNew = 383;     // as if the fill had made the tet in the far corner
  auto invert = [&](GlobalId gid) {
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (mesh.tet_gid[t] == gid) std::swap(mesh.tet_nodes[4 * t + 2], mesh.tet_nodes[4 * t + 3]);
  };
  Topology topology(mesh, comm);
  const auto scope = changed_scope(mesh, comm, kFirstNew, topology);
  REQUIRE(scope.size() == mesh.num_tets());
  auto copied = scope;
  topology.tet_halo().sync(comm, copied);
  CHECK(copied == scope);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_gid[t] >= kFirstNew || mesh.tet_ghost[t] != kOwned) CHECK(scope[t] == 1);
    if (mesh.tet_gid[t] == 0 && comm.size() == 1) CHECK(scope[t] == 0);  // the near corner, far from both
  }
  const auto clean = check_mesh(mesh, comm, {}, 10, &topology, scope);
  CHECK(clean.valid());
  CHECK_FALSE(clean.whole_mesh);
  CHECK(clean.checked_tets > 0);
  if (comm.size() == 1) CHECK(clean.checked_tets < clean.owned_tets);

  invert(kFirstNew);  // what the fill made is always looked at
  {
    Topology changed(mesh, comm);
    const auto report = check_mesh(mesh, comm, {}, 10, &changed, changed_scope(mesh, comm, kFirstNew, changed));
    CHECK(report.quality.non_positive == 1);
    if (comm.rank() == 0) CHECK(mentions(report, "tet 383 "));
  }
  invert(kFirstNew);
  {
    // A wall triangle at the far corner taken away: the scope's face check sees the open face.
    Mesh open = mesh;
    std::vector<bool> keep_tet(open.num_tets(), true), keep_tri(open.num_tris(), true);
    for (std::size_t s = 0; s < open.num_tris(); ++s) {
      bool far = true;
      for (auto n : open.tri(s)) far = far && open.point(n)[0] + open.point(n)[1] + open.point(n)[2] > 2.45;
      if (far) keep_tri[s] = false;
    }
    open.keep(keep_tet, keep_tri);
    Topology changed(open, comm);
    const auto report = check_mesh(open, comm, {}, 10, &changed, changed_scope(open, comm, kFirstNew, changed));
    CHECK_FALSE(report.valid());
    if (comm.rank() == 0) CHECK(mentions(report, "no neighbour and no boundary triangle"));
  }
  invert(0);  // the whole check sees a tet the cycle did not touch; the scope, on one rank, not
  Topology changed(mesh, comm);
  CHECK_FALSE(check_mesh(mesh, comm, {}, 10, &changed).valid());
  if (comm.size() == 1) CHECK(check_mesh(mesh, comm, {}, 10, &changed, changed_scope(mesh, comm, kFirstNew, changed)).valid());
}
