#pragma once
// Global ids for entities a stage creates (new nodes and cells after a fill), without
// collisions and without a central counter: every rank claims a consecutive range above the
// largest id in use, ranges ordered by rank.
#include <cstdint>

#include "comm.hpp"
#include "mesh.hpp"

namespace remesh {

struct FreeIds {
  GlobalId node = 0;  // larger than every GlobalPointIds value on any rank
  GlobalId cell = 0;  // larger than every GlobalCellIds value (tets and triangles)
};

// Collective.
FreeIds first_free_ids(const Mesh& mesh, const Comm& comm);

// The first of `count` consecutive ids for this rank: first_free plus the counts of the
// ranks below. The same for a given input and rank count. Collective.
GlobalId claim_ids(std::int64_t count, GlobalId first_free, const Comm& comm);

}  // namespace remesh
