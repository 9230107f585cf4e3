#pragma once
// Moving cells between ranks, and the ghost layer that follows from ownership. Split,
// repartition and balance all go through migrate().
#include <vector>

#include "adjacency.hpp"
#include "comm.hpp"
#include "mesh.hpp"

namespace remesh {

// Sends every owned tet to dest[t] (entries of ghost tets are ignored), with its nodes, the
// boundary triangles on its faces and all their arrays, then rebuilds the ghost layer.
// Collective. The result is deterministic for a given input and rank count.
void migrate(Mesh& mesh, const std::vector<int>& dest, const Comm& comm);

// Drops whatever ghosts the mesh has and adds every tet owned elsewhere that shares a node
// with an owned tet, with its nodes and triangles. Collective.
void rebuild_ghosts(Mesh& mesh, const Comm& comm);

// For each owned triangle, the owned tet it bounds. Throws if a triangle bounds no owned tet.
std::vector<LocalId> triangle_tets(const Mesh& mesh);
// The same with the mesh's node -> tets map at hand (a Topology's).
std::vector<LocalId> triangle_tets(const Mesh& mesh, const Csr& node_tets);

}  // namespace remesh
