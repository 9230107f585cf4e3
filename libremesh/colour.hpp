#pragma once
// Regions: the face-connected components of marked tets (paper section 5). Coloured in an
// advancing front inside each rank, then owners and ghost copies trade colours in rounds until
// a global reduction says nothing changed. A region's id is the smallest GlobalCellIds among
// its tets, so it does not depend on the rank count or the partition.
#include <array>
#include <cstdint>
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

constexpr const char* kRegion = "Region";

struct RegionSummary {
  GlobalId id = -1;
  std::int64_t tets = 0;
  std::array<double, 3> lo{}, hi{};  // bounding box of its nodes
};

struct Colouring {
  std::vector<GlobalId> region;  // per local tet (ghosts too): region id, -1 if unmarked
  std::int64_t rounds = 0;
};

// `marked` per local tet, ghosts equal to owners. `topology`: the caller's topology of this mesh
// state, else one is built. Collective.
Colouring colour_regions(const Mesh& mesh, const std::vector<bool>& marked, const Comm& comm,
                         Topology* topology = nullptr);

// Every region's size and box, sorted by id, on every rank (regions are few next to tets:
// this is a list of regions, not of cells). Collective.
std::vector<RegionSummary> summarise_regions(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm);

// The RemeshMark array as flags per local tet; throws if the mesh has none.
std::vector<bool> marked_tets(const Mesh& mesh);

// Stores `region` as the Int64 cell array Region (-1 on triangles).
void store_regions(Mesh& mesh, const std::vector<GlobalId>& region);

}  // namespace remesh
