#pragma once
// Mending a fill where it is poor, in place: the fill's own tets around its poor tets are cut
// out again and that small hole is filled anew, its boundary (faces of the fill's other tets
// and of the hole) kept exactly; the rest of the fill stays as it was. What a mesher leaves
// poor is mostly a few tets in one spot (often on wall triangles), so mending the spots costs
// a few small fills where filling the whole hole again, or enlarging it, costs as much as the
// first fill.
#include <functional>
#include <span>

#include "fill.hpp"

namespace remesh {

// Fills one small hole (a spot's boundary and its points) in the given round (0 first);
// throws FillFailure when it cannot.
using SpotFiller = std::function<FilledHole(const HoleBoundary&, std::span<const Point>, int round)>;

struct SpotRepairReport {
  int spots = 0;   // cut out and tried
  int mended = 0;  // whose new tets were better than the ones they replaced, and replaced them
};

// Tries every poor spot of `filled` (a fill of `boundary`, measured), for up to three rounds:
// the poor tets with every tet that shares a node with them (and one node layer more in each
// later round), each face-connected group one spot. A spot's new tets replace its old ones only
// if they are valid (the spot filler's verification) and their worst is better than the old
// ones' worst, so the fill never gets worse. Re-measures the fill when anything changed.
SpotRepairReport repair_poor_spots(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                                   const FillOptions& options, const SpotFiller& fill_spot);

// Closes the gaps a mesher left inside a fill (gap_faces): the fill's tets within a node layer
// of a gap's corners (more layers where that spot's boundary is not fillable as it is) are cut
// out and the spot, the gap with them, filled anew by `fill_spot` (round 0), its boundary kept;
// its new tets are taken whatever their quality, as the fill was not valid without them.
// Returns how many spots it filled, and re-measures the fill when it changed; gaps it could
// not close stay (fill_defect names them).
int close_gaps(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
               const SpotFiller& fill_spot, int threads = 1);

}  // namespace remesh
