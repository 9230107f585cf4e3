#include "mesh.hpp"

#include <algorithm>

namespace remesh {

std::size_t Mesh::num_owned_tets() const {
  return static_cast<std::size_t>(std::count(tet_ghost.begin(), tet_ghost.end(), kOwned));
}

std::size_t Mesh::num_owned_tris() const {
  return static_cast<std::size_t>(std::count(tri_ghost.begin(), tri_ghost.end(), kOwned));
}

void Mesh::remove_ghosts() {
  std::vector<bool> keep_tet(num_tets()), keep_tri(num_tris());
  for (std::size_t t = 0; t < num_tets(); ++t) keep_tet[t] = tet_ghost[t] == kOwned;
  for (std::size_t t = 0; t < num_tris(); ++t) keep_tri[t] = tri_ghost[t] == kOwned;
  keep(keep_tet, keep_tri);
}

namespace {
template <class T>
void keep_entries(std::vector<T>& values, const std::vector<bool>& mask, std::size_t width) {
  std::size_t out = 0;
  for (std::size_t i = 0; i < mask.size(); ++i) {
    if (!mask[i]) continue;
    for (std::size_t k = 0; k < width; ++k) values[out * width + k] = values[i * width + k];
    ++out;
  }
  values.resize(out * width);
}

std::vector<LocalId> kept_indices(const std::vector<bool>& mask) {
  std::vector<LocalId> out;
  for (std::size_t i = 0; i < mask.size(); ++i)
    if (mask[i]) out.push_back(static_cast<LocalId>(i));
  return out;
}
}  // namespace

void Mesh::keep(const std::vector<bool>& keep_tet, const std::vector<bool>& keep_tri) {
  ++kept;
  keep_entries(tet_nodes, keep_tet, 4);
  keep_entries(tet_gid, keep_tet, 1);
  keep_entries(tet_ghost, keep_tet, 1);
  tet_fields.select(kept_indices(keep_tet));
  keep_entries(tri_nodes, keep_tri, 3);
  keep_entries(tri_gid, keep_tri, 1);
  keep_entries(tri_ghost, keep_tri, 1);
  keep_entries(tri_patch, keep_tri, 1);
  tri_fields.select(kept_indices(keep_tri));

  std::vector<bool> used(num_nodes(), false);
  for (auto n : tet_nodes) used[n] = true;
  for (auto n : tri_nodes) used[n] = true;
  std::vector<LocalId> renumber(num_nodes(), -1);
  LocalId next = 0;
  for (std::size_t n = 0; n < used.size(); ++n)
    if (used[n]) renumber[n] = next++;
  for (auto& n : tet_nodes) n = renumber[n];
  for (auto& n : tri_nodes) n = renumber[n];
  keep_entries(coords, used, 3);
  keep_entries(node_gid, used, 1);
  node_fields.select(kept_indices(used));
}


}  // namespace remesh
