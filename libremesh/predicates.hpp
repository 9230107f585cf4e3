#pragma once
// Exact geometric predicates (CGAL's filtered exact kernel). CGAL's headers are heavy, so
// they stay in predicates.cpp and nothing else includes them.
#include <array>

namespace remesh {

using Point = std::array<double, 3>;

// Sign of det(b - a, c - a, d - a): +1 for a positively oriented tet, 0 for a flat one.
// Exact for every input, unlike the floating-point determinant.
int orientation(const Point& a, const Point& b, const Point& c, const Point& d);

}  // namespace remesh
