#pragma once
// Constrained repartitioning (paper section 5): afterwards every region lies wholly on one
// rank, and ranks are balanced both in mesh size and in remeshing work. See repartition.cpp
// for how that is reached with PT-Scotch's single vertex weight.
#include <cstdint>
#include <string>
#include <vector>

#include "colour.hpp"
#include "comm.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

struct RepartitionOptions {
  int parts = 0;              // 0: one per rank
  double tolerance = 1.05;    // an imbalance (max / mean) this good needs no repair
};

struct RepartitionPlan {
  std::vector<int> part;  // per local tet (ghosts agree with owners)
  std::string method;  // "kept" (regions to the rank owning most of them, the rest diffused),
                       // "graph" (regions agglomerated) or "repaired" (regions dealt, rest fitted)
  double tet_imbalance = 1, node_imbalance = 1, work_imbalance = 1;
  std::vector<std::int64_t> tets, nodes, work;  // per part
  std::int64_t moving = 0;                      // tets whose part is not their rank
  std::vector<GlobalId> oversized;              // regions larger than a fair share of the work
  double other_worst = 0;  // worst imbalance of the plan not taken (0: only one was tried)
};

struct RegionInfo {
  GlobalId id;
  std::int64_t tets;       // owned tets over all ranks
  int host;                // lowest rank owning one of its tets
  int keeper;              // rank owning most of its tets (the lowest of those on a tie)
  std::int64_t kept_tets;  // how many the keeper owns
};
// Every region of `region` (ids per local tet) with its size, host and keeper, on every rank,
// sorted by id. Collective.
std::vector<RegionInfo> region_infos(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm);

// Work of a region: its tet count (what the fill will remove; the size spec's estimate of what
// it creates is not used yet). `region` per local tet as colour_regions gives it. Collective.
// `topology`: the caller's topology of this mesh state, else one is built.
RepartitionPlan plan_repartition(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm,
                                 const RepartitionOptions& options = {}, Topology* topology = nullptr);

// The per-part tet, node and work counts of a part assignment, and their imbalances. Collective.
void measure_plan(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm, RepartitionPlan& plan,
                  int parts, Topology& topology);

// Throws unless every region's tets are owned by one rank and its id is the smallest cell id
// among its tets (remesh-colour's). Collective.
void verify_regions_local(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm);

// Regions grown by `layers` node layers and coloured again (grown regions that touch become
// one): planning with these keeps that margin around each region on its rank, so the fill can
// enlarge a failing region without reaching another rank. Collective.
std::vector<GlobalId> regions_with_margin(const Mesh& mesh, const std::vector<GlobalId>& region, int layers,
                                          const Comm& comm, Topology* topology = nullptr);

// Each region with a margin of its own, `layers` node layers: a tet within reach of several
// regions goes to the one reaching it in the fewest layers, the smallest id on a tie, so that
// no margin joins two regions and the plan can put each on a rank of its own. A fill's
// enlargement then stops where its region's share ends, if the other region is on another
// rank: for regions whose tets are valid as they are (the last pass over the cuts), which are
// then kept rather than failing. Planned ids are the regions' own. Collective.
std::vector<GlobalId> regions_with_own_margins(const Mesh& mesh, const std::vector<GlobalId>& region, int layers,
                                               const Comm& comm, Topology* topology = nullptr);

// The Region array as ids per local tet; throws if the mesh has none.
std::vector<GlobalId> region_ids(const Mesh& mesh);

}  // namespace remesh
