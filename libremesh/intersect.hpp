#pragma once
// Exact overlap test of two tetrahedra, for the intersection check after motion.
#include <array>
#include <cstdint>
#include <span>
#include <utility>
#include <vector>

#include "predicates.hpp"

namespace remesh {

using TetPoints = std::array<Point, 4>;

// True when no plane separates the two tets, i.e. they share more than contact: two tets that
// only touch (a common face, edge or node, or a touching face) do not overlap. Exact: a
// separating-axis test over the 44 candidate directions (4 + 4 face normals, 36 edge-edge
// cross products), every comparison a filtered exact sign. For non-degenerate tets this is
// "their interiors intersect"; a flat tet counts as overlapping a tet it cuts through.
bool tets_overlap(const TetPoints& a, const TetPoints& b);

// Whether the tets' bounding boxes are apart (touching counts as apart): then they do not
// overlap. Exact on double coordinates, and a dozen comparisons.
bool boxes_apart(const TetPoints& a, const TetPoints& b);

// Pairs of triangles of a surface that meet in more than a surface mesh allows: two triangles
// may share a node or an edge and nothing else, and a triangle with collinear corners is a
// pair with itself. `triangles` holds three indices into `points` per triangle. Exact. Stops
// after `limit` pairs (the fill only needs to know whether there is one).
std::vector<std::pair<std::int32_t, std::int32_t>> surface_self_intersections(std::span<const Point> points,
                                                                            std::span<const std::int32_t> triangles,
                                                                            std::size_t limit = 1);

}  // namespace remesh
