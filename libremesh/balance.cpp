#include "balance.hpp"

#include "halo.hpp"
#include "migrate.hpp"
#include "partition.hpp"

namespace remesh {

MeshBalance measure_balance(const Mesh& mesh, const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  const Halo& halo = shared_or_own(topology, own, mesh, comm).node_halo();
  std::int64_t owned_nodes = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) owned_nodes += halo.owned(n, comm);
  MeshBalance b;
  b.tets = comm.allgather(static_cast<std::int64_t>(mesh.num_owned_tets()));
  b.nodes = comm.allgather(owned_nodes);
  b.tet_imbalance = imbalance(b.tets);
  b.node_imbalance = imbalance(b.nodes);
  return b;
}

void rebalance(Mesh& mesh, const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  if (comm.min(static_cast<std::int64_t>(mesh.num_owned_tets())) == 0)
    topo.invalidate(migrate(mesh, parts_by_position(mesh, comm), comm));
  const auto part = partition_tets(mesh, comm, {}, &topo);
  topo.invalidate(migrate(mesh, part, comm));
}

}  // namespace remesh
