#pragma once
// The on-disk contract of docs/file-format.md, checked where a mesh enters a tool: finite
// coordinates, cells with distinct corners, boundary patches above 0, and every array the stages rely on (the
// point arrays Displacement and MeshSize, the cell arrays RemeshMark, Region and
// AcceptedQuality) of the right kind, with finite values in their ranges. A piece that breaks it
// is refused with the first problem found, so no stage works on silent garbage.
#include <string>

#include "mesh.hpp"

namespace remesh {

// The first way the piece breaks the contract, as a phrase ("tet 12 repeats node 7"), or "".
// Only what one piece shows; what needs every piece (ids, shared nodes) is validate_distributed.
std::string contract_defect(const Mesh& piece);

}  // namespace remesh
