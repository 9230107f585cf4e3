#pragma once
// Oversized regions cut into parts that several ranks fill. The paper remeshes a region on the
// one processor holding it, so one large region keeps every other processor waiting. Here a
// planned region (a region with its margin) whose work exceeds `split_above` times the mean work
// per part is cut along its own tet graph (Scotch) into as many parts as that mean work gives,
// of equal fill work (the tets each removes and those its fill is to make); each part is then
// placed like a region. The faces between two parts stay: both fills keep them, so the
// two sides meet. Such a face must be valid, which the faces of a tangled region are not: the
// cut's nodes that only the region uses are first moved where a smooth deformation of the last
// valid mesh puts them, the cut runs between tets that are positive there, every cut face is
// checked not to cross the region's surface or another, and a cut that would pinch a part at a
// node or an edge is moved off it (split.cpp). The nodes of the cut faces are 1 in the Float64
// point array RegionCut (a new node of the fill gets a blend, below 1 unless all its old
// neighbours are on the cut); the fills accept poor tets touching them without growing (a
// second pass remeshes there), and after the fill the second pass (mark_near_cuts, then colour,
// repartition, fill and merge as usual) remeshes the tets around them, so that nothing is left
// of the cut; where that pass split again, a third one, unsplit, goes over its cuts (cycle.cpp).
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "comm.hpp"
#include "predicates.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

constexpr const char* kRegionCut = "RegionCut";
// Float64 cell array: SplitResult::removed_per_implied, for the parts' fills.
constexpr const char* kCountPerImplied = "CountPerImplied";

struct SplitOptions {
  // Times the mean work per part; 0: never split.
  double split_above = 1.2;
  // Nor below this many tets with the margin: below, the host's cut and the passes over the
  // cuts cost more than the fill they spread (docs/design.md, "Split").
  std::int64_t min_tets = 1000000;
  // Nor into fewer parts than this: the host's serial cut costs a large share of the region's
  // fill on one rank, so two parts leave the cycle as long or longer (docs/design.md, "Split").
  int min_parts = 3;
};

struct RegionSplit {
  GlobalId region = -1;    // the planned region
  std::int64_t tets = 0;   // its tets, margin included: the work the plan balances
  int parts = 1;           // non-empty parts it was cut into; 1: left whole, for `why`
  std::string why;
  // Marked tets of its largest cluster of tets never cut apart (split.cpp): the tangled core
  // around a moving body with its room, which one part takes whole.
  std::int64_t largest_cluster = 0;
  int tries = 0;  // cuts made: a cut that pinched a part or crossed itself is made again
};

struct SplitResult {
  std::vector<GlobalId> region;   // per local tet: regions after the split (-1 unmarked)
  std::vector<GlobalId> planned;  // per local tet: planned regions after the split
  std::vector<double> cut_node;  // per local node: 1 on a face between two parts, else 0
  // Cut nodes the cut moved (local node, its new point): see the top of this file.
  std::vector<std::pair<LocalId, Point>> moved;
  // Per local tet: in a part of a cut region, the region's removed tets per tet its target
  // implies (the cell array CountPerImplied), else 0.
  std::vector<double> removed_per_implied;
  std::vector<RegionSplit> splits;     // every region that was over the threshold, by id
  std::int64_t cut_faces = 0;
  int regions_cut() const;
};

// `region`: colour_regions' ids per local tet; `planned`: the same with their margins
// (regions_with_margin), or `region` itself. Every part's marked tets make one region per
// face-connected piece, its id the smallest cell id among them (what remesh-colour would
// give), and the part is one planned region. Results do not depend on the rank count for a
// given `parts`. Collective.
SplitResult split_oversized_regions(const Mesh& mesh, const std::vector<GlobalId>& region,
                                    const std::vector<GlobalId>& planned, int parts, const SplitOptions& options,
                                    const Comm& comm, Topology& topology);

// Puts the cut's nodes where split_oversized_regions moved them; Displacement, if present,
// grows by as much, so the last valid mesh stays where it was.
void move_cut_nodes(Mesh& mesh, const std::vector<std::pair<LocalId, Point>>& moved);

// The second pass over a cut: RemeshMark 64 (near a cut) on every tet with a node whose
// RegionCut is 1,
// then `layers` node layers grown around them (16), all other tets 0. Returns the marked tets.
// Collective.
std::int64_t mark_near_cuts(Mesh& mesh, int layers, const Comm& comm, Topology& topology);

}  // namespace remesh
