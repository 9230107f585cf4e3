#include "interpolate.hpp"

#include <algorithm>
#include <limits>

namespace remesh {

namespace {
std::vector<TetCorners> corners(const Mesh& mesh, std::span<const LocalId> tets) {
  std::vector<TetCorners> out(tets.size());
  for (std::size_t k = 0; k < tets.size(); ++k) {
    const auto v = mesh.tet(static_cast<std::size_t>(tets[k]));
    for (int i = 0; i < 4; ++i) out[k][i] = mesh.point(v[i]);
  }
  return out;
}

double distance2(const Point& a, const Point& b) {
  return (a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1]) + (a[2] - b[2]) * (a[2] - b[2]);
}
}  // namespace

OldCells::OldCells(const Mesh& mesh, std::span<const LocalId> tets, std::span<const LocalId> boundary_nodes)
    : mesh_(mesh),
      tets_(tets.begin(), tets.end()),
      boundary_nodes_(boundary_nodes.begin(), boundary_nodes.end()),
      locator_(corners(mesh, tets)) {}

Weights OldCells::node_weights(const Point& p) const {
  if (const auto at = locator_.find(p)) {
    const auto v = mesh_.tet(static_cast<std::size_t>(tets_[at->tet]));
    Weights w;
    for (int i = 0; i < 4; ++i) w.push_back({v[i], at->weights[i]});
    return w;
  }
  LocalId nearest = boundary_nodes_.front();
  double best = std::numeric_limits<double>::infinity();
  for (auto n : boundary_nodes_)
    if (const double d = distance2(p, mesh_.point(n)); d < best) best = d, nearest = n;
  return {{nearest, 1.0}};
}

LocalId OldCells::cell_for(const Point& centroid) const {
  if (const auto at = locator_.find(centroid)) return tets_[at->tet];
  LocalId nearest = tets_.front();
  double best = std::numeric_limits<double>::infinity();
  for (auto t : tets_) {
    Point c{0, 0, 0};
    for (auto n : mesh_.tet(static_cast<std::size_t>(t)))
      for (int k = 0; k < 3; ++k) c[k] += mesh_.coords[3 * n + k] / 4;
    if (const double d = distance2(centroid, c); d < best) best = d, nearest = t;
  }
  return nearest;
}

void append_interpolated(FieldSet& fields, const Weights& weights) {
  const auto heaviest =
      std::max_element(weights.begin(), weights.end(), [](const auto& a, const auto& b) { return a.second < b.second; })
          ->first;
  for (auto& f : fields.fields) {
    const std::size_t i = f.size();
    if (!f.floating()) {
      const auto tuple = f.tuple(static_cast<std::size_t>(heaviest));
      const std::vector<std::byte> copy(tuple.begin(), tuple.end());
      f.bytes.insert(f.bytes.end(), copy.begin(), copy.end());
      continue;
    }
    std::vector<double> blended(static_cast<std::size_t>(f.components), 0.0);
    for (const auto& [node, w] : weights)
      for (int c = 0; c < f.components; ++c) blended[c] += w * f.value(static_cast<std::size_t>(node), c);
    f.bytes.resize(f.bytes.size() + f.tuple_bytes());
    for (int c = 0; c < f.components; ++c) f.set(i, c, blended[c]);
  }
}

}  // namespace remesh
