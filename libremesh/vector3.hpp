#pragma once
// Plain vector arithmetic on points, for the geometry code that is not exact (quality
// measures, distances, the wall remeshing); exact signs are predicates.hpp's.
#include <array>
#include <cmath>

#include "predicates.hpp"

namespace remesh::vec {

using V = std::array<double, 3>;
inline V sub(const Point& a, const Point& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
inline double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
inline V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
inline double norm(const V& a) { return std::sqrt(dot(a, a)); }
inline double distance(const Point& a, const Point& b) { return norm(sub(a, b)); }

// The point of the segment from a to b nearest to p.
inline Point closest_on_segment(const Point& p, const Point& a, const Point& b) {
  const V ab = sub(b, a);
  const double length2 = dot(ab, ab);
  double t = length2 > 0 ? dot(sub(p, a), ab) / length2 : 0.0;
  t = t < 0 ? 0 : (t > 1 ? 1 : t);
  return {a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]};
}

}  // namespace remesh::vec
