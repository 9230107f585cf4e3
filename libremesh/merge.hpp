#pragma once
// Stitching filled pieces back into one consistent distributed mesh (the paper's "merge"):
// the nodes and cells a fill created (global id -1) get ids above every id in use, ranges
// claimed by prefix sums in rank order; the ghost layer is rebuilt from ownership; the pieces
// are validated against each other.
#include <cstdint>

#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

struct MergeCounts {
  std::int64_t new_nodes = 0, new_cells = 0;  // global
  GlobalId first_new_cell = 0;                // every new cell's id is this or above
};

// Where the filled pieces come from. Read: files, perhaps of another run or another tool, whose
// cell ids and ghosts are checked across pieces again (build_tet_halo's rendezvous over every
// cell id). InMemory: this run's own fill, whose ids were checked when read and whose new ids
// merge claims itself; the tet halo then comes from the ghost rebuild, without a rendezvous.
// Shared nodes' coordinates and the boundary triangles are checked either way.
enum class FilledPieces { Read, InMemory };

// Collective. Deterministic for a given input and rank count. Throws CollectiveError if the
// pieces do not fit together. `topology`: the caller's, invalidated, then keeping the halos
// the validation builds (for the check after, which needs them too).
MergeCounts merge_filled(Mesh& mesh, const Comm& comm, Topology* topology = nullptr,
                         FilledPieces from = FilledPieces::Read);

}  // namespace remesh
