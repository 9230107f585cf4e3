#include <catch2/catch.hpp>

#include <vtkType.h>

#include "adjacency.hpp"
#include "halo.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"
#include "topology.hpp"

using namespace remesh;

namespace {
bool same(const Halo& a, const Halo& b) { return a.owner == b.owner && a.send == b.send && a.recv == b.recv; }
}  // namespace

TEST_CASE("a topology answers what fresh builds answer, built once per mesh state", "[Parallel][topology]") {
  const Comm comm;
  Mesh mesh = test::split_cube(5, comm);
  Topology topology(mesh, comm);
  const auto& neighbours = topology.face_neighbours();
  CHECK(neighbours == face_neighbours(mesh));
  CHECK(&topology.face_neighbours() == &neighbours);  // the same array, not built again
  CHECK(topology.node_tets().items == node_to_tets(mesh).items);
  CHECK(same(topology.tet_halo(), build_tet_halo(mesh, comm, build_node_halo(mesh, comm))));
  CHECK(same(topology.node_halo(), build_node_halo(mesh, comm)));

  // Arrays added to the mesh do not change its state.
  mesh.tet_fields.assign("Extra", VTK_DOUBLE, 1, std::vector<double>(mesh.num_tets(), 1.0));
  CHECK_NOTHROW(topology.tet_halo());

  // A migration does: used without invalidate() the topology refuses, then it answers anew.
  std::vector<int> part(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) part[t] = static_cast<int>(mesh.tet_gid[t] % comm.size());
  migrate(mesh, part, comm);
  CHECK_THROWS_WITH(topology.face_neighbours(), Catch::Contains("without Topology::invalidate()"));
  topology.invalidate();
  CHECK(topology.face_neighbours() == face_neighbours(mesh));
  CHECK(same(topology.tet_halo(), build_tet_halo(mesh, comm, build_node_halo(mesh, comm))));
}

TEST_CASE("the halos the reader built serve the cycle's topology", "[Parallel][topology]") {
  const Comm comm;
  const auto folder = test::scratch_folder(comm, "topology-halos");
  write_pvtu(test::split_cube(4, comm), folder + "/cube.pvtu", comm);
  Halos halos;
  const Mesh mesh = read_pvtu(folder + "/cube.pvtu", comm, PieceCount::OnePerRank, Validation::Full, &halos);
  const Halo fresh_nodes = build_node_halo(mesh, comm), fresh_tets = build_tet_halo(mesh, comm, fresh_nodes);
  CHECK(same(halos.nodes, fresh_nodes));
  CHECK(same(halos.tets, fresh_tets));
  Topology topology(mesh, comm, std::move(halos));
  CHECK(same(topology.tet_halo(), fresh_tets));
  CHECK(same(topology.node_halo(), fresh_nodes));
  Halos wrong;
  CHECK_THROWS(Topology(mesh, comm, std::move(wrong)));  // sized for no mesh
}
