#pragma once
// Graph partitioning with PT-Scotch (built against MPICH: see scripts/setup.sh).
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

struct PartitionOptions {
  int parts = 0;  // 0: one part per rank
  // Below this many tets per part, or with a rank holding no tet, PT-Scotch is not called
  // (partitioners are fragile on nearly empty graphs): tets are dealt out by global id.
  std::int64_t min_tets_per_part = 16;
};

// This rank's share of a distributed graph: vertices numbered contiguously rank after rank
// (this rank's first is the sum of the counts below it), edges by those global numbers, and
// symmetric.
struct DistributedGraph {
  std::vector<std::int64_t> offsets{0};  // compressed rows over the local vertices
  std::vector<std::int64_t> edges;
  std::vector<std::int64_t> weights;  // per local vertex; empty: all 1
  std::size_t vertices() const { return offsets.size() - 1; }
};

// A part for each local vertex, from PT-Scotch. `capacities` (one per part; empty: equal
// parts) are the relative weights the parts should receive. Collective; every rank must hold
// at least one vertex. The graph is taken (move it in): its 64-bit arrays are freed as they
// are narrowed to Scotch's width, before Scotch allocates its own.
std::vector<int> partition_graph(DistributedGraph graph, const Comm& comm, int parts,
                                 const std::vector<std::int64_t>& capacities = {});

// A graph held whole by one rank: compressed rows, symmetric, weights optional.
struct LocalGraph {
  std::vector<std::int64_t> offsets{0};
  std::vector<std::int64_t> edges;
  std::vector<std::int64_t> vertex_weights;  // empty: all 1
  std::vector<std::int64_t> edge_weights;    // per entry of edges; empty: all 1
  std::size_t vertices() const { return offsets.size() - 1; }
};

// A part for each vertex, from Scotch's sequential partitioner, balancing the vertex weights
// and cutting little edge weight. Not collective.
std::vector<int> partition_local_graph(const LocalGraph& graph, int parts);

// A part for every local tet (ghosts get their owner's part), balancing owned tets and
// cutting few faces: PT-Scotch on the distributed dual graph. `topology`: the caller's
// topology of this mesh state, else one is built. Collective.
std::vector<int> partition_tets(const Mesh& mesh, const Comm& comm, const PartitionOptions& options = {},
                                Topology* topology = nullptr);

// Parts by position in the global order of owned tets (rank by rank), as even as counts go:
// the cheap first spreading of a mesh read on one rank, before the real partitioning.
std::vector<int> parts_by_position(const Mesh& mesh, const Comm& comm);

// Parts by ranges of a Morton curve through the owned tets' centroids, about even in count:
// compact pieces (few ghosts) for a mesh whose tets come in file order, not in space, so the
// partitioner and the migrations after it do not carry a ghost layer as large as the mesh.
// Deterministic for a given mesh and rank count. Collective.
std::vector<int> parts_along_curve(const Mesh& mesh, const Comm& comm);

// Max over parts of the part's count, divided by the mean: 1 is perfect balance.
double imbalance(const std::vector<std::int64_t>& per_part);

}  // namespace remesh
