#include "merge.hpp"

#include <algorithm>

#include "global_ids.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"

namespace remesh {

MergeCounts merge_filled(Mesh& mesh, const Comm& comm, Topology* topology, FilledPieces from) {
  mesh.remove_ghosts();
  auto unnumbered = [](const std::vector<GlobalId>& ids) {
    return static_cast<std::int64_t>(std::count_if(ids.begin(), ids.end(), [](GlobalId g) { return g < 0; }));
  };
  const std::int64_t nodes = unnumbered(mesh.node_gid), cells = unnumbered(mesh.tet_gid) + unnumbered(mesh.tri_gid);
  const FreeIds free = first_free_ids(mesh, comm);
  GlobalId next_node = claim_ids(nodes, free.node, comm), next_cell = claim_ids(cells, free.cell, comm);
  for (auto& g : mesh.node_gid)
    if (g < 0) g = next_node++;
  for (auto* ids : {&mesh.tet_gid, &mesh.tri_gid})
    for (auto& g : *ids)
      if (g < 0) g = next_cell++;
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  Halo tet_halo = rebuild_ghosts(mesh, comm);
  if (from == FilledPieces::InMemory)
    topo.invalidate(std::move(tet_halo));
  else
    topo.invalidate();
  validate_distributed(mesh, comm, &topo);
  return {comm.sum(nodes), comm.sum(cells), free.cell};
}

}  // namespace remesh
