#include <catch2/catch.hpp>

#include <algorithm>

#include "locate.hpp"

using namespace remesh;

TEST_CASE("the locator finds the tet holding a point and its barycentric weights", "[locate]") {
  // Two tets sharing the face (1, 2, 3), the second inverted: orientation does not matter.
  const TetCorners a{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  const TetCorners b{{{1, 1, 1}, {1, 0, 0}, {0, 0, 1}, {0, 1, 0}}};
  const TetLocator locator({a, b});
  const Point p{0.1, 0.2, 0.3};
  const auto at = locator.find(p);
  REQUIRE(at);
  CHECK(at->tet == 0);
  Point back{0, 0, 0};
  for (int v = 0; v < 4; ++v)
    for (int k = 0; k < 3; ++k) back[k] += at->weights[v] * a[v][k];
  for (int k = 0; k < 3; ++k) CHECK(back[k] == Approx(p[k]).margin(1e-15));
  const auto in_b = locator.find({0.6, 0.6, 0.6});
  REQUIRE(in_b);
  CHECK(in_b->tet == 1);
  CHECK(locator.find({0.9, 0.9, -0.1}) == std::nullopt);
  CHECK(locator.find({5, 5, 5}) == std::nullopt);
  // A corner belongs to the tets around it: weight one there.
  const auto corner = locator.find({1, 0, 0});
  REQUIRE(corner);
  CHECK(*std::max_element(corner->weights.begin(), corner->weights.end()) == Approx(1.0));
}

TEST_CASE("flat tets are never found", "[locate]") {
  const TetCorners flat{{{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}};
  CHECK(TetLocator({flat}).find({0.2, 0.2, 0}) == std::nullopt);
}
