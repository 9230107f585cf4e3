#include "adjacency.hpp"

#include <algorithm>

namespace remesh {

Csr node_to_tets(std::span<const LocalId> tet_nodes, std::size_t nodes) { return node_to_tets(tet_nodes, nodes, {}); }

Csr node_to_tets(std::span<const LocalId> tet_nodes, std::size_t nodes, std::span<const std::uint8_t> only) {
  const auto wanted = [&](LocalId n) { return only.empty() || only[static_cast<std::size_t>(n)]; };
  Csr csr;
  csr.offset.assign(nodes + 1, 0);
  for (auto n : tet_nodes)
    if (wanted(n)) ++csr.offset[static_cast<std::size_t>(n) + 1];
  for (std::size_t i = 0; i < nodes; ++i) csr.offset[i + 1] += csr.offset[i];
  csr.items.resize(static_cast<std::size_t>(csr.offset.back()));
  std::vector<std::int64_t> fill(csr.offset.begin(), csr.offset.end() - 1);
  for (std::size_t i = 0; i < tet_nodes.size(); ++i)
    if (wanted(tet_nodes[i]))
      csr.items[static_cast<std::size_t>(fill[static_cast<std::size_t>(tet_nodes[i])]++)] = static_cast<LocalId>(i / 4);
  return csr;
}

Csr node_neighbours(const Mesh& mesh, const Csr& node_tets) {
  // One pass, rows appended in node order: a counting pass first visited every tet around
  // every node twice, each visit a cache miss on a mesh of millions of tets.
  Csr csr;
  csr.offset.assign(mesh.num_nodes() + 1, 0);
  csr.items.reserve(14 * mesh.num_nodes());  // about what a tet mesh has per node
  std::vector<LocalId> seen(mesh.num_nodes(), -1);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    for (auto t : node_tets.row(n))
      for (auto m : mesh.tet(t)) {
        if (m == static_cast<LocalId>(n) || seen[m] == static_cast<LocalId>(n)) continue;
        seen[m] = static_cast<LocalId>(n);
        csr.items.push_back(m);
      }
    csr.offset[n + 1] = static_cast<std::int64_t>(csr.items.size());
  }
  return csr;
}

int face_index(const Mesh& mesh, std::size_t t, const std::array<LocalId, 3>& nodes) {
  const auto v = mesh.tet(t);
  int missing = -1, found = 0;
  for (int k = 0; k < 4; ++k) {
    if (v[k] == nodes[0] || v[k] == nodes[1] || v[k] == nodes[2])
      ++found;
    else
      missing = k;
  }
  return found == 3 ? missing : -1;
}

// Every face once per tet, bucketed by its smallest corner (a counting sort), then sorted by
// the other two within its bucket: the tets of one face are then adjacent. Matching each face
// against the tets around its first corner, or one global sort of the faces, cost several
// times more; each bucket holds a few dozen.
std::vector<LocalId> face_neighbours(const Mesh& mesh, int threads) { return face_neighbours(mesh, {}, threads); }

std::vector<LocalId> face_neighbours(const Mesh& mesh, std::span<const std::uint8_t> nodes, int threads) {
  const auto looked_at = [&](const std::array<LocalId, 3>& face) {
    return nodes.empty() || (nodes[face[0]] && nodes[face[1]] && nodes[face[2]]);
  };
  struct Face {
    std::uint64_t rest;  // the face's middle and largest corner as one key: compared as two
                         // ids, the buckets' sorts made the whole slower
    LocalId tet;
    int face;
  };
  const auto key_of = [](LocalId middle, LocalId largest) {
    return static_cast<std::uint64_t>(static_cast<std::uint32_t>(middle)) << 32 | static_cast<std::uint32_t>(largest);
  };
  const std::size_t tets = mesh.num_tets();
  std::vector<std::int64_t> offset(mesh.num_nodes() + 1, 0);
  for (std::size_t t = 0; t < tets; ++t)
    for (int f = 0; f < 4; ++f)
      if (const auto key = sorted(tet_face(mesh, t, f)); looked_at(key)) ++offset[static_cast<std::size_t>(key[0]) + 1];
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) offset[n + 1] += offset[n];
  std::vector<Face> faces(static_cast<std::size_t>(offset.back()));
  {
    std::vector<std::int64_t> cursor(offset.begin(), offset.end() - 1);
    for (std::size_t t = 0; t < tets; ++t)
      for (int f = 0; f < 4; ++f) {
        const auto key = sorted(tet_face(mesh, t, f));
        if (!looked_at(key)) continue;
        faces[static_cast<std::size_t>(cursor[static_cast<std::size_t>(key[0])]++)] = {key_of(key[1], key[2]),
                                                                                     static_cast<LocalId>(t), f};
      }
  }
  // Each face is in the bucket of its lowest node alone: the buckets write disjoint entries.
  std::vector<LocalId> neighbour(4 * tets, kNoNeighbour);
  parallel_for(threads, mesh.num_nodes(), [&](std::size_t begin, std::size_t end_node, std::size_t) {
    for (std::size_t n = begin; n < end_node; ++n) {
      const auto first = faces.begin() + offset[n], last = faces.begin() + offset[n + 1];
      std::sort(first, last, [](const Face& a, const Face& b) { return a.rest < b.rest; });
      for (auto k = first; k != last;) {
        auto end = k + 1;
        while (end != last && end->rest == k->rest) ++end;
        if (end - k == 2) {
          neighbour[4 * static_cast<std::size_t>(k->tet) + k->face] = (k + 1)->tet;
          neighbour[4 * static_cast<std::size_t>((k + 1)->tet) + (k + 1)->face] = k->tet;
        } else if (end - k > 2) {
          for (auto m = k; m != end; ++m) neighbour[4 * static_cast<std::size_t>(m->tet) + m->face] = kNonManifold;
        }
        k = end;
      }
    }
  });
  return neighbour;
}

}  // namespace remesh
