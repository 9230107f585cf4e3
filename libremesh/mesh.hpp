#pragma once
// One rank's part of a distributed tetrahedral mesh, struct-of-arrays.
//
// Ownership, as docs/file-format.md defines it: every tet is owned by exactly one rank; a rank also
// holds, as ghosts, every tet owned elsewhere that shares a node with one of its owned tets.
// A boundary triangle lives with the tet it bounds and has that tet's ghost state. A node is
// present wherever a tet using it is; its owner is the lowest rank owning a tet that uses it
// (see halo.hpp).
#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "field.hpp"

namespace remesh {

using GlobalId = std::int64_t;
using LocalId = std::int32_t;

constexpr std::uint8_t kOwned = 0;
constexpr std::uint8_t kGhost = 1;  // vtkDataSetAttributes::DUPLICATECELL

struct Mesh {
  // Nodes.
  std::vector<double> coords;  // x, y, z per node
  std::vector<GlobalId> node_gid;
  FieldSet node_fields;

  // Tets: four local node indices each, positively oriented when valid.
  std::vector<LocalId> tet_nodes;
  std::vector<GlobalId> tet_gid;
  std::vector<std::uint8_t> tet_ghost;
  FieldSet tet_fields;

  // Boundary triangles: three local node indices each, with their patch.
  std::vector<LocalId> tri_nodes;
  std::vector<GlobalId> tri_gid;
  std::vector<std::uint8_t> tri_ghost;
  std::vector<std::int32_t> tri_patch;
  FieldSet tri_fields;  // same arrays as tet_fields: on disk both are cell data

  std::vector<std::string> history;      // RemeshHistory, one line per tool run
  std::vector<std::string> patch_names;  // PatchNames, "id=name"
  // ReferenceTets: the tet count fills without a size spec keep the mesh at (fill_stage sets
  // it at the first such fill); 0: none yet.
  std::int64_t reference_tets = 0;

  // How many times keep() ran: a Topology tells a changed state by it, as a keep() compacts in
  // place and may leave every size as it was (a migration that moves nothing).
  std::uint64_t kept = 0;

  std::size_t num_nodes() const { return node_gid.size(); }
  std::size_t num_tets() const { return tet_gid.size(); }
  std::size_t num_tris() const { return tri_gid.size(); }
  std::size_t num_owned_tets() const;
  std::size_t num_owned_tris() const;

  std::span<const LocalId, 4> tet(std::size_t t) const {
    return std::span<const LocalId, 4>(tet_nodes.data() + 4 * t, 4);
  }
  std::span<const LocalId, 3> tri(std::size_t t) const {
    return std::span<const LocalId, 3>(tri_nodes.data() + 3 * t, 3);
  }
  std::array<double, 3> point(LocalId n) const {
    return {coords[3 * n], coords[3 * n + 1], coords[3 * n + 2]};
  }

  // Drops ghost tets and triangles and the nodes only they used.
  void remove_ghosts();
  // Keeps the tets and triangles flagged in the masks (and the nodes they use), in order.
  void keep(const std::vector<bool>& keep_tet, const std::vector<bool>& keep_tri);
};

// The corners of face f of a tet (the face opposite its corner f), ordered so that the face's
// normal points out of a positively oriented tet.
inline constexpr int kTetFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

// Local node indices of face f of tet t, as kTetFaces orders them.
inline std::array<LocalId, 3> tet_face(const Mesh& mesh, std::size_t t, int f) {
  const auto v = mesh.tet(t);
  return {v[kTetFaces[f][0]], v[kTetFaces[f][1]], v[kTetFaces[f][2]]};
}

// The face's node indices sorted ascending: the key under which two tets share it. Inline,
// by three compare-exchanges, not a call to std::sort: merges and checks call it per face.
inline std::array<LocalId, 3> sorted(std::array<LocalId, 3> face) {
  if (face[0] > face[1]) std::swap(face[0], face[1]);
  if (face[1] > face[2]) std::swap(face[1], face[2]);
  if (face[0] > face[1]) std::swap(face[0], face[1]);
  return face;
}

}  // namespace remesh
