#pragma once
// Load balance of a distributed mesh (paper section 2, step 4): owned tets and owned nodes per
// rank, and rebalancing with PT-Scotch when either is too uneven.
#include <cstdint>
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

struct MeshBalance {
  std::vector<std::int64_t> tets, nodes;  // per rank
  double tet_imbalance = 1, node_imbalance = 1;  // max / mean
  double worst() const { return tet_imbalance > node_imbalance ? tet_imbalance : node_imbalance; }
};

// `topology`: the caller's topology of this mesh state, else one is built. Collective.
MeshBalance measure_balance(const Mesh& mesh, const Comm& comm, Topology* topology = nullptr);

// Repartitions (PT-Scotch on the dual graph) and migrates; spreads the tets first when a rank
// owns none. Invalidates `topology`, the caller's of this mesh state, if given. Collective.
void rebalance(Mesh& mesh, const Comm& comm, Topology* topology = nullptr);

}  // namespace remesh
