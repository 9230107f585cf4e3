#pragma once
// Bringing a serial mesh file into the distributed pipeline without holding it on one rank.
//
// Rank 0 reads the file in one sequential pass and, every few megabytes, deals what it has read
// out to the ranks: nodes to the rank their id names (id mod ranks: a directory), tets in file
// order by an even share of the count the headers announce, triangles to the directory of
// their smallest node. The ranks then fetch the coordinates their tets use from the
// directory, and each triangle travels to a rank holding a tet it bounds. No rank holds more
// than its share plus one batch; the real partition follows (partition.hpp, migrate.hpp).
#include <filesystem>
#include <functional>

#include "comm.hpp"
#include "mesh.hpp"
#include "msh.hpp"

namespace remesh {

struct ImportOptions {
  // Bytes of records rank 0 reads before dealing them out.
  std::size_t batch_bytes = std::size_t{32} << 20;
};

// The mesh `read` hands to its sink (called on rank 0 only), spread over the ranks: every tet
// owned once with its nodes, every triangle beside a tet it bounds, no ghosts, the file's ids.
// Errors of the file (`name` in their message: what `read` throws, duplicate or unknown node
// ids, duplicate element ids, a triangle on no tet, no tets at all) reach every rank as the
// same CollectiveError. Collective.
Mesh import_mesh(const std::string& name, const std::function<void(MeshSink&)>& read, const Comm& comm,
                 const ImportOptions& options = {});

// A Gmsh .msh (msh.hpp), CGNS file (cgns.hpp) or serial .vtu (vtu_stream.hpp), by its
// extension, streamed as above.
Mesh import_file(const std::filesystem::path& file, const Comm& comm, const ImportOptions& options = {});

}  // namespace remesh
