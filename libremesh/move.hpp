#pragma once
// A prescribed motion standing in for the flow solver's mesh motion: one boundary patch moves
// rigidly (rotation about a point, then translation) and the volume nodes near it follow with a
// weight falling smoothly from 1 at the patch to 0 at distance `decay`:
//   w(d) = (1 - d/R)^2 (1 + 2 d/R) for d < R, else 0,   d the distance to the nearest patch node.
// Every node's Displacement is w times its rigid displacement; points move by it. With
// decay 0 only the patch moves, which tangles the mesh at once for motions larger than a cell.
// Nodes on other walls stay where they are, bitwise: a fixed wall (a pylon, a pipe) is part of
// the geometry, and moving its nodes changes the body the flow sees. The exception is a planar
// patch named to slide (a symmetry plane the moving body sits on): its nodes follow the motion
// within their plane, or along the line where two sliding planes meet.
#include <array>
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"

namespace remesh {

struct RigidMotion {
  int patch = 0;
  std::array<double, 3> translate{0, 0, 0};
  double degrees = 0;
  std::array<double, 3> axis{0, 0, 1};
  std::array<double, 3> about{0, 0, 0};
  double decay = 0;
  std::vector<int> slide;  // planar patches whose nodes may follow in their plane
};

struct MoveResult {
  std::int64_t patch_nodes = 0;  // global count
  std::int64_t moved_nodes = 0;
  std::int64_t held_nodes = 0;  // within the decay distance but on another wall: not moved
  std::int64_t slid_nodes = 0;  // on a sliding patch, moved within its plane
  double max_displacement = 0;
};

// Applies the motion and sets (replaces) the Float64 x3 point array Displacement, the motion
// since the input; an existing Displacement is accumulated so it stays the motion since the
// last valid mesh. Collective; identical on every copy of a node. Throws Error if the patch
// has no triangles, or a sliding patch has none or is not planar.
MoveResult move_patch(Mesh& mesh, const RigidMotion& motion, const Comm& comm);

}  // namespace remesh
