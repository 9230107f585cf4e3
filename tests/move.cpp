#include "move.hpp"

#include <catch2/catch.hpp>
#include <cmath>

#include "check.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "mark.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"

using namespace remesh;

namespace {
Point displacement(const Mesh& mesh, std::size_t n) {
  const Field* d = mesh.node_fields.find(kDisplacement);
  return {d->value(n, 0), d->value(n, 1), d->value(n, 2)};
}

// Per node, the patches of the triangles at it (a node of a ghost triangle counts too).
std::vector<std::vector<int>> node_patches(const Mesh& mesh) {
  std::vector<std::vector<int>> patches(mesh.num_nodes());
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    for (auto n : mesh.tri(s))
      if (std::find(patches[n].begin(), patches[n].end(), mesh.tri_patch[s]) == patches[n].end())
        patches[n].push_back(mesh.tri_patch[s]);
  return patches;
}

// The volume a closed patch encloses (divergence theorem over its owned triangles).
double enclosed_volume(const Mesh& mesh, int patch, const Comm& comm) {
  double volume = 0;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_patch[s] != patch || mesh.tri_ghost[s] != kOwned) continue;
    const auto v = mesh.tri(s);
    const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]);
    volume +=
        (a[0] * (b[1] * c[2] - b[2] * c[1]) - a[1] * (b[0] * c[2] - b[2] * c[0]) + a[2] * (b[0] * c[1] - b[1] * c[0])) /
        6;
  }
  return comm.sum(volume);
}
}  // namespace

TEST_CASE("a patch moves rigidly and the volume follows within the decay distance; other walls stay",
          "[Parallel][move]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  const auto patches = node_patches(mesh);
  // Patch 1 is the side x = 0: move it by +0.05 in x; nodes within 0.5 follow, fading out.
  RigidMotion motion;
  motion.patch = 1;
  motion.translate = {0.05, 0, 0};
  motion.decay = 0.5;
  std::vector<double> before = mesh.coords;
  const auto result = move_patch(mesh, motion, comm);
  CHECK(result.patch_nodes == 25);
  CHECK(result.max_displacement == Approx(0.05));
  // Within 0.5 of x = 0 and on the other sides (y, z = 0 or 1), not on patch 1: 3 columns of
  // x (0.25, 0.5 is at w = 0... only 0.25) by the 16 border nodes of a 5 x 5 section.
  CHECK(result.held_nodes == 16);
  CHECK(result.slid_nodes == 0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const double x = before[3 * n];
    const auto d = displacement(mesh, n);
    const double t = x / 0.5;
    const bool on_moving = std::count(patches[n].begin(), patches[n].end(), 1) > 0;
    const double w = on_moving ? 1.0 : !patches[n].empty() ? 0.0 : t < 1 ? (1 - t) * (1 - t) * (1 + 2 * t) : 0.0;
    CHECK(d[0] == Approx(0.05 * w).margin(1e-15));
    CHECK(d[1] == 0.0);
    CHECK(mesh.coords[3 * n] - before[3 * n] == Approx(d[0]).margin(1e-15));
    if (!on_moving && !patches[n].empty())
      for (int k = 0; k < 3; ++k) CHECK(mesh.coords[3 * n + k] == before[3 * n + k]);  // bitwise
  }
  CHECK(check_mesh(mesh, comm).valid());  // a small smooth motion keeps the mesh valid
}

TEST_CASE("sliding patches follow the motion within their plane, and along the line of two", "[Parallel][move]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  const auto patches = node_patches(mesh);
  RigidMotion motion;
  motion.patch = 1;                    // x = 0
  motion.translate = {0.05, 0, 0.04};  // into the cube and up
  motion.decay = 0.5;
  motion.slide = {5, 3};  // z = 0 and y = 0
  const std::vector<double> before = mesh.coords;
  const auto result = move_patch(mesh, motion, comm);
  CHECK(result.slid_nodes == 7);  // at x = 0.25: 5 on z = 0, 5 on y = 0, one on both
  CHECK(result.held_nodes == 9);  // the rest of the section's border: y = 1 or z = 1
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const auto& at = patches[n];
    if (at.empty() || std::count(at.begin(), at.end(), 1)) continue;
    const auto d = displacement(mesh, n);
    const double t = before[3 * n] / 0.5;
    const double w = t < 1 ? (1 - t) * (1 - t) * (1 + 2 * t) : 0.0;
    const bool slides = std::all_of(at.begin(), at.end(), [](int p) { return p == 3 || p == 5; });
    CHECK(d[0] == Approx(slides ? 0.05 * w : 0.0).margin(1e-15));
    CHECK(d[1] == 0.0);
    const bool on_floor = std::count(at.begin(), at.end(), 5) > 0;
    // On z = 0 the rise is taken out exactly; on y = 0 alone it stays (in that plane).
    CHECK(d[2] == Approx(slides && !on_floor ? 0.04 * w : 0.0).margin(1e-15));
    if (on_floor) CHECK(mesh.coords[3 * n + 2] == 0.0);
  }
  CHECK(check_mesh(mesh, comm).valid());

  RigidMotion bent = motion;
  Mesh curved = test::split_cube(4, comm);
  for (std::size_t n = 0; n < curved.num_nodes(); ++n)  // one node of z = 0's inside lifted
    if (before[3 * n + 2] == 0 && before[3 * n] == 0.5 && before[3 * n + 1] == 0.5) curved.coords[3 * n + 2] = 0.01;
  CHECK_THROWS_WITH(move_patch(curved, bent, comm), Catch::Contains("--slide: patch 5 is not planar"));
  bent.slide = {7};
  CHECK_THROWS_WITH(move_patch(curved, bent, comm), Catch::Contains("--slide: patch 7 has no triangles"));
  bent.slide = {1};
  CHECK_THROWS_WITH(move_patch(curved, bent, comm), Catch::Contains("--slide: patch 1 is the moving patch"));
}

TEST_CASE("a moved store keeps its volume and the pylon beside it does not move", "[Parallel][move]") {
  Comm comm;
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  const auto patches = node_patches(mesh);
  const double store = enclosed_volume(mesh, 3, comm);
  const std::vector<double> before = mesh.coords;
  // The store down and pitched about its middle; the decay reaches the pylon (patch 2).
  const auto result = move_patch(mesh, RigidMotion{3, {0, 0, -0.05}, 4.0, {0, 1, 0}, {1.5, 0, 0}, 0.3, {}}, comm);
  CHECK(result.held_nodes > 0);
  CHECK(std::abs(enclosed_volume(mesh, 3, comm) - store) <= 1e-12 * std::abs(store));
  std::int64_t pylon_moved = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (std::count(patches[n].begin(), patches[n].end(), 2) && !std::count(patches[n].begin(), patches[n].end(), 3))
      for (int k = 0; k < 3; ++k) pylon_moved += mesh.coords[3 * n + k] != before[3 * n + k];
  CHECK(comm.sum(pylon_moved) == 0);
}

TEST_CASE("rotation about a point and accumulated displacement", "[Parallel][move]") {
  Comm comm;
  Mesh mesh = test::split_cube(2, comm);
  RigidMotion quarter;
  quarter.patch = 5;  // z = 0
  quarter.degrees = 90;
  quarter.axis = {0, 0, 1};
  quarter.about = {0.5, 0.5, 0};
  const std::vector<double> start = mesh.coords;
  move_patch(mesh, quarter, comm);
  move_patch(mesh, quarter, comm);  // half a turn in all, recorded as one displacement
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const auto d = displacement(mesh, n);
    if (start[3 * n + 2] == 0) {
      CHECK(mesh.coords[3 * n] == Approx(1 - start[3 * n]).margin(1e-14));
      CHECK(mesh.coords[3 * n + 1] == Approx(1 - start[3 * n + 1]).margin(1e-14));
    }
    for (int k = 0; k < 3; ++k) CHECK(mesh.coords[3 * n + k] - d[k] == Approx(start[3 * n + k]).margin(1e-14));
  }
  // Half a turn of the bottom face alone inverts the tets on it.
  CHECK(count_inverted(mesh, comm) > 0);
  RigidMotion none;
  none.patch = 99;
  CHECK_THROWS_WITH(move_patch(mesh, none, comm), Catch::Contains("patch 99 has no triangles"));
}
