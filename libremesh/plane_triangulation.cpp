#include "plane_triangulation.hpp"

#include <CGAL/Constrained_Delaunay_triangulation_2.h>
#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Triangulation_face_base_with_info_2.h>
#include <CGAL/Triangulation_vertex_base_with_info_2.h>

#include <algorithm>
#include <deque>
#include <string>

#include "error.hpp"

namespace remesh {

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;
struct Nesting {
  int depth = -1;  // loops crossed from outside; odd: inside the region
};
using VertexBase = CGAL::Triangulation_vertex_base_with_info_2<std::int32_t, Kernel>;
using FaceBase =
    CGAL::Constrained_triangulation_face_base_2<Kernel, CGAL::Triangulation_face_base_with_info_2<Nesting, Kernel>>;
using Cdt =
    CGAL::Constrained_Delaunay_triangulation_2<Kernel, CGAL::Triangulation_data_structure_2<VertexBase, FaceBase>,
                                               CGAL::No_constraint_intersection_tag>;

// Every face's depth: 0 for those reached from the infinite face without crossing a constraint,
// one more across each.
void nest(Cdt& cdt) {
  for (auto f = cdt.all_faces_begin(); f != cdt.all_faces_end(); ++f) f->info().depth = -1;
  std::deque<std::pair<Cdt::Face_handle, int>> next{{cdt.infinite_face(), 0}};
  std::deque<std::pair<Cdt::Face_handle, int>> across;
  while (!next.empty() || !across.empty()) {
    if (next.empty()) std::swap(next, across);
    const auto [face, depth] = next.front();
    next.pop_front();
    if (face->info().depth >= 0) continue;
    face->info().depth = depth;
    for (int i = 0; i < 3; ++i) {
      const auto neighbour = face->neighbor(i);
      if (neighbour->info().depth >= 0) continue;
      if (cdt.is_constrained({face, i}))
        across.emplace_back(neighbour, depth + 1);
      else
        next.emplace_back(neighbour, depth);
    }
  }
}

}  // namespace

std::vector<std::array<std::int32_t, 3>> triangulate_plane_region(std::span<const std::array<double, 2>> points,
                                                                  std::span<const std::array<std::int32_t, 2>> edges) {
  Cdt cdt;
  std::vector<Cdt::Vertex_handle> vertex(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    vertex[i] = cdt.insert({points[i][0], points[i][1]});
    vertex[i]->info() = static_cast<std::int32_t>(i);
  }
  if (cdt.number_of_vertices() != points.size()) throw Error("two points of the outline coincide in its plane");
  try {
    for (const auto& [a, b] : edges)
      cdt.insert_constraint(vertex[static_cast<std::size_t>(a)], vertex[static_cast<std::size_t>(b)]);
  } catch (const Cdt::Intersection_of_constraints_exception&) {
    throw Error("the outline crosses itself in its plane");
  }
  nest(cdt);
  std::vector<std::array<std::int32_t, 3>> triangles;
  for (auto f = cdt.finite_faces_begin(); f != cdt.finite_faces_end(); ++f)
    if (f->info().depth % 2 == 1)
      triangles.push_back({f->vertex(0)->info(), f->vertex(1)->info(), f->vertex(2)->info()});
  // Each edge of the outline must be an edge of one triangle, in its own direction.
  std::vector<std::array<std::int32_t, 2>> made;
  for (const auto& t : triangles)
    for (int k = 0; k < 3; ++k) made.push_back({t[k], t[(k + 1) % 3]});
  std::sort(made.begin(), made.end());
  for (const auto& e : edges)
    if (!std::binary_search(made.begin(), made.end(), e))
      throw Error("the outline does not turn around the region the way its edges say (an edge from point " +
                  std::to_string(e[0]) + " to " + std::to_string(e[1]) + ")");
  return triangles;
}

}  // namespace remesh
