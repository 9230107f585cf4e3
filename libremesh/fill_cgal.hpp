#pragma once
// The CGAL backend of the hole filler (CGAL 5.5.1, as measured in DESIGN.md): the Delaunay
// triangulation of the boundary nodes; boundary triangles that are not Delaunay facets
// recovered by 2-3 and 3-2 flips that never destroy a boundary facet or edge already there;
// cells classified inside by parity from the infinite cells; the inside remeshed by
// tetrahedral_isotropic_remeshing with the boundary protected, at one target length per hole
// (5.5.1 evaluates a sizing function only at the origin). CGAL's heavy headers stay in
// fill_cgal.cpp.
#include <span>
#include <string>
#include <vector>

#include "fill.hpp"

namespace remesh {

// The one target edge length of a hole: the mean of the target sizes at its boundary nodes
// (no size factor: CGAL keeps edges within 4/5 and 4/3 of the target).
double cgal_target_length(std::span<const Point> points, const SizeAt& size);

// Boundary triangles that flips could not make facets of the triangulation: `near` holds their
// corners. An interface triangle goes away when the hole is enlarged around it; a wall
// triangle stays whatever is done, so the hole must go to Gmsh.
struct BoundaryNotRecovered : FillFailure {
  BoundaryNotRecovered(const std::string& what, std::vector<std::int32_t> corners, std::size_t walls)
      : FillFailure(what, std::move(corners)), walls_lost(walls) {}
  std::size_t walls_lost;
};

// The raw fill, measured, to be passed to finish_fill(). Throws BoundaryNotRecovered, or FillFailure for
// a boundary CGAL cannot triangulate at all (coplanar, or not separating inside from outside).
FilledHole cgal_fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                     const FillOptions& options);

}  // namespace remesh
