#pragma once
// What must be remeshed (paper section 3): the RemeshMark bits of docs/file-format.md on every
// tet, ghost copies equal to their owners'. All results are independent of the rank count.
#include <cstdint>
#include <optional>
#include <vector>

#include "comm.hpp"
#include "halo.hpp"
#include "mesh.hpp"
#include "sizing.hpp"
#include "stopwatch.hpp"
#include "topology.hpp"

namespace remesh {

constexpr std::uint8_t kMarkQuality = 1;
constexpr std::uint8_t kMarkInvalid = 2;
constexpr std::uint8_t kMarkSize = 4;
constexpr std::uint8_t kMarkMotion = 8;  // intersection after motion, or too large a volume change
constexpr std::uint8_t kMarkGrown = 16;
// A wall triangle the motion turned over: some corners moved, some did not, and its normal
// points against what it was before the motion (points - Displacement), as a body pitching on
// a symmetry plane leaves the plane's triangles at its root. On the triangle and the tet behind
// it; the fill repairs such walls even without --remesh-walls (walls.hpp).
constexpr std::uint8_t kMarkFoldedWall = 32;
// Near the cut of a region split across ranks: the second pass over it (split.hpp).
constexpr std::uint8_t kMarkNearCut = 64;

struct MarkOptions {
  bool quality = true;
  double min_angle = 1.0;  // degrees, boundary triangles
  double max_sliver = 5.0;
  double max_skewness = 10.0;
  bool invalid = true;
  bool size = true;
  double sigma = 1.9;  // a tet is off size outside [h / sigma, sigma h]
  // The size criterion on wall triangles too, for a fill that remeshes walls (remesh-fill
  // --remesh-walls): the fill keeps walls otherwise, and would leave them to be marked again.
  bool walls = false;
  bool motion = false;  // intersection check; needs Displacement
  std::optional<double> max_volume_change;  // relative, needs Displacement
  // Node layers around invalid, overlapping and moved marked tets: by default what each needs
  // (room_needed); given (--grow), that many around every one of them.
  std::optional<int> grow_loops;
};

struct MarkCounts {
  std::int64_t quality = 0, invalid = 0, size = 0, motion = 0, grown = 0, marked = 0;
  std::int64_t wall_triangles = 0;  // marked: their regions' walls are to be remeshed
  std::int64_t folded_walls = 0;    // wall triangles marked kMarkFoldedWall
  std::int64_t intersection_tests = 0, intersecting_pairs = 0, rounds = 0;
  std::int64_t intersection_tests_shipped = 0;  // tested on another rank than the one finding them
  std::int64_t moved_tets = 0;      // owned tets with a moved node, where the walk may start
  double intersection_seconds = 0;  // the walk, on the slowest rank
};

// Point array of motion since the last valid mesh.
constexpr const char* kDisplacement = "Displacement";
constexpr const char* kMeshSize = "MeshSize";
constexpr const char* kRemeshMark = "RemeshMark";
// Cell array (Float64 x 2) written by the fill: (lambda, kappa) of a tet a fill accepted past
// the quality limits as no worse than what it replaced, 0 0 elsewhere. Such a tet is marked for
// quality again only once it is worse than that.
constexpr const char* kAcceptedQuality = "AcceptedQuality";

// The AcceptedQuality array, or null; throws if it is not floating-point with two components.
const Field* accepted_quality(const Mesh& mesh);

// Cell array (Float64) written by a fill that remeshed walls: on a new wall triangle its size
// ratio (mean edge over target, triangle_size_ratio) when the remeshing could not bring it
// within [1 / sigma, sigma] (kept edges or features force it, or curvature: the store's nose
// tip), 0 elsewhere and on tets. Such a triangle is marked for size again only once its ratio
// is worse than that.
constexpr const char* kAcceptedSize = "AcceptedSize";
const Field* accepted_size(const Mesh& mesh);

// The Displacement array, or null; throws if it has not three components.
const Field* displacement_field(const Mesh& mesh);
// Where node n was in the last valid mesh: its point less its Displacement (`disp`, if any).
Point old_point(const Mesh& mesh, const Field* disp, LocalId n);

// The target size at every local node: from the spec if given, else the mesh's own MeshSize
// array, else the mean length of the edges at the node in the last valid mesh (points minus
// Displacement), all scaled by one factor so that the mesh implies its own tet count
// (sizing.hpp implied_tets). Stores it as the Float64 point array MeshSize. Collective.
// `topology`: the caller's topology of this mesh state (topology.hpp), else one is built.
std::vector<double> assign_mesh_size(Mesh& mesh, const Comm& comm, const SizeSpec* spec, Topology* topology = nullptr);

// Marks, and stores the result as the UInt8 cell array RemeshMark; with the size criterion
// on, also MeshSize (assign_mesh_size). A wall triangle's RemeshMark is 1 below the minimum
// angle, 32 folded by the motion (with Displacement) and, with `walls`, 4 off size; the tet
// behind it then has that mark too. Collective. With a stopwatch, each
// step is a phase of its own (halo, size, criteria, intersections, grow).
MarkCounts mark(Mesh& mesh, const Comm& comm, const MarkOptions& options, const SizeSpec* spec,
                Stopwatch* clock = nullptr, Topology* topology = nullptr);

// The node layers a marked tet's region takes in around it (the growth rules; README): a tet
// the motion moved (`swept`: the farthest any of its corners moved) one more than that
// distance in its mean edge length before the motion (`edge`), rounded up, from kMinRoom to
// kMaxRoom; an invalid or overlapping tet that did not move, kMinRoom; a tet marked only for
// quality or size that did not move, none. Every marked tet also takes the tets across its
// faces (mark.cpp). The fill enlarges a hole whose fill fails or ends poor
// (remesh_regions.hpp).
constexpr int kMinRoom = 2;
constexpr int kMaxRoom = 3;
int room_needed(std::uint8_t mark, double swept, double edge);

// Growing: every unmarked tet sharing a node with a tet that has room gets the bits `added`
// and that room less one, layer by layer, until no room is left (the paper's region growing,
// and repartition's margin). `room` per local tet, ghosts agreeing with their owners; ghosts'
// marks follow their owners through `tet_halo` (build_tet_halo). Collective.
void grow_marks(const Mesh& mesh, const Halo& tet_halo, std::vector<std::uint8_t>& marks, std::uint8_t added,
                std::vector<std::uint8_t> room, const Comm& comm);

// One face layer: every unmarked tet sharing a face with a tet that has one of the bits `from`
// gets the bits `added`. `neighbour`: face_neighbours(mesh). Collective.
void grow_across_faces(const Mesh& mesh, const std::vector<LocalId>& neighbour, const Halo& tet_halo,
                       std::vector<std::uint8_t>& marks, std::uint8_t added, std::uint8_t from, const Comm& comm);

// The intersection walk alone: for every local tet, whether it overlaps another after the
// motion (owners and ghosts agree). Needs Displacement; the mesh before it (points minus
// Displacement) is taken to be valid, so two tets with no moved corner are never tested.
// Collective.
std::vector<bool> intersecting_tets(const Mesh& mesh, const Comm& comm, MarkCounts* counts = nullptr);

}  // namespace remesh
