#pragma once
// Moving cells between ranks, and the ghost layer that follows from ownership. Split,
// repartition and balance all go through migrate().
#include <vector>

#include "adjacency.hpp"
#include "comm.hpp"
#include "halo.hpp"
#include "mesh.hpp"

namespace remesh {

// Sends every owned tet to dest[t] (entries of ghost tets are ignored), with its nodes, the
// boundary triangles on its faces and all their arrays, then rebuilds the ghost layer; returns
// the tet halo of the result (rebuild_ghosts). Collective. The result is deterministic for a
// given input and rank count.
Halo migrate(Mesh& mesh, const std::vector<int>& dest, const Comm& comm);

// Drops whatever ghosts the mesh has and adds every tet owned elsewhere that shares a node
// with an owned tet, with its nodes and triangles. Collective. Returns the tet halo of the
// result, the same as build_tet_halo would find, without its checks of pieces made elsewhere.
Halo rebuild_ghosts(Mesh& mesh, const Comm& comm);

// For each owned triangle, the owned tet it bounds. Throws if a triangle bounds no owned tet.
std::vector<LocalId> triangle_tets(const Mesh& mesh);
// The same with the mesh's node -> tets map at hand (a Topology's).
std::vector<LocalId> triangle_tets(const Mesh& mesh, const Csr& node_tets);

}  // namespace remesh
