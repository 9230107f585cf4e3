#include <catch2/catch.hpp>

#include <algorithm>
#include <array>
#include <filesystem>
#include <map>
#include <fstream>
#include <set>
#include <unistd.h>

#include "gmsh_session.hpp"
#include "msh.hpp"
#include "predicates.hpp"

using namespace remesh;
namespace fs = std::filesystem;

TEST_CASE("the demo case imports with its three patches and Gmsh's ids", "[msh]") {
  const Mesh mesh = read_msh(fs::path(REMESH_DATA_DIR) / "store.msh");
  CHECK(mesh.num_tets() > 30000);
  CHECK(mesh.num_tris() > 1000);
  std::set<int> patches(mesh.tri_patch.begin(), mesh.tri_patch.end());
  CHECK(patches == std::set<int>{1, 2, 3});
  CHECK(mesh.patch_names == std::vector<std::string>{"1=farfield", "2=aircraft", "3=store"});
  std::set<GlobalId> ids(mesh.tet_gid.begin(), mesh.tet_gid.end());
  ids.insert(mesh.tri_gid.begin(), mesh.tri_gid.end());
  CHECK(ids.size() == mesh.num_tets() + mesh.num_tris());
  std::size_t positive = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    positive += orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) > 0;
  }
  CHECK(positive == mesh.num_tets());
}

TEST_CASE("a hand-written msh 4.1 file keeps its tags as ids", "[msh]") {
  const fs::path file = fs::temp_directory_path() / ("remesh-test-" + std::to_string(::getpid()) + ".msh");
  std::ofstream(file) << R"($MeshFormat
4.1 0 8
$EndMeshFormat
$PhysicalNames
1
2 7 "wall"
$EndPhysicalNames
$Entities
0 0 1 1
5 0 0 0 1 1 0 1 7 0
9 0 0 0 1 1 1 0 0
$EndEntities
$Nodes
2 4 10 40
2 5 0 3
10
20
30
0 0 0
1 0 0
0 1 0
3 9 0 1
40
0 0 1
$EndNodes
$Elements
2 2 100 200
2 5 2 1
100 10 30 20
3 9 4 1
200 10 20 30 40
$EndElements
)";
  const Mesh mesh = read_msh(file);
  fs::remove(file);
  REQUIRE(mesh.num_tets() == 1);
  REQUIRE(mesh.num_tris() == 1);
  CHECK(mesh.tet_gid[0] == 200);
  CHECK(mesh.tri_gid[0] == 100);
  CHECK(mesh.tri_patch[0] == 7);
  CHECK(mesh.patch_names == std::vector<std::string>{"7=wall"});
  std::set<GlobalId> nodes(mesh.node_gid.begin(), mesh.node_gid.end());
  CHECK(nodes == std::set<GlobalId>{10, 20, 30, 40});
  CHECK(mesh.node_gid[mesh.tet(0)[3]] == 40);
}

TEST_CASE("a missing or broken msh file is an error naming it", "[msh]") {
  const fs::path file = fs::temp_directory_path() / ("remesh-test-broken-" + std::to_string(::getpid()) + ".msh");
  std::ofstream(file) << "$MeshFormat\n4.1 0 8\n$EndMeshFormat\n$Nodes\n1 2 1 2\n";
  CHECK_THROWS_WITH(read_msh(file), Catch::Contains(file.string()));
  fs::remove(file);
}

namespace {

// Each tet and triangle by its id, as its corners' coordinates (sorted) and its patch: what a
// rewrite that renumbers the nodes keeps.
std::map<GlobalId, std::vector<double>> elements_by_id(const Mesh& mesh) {
  std::map<GlobalId, std::vector<double>> out;
  auto add = [&](GlobalId id, std::span<const LocalId> corners, double patch) {
    std::vector<std::array<double, 3>> points;
    for (auto n : corners) points.push_back(mesh.point(n));
    std::sort(points.begin(), points.end());
    auto& entry = out[id];
    for (const auto& p : points) entry.insert(entry.end(), p.begin(), p.end());
    entry.push_back(patch);
  };
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) add(mesh.tet_gid[t], mesh.tet(t), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) add(mesh.tri_gid[s], mesh.tri(s), mesh.tri_patch[s]);
  return out;
}

}  // namespace

TEST_CASE("Gmsh's own msh 2.2 and 4.1 files, ASCII and binary, read as the same mesh", "[msh]") {
  const fs::path original = fs::path(REMESH_DATA_DIR) / "store.msh";
  const auto reference = read_msh(original);
  const auto expected = elements_by_id(reference);
  for (const auto& [version, binary] : {std::pair{2.2, 0}, {2.2, 1}, {4.1, 0}, {4.1, 1}}) {
    const fs::path file = fs::temp_directory_path() / ("remesh-test-" + std::to_string(::getpid()) + "-" +
                                                       std::to_string(version) + "-" + std::to_string(binary) + ".msh");
    {
      GmshSession session;
      gmsh::open(original.string());
      gmsh::option::setNumber("Mesh.MshFileVersion", version);
      gmsh::option::setNumber("Mesh.Binary", binary);
      gmsh::write(file.string());
      gmsh::clear();
    }
    INFO(file.string());
    const Mesh mesh = read_msh(file);
    fs::remove(file);
    CHECK(mesh.num_nodes() == reference.num_nodes());
    CHECK(mesh.patch_names == reference.patch_names);
    CHECK(elements_by_id(mesh) == expected);
  }
}

TEST_CASE("prisms, pyramids and other msh formats are refused by name", "[msh]") {
  const fs::path file = fs::temp_directory_path() / ("remesh-test-prism-" + std::to_string(::getpid()) + ".msh");
  std::ofstream(file) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$Nodes\n6\n1 0 0 0\n2 1 0 0\n3 0 1 0\n"
                         "4 0 0 1\n5 1 0 1\n6 0 1 1\n$EndNodes\n$Elements\n1\n1 6 2 0 1 1 2 3 4 5 6\n$EndElements\n";
  CHECK_THROWS_WITH(read_msh(file), Catch::Contains(file.string()) && Catch::Contains("prism"));
  std::ofstream(file) << "$MeshFormat\n3.0 0 8\n$EndMeshFormat\n";
  CHECK_THROWS_WITH(read_msh(file), Catch::Contains("msh format 3.0 is not supported"));
  fs::remove(file);
}
