#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <random>

#include "locate.hpp"
#include "quality.hpp"
#include "support.hpp"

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

TEST_CASE("in a strongly graded mesh the locator finds what a search of every tet finds", "[locate]") {
  // A cube mesh squeezed towards one corner (x -> x^4 on every axis): near it hundreds of tets
  // fall in one bucket of a grid sized for the mean.
  Comm comm(MPI_COMM_SELF);
  const Mesh mesh = test::cube_mesh(12, comm);
  std::vector<TetCorners> tets(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int v = 0; v < 4; ++v)
      for (int k = 0; k < 3; ++k) tets[t][v][k] = std::pow(mesh.coords[3 * mesh.tet(t)[v] + k], 4);
  const TetLocator locator(tets);
  // The smallest barycentric weight of p in tet t: >= 0 inside, faces included.
  const auto smallest_weight = [&](std::size_t t, const Point& p) {
    const auto& c = tets[t];
    const double total = signed_volume(c[0], c[1], c[2], c[3]);
    return std::min({signed_volume(p, c[1], c[2], c[3]) / total, signed_volume(c[0], p, c[2], c[3]) / total,
                     signed_volume(c[0], c[1], p, c[3]) / total, signed_volume(c[0], c[1], c[2], p) / total});
  };
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int near_corner = 0;
  for (int q = 0; q < 3000; ++q) {
    Point p;
    for (auto& x : p) x = std::pow(unit(random), 4);  // most points where the tets are small
    near_corner += p[0] < 0.01 && p[1] < 0.01 && p[2] < 0.01;
    const auto at = locator.find(p);
    REQUIRE(at);
    CHECK(smallest_weight(static_cast<std::size_t>(at->tet), p) >= -1e-9);
    // No other tet holds it clearly inside (ties on shared faces may go either way).
    int others = 0;
    for (std::size_t t = 0; t < tets.size(); ++t)
      others += t != static_cast<std::size_t>(at->tet) && smallest_weight(t, p) > 1e-9;
    CHECK(others == 0);
  }
  CHECK(near_corner > 50);
}
