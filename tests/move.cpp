#include <catch2/catch.hpp>

#include <cmath>

#include "check.hpp"
#include "mark.hpp"
#include "move.hpp"
#include "support.hpp"

using namespace remesh;

namespace {
Point displacement(const Mesh& mesh, std::size_t n) {
  const Field* d = mesh.node_fields.find(kDisplacement);
  return {d->value(n, 0), d->value(n, 1), d->value(n, 2)};
}
}  // namespace

TEST_CASE("a patch moves rigidly and the volume follows within the decay distance", "[Parallel][move]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  // Patch 1 is the side x = 0: move it by +0.05 in x; nodes within 0.5 follow, fading out.
  RigidMotion motion;
  motion.patch = 1;
  motion.translate = {0.05, 0, 0};
  motion.decay = 0.5;
  std::vector<double> before = mesh.coords;
  const auto result = move_patch(mesh, motion, comm);
  CHECK(result.patch_nodes == 25);
  CHECK(result.max_displacement == Approx(0.05));
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const double x = before[3 * n];
    const auto d = displacement(mesh, n);
    const double t = x / 0.5;
    const double w = t < 1 ? (1 - t) * (1 - t) * (1 + 2 * t) : 0.0;
    CHECK(d[0] == Approx(0.05 * w).margin(1e-15));
    CHECK(d[1] == 0.0);
    CHECK(mesh.coords[3 * n] - before[3 * n] == Approx(d[0]).margin(1e-15));
  }
  CHECK(check_mesh(mesh, comm).valid());  // a small smooth motion keeps the mesh valid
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
