#pragma once
// Data for the nodes and tets a fill creates, taken from the tets it removed (docs/file-format.md:
// "remesh gives new nodes interpolated values").
//
// A new node inside an old tet gets the old tet's barycentric blend of its four nodes' values;
// a node no old tet contains (rounding at the hole's boundary) takes the values of the nearest
// boundary node. Floating-point arrays are blended; integer arrays (ids, flags, zones) take
// the value of the node with the largest weight, since a blend of them means nothing. A new
// tet takes the cell data of the old tet that contains its centroid, else of the old tet with
// the nearest centroid.
#include <array>
#include <initializer_list>
#include <span>
#include <utility>
#include <vector>

#include "field.hpp"
#include "locate.hpp"
#include "mesh.hpp"

namespace remesh {

// Old entities and their weights: the four corners of an old tet, or one node. A fixed array,
// not a vector: the fill's size callback asks for weights at every point Gmsh considers
// (millions per large hole, from several threads), and an allocation each was measurable.
class Weights {
 public:
  using Item = std::pair<LocalId, double>;  // old entity, weight
  Weights() = default;
  Weights(std::initializer_list<Item> items) {
    for (const auto& item : items) push_back(item);
  }
  void push_back(const Item& item) { items_.at(count_++) = item; }
  std::size_t size() const { return count_; }
  const Item& operator[](std::size_t i) const { return items_[i]; }
  const Item* begin() const { return items_.data(); }
  const Item* end() const { return items_.data() + count_; }

 private:
  std::array<Item, 4> items_{};
  std::size_t count_ = 0;
};

// The removed tets of one hole at their current positions, for finding which contains a point.
class OldCells {
 public:
  OldCells(const Mesh& mesh, std::span<const LocalId> tets, std::span<const LocalId> boundary_nodes);
  // Weights over old nodes for a new point.
  Weights node_weights(const Point& p) const;
  // The old tet whose cell data a new tet with this centroid takes.
  LocalId cell_for(const Point& centroid) const;

 private:
  const Mesh& mesh_;
  std::vector<LocalId> tets_;
  std::vector<LocalId> boundary_nodes_;
  TetLocator locator_;
};

// Appends one tuple to every array of `fields`: the weighted values of the tuples `weights`
// name (see the header comment for integer arrays).
void append_interpolated(FieldSet& fields, const Weights& weights);

}  // namespace remesh
