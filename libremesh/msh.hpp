#pragma once
// Gmsh .msh import (formats 2.2 and 4.1, ASCII or binary), through the Gmsh library.
#include <filesystem>

#include "mesh.hpp"

namespace remesh {

// Tetrahedra become the volume, triangles the boundary with their physical surface tag as
// patch (the entity tag where a surface has no physical group); points and lines are dropped
// and other element types refused. Ids are Gmsh's node and element tags.
Mesh read_msh(const std::filesystem::path& file);

}  // namespace remesh
