#pragma once
// A region of a plane, bounded by closed loops of directed edges, triangulated afresh: the
// constrained Delaunay triangulation of the loops' points (no new point), the triangles inside
// the loops only, each turning the way the loops do around the region (the region on the left
// of every edge). For a wall the motion folded within its plane (walls.hpp): local operations
// keep orientations and cannot untangle it; a triangulation of its outline can. CGAL's, in a
// translation unit of its own.
#include <array>
#include <cstdint>
#include <span>
#include <vector>

namespace remesh {

// `points` in the plane's own coordinates; `edges` (from, to) index them. Throws Error if two
// points coincide, the loops cross, or the region is not on the left of every edge (loops that
// are not closed or turn the wrong way).
std::vector<std::array<std::int32_t, 3>> triangulate_plane_region(std::span<const std::array<double, 2>> points,
                                                                  std::span<const std::array<std::int32_t, 2>> edges);

}  // namespace remesh
