#pragma once
// The byte layout of a piece's appended data, checked before VTK reads it.
#include <filesystem>

namespace remesh {

// VTK's reader trusts a piece's header: a byte order or header type that does not match the
// appended data (a damaged or hand-edited file) makes it read sizes from the wrong bytes and
// crash. So the appended blocks are checked first: a little-endian file, each block's header
// of the type named, every block inside the file, and the blocks following each other as
// VTK's writer lays them out (the offsets say where each begins). Throws Error naming the file.
void check_appended_layout(const std::filesystem::path& file);

}  // namespace remesh
