#include <catch2/catch.hpp>

#include <vtkType.h>

#include <cmath>
#include <limits>

#include "colour.hpp"
#include "contract.hpp"
#include "mark.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("a piece that breaks the on-disk contract is named by its first problem", "[contract]") {
  const Comm comm;
  if (comm.size() > 1) return;
  const Mesh good = test::cube_mesh(2, comm);
  REQUIRE(contract_defect(good).empty());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto defect = [&](auto&& damage) {
    Mesh m = good;
    damage(m);
    return contract_defect(m);
  };
  CHECK_THAT(defect([](Mesh& m) { m.tet_nodes[1] = m.tet_nodes[0]; }), Catch::Contains("tet 0 repeats node"));
  CHECK_THAT(defect([](Mesh& m) { m.tri_nodes[2] = m.tri_nodes[1]; }), Catch::Contains("triangle 0 repeats node"));
  CHECK_THAT(defect([](Mesh& m) { m.tri_patch[3] = 0; }), Catch::Contains("triangle 3 has patch 0"));
  CHECK_THAT(defect([&](Mesh& m) {
               m.node_fields.assign(kDisplacement, VTK_DOUBLE, 2, std::vector<double>(2 * m.num_nodes(), 0.0));
             }),
             Catch::Contains("Displacement must have 3 components, not 2"));
  CHECK_THAT(defect([&](Mesh& m) {
               std::vector<double> d(3 * m.num_nodes(), 0.0);
               d[7] = nan;
               m.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, d);
             }),
             Catch::Contains("Displacement: value nan at 2 is not finite"));
  CHECK_THAT(defect([&](Mesh& m) {
               std::vector<double> h(m.num_nodes(), 0.1);
               h[4] = nan;
               m.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, h);
             }),
             Catch::Contains("MeshSize: value nan at 4 is not a finite size > 0"));
  CHECK_THAT(defect([&](Mesh& m) {
               m.node_fields.assign(kMeshSize, VTK_DOUBLE, 3, std::vector<double>(3 * m.num_nodes(), 0.1));
             }),
             Catch::Contains("MeshSize must have 1 component, not 3"));
  CHECK_THAT(defect([&](Mesh& m) {
               std::vector<std::uint8_t> marks(m.num_tets(), 0);
               marks[5] = 128;
               m.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, marks);
             }),
             Catch::Contains("RemeshMark: value 128.000000 at 5"));
  CHECK_THAT(defect([&](Mesh& m) {
               m.tet_fields.assign(kRemeshMark, VTK_DOUBLE, 1, std::vector<double>(m.num_tets(), nan));
             }),
             Catch::Contains("RemeshMark must be an integer array"));
  auto with_regions = [&](Mesh& m, GlobalId id, std::uint8_t mark) {
    m.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(m.num_tets(), mark));
    std::vector<GlobalId> region(m.num_tets(), -1);
    region[2] = id;
    m.tet_fields.assign(kRegion, VTK_LONG_LONG, 1, region);
  };
  CHECK(defect([&](Mesh& m) { with_regions(m, 2, 1); }).empty());
  CHECK_THAT(defect([&](Mesh& m) { with_regions(m, -2, 1); }), Catch::Contains("is not a region id (>= 0) or -1"));
  CHECK_THAT(defect([&](Mesh& m) { with_regions(m, 2, 0); }), Catch::Contains("tet 2 is in region 2 but not marked"));
  CHECK_THAT(defect([&](Mesh& m) {
               std::vector<double> q(2 * m.num_tets(), 0.0);
               q[9] = -1;
               m.tet_fields.assign(kAcceptedQuality, VTK_DOUBLE, 2, q);
             }),
             Catch::Contains("AcceptedQuality: value -1.000000 at 4"));
}
