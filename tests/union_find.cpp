#include <catch2/catch.hpp>

#include "union_find.hpp"

using namespace remesh;

TEST_CASE("disjoint sets join transitively and keep their smallest member as the root", "[union_find]") {
  UnionFind sets(6);
  sets.join(4, 2);
  sets.join(5, 4);
  sets.join(1, 3);
  CHECK(sets.find(5) == 2);
  CHECK(sets.find(4) == 2);
  CHECK(sets.find(3) == 1);
  CHECK(sets.find(0) == 0);
  CHECK(sets.find(1) != sets.find(2));
  sets.join(3, 5);  // joins {1, 3} and {2, 4, 5}
  for (std::size_t x : {2, 3, 4, 5}) CHECK(sets.find(x) == 1);
  CHECK(sets.find(0) == 0);
}
