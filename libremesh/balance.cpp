#include "balance.hpp"

#include "halo.hpp"
#include "migrate.hpp"
#include "partition.hpp"

namespace remesh {

MeshBalance measure_balance(const Mesh& mesh, const Comm& comm) {
  const auto halo = build_node_halo(mesh, comm);
  std::int64_t owned_nodes = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) owned_nodes += halo.owned(n, comm);
  MeshBalance b;
  b.tets = comm.allgather(static_cast<std::int64_t>(mesh.num_owned_tets()));
  b.nodes = comm.allgather(owned_nodes);
  b.tet_imbalance = imbalance(b.tets);
  b.node_imbalance = imbalance(b.nodes);
  return b;
}

void rebalance(Mesh& mesh, const Comm& comm) {
  if (comm.min(static_cast<std::int64_t>(mesh.num_owned_tets())) == 0) migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
}

}  // namespace remesh
