#pragma once
// Local adjacency in O(n): compressed rows, no hash maps of faces (a face is found by looking
// through the few tets around its lowest node).
#include <algorithm>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "cores.hpp"
#include "mesh.hpp"

namespace remesh {

// An edge between two nodes (indices >= 0) as one sortable key, the same either way round.
inline std::uint64_t edge_key(std::int32_t a, std::int32_t b) {
  if (a > b) std::swap(a, b);
  return (static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) << 32) | static_cast<std::uint32_t>(b);
}
// Its two nodes, the smaller first.
inline std::pair<std::int32_t, std::int32_t> edge_ends(std::uint64_t key) {
  return {static_cast<std::int32_t>(key >> 32), static_cast<std::int32_t>(key & 0xffffffffu)};
}

// Compressed sparse rows: row i is items[offset[i] .. offset[i+1]).
struct Csr {
  std::vector<std::int64_t> offset;
  std::vector<LocalId> items;
  std::size_t rows() const { return offset.empty() ? 0 : offset.size() - 1; }
  std::span<const LocalId> row(std::size_t i) const {
    return {items.data() + offset[i], static_cast<std::size_t>(offset[i + 1] - offset[i])};
  }
};

// Sorts records that each name a node below `nodes` (node_of(record)) as std::sort would, when
// that node is what they sort by first: a counting sort on the node, then each node's few
// records sorted (on `threads`, cores.hpp): one std::sort of a large fill's faces or edges
// costs about a second.
template <class Record, class NodeOf>
void sort_by_node(std::vector<Record>& records, std::size_t nodes, NodeOf node_of, int threads = 1) {
  std::vector<std::int64_t> offset(nodes + 1, 0);
  for (const auto& r : records) ++offset[static_cast<std::size_t>(node_of(r)) + 1];
  for (std::size_t n = 0; n < nodes; ++n) offset[n + 1] += offset[n];
  std::vector<Record> sorted(records.size());
  {
    std::vector<std::int64_t> cursor(offset.begin(), offset.end() - 1);
    for (const auto& r : records)
      sorted[static_cast<std::size_t>(cursor[static_cast<std::size_t>(node_of(r))]++)] = r;
  }
  parallel_for(threads, nodes, [&](std::size_t begin, std::size_t end, std::size_t) {
    for (std::size_t n = begin; n < end; ++n) std::sort(sorted.begin() + offset[n], sorted.begin() + offset[n + 1]);
  });
  records.swap(sorted);
}

// Tets around each of `nodes` nodes, tets given as four node indices each (a mesh's, or a
// fill's), in increasing tet order. A counting sort: no allocation per node.
Csr node_to_tets(std::span<const LocalId> tet_nodes, std::size_t nodes);
// The same with rows only for the nodes flagged in `only` (one flag per node); the others empty.
Csr node_to_tets(std::span<const LocalId> tet_nodes, std::size_t nodes, std::span<const std::uint8_t> only);

// Tets (owned and ghost) around each local node.
inline Csr node_to_tets(const Mesh& mesh) { return node_to_tets(mesh.tet_nodes, mesh.num_nodes()); }

// Distinct nodes sharing an edge with each local node.
Csr node_neighbours(const Mesh& mesh, const Csr& node_tets);

constexpr LocalId kNoNeighbour = -1;    // a boundary face, or the mesh ends here (ghost layer)
constexpr LocalId kNonManifold = -2;    // three or more tets share this face

// neighbour[4 t + f]: the tet across face f of tet t. Complete for owned tets, because every
// tet sharing a face with an owned tet shares its nodes and so is in the ghost layer. The faces
// are matched on `threads` (cores.hpp).
std::vector<LocalId> face_neighbours(const Mesh& mesh, int threads = 1);
// The same for the faces whose three nodes are all flagged in `nodes` (one flag per node); the
// other faces are not looked at and read kNoNeighbour. For a check of part of a mesh, where
// all of it was a third of the check.
std::vector<LocalId> face_neighbours(const Mesh& mesh, std::span<const std::uint8_t> nodes, int threads = 1);

// Which face of tet t has these three nodes (any order): the index of the vertex opposite
// it, or -1 if t has no such face.
int face_index(const Mesh& mesh, std::size_t t, const std::array<LocalId, 3>& nodes);

// The first tet that `accept`s and has the face with these nodes, or -1; the face index goes
// to *face.
template <class Accept>
LocalId find_tet_with_face(const Mesh& mesh, const Csr& node_tets, const std::array<LocalId, 3>& nodes, int* face,
                           Accept accept) {
  for (auto t : node_tets.row(std::min({nodes[0], nodes[1], nodes[2]}))) {
    if (!accept(t)) continue;
    const int f = face_index(mesh, static_cast<std::size_t>(t), nodes);
    if (f >= 0) {
      if (face) *face = f;
      return t;
    }
  }
  return -1;
}

inline LocalId find_tet_with_face(const Mesh& mesh, const Csr& node_tets, const std::array<LocalId, 3>& nodes,
                                  int* face = nullptr) {
  return find_tet_with_face(mesh, node_tets, nodes, face, [](LocalId) { return true; });
}

}  // namespace remesh
