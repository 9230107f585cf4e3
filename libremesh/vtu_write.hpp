#pragma once
// Writing a distributed mesh as docs/file-format.md lays it out: NAME.pvtu plus NAME_<i>.vtu
// beside it, appended raw binary, piece i written by rank i, each renamed into place from a
// temporary name and the .pvtu last, so a .pvtu that exists is complete.
#include <filesystem>

#include "comm.hpp"
#include "mesh.hpp"

namespace remesh {

struct WriteOptions {
  bool compress = false;  // zlib instead of raw appended data
};

// Writes every rank's part as one piece. Collective.
void write_pvtu(const Mesh& mesh, const std::filesystem::path& pvtu, const Comm& comm,
                const WriteOptions& options = {});

}  // namespace remesh
