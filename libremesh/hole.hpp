#pragma once
// The hole a region leaves when its tets are cut out (paper section 5): the boundary the fill
// must reproduce exactly, split into closed shells, the checks it must pass before it is worth
// meshing, and the enlargement that is tried when a fill fails.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "adjacency.hpp"
#include "mesh.hpp"
#include "predicates.hpp"

namespace remesh {

struct HoleBoundary {
  std::vector<LocalId> nodes;           // the mesh nodes on the boundary, ascending
  // New wall nodes made by remeshing the hole's walls (walls.hpp): boundary node nodes.size() + k.
  std::vector<Point> wall_points;
  std::vector<std::int32_t> triangles;  // 3 per triangle, boundary node indices, normal out of the hole
  std::vector<std::int32_t> shell;      // per triangle: its shell, 0 the outer one
  std::vector<LocalId> across;          // per triangle: the tet that stays behind it, -1 on a wall
  std::vector<double> shell_volume;     // volume enclosed by each shell (an inner shell's is negative)
  // After a wall remeshing: per triangle, the patch of a wall triangle it made (0 for the
  // others), and the mesh's triangles those replace (empty otherwise).
  std::vector<std::int32_t> new_wall_patch;
  std::vector<double> new_wall_accepted_size;  // per triangle: its AcceptedSize (mark.hpp), 0 if none
  std::vector<LocalId> replaced_walls;
  // Per patch of new wall triangles: -1 where the mesh's triangles of that patch list their
  // corners against the boundary's order (a mesher orients each CAD face its own way), else 1.
  std::vector<std::pair<std::int32_t, int>> wall_orders;
  // Per node of `nodes`: on the cut of a split region, which a second pass remeshes around
  // (split.hpp); empty when the hole touches no cut. Poor tets there are not worth another try.
  std::vector<bool> on_cut;

  std::size_t num_nodes() const { return nodes.size() + wall_points.size(); }
  std::size_t num_triangles() const { return triangles.size() / 3; }
  std::size_t num_shells() const { return shell_volume.size(); }
  double volume() const;  // of the hole: what the fill must conserve
};

// The faces of the hole tets that no other hole tet shares: faces towards the tets that stay
// and faces on the domain boundary (the wall triangles, which the fill keeps). `in_hole` per
// local tet; every hole tet must be owned. Throws Error if a hole face is shared by three tets.
HoleBoundary hole_boundary(const Mesh& mesh, std::span<const LocalId> hole, const std::vector<bool>& in_hole,
                           const std::vector<LocalId>& face_neighbour);
// The same without the shells (find_shells), for a look at the faces that may change the hole
// before it is filled (remesh_regions' clearing rounds).
HoleBoundary hole_faces(const Mesh& mesh, std::span<const LocalId> hole, const std::vector<bool>& in_hole,
                        const std::vector<LocalId>& face_neighbour);

// Splits the triangles into shells (connected through shared edges) and sets `shell` and
// `shell_volume`: the outer shell (the largest enclosed volume) first, then the cavities.
// `points`: the coordinates of `nodes`.
void find_shells(HoleBoundary& boundary, std::span<const Point> points);

// Coordinates of the boundary nodes: `boundary.nodes`' then the wall points.
std::vector<Point> boundary_points(const Mesh& mesh, const HoleBoundary& boundary);

// Why the boundary cannot be filled as it is, or "" when it can: it must be closed and
// consistently oriented (every edge used as often in each direction), have exactly one outer
// shell enclosing positive volume, and, with `crossings`, not intersect itself (exact).
std::string boundary_defect(const HoleBoundary& boundary, std::span<const Point> points, bool crossings = true);

// The tets outside the hole around the pinches of its boundary: edges shared by more than two
// boundary triangles, and nodes where the triangles around them form more than one fan. A
// pinch makes the mesher see two volumes that touch (a pocket of the untouched mesh held by
// an edge makes HXT fail); taking these tets into the hole removes it. Ascending.
std::vector<LocalId> pinch_tets(const Mesh& mesh, const Csr& node_tets, const HoleBoundary& boundary,
                                const std::vector<bool>& in_hole);

// The tets behind the boundary triangles (not walls) with an angle below `min_angle` degrees.
// A fill keeps such a triangle and must put a tet on it, which is then poor too (faces of tets
// squashed by a moving body gave new tets with lambda past 10);
// taking the tet behind into the hole moves the boundary past it. Ascending.
std::vector<LocalId> tets_behind_thin_faces(const HoleBoundary& boundary, std::span<const Point> points,
                                            double min_angle);

// The tets outside the hole that use one of `nodes` (mesh nodes), ascending.
std::vector<LocalId> tets_around_nodes(const Csr& node_tets, std::span<const LocalId> nodes,
                                       const std::vector<bool>& in_hole);

// One node-neighbour layer: the tets outside the hole that share a node with it, ascending.
std::vector<LocalId> hole_layer(const Mesh& mesh, const Csr& node_tets, std::span<const LocalId> hole,
                                const std::vector<bool>& in_hole);

}  // namespace remesh
