#pragma once
// Disjoint sets over 0..n-1 with path halving: the components of triangles, tets or regions
// that share a face or an edge. A set's root is its smallest member.
#include <algorithm>
#include <cstddef>
#include <numeric>
#include <vector>

namespace remesh {

class UnionFind {
 public:
  explicit UnionFind(std::size_t n) : parent_(n) { std::iota(parent_.begin(), parent_.end(), std::size_t{0}); }
  std::size_t find(std::size_t x) {
    while (parent_[x] != x) x = parent_[x] = parent_[parent_[x]];
    return x;
  }
  void join(std::size_t a, std::size_t b) {
    a = find(a);
    b = find(b);
    if (a != b) parent_[std::max(a, b)] = std::min(a, b);
  }

 private:
  std::vector<std::size_t> parent_;
};

}  // namespace remesh
