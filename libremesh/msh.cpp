#include "msh.hpp"

#include <unordered_map>

#include "error.hpp"
#include "gmsh_session.hpp"

namespace remesh {

namespace {

constexpr int kGmshTriangle = 2;
constexpr int kGmshTetrahedron = 4;
constexpr int kGmshLine = 1;
constexpr int kGmshPoint = 15;

}  // namespace

Mesh read_msh(const std::filesystem::path& file) {
  const std::string name = file.string();
  GmshSession session;
  try {
    gmsh::open(name);
  } catch (const std::string& e) {
    throw Error(name + ": " + e);
  } catch (const std::exception& e) {
    throw Error(name + ": " + e.what());
  }
  if (const auto last = GmshSession::last_error(); !last.empty()) throw Error(name + ": " + last);

  std::vector<std::size_t> node_tags;
  std::vector<double> xyz, parametric;
  gmsh::model::mesh::getNodes(node_tags, xyz, parametric, -1, -1, false, false);
  Mesh mesh;
  std::unordered_map<std::size_t, LocalId> index;
  index.reserve(node_tags.size());
  for (std::size_t k = 0; k < node_tags.size(); ++k) {
    if (!index.emplace(node_tags[k], static_cast<LocalId>(mesh.num_nodes())).second) continue;
    mesh.node_gid.push_back(static_cast<GlobalId>(node_tags[k]));
    mesh.coords.insert(mesh.coords.end(), xyz.begin() + 3 * k, xyz.begin() + 3 * k + 3);
  }
  auto local = [&](std::size_t tag) {
    auto it = index.find(tag);
    if (it == index.end()) throw Error(name + ": an element refers to unknown node " + std::to_string(tag));
    return it->second;
  };

  gmsh::vectorpair entities;
  gmsh::model::getEntities(entities);
  std::unordered_map<int, std::string> names;
  for (const auto& [dim, tag] : entities) {
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> element_tags, element_nodes;
    gmsh::model::mesh::getElements(types, element_tags, element_nodes, dim, tag);
    std::int32_t patch = tag;
    if (dim == 2) {
      std::vector<int> physicals;
      gmsh::model::getPhysicalGroupsForEntity(dim, tag, physicals);
      if (!physicals.empty()) {
        patch = physicals.front();
        std::string physical_name;
        gmsh::model::getPhysicalName(dim, patch, physical_name);
        if (!physical_name.empty()) names.emplace(patch, physical_name);
      }
      if (patch <= 0) throw Error(name + ": surface " + std::to_string(tag) + " has a non-positive patch id");
    }
    for (std::size_t k = 0; k < types.size(); ++k) {
      const int type = types[k];
      if (type == kGmshLine || type == kGmshPoint) continue;
      if (!(type == kGmshTetrahedron && dim == 3) && !(type == kGmshTriangle && dim == 2))
        throw Error(name + ": unsupported element type " + std::to_string(type) + " on entity (" +
                    std::to_string(dim) + ", " + std::to_string(tag) +
                    "); only linear tetrahedra (4) and triangles (2) are accepted");
      const auto& tags = element_tags[k];
      const auto& nodes = element_nodes[k];
      if (type == kGmshTetrahedron) {
        for (std::size_t e = 0; e < tags.size(); ++e) {
          mesh.tet_gid.push_back(static_cast<GlobalId>(tags[e]));
          for (int v = 0; v < 4; ++v) mesh.tet_nodes.push_back(local(nodes[4 * e + v]));
        }
      } else {
        for (std::size_t e = 0; e < tags.size(); ++e) {
          mesh.tri_gid.push_back(static_cast<GlobalId>(tags[e]));
          mesh.tri_patch.push_back(patch);
          for (int v = 0; v < 3; ++v) mesh.tri_nodes.push_back(local(nodes[3 * e + v]));
        }
      }
    }
  }
  if (mesh.tet_gid.empty()) throw Error(name + ": contains no tetrahedra");
  mesh.tet_ghost.assign(mesh.num_tets(), kOwned);
  mesh.tri_ghost.assign(mesh.num_tris(), kOwned);
  for (const auto& [id, text] : names) mesh.patch_names.push_back(std::to_string(id) + "=" + text);
  std::sort(mesh.patch_names.begin(), mesh.patch_names.end());
  // Drops nodes no element uses (Gmsh keeps the nodes of geometric points and curves).
  mesh.keep(std::vector<bool>(mesh.num_tets(), true), std::vector<bool>(mesh.num_tris(), true));
  return mesh;
}

}  // namespace remesh
