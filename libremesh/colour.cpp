#include "colour.hpp"

#include <vtkType.h>

#include <algorithm>
#include <numeric>
#include <unordered_map>

#include "adjacency.hpp"
#include "halo.hpp"
#include "mark.hpp"
#include "union_find.hpp"

namespace remesh {

std::vector<bool> marked_tets(const Mesh& mesh) {
  const Field* f = mesh.tet_fields.find(kRemeshMark);
  if (!f) throw Error(std::string("no cell array ") + kRemeshMark + " (run remesh-mark first)");
  std::vector<bool> marked(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) marked[t] = f->value(t) != 0;
  return marked;
}

Colouring colour_regions(const Mesh& mesh, const std::vector<bool>& marked, const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const auto& neighbour = topo.face_neighbours();
  // The components inside this rank do not change between rounds: find them once.
  UnionFind components(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (!marked[t]) continue;
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour[4 * t + f];
      if (n >= 0 && marked[n]) components.join(t, static_cast<std::size_t>(n));
    }
  }
  Colouring out;
  out.region.assign(mesh.num_tets(), -1);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (marked[t]) out.region[t] = mesh.tet_gid[t];
  const Halo& halo = topo.tet_halo();
  auto smaller = [](GlobalId a, GlobalId b) { return (a < 0 || (b >= 0 && b < a)) ? b : a; };
  while (true) {
    // Each component takes the smallest colour any of its tets has.
    std::unordered_map<std::size_t, GlobalId> best;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      if (!marked[t]) continue;
      auto [it, added] = best.emplace(components.find(t), out.region[t]);
      if (!added) it->second = std::min(it->second, out.region[t]);
    }
    std::int64_t changed = 0;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      if (!marked[t]) continue;
      const GlobalId colour = best.at(components.find(t));
      changed += colour != out.region[t];
      out.region[t] = colour;
    }
    // Owners take the smallest colour of their copies; copies take the owner's.
    std::vector<GlobalId> before = out.region;
    halo.reduce(comm, out.region, smaller);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) changed += before[t] != out.region[t];
    if (comm.sum(changed) == 0) break;
    ++out.rounds;
  }
  return out;
}

std::vector<RegionSummary> summarise_regions(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm) {
  std::unordered_map<GlobalId, RegionSummary> mine;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned || region[t] < 0) continue;
    auto [it, added] = mine.emplace(region[t], RegionSummary{});
    RegionSummary& r = it->second;
    if (added) {
      r.id = region[t];
      r.lo = r.hi = mesh.point(mesh.tet(t)[0]);
    }
    ++r.tets;
    for (auto n : mesh.tet(t)) {
      const auto p = mesh.point(n);
      for (int k = 0; k < 3; ++k) {
        r.lo[k] = std::min(r.lo[k], p[k]);
        r.hi[k] = std::max(r.hi[k], p[k]);
      }
    }
  }
  // Each region's parts meet at its id's home, which merges them and tells every rank.
  std::vector<std::vector<RegionSummary>> to_home(comm.size());
  for (const auto& [id, r] : mine) to_home[static_cast<std::size_t>(id % comm.size())].push_back(r);
  const auto at_home = comm.exchange(to_home);
  std::unordered_map<GlobalId, RegionSummary> merged;
  for (const auto& r : at_home.data) {
    auto [it, added] = merged.emplace(r.id, r);
    if (added) continue;
    it->second.tets += r.tets;
    for (int k = 0; k < 3; ++k) {
      it->second.lo[k] = std::min(it->second.lo[k], r.lo[k]);
      it->second.hi[k] = std::max(it->second.hi[k], r.hi[k]);
    }
  }
  std::vector<std::vector<RegionSummary>> to_all(comm.size());
  for (const auto& [id, r] : merged)
    for (int k = 0; k < comm.size(); ++k) to_all[k].push_back(r);
  auto all = comm.exchange(to_all).data;
  std::sort(all.begin(), all.end(), [](const RegionSummary& a, const RegionSummary& b) { return a.id < b.id; });
  return all;
}

void store_regions(Mesh& mesh, const std::vector<GlobalId>& region) {
  mesh.tet_fields.assign(kRegion, VTK_LONG_LONG, 1, region);
  mesh.tri_fields.assign(kRegion, VTK_LONG_LONG, 1, std::vector<GlobalId>(mesh.num_tris(), -1));
}

}  // namespace remesh
