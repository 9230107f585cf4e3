#pragma once
// The remesh stage on one piece (paper section 5): every region's tets are cut out and the
// hole filled with the boundary kept exactly; a hole that cannot be filled (boundary defect,
// filler failure, failed verification) or whose fill is past the quality limits grows and is
// tried again, up to a limit. Validity is the only hard gate: when the limits are not met
// after the allowed attempts, the best valid attempt is kept if it is no worse than what it
// replaces (no_worse in the .cpp), else the region stays as it was if all its tets are valid
// (positive, not overlapping another after the motion); the tets past the limits of either
// are recorded in the cell array AcceptedQuality so that remesh-mark does not cut them out
// again while they stay as they are. Only a region with an invalid tet that no valid fill
// replaced fails. No communication: remesh-repartition put every region, with a margin of layers for
// enlargement, on one rank.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "comm.hpp"
#include "error.hpp"
#include "fill.hpp"
#include "mesh.hpp"
#include "sizing.hpp"
#include "cad_match.hpp"
#include "region_report.hpp"
#include "walls.hpp"

namespace remesh {

struct RemeshOptions {
  FillOptions fill;
  int max_enlarge = 3;
  // With walls.remesh, a hole's walls of a patch connected to a wall triangle remesh-mark
  // marked (RemeshMark on the triangle) are remeshed before the fill (walls.hpp).
  WallOptions walls;
  CadOptions cad;  // how --geometry's faces are matched to the patches (cad_match.hpp)
  double count_scale = 1;  // without a spec (ReplacedQuality::count_scale); fill_stage sets it
};

// A region that could not be filled: the message names it, its size and where it is.
struct RegionFailure : Error {
  using Error::Error;
};

// Replaces every region owned here by its fill. `region` per local tet (Region). The target
// size is the spec's if given, else the MeshSize point array interpolated in the removed tets.
// With options.walls.remesh, marked walls are remeshed first (on `geometry`'s CAD if given);
// their new triangles have global id -1, RemeshMark 0 and the patch they replace.
// Afterwards the piece has no ghosts (they are stale: merge rebuilds them); the nodes and tets
// it created have global id -1 (merge numbers them), RemeshMark 0 and Region -1, and
// Displacement is zero; the cell array AcceptedQuality exists (added with zeros if missing)
// and holds (lambda, kappa) of every new tet past the limits, 0 0 for the other new tets;
// a region kept as it was has RemeshMark 0 and Region -1 too, and its tets past the limits
// their own (lambda, kappa). Throws RegionFailure, and leaves `mesh` unchanged, if a region
// fails.
std::vector<RegionReport> remesh_regions(Mesh& mesh, const std::vector<GlobalId>& region, const RemeshOptions& options,
                                         const SizeSpec* spec, const Geometry* geometry = nullptr);
// The same with the run's filler (one Gmsh session per process), made from `options.fill`.
std::vector<RegionReport> remesh_regions(Mesh& mesh, const std::vector<GlobalId>& region, const RemeshOptions& options,
                                         const SizeSpec* spec, const HoleFiller& filler,
                                         const Geometry* geometry = nullptr);

}  // namespace remesh
