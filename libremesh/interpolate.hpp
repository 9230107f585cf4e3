#pragma once
// Data for the nodes and tets a fill creates, taken from the tets it removed (CONVENTIONS.md:
// "remesh gives new nodes interpolated values").
//
// A new node inside an old tet gets the old tet's barycentric blend of its four nodes' values;
// a node no old tet contains (rounding at the hole's boundary) takes the values of the nearest
// boundary node. Floating-point arrays are blended; integer arrays (ids, flags, zones) take
// the value of the node with the largest weight, since a blend of them means nothing. A new
// tet takes the cell data of the old tet that contains its centroid, else of the old tet with
// the nearest centroid.
#include <span>
#include <utility>
#include <vector>

#include "field.hpp"
#include "locate.hpp"
#include "mesh.hpp"

namespace remesh {

using Weights = std::vector<std::pair<LocalId, double>>;  // old entity, weight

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
