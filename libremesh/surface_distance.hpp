#pragma once
// The distance from a point to the nearest of a set of triangles (a boundary patch), with a
// bounding-box tree so that a query looks at the triangles near the point only, near or far
// from the patch (a bucket grid sized for the whole patch's box put a hundred triangles of a
// slender body in each cell: half of the fill's time on the demo went to the size callback). Used for size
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
  // The nearest point of the triangles (p itself when there are none).
  Point closest(const Point& p) const;
  // The nearest triangle nearer than `limit` (-1: none), the point of it and the distance.
  struct Nearest {
    double distance;
    Point at;
    std::int32_t triangle;
  };
  Nearest nearest(const Point& p, double limit) const;
  std::size_t num_triangles() const { return triangles_.size(); }
  const std::array<Point, 3>& triangle(std::size_t i) const { return triangles_[i]; }

 private:
  // A box of triangles order_[first, first + count) (a leaf), or of its two children: the
  // node right after it and `second` (count 0).
  struct Node {
    Point lo{}, hi{};
    std::int32_t first = 0, count = 0, second = 0;
  };
  std::vector<std::array<Point, 3>> triangles_;
  std::vector<std::int32_t> order_;
  std::vector<Node> nodes_;
  double scale_ = 0;  // the largest coordinate magnitude, for the rounding allowance
};

// The point of the triangle (a, b, c) (its interior, edges or corners) nearest to p, and the
// distance to it.
Point closest_on_triangle(const Point& p, const Point& a, const Point& b, const Point& c);
double point_triangle_distance(const Point& p, const Point& a, const Point& b, const Point& c);

}  // namespace remesh
