#include "adjacency.hpp"

#include <algorithm>

namespace remesh {

Csr node_to_tets(const Mesh& mesh) {
  Csr csr;
  csr.offset.assign(mesh.num_nodes() + 1, 0);
  for (auto n : mesh.tet_nodes) ++csr.offset[n + 1];
  for (std::size_t i = 0; i < mesh.num_nodes(); ++i) csr.offset[i + 1] += csr.offset[i];
  csr.items.resize(mesh.tet_nodes.size());
  std::vector<std::int64_t> fill(csr.offset.begin(), csr.offset.end() - 1);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (auto n : mesh.tet(t)) csr.items[fill[n]++] = static_cast<LocalId>(t);
  return csr;
}

Csr node_neighbours(const Mesh& mesh, const Csr& node_tets) {
  Csr csr;
  csr.offset.assign(mesh.num_nodes() + 1, 0);
  std::vector<LocalId> seen(mesh.num_nodes(), -1);
  for (int pass = 0; pass < 2; ++pass) {
    std::fill(seen.begin(), seen.end(), -1);
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
      std::int64_t count = 0;
      for (auto t : node_tets.row(n))
        for (auto m : mesh.tet(t)) {
          if (m == static_cast<LocalId>(n) || seen[m] == static_cast<LocalId>(n)) continue;
          seen[m] = static_cast<LocalId>(n);
          if (pass == 1) csr.items[csr.offset[n] + count] = m;
          ++count;
        }
      if (pass == 0) csr.offset[n + 1] = csr.offset[n] + count;
    }
    if (pass == 0) csr.items.resize(csr.offset.back());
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

std::vector<LocalId> face_neighbours(const Mesh& mesh, const Csr& node_tets) {
  std::vector<LocalId> neighbour(4 * mesh.num_tets(), kNoNeighbour);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    for (int f = 0; f < 4; ++f) {
      if (neighbour[4 * t + f] != kNoNeighbour) continue;
      const auto key = sorted(tet_face(mesh, t, f));
      LocalId other = kNoNeighbour;
      int other_face = -1, matches = 0;
      for (auto s : node_tets.row(key[0])) {
        if (s == static_cast<LocalId>(t)) continue;
        const int f_other = face_index(mesh, static_cast<std::size_t>(s), key);
        if (f_other >= 0) {
          ++matches;
          other = s;
          other_face = f_other;
        }
      }
      if (matches == 1) {
        neighbour[4 * t + f] = other;
        neighbour[4 * static_cast<std::size_t>(other) + other_face] = static_cast<LocalId>(t);
      } else if (matches > 1) {
        neighbour[4 * t + f] = kNonManifold;
      }
    }
  }
  return neighbour;
}

}  // namespace remesh
