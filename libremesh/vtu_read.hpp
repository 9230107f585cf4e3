#pragma once
// Reading partitioned VTU files as docs/file-format.md lays them out (NAME.pvtu plus
// NAME_<i>.vtu beside it, piece i read by rank i), and serial meshes (.vtu, Gmsh .msh) for
// splitting. Every piece is checked against the format before it is used.
#include <filesystem>
#include <string>
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

enum class PieceCount {
  OnePerRank,  // the input must have exactly one piece per rank; ghosts are kept
  Any,         // rank r reads pieces r, r + size, ...; ghosts are dropped (split, balance)
};

// The piece files a .pvtu names, resolved against its folder; throws (naming the file) if it
// is not a PUnstructuredGrid, or a piece path is absolute or leaves the folder.
std::vector<std::filesystem::path> pvtu_pieces(const std::filesystem::path& pvtu);

enum class Validation {
  Full,        // shared nodes, cell ids and ghosts checked across pieces
  Unnumbered,  // remesh-fill's output: new entities have id -1, no ghosts; the reader checks them later
};

// Reads a distributed mesh and validates it across pieces. Collective; every rank throws the
// same CollectiveError on bad input. With `halos` (and Validation::Full), the node and tet
// halos the validation built are handed back, for a Topology of the mesh as read.
Mesh read_pvtu(const std::filesystem::path& pvtu, const Comm& comm, PieceCount count,
               Validation validation = Validation::Full, Halos* halos = nullptr);

// The cross-piece checks read_pvtu makes: shared nodes' coordinates, cell ids owned once,
// ghosts matching their owners, every triangle on a tet. Collective. `topology`: the caller's
// topology of this mesh state, which keeps the halos the checks build, else they are dropped.
void validate_distributed(const Mesh& mesh, const Comm& comm, Topology* topology = nullptr);

// Rank 0's arrays (names, types, widths) and field data (RemeshHistory, PatchNames,
// ReferenceTets) on every rank, the same text the readers agree on: `mesh`'s arrays become
// empty ones of that layout. Collective.
void broadcast_layout(Mesh& mesh, const Comm& comm);

// Reads a serial mesh (.vtu, Gmsh .msh 2.2/4.1) on rank 0; the other ranks get an empty mesh
// with the same arrays. Without GlobalPointIds/GlobalCellIds the ids are the file's own node
// and element tags (msh) or positions (vtu). Collective.
Mesh read_serial(const std::filesystem::path& file, const Comm& comm);

// A serial .vtu read on this rank alone (a background mesh, replicated on every rank).
Mesh read_vtu_here(const std::filesystem::path& file);

// Any supported input, spread over the ranks as it is read: .pvtu (with PieceCount::Any),
// .msh, .cgns or .vtu (import.hpp); a .vtu that vtu_stream.hpp leaves to VTK (an LZ4 or LZMA
// compressor, several pieces) is read on rank 0 (read_serial).
Mesh read_any(const std::filesystem::path& file, const Comm& comm);

}  // namespace remesh
