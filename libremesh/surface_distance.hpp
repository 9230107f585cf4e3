#pragma once
// The distance from a point to the nearest of a set of triangles (a boundary patch), with a
// bucket grid so that a query looks at the triangles near the point only. Used for size
// sources that follow a moving body: the distance is to the patch where it is now.
#include <array>
#include <cstdint>
#include <vector>

#include "predicates.hpp"

namespace remesh {

class SurfaceDistance {
 public:
  // Three corners per triangle.
  explicit SurfaceDistance(std::vector<std::array<Point, 3>> triangles);

  // The distance to the nearest triangle, or `limit` if none is nearer (or there are none).
  double distance(const Point& p, double limit) const;
  std::size_t num_triangles() const { return triangles_.size(); }

 private:
  std::vector<std::array<Point, 3>> triangles_;
  Point lo_{}, cell_{};
  std::array<int, 3> cells_{};
  std::vector<std::int32_t> start_, members_;  // CSR: the triangles touching each cell
};

// The exact distance from p to the triangle (a, b, c) (its interior, edges or corners).
double point_triangle_distance(const Point& p, const Point& a, const Point& b, const Point& c);

}  // namespace remesh
