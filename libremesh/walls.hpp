#pragma once
// Remeshing the wall part of a hole's boundary (paper section 4), before the hole is filled
// against it: the wall triangles chosen are re-triangulated at the target size, the edges they
// share with the rest of the boundary (the interface to the kept tets, walls that stay) and
// the nodes on them unchanged. Feature curves inside (a change of Patch, or a dihedral angle
// between neighbouring wall triangles above the feature angle) are re-discretised first, their
// corners fixed; then the surfaces between them. New nodes lie on the old wall triangles (and
// feature nodes on the old feature polylines), or, with a Geometry, on its CAD surfaces and
// curves for the patches the CAD covers (cad_match.hpp). Every region is on one rank
// (remesh-repartition), so no wall group is cut by a rank boundary and the interfaces between
// ranks never move (the paper's first strategy).
//
// The method is local re-triangulation (split edges longer than 4/3 of the target, collapse
// those shorter than 4/5, flip towards Delaunay, smooth tangentially, project back), which keeps
// every orientation and needs no parametrisation of the surface.
#include <cstdint>
#include <span>
#include <vector>

#include "fill.hpp"
#include "hole.hpp"

namespace remesh {

class Geometry;

struct WallOptions {
  bool remesh = false;          // --remesh-walls
  double feature_angle = 30.0;  // degrees between the normals of neighbouring wall triangles
  int curve_rounds = 4;         // rounds on the feature curves alone, then
  int surface_rounds = 12;      // rounds on everything
  double sigma = 1.9;           // of the size criterion, for the report
};

// What remeshing a hole's walls did.
struct WallReport {
  std::int64_t old_triangles = 0, new_triangles = 0, new_nodes = 0;
  // The largest distance of a new wall node from the surface it must lie on (the CAD with a
  // Geometry, the old wall triangles without), and from the old wall triangles (how far the
  // re-approximation moved the wall).
  double max_distance = 0, max_shift = 0;
  // New wall triangles whose mean edge is within [h / sigma, sigma h] of the target (the mean
  // at their corners), as a fraction; and the extreme ratios.
  double size_conformity = 1, min_size_ratio = 0, max_size_ratio = 0;
  double volume_change = 0;  // of the hole, relative to it (set by the caller)
  // Projections onto the CAD that failed (Gmsh could not evaluate the face, or did not come
  // nearer than its samples): those points went onto the old wall triangles instead.
  std::int64_t cad_fallbacks = 0;
  std::int64_t unfolded_patches = 0;  // planar patch parts a fold was triangulated afresh in
  bool operator==(const WallReport&) const = default;
};

// A wall remeshing that did not give a usable surface (a projection onto the CAD folded a
// triangle, the new walls cross the hole's interface): the walls are kept as they were.
struct WallFailure : Error {
  using Error::Error;
};

// Replaces the triangles with a patch > 0 in `remeshed_patch` (one entry per boundary
// triangle; they must be walls) by a new triangulation at `size`, and returns the boundary
// with them: new nodes as wall_points, the old nodes no triangle uses any more dropped, the
// shells found again, new_wall_patch and new_wall_accepted_size set (replaced_walls is the
// caller's). The chosen triangles, part of a closed boundary (boundary_defect), are bounded by
// closed loops of kept edges. Throws Error if they are not a manifold surface (an edge of three
// of them), WallFailure if the result fails its checks (watertight with the kept boundary, no
// fold, no node off its surface). `folded` (per boundary triangle, or empty): the triangles
// remesh-mark found folded by the motion; the chosen part of their patch is triangulated
// afresh in its plane first (WallFailure if it is not planar or its outline crosses itself).
HoleBoundary remesh_walls(const HoleBoundary& boundary, std::span<const Point> points,
                          std::span<const std::int32_t> remeshed_patch, const SizeAt& size, const Geometry* geometry,
                          const WallOptions& options, WallReport& report, std::span<const char> folded = {});

}  // namespace remesh
