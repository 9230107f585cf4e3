#pragma once
// CGNS, the format CFD tools exchange meshes in, through Debian's libcgns (serial HDF5, 32-bit
// cgsize_t: up to 2^31 - 1 nodes and elements per zone).
//
// Reading: one base, unstructured zones of TETRA_4 cells with TRI_3 boundary sections. A
// boundary triangle's patch is the BC_t that covers it (by element list or range, or by a
// vertex list holding its three corners), named by the BC's family where it has one, else by
// the BC's name; a triangle no BC covers takes its section's name. Patch ids count the names in
// the order they are met. Zones meet at Abutting1to1 vertex connectivities, whose vertices
// become one node. Ids: nodes and elements are numbered zone after zone from 1, so that the
// ids are CGNS's own within a one-zone file.
//
// Writing: one base, one zone, one TETRA_4 section, and per patch a TRI_3 section, a BC_t
// over its element range and a Family_t, all under the patch's name (PatchNames, else
// "patch_<id>"), so names survive a round trip. Rank 0 writes the file; the other ranks send
// it their nodes and cells in bounded chunks. Node and cell arrays are not written.
#include <filesystem>

#include "comm.hpp"
#include "mesh.hpp"
#include "msh.hpp"

namespace remesh {

// Streams the file into `sink` (see msh.hpp); throws Error naming the file and the problem.
void read_cgns(const std::filesystem::path& file, MeshSink& sink);

// Writes the distributed mesh (ghosts ignored) as one CGNS file, atomically. Collective.
void write_cgns(const Mesh& mesh, const std::filesystem::path& file, const Comm& comm);

}  // namespace remesh
