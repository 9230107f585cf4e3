#include "fill_cgal.hpp"

#include <CGAL/Delaunay_triangulation_3.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Tetrahedral_remeshing/Remeshing_cell_base_3.h>
#include <CGAL/Tetrahedral_remeshing/Remeshing_vertex_base_3.h>
#include <CGAL/Triangulation_vertex_base_with_info_3.h>
#include <CGAL/intersections.h>
#include <CGAL/tetrahedral_remeshing.h>

#include <algorithm>
#include <array>
#include <iterator>
#include <set>
#include <string>
#include <utility>
#include <vector>

namespace remesh {

namespace {

using K = CGAL::Exact_predicates_inexact_constructions_kernel;
// The index of a vertex: boundary node i < boundary nodes, new nodes after them; -1 for the
// infinite vertex. Set by us before each use (CGAL leaves it unset on the vertices it makes).
using Vb =
    CGAL::Tetrahedral_remeshing::Remeshing_vertex_base_3<K, CGAL::Triangulation_vertex_base_with_info_3<int, K>>;
using Cb = CGAL::Tetrahedral_remeshing::Remeshing_cell_base_3<K>;
using Triangulation = CGAL::Delaunay_triangulation_3<K, CGAL::Triangulation_data_structure_3<Vb, Cb>>;
using Vertex = Triangulation::Vertex_handle;
using Cell = Triangulation::Cell_handle;

constexpr int kInside = 1, kOutside = 0, kUnknown = -1;
// Flips tried per missing boundary triangle before it counts as not recoverable.
constexpr int kMaxFlipsPerTriangle = 200;

// The boundary's triangles and edges by node index, unoriented.
class BoundaryLookup {
 public:
  explicit BoundaryLookup(const HoleBoundary& boundary) {
    for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
      const std::int32_t* v = &boundary.triangles[3 * t];
      triangles_.push_back(sorted(v[0], v[1], v[2]));
      for (int k = 0; k < 3; ++k) edges_.push_back(ordered(v[k], v[(k + 1) % 3]));
    }
    std::sort(triangles_.begin(), triangles_.end());
    std::sort(edges_.begin(), edges_.end());
  }
  bool triangle(int a, int b, int c) const {
    return a >= 0 && b >= 0 && c >= 0 && std::binary_search(triangles_.begin(), triangles_.end(), sorted(a, b, c));
  }
  bool edge(int a, int b) const { return std::binary_search(edges_.begin(), edges_.end(), ordered(a, b)); }
  bool facet(const Cell& c, int i) const {
    return triangle(c->vertex((i + 1) & 3)->info(), c->vertex((i + 2) & 3)->info(), c->vertex((i + 3) & 3)->info());
  }

 private:
  static std::pair<int, int> ordered(int a, int b) { return a < b ? std::pair{a, b} : std::pair{b, a}; }
  static std::array<int, 3> sorted(int a, int b, int c) {
    std::array<int, 3> s{a, b, c};
    std::sort(s.begin(), s.end());
    return s;
  }
  std::vector<std::array<int, 3>> triangles_;
  std::vector<std::pair<int, int>> edges_;
};

// The finite cells whose closed tets meet the closed triangle t (a is one of its corners).
std::vector<Cell> cells_meeting(const Triangulation& tr, const Vertex& a, const K::Triangle_3& t) {
  std::vector<Cell> found, stack;
  tr.incident_cells(a, std::back_inserter(stack));
  std::set<Cell> seen(stack.begin(), stack.end());
  while (!stack.empty()) {
    const Cell c = stack.back();
    stack.pop_back();
    if (tr.is_infinite(c) || !CGAL::do_intersect(tr.tetrahedron(c), t)) continue;
    found.push_back(c);
    for (int i = 0; i < 4; ++i)
      if (seen.insert(c->neighbor(i)).second) stack.push_back(c->neighbor(i));
  }
  return found;
}

// One flip that removes something in the way of the missing triangle (a, b, c): an edge
// crossing it (3-2), a facet one of its sides pierces (2-3), or a facet around a crossing edge
// of more than three cells (2-3, lowering that edge's degree). Never a boundary facet or edge.
bool flip_towards(Triangulation& tr, const std::array<Vertex, 3>& corner, const BoundaryLookup& boundary) {
  const K::Triangle_3 t(corner[0]->point(), corner[1]->point(), corner[2]->point());
  const auto cells = cells_meeting(tr, corner[0], t);
  auto is_corner = [&](const Vertex& v) { return v == corner[0] || v == corner[1] || v == corner[2]; };
  std::vector<std::pair<Cell, std::pair<int, int>>> crossing;
  for (const Cell& c : cells)
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j) {
        const Vertex &u = c->vertex(i), &v = c->vertex(j);
        if (is_corner(u) || is_corner(v) || boundary.edge(u->info(), v->info())) continue;
        if (!CGAL::do_intersect(K::Segment_3(u->point(), v->point()), t)) continue;
        if (tr.flip(c, i, j)) return true;
        crossing.push_back({c, {i, j}});
      }
  for (const Cell& c : cells)
    for (int i = 0; i < 4; ++i) {
      if (tr.is_infinite(c->neighbor(i)) || boundary.facet(c, i)) continue;
      const K::Triangle_3 f(c->vertex((i + 1) & 3)->point(), c->vertex((i + 2) & 3)->point(),
                            c->vertex((i + 3) & 3)->point());
      for (int s = 0; s < 3; ++s) {
        const Vertex &p = corner[s], &q = corner[(s + 1) % 3];
        bool shares = false;
        for (int k = 1; k < 4; ++k) shares = shares || c->vertex((i + k) & 3) == p || c->vertex((i + k) & 3) == q;
        if (!shares && CGAL::do_intersect(K::Segment_3(p->point(), q->point()), f) && tr.flip(c, i)) return true;
      }
    }
  for (const auto& [c, e] : crossing) {
    std::vector<Triangulation::Facet> around;
    auto facet = tr.incident_facets(Triangulation::Edge(c, e.first, e.second));
    const auto end = facet;
    do around.push_back(*facet);
    while (++facet != end);
    for (const auto& f : around)
      if (!tr.is_infinite(f) && !tr.is_infinite(f.first->neighbor(f.second)) && !boundary.facet(f.first, f.second) &&
          tr.flip(f))
        return true;
  }
  return false;
}

bool recover(Triangulation& tr, const std::array<Vertex, 3>& corner, const BoundaryLookup& boundary) {
  for (int flips = 0; flips < kMaxFlipsPerTriangle; ++flips) {
    Cell c;
    int i = 0, j = 0, k = 0;
    if (tr.is_facet(corner[0], corner[1], corner[2], c, i, j, k)) return true;
    if (!flip_towards(tr, corner, boundary)) return false;
  }
  return false;
}

// Subdomain 1 for the cells inside the boundary, 0 for the others, the infinite ones included
// (without it the remesher does not see the boundary and destroys it): the parity of the
// boundary facets crossed on the way from an infinite cell. Throws if the parity is not
// consistent (the boundary does not close).
void classify(Triangulation& tr, const BoundaryLookup& boundary) {
  for (auto c = tr.all_cells_begin(); c != tr.all_cells_end(); ++c) c->set_subdomain_index(kUnknown);
  std::vector<Cell> stack;
  tr.incident_cells(tr.infinite_vertex(), std::back_inserter(stack));
  for (const Cell& c : stack) c->set_subdomain_index(kOutside);
  while (!stack.empty()) {
    const Cell c = stack.back();
    stack.pop_back();
    for (int i = 0; i < 4; ++i) {
      const Cell n = c->neighbor(i);
      const int side = boundary.facet(c, i) ? kInside + kOutside - c->subdomain_index() : c->subdomain_index();
      if (n->subdomain_index() == kUnknown) {
        n->set_subdomain_index(side);
        stack.push_back(n);
      } else if (n->subdomain_index() != side) {
        throw FillFailure("the boundary facets do not separate an inside from the outside");
      }
    }
  }
}

struct InsideCells {
  bool operator()(const Cell& c) const { return c->subdomain_index() == kInside; }
};

}  // namespace

double cgal_target_length(std::span<const Point> points, const SizeAt& size) {
  double sum = 0;
  for (const auto& p : points) sum += size(p);
  return points.empty() ? 0.0 : sum / static_cast<double>(points.size());
}

FilledHole cgal_fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                     const FillOptions& options) {
  const auto boundary_nodes = static_cast<int>(points.size());
  std::vector<std::pair<K::Point_3, int>> input;
  input.reserve(points.size());
  for (int i = 0; i < boundary_nodes; ++i) input.emplace_back(K::Point_3(points[i][0], points[i][1], points[i][2]), i);
  Triangulation tr;
  tr.insert(input.begin(), input.end());
  if (tr.dimension() < 3 || static_cast<int>(tr.number_of_vertices()) != boundary_nodes)
    throw FillFailure("the boundary nodes are coplanar or repeated");
  tr.infinite_vertex()->info() = -1;
  std::vector<Vertex> vertex(points.size());
  for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v) vertex[v->info()] = v;

  // A triangle the flips could not reach may become reachable once its neighbours are in (the
  // cells around it changed): passes until one recovers nothing more.
  const BoundaryLookup lookup(boundary);
  std::vector<std::size_t> missing(boundary.num_triangles());
  for (std::size_t t = 0; t < missing.size(); ++t) missing[t] = t;
  for (std::size_t before = missing.size() + 1; !missing.empty() && missing.size() < before;) {
    before = missing.size();
    std::erase_if(missing, [&](std::size_t t) {
      const std::int32_t* v = &boundary.triangles[3 * t];
      return recover(tr, {vertex[v[0]], vertex[v[1]], vertex[v[2]]}, lookup);
    });
  }
  if (!missing.empty()) {
    std::vector<std::int32_t> corners;
    std::size_t walls = 0;
    for (auto t : missing) {
      corners.insert(corners.end(), &boundary.triangles[3 * t], &boundary.triangles[3 * t] + 3);
      walls += boundary.across[t] < 0;
    }
    throw BoundaryNotRecovered(std::to_string(missing.size()) + " of " + std::to_string(boundary.num_triangles()) +
                                   " boundary triangles (" + std::to_string(walls) +
                                   " on walls) are not Delaunay facets and flips do not recover them",
                               std::move(corners), walls);
  }
  classify(tr, lookup);

  CGAL::tetrahedral_isotropic_remeshing(tr, cgal_target_length(points, size),
                                        CGAL::parameters::remesh_boundaries(false)
                                            .cell_is_selected_map(InsideCells{})
                                            .number_of_iterations(options.cgal_iterations));

  // The boundary vertices were protected: they are where they were, bitwise.
  FilledHole filled;
  FillNumbering numbering(points, filled);
  for (auto v = tr.finite_vertices_begin(); v != tr.finite_vertices_end(); ++v)
    v->info() = numbering.index(Point{v->point().x(), v->point().y(), v->point().z()});
  for (auto c = tr.finite_cells_begin(); c != tr.finite_cells_end(); ++c) {
    if (c->subdomain_index() != kInside) continue;
    // CGAL's finite cells are positively oriented, as ours are (predicates.hpp).
    for (int k = 0; k < 4; ++k) filled.tets.push_back(c->vertex(k)->info());
  }
  if (filled.tets.empty()) throw FillFailure("no cell inside the boundary");
  filled.filler = Filler::Cgal;
  measure_fill(filled, boundary, points);
  return filled;
}

}  // namespace remesh
