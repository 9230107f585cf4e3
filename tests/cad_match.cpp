#include "cad_match.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "error.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

const std::string kStore = std::string(REMESH_DATA_DIR) + "/store.geo";

Mesh demo_mesh(const Comm& comm, double scale = 1) {
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  for (auto& x : mesh.coords) x *= scale;
  return mesh;
}

const PatchOnCad& patch(const CadMatch& match, std::int32_t id) {
  for (const auto& p : match.patches)
    if (p.patch == id) return p;
  FAIL("no patch " << id);
  return match.patches.front();
}

}  // namespace

TEST_CASE("cad match: the demo's patches by its physical groups, and found again from the walls alone",
          "[Parallel][cad_match]") {
  Comm comm;
  const Mesh mesh = demo_mesh(comm);
  Geometry store(kStore);
  const auto groups = store.groups();
  const auto by_groups = match_cad(store, mesh, comm, {});
  CHECK(by_groups.by_groups);
  CHECK(by_groups.scale == 1);
  for (std::int32_t id : {1, 2, 3}) {
    CHECK(patch(by_groups, id).faces == groups.at(id));
    CHECK(patch(by_groups, id).on_faces >= 0.98 * static_cast<double>(patch(by_groups, id).samples));
    CHECK(patch(by_groups, id).worst < 0.01);  // facets' chord error at the store's nose
  }
  // Without the groups: every face goes to the patch whose walls lie on it, the fins' small
  // tip faces (no sampled triangle lands on them) included; the same on any rank count.
  const auto by_walls = match_cad(store, mesh, comm, {true, 0});
  CHECK_FALSE(by_walls.by_groups);
  CHECK(by_walls.scale == 1);
  CHECK(by_walls.scale_found);
  for (std::int32_t id : {1, 2, 3}) CHECK(patch(by_walls, id).faces == groups.at(id));
  CHECK(store.patch_faces() == groups);
  const auto line = by_walls.summary("store.geo");
  CHECK(line.find("store.geo: scale 1 (found), patches by their walls: 1 -> 6 faces") == 0);
  CHECK(line.find('\n') == std::string::npos);
}

TEST_CASE("cad match: the CAD's unit is found from the walls, or taken as given", "[Parallel][cad_match]") {
  Comm comm;
  for (double scale : {1e-3, 1 / 25.4}) {
    INFO(scale);
    const Mesh mesh = demo_mesh(comm, scale);
    Geometry store(kStore);
    const auto match = match_cad(store, mesh, comm, {true, 0});
    CHECK(match.scale == scale);
    for (std::int32_t id : {1, 2, 3}) CHECK(patch(match, id).faces == store.groups().at(id));
    // Projections in the mesh's units: onto the store's cylinder (radius 0.17 CAD units).
    const auto on = store.on_surface(3, {1.5 * scale, 0.19 * scale, 0});
    REQUIRE(on);
    CHECK(std::hypot((*on)[0] - 1.5 * scale, (*on)[1] - 0.17 * scale, (*on)[2]) < 1e-9 * scale);
  }
  const Mesh in_mm = demo_mesh(comm, 1e3);
  Geometry store(kStore);
  CHECK(match_cad(store, in_mm, comm, {false, 1e3}).scale == 1e3);
  CHECK(test::error_of([&] {
          match_cad(store, in_mm, comm, {false, 1});
        }) == kStore +
                  ": no wall of the mesh lies on its faces (at --cad-scale 1): the CAD of another body, or walls "
                  "that moved since?");
}

TEST_CASE("cad match: a CAD of part of the walls serves those; one of another body is an error",
          "[Parallel][cad_match]") {
  Comm comm;
  const Mesh mesh = demo_mesh(comm);
  const auto folder = test::scratch_folder(comm, "cad_match");
  if (comm.rank() == 0) {
    // The far field alone, as a user's CAD of the box would be; and a box somewhere else.
    std::ofstream(folder + "/far.geo") << "SetFactory(\"OpenCASCADE\");\nBox(1) = {-6, -6, -7, 16, 12, 11};\n";
    std::ofstream(folder + "/elsewhere.geo") << "SetFactory(\"OpenCASCADE\");\nBox(1) = {40, 40, 40, 1, 2, 3};\n";
  }
  comm.barrier();
  Geometry far(folder + "/far.geo");
  const auto match = match_cad(far, mesh, comm, {});
  CHECK(patch(match, 1).faces.size() == 6);
  CHECK(patch(match, 2).faces.empty());
  CHECK(patch(match, 3).faces.empty());
  CHECK(patch(match, 3).on_faces == 0);
  CHECK(far.covers(1));
  CHECK_FALSE(far.covers(3));
  CHECK(match.summary("far.geo").find("; 3 -> own triangles (0 of ") != std::string::npos);
  Geometry elsewhere(folder + "/elsewhere.geo");
  CHECK(test::error_of([&] { match_cad(elsewhere, mesh, comm, {}); }) ==
        folder +
            "/elsewhere.geo: no wall of the mesh lies on its faces (at any usual unit scale): the CAD of "
            "another body, or walls that moved since?");
}
