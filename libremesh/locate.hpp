#pragma once
// Which tet of a set contains a point, and where inside it: a bucket grid over the tets'
// boxes. Serves the background size mesh and the interpolation of data onto new nodes.
#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "predicates.hpp"

namespace remesh {

using TetCorners = std::array<Point, 4>;

struct Location {
  std::int32_t tet = -1;            // index into the locator's tets
  std::array<double, 4> weights{};  // barycentric, summing to 1
};

class TetLocator {
 public:
  explicit TetLocator(const std::vector<TetCorners>& tets);
  // A tet that contains p, faces included; flat tets are never found. Tets need not be
  // positive nor disjoint: of overlapping ones, which is found depends only on the tets and p.
  std::optional<Location> find(const Point& p) const;

 private:
  // A tet's barycentric coordinates as an affine map: weights 1-3 are inverse * (p - origin).
  // The fill's size callback locates every point Gmsh asks about: five determinants per
  // candidate tet were a sizeable part of a large fill.
  struct BarycentricMap {
    Point origin{};
    std::array<double, 9> inverse{};
  };
  std::vector<BarycentricMap> maps_;
  Point lo_{}, hi_{};
  std::array<int, 3> cells_{1, 1, 1};
  std::vector<std::int64_t> bucket_offset_;
  std::vector<std::int32_t> bucket_tets_;
  int cell(double x, int axis) const;
  std::size_t bucket(int i, int j, int k) const;
};

}  // namespace remesh
