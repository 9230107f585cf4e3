#include <catch2/catch.hpp>

#include <cmath>
#include <random>

#include "surface_distance.hpp"

using namespace remesh;

TEST_CASE("the distance to a triangle is that to its face, edge or corner", "[surface_distance]") {
  const Point a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  CHECK(point_triangle_distance({0.2, 0.2, 0.5}, a, b, c) == Approx(0.5));   // above the face
  CHECK(point_triangle_distance({0.5, -0.3, 0.4}, a, b, c) == Approx(0.5));  // beside edge ab
  CHECK(point_triangle_distance({1, 1, 0}, a, b, c) == Approx(std::sqrt(0.5)));  // beside edge bc
  CHECK(point_triangle_distance({-3, -4, 0}, a, b, c) == Approx(5));        // beyond corner a
  CHECK(point_triangle_distance({2, 0, 0}, a, b, c) == Approx(1));          // beyond corner b
  CHECK(point_triangle_distance({0.1, 0.1, 0}, a, b, c) == 0);
}

TEST_CASE("the tree finds the nearest triangle that a search of all of them finds", "[surface_distance]") {
  // The surface of a unit sphere of 2,000 small triangles, and points in and around it.
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(-1, 1);
  auto on_sphere = [&] {
    Point p{unit(random), unit(random), unit(random)};
    const double r = std::hypot(p[0], p[1], p[2]);
    for (auto& x : p) x /= r;
    return p;
  };
  std::vector<std::array<Point, 3>> triangles;
  for (int t = 0; t < 2000; ++t) {
    const Point centre = on_sphere();
    std::array<Point, 3> tri;
    for (auto& corner : tri)
      for (int k = 0; k < 3; ++k) corner[k] = centre[k] + 0.05 * unit(random);
    triangles.push_back(tri);
  }
  const SurfaceDistance surface(triangles);
  for (int q = 0; q < 300; ++q) {
    const Point p{3 * unit(random), 3 * unit(random), 3 * unit(random)};
    double all = 1e300;
    for (const auto& t : triangles) all = std::min(all, point_triangle_distance(p, t[0], t[1], t[2]));
    CHECK(surface.distance(p, 1e300) == all);
    CHECK(surface.distance(p, 0.5) == std::min(all, 0.5));
  }
  CHECK(SurfaceDistance({}).distance({0, 0, 0}, 2.0) == 2.0);
}
