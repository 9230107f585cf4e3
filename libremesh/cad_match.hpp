#pragma once
// Which CAD faces each of a mesh's wall patches lies on, and in which unit the CAD is, found
// from the walls themselves: CAD arrives as it comes (STEP and IGES without physical groups,
// OpenCASCADE's millimetres against a mesh in metres, only the bodies while the far field and
// symmetry planes were made in the mesher).
//
// A fixed number of wall triangles per patch, chosen by a hash of their global ids (the same
// on any rank count), are projected onto the faces; a triangle is on a face when its centroid
// is within kOnFace of its longest edge (a facet's chord error on a curved face stays well
// below that, a wrong unit or another body far above it). The scale is the first of the usual
// ones (1, 1e-3, 1e-2, 1e-1, 1/25.4, 1/304.8, 10, 100, 1000, 25.4) at which the most triangles
// are on faces; a face belongs to the patch most of whose triangles lie on it, a patch is
// served by the CAD when at least half of its triangles do, and by its own triangles
// otherwise. With physical groups (and no --match-patches) a patch's faces are its group's and
// only the scale and the coverage are found.
#include <cstdint>
#include <string>
#include <vector>

#include "comm.hpp"
#include "geometry.hpp"
#include "json.hpp"
#include "mesh.hpp"

namespace remesh {

struct CadOptions {
  bool match_patches = false;  // --match-patches: by the walls even if the file has groups
  double scale = 0;            // --cad-scale: mesh units per CAD unit; 0: found
};

struct PatchOnCad {
  std::int32_t patch = 0;
  std::vector<int> faces;     // empty: served by its own triangles
  std::int64_t samples = 0;   // triangles tried
  std::int64_t on_faces = 0;  // of those, on a face
  double worst = 0;           // the largest distance of those on a face (mesh units)
};

struct CadMatch {
  double scale = 1;
  bool scale_found = false;  // by the match, not given
  bool by_groups = false;    // the patches' faces are the file's physical groups
  std::vector<PatchOnCad> patches;
  double seconds = 0;
  std::string summary(const std::string& file) const;  // one line
  Json json() const;
};

// Matches and assigns the result to `geometry`. Collective. Throws CollectiveError naming the
// file when no patch lies on the CAD (another body, or a unit off, or a --cad-scale that is).
CadMatch match_cad(Geometry& geometry, const Mesh& mesh, const Comm& comm, const CadOptions& options);

}  // namespace remesh
