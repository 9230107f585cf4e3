#include <catch2/catch.hpp>

#include "balance.hpp"
#include "check.hpp"
#include "migrate.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("an uneven mesh is measured and rebalanced with its content kept", "[Parallel][balance]") {
  Comm comm;
  Mesh mesh = test::cube_mesh(6, comm);  // everything on rank 0
  const auto digest = content_digest(mesh, comm);
  rebuild_ghosts(mesh, comm);
  const auto before = measure_balance(mesh, comm);
  CHECK(before.tets[0] == 6 * 216);
  CHECK(before.nodes[0] == 343);
  CHECK(before.tet_imbalance == Approx(comm.size()));
  rebalance(mesh, comm);
  const auto after = measure_balance(mesh, comm);
  CHECK(after.tet_imbalance < 1.05);
  CHECK(after.node_imbalance < 1.25);
  std::int64_t nodes = 0;
  for (auto n : after.nodes) nodes += n;
  CHECK(nodes == 343);  // every node owned exactly once
  CHECK(content_digest(mesh, comm) == digest);
  CHECK(check_mesh(mesh, comm).valid());
}
