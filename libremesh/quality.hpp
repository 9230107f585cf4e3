#pragma once
// The paper's element quality measures (section 3), with the two corrections of DESIGN.md so
// that the regular tetrahedron scores exactly 1, plus dihedral angles.
#include "predicates.hpp"

namespace remesh {

constexpr double kPi = 3.14159265358979323846;

double signed_volume(const Point& a, const Point& b, const Point& c, const Point& d);

// Smallest inner angle of a triangle, in degrees (0 for a degenerate one).
double triangle_min_angle(const Point& a, const Point& b, const Point& c);

// The mean of a tet's six edge lengths.
double mean_edge_length(const Point& a, const Point& b, const Point& c, const Point& d);

// Sliver value lambda = (sqrt(2)/12) lavg^3 / V, lavg the mean edge length. 1 for the regular
// tet, growing without bound as the tet flattens; infinite for V <= 0.
double sliver(const Point& a, const Point& b, const Point& c, const Point& d);

// Skewness kappa = cbrt(Videal(l) / V), Videal(l) = (sqrt(2)/12) l^3, l = R / sqrt(3/8) with R
// the circumradius. 1 for the regular tet; infinite for V <= 0.
double skewness(const Point& a, const Point& b, const Point& c, const Point& d);

// The least badness, max(lambda / max_sliver, kappa / max_skewness), of any tet standing on the
// triangle a b c (over all apexes; searched on a grid about the triangle, then refined: an
// upper bound, within about a percent of the least). A fill keeps every wall triangle and puts
// one tet on each: where this passes 1, no fill of any hole meets the limits there.
double best_badness_on(const Point& a, const Point& b, const Point& c, double max_sliver, double max_skewness);

// Radius ratio 3 r / R (inscribed over circumscribed sphere radius): 1 for the regular tet,
// 0 for a flat one; 0 for V <= 0.
double radius_ratio(const Point& a, const Point& b, const Point& c, const Point& d);

struct DihedralRange {
  double min = 180.0;  // degrees
  double max = 0.0;
};
DihedralRange dihedral_angles(const Point& a, const Point& b, const Point& c, const Point& d);

}  // namespace remesh
