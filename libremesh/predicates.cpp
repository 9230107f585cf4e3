#include "predicates.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

namespace remesh {

namespace {
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
Kernel::Point_3 cgal(const Point& p) { return {p[0], p[1], p[2]}; }
}  // namespace

int orientation(const Point& a, const Point& b, const Point& c, const Point& d) {
  // CGAL::orientation(p, q, r, s) is POSITIVE when s lies on the positive side of (p, q, r),
  // which is the sign of det(q - p, r - p, s - p).
  return static_cast<int>(CGAL::orientation(cgal(a), cgal(b), cgal(c), cgal(d)));
}

}  // namespace remesh
