#include "global_ids.hpp"

#include <algorithm>

namespace remesh {

FreeIds first_free_ids(const Mesh& mesh, const Comm& comm) {
  GlobalId node = -1, cell = -1;
  for (auto g : mesh.node_gid) node = std::max(node, g);
  for (auto g : mesh.tet_gid) cell = std::max(cell, g);
  for (auto g : mesh.tri_gid) cell = std::max(cell, g);
  return {comm.max(node) + 1, comm.max(cell) + 1};
}

GlobalId claim_ids(std::int64_t count, GlobalId first_free, const Comm& comm) {
  return first_free + comm.exclusive_scan(count);
}

}  // namespace remesh
