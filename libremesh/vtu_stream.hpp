#pragma once
// A serial .vtu read without holding it: each array is decoded front to back, a block at a
// time, and the nodes and cells go to a MeshSink record by record (import.hpp spreads them
// over the ranks as they come). It reads what VTK's XML writer, meshio and ParaView write:
// appended data raw or base64, inline binary (base64) or ASCII, uncompressed or zlib blocks,
// UInt32 or UInt64 headers, one piece.
#include <filesystem>

#include "msh.hpp"

namespace remesh {

// Whether read_vtu streams `file`: false for what it leaves to VTK's reader (vtu_read.hpp),
// a compressor other than zlib (LZ4, LZMA), big-endian data or several pieces; true for a
// file it will read or refuse itself. Throws Error if the file cannot be opened.
bool vtu_streamable(const std::filesystem::path& file);

// Points become nodes (ids: GlobalPointIds, else their position), tetra (10) and triangle
// (5) cells tets and triangles (ids: GlobalCellIds, else their position; a triangle's patch
// from Patch or another writer's patch array, else 1), ghost cells are skipped, every other
// point and cell array travels with its records, RemeshHistory, PatchNames and ReferenceTets
// with the field data. Throws Error naming the file and what is wrong with it.
void read_vtu(const std::filesystem::path& file, MeshSink& sink);

}  // namespace remesh
