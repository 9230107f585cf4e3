#pragma once
// Exact overlap test of two tetrahedra, for the intersection check after motion.
#include <array>

#include "predicates.hpp"

namespace remesh {

using TetPoints = std::array<Point, 4>;

// True when no plane separates the two tets, i.e. they share more than contact: two tets that
// only touch (a common face, edge or node, or a touching face) do not overlap. Exact: a
// separating-axis test over the 44 candidate directions (4 + 4 face normals, 36 edge-edge
// cross products), every comparison a filtered exact sign. For non-degenerate tets this is
// "their interiors intersect"; a flat tet counts as overlapping a tet it cuts through.
bool tets_overlap(const TetPoints& a, const TetPoints& b);

}  // namespace remesh
