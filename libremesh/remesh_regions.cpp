#include "remesh_regions.hpp"

#include <malloc.h>
#include <vtkType.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <future>
#include <map>
#include <memory>
#include <numeric>
#include <optional>
#include <span>

#include "adjacency.hpp"
#include "colour.hpp"
#include "cores.hpp"
#include "hole.hpp"
#include "interpolate.hpp"
#include "mark.hpp"
#include "quality.hpp"
#include "split.hpp"
#include "union_find.hpp"
#include "vector3.hpp"

namespace remesh {

namespace {

// A valid fill past the quality limits, kept in case no later attempt does better: the hole
// as it was then (its tets, and how many regions it had absorbed), the fill and its verdict.
struct Attempt {
  std::vector<LocalId> tets;
  std::size_t absorbed_holes = 0, absorbed_ids = 0;
  HoleBoundary boundary;
  FilledHole filled;
  ReplacedQuality replaced;
  bool no_worse = false;
  WallReport walls;
  std::shared_ptr<const OldCells> old_cells;
};

// A hole being worked on: a region, grown by enlargements and by the regions they reached.
struct Hole {
  GlobalId id = -1;
  std::vector<GlobalId> absorbed;            // ids, those the absorbed regions had absorbed included
  std::vector<std::size_t> absorbed_holes;   // indices of the holes it took in itself, in order
  std::vector<LocalId> tets;  // ascending
  int enlargements = 0;
  bool alive = true;  // false once another hole absorbed it
  std::vector<std::string> failures;
  double seconds = 0;
  HoleBoundary boundary;  // of the accepted fill
  FilledHole filled;
  Acceptance acceptance = Acceptance::Limits;
  ReplacedQuality replaced;     // of the accepted fill's removed tets
  std::optional<Attempt> best;  // the best valid attempt past the limits so far
  std::vector<PoorSpot> finer;  // where earlier attempts were poor: the target size is halved there
  WallReport walls;             // of the accepted fill's boundary, if it remeshed walls
  // The accepted fill's removed tets, located: the fill's size callback used them, and the
  // new nodes and tets take their data from them, without building them again.
  std::shared_ptr<const OldCells> old_cells;
};

// The mesh's owned wall triangles by their corners: the one a hole's wall face is; and the
// RemeshMark bits that choose a triangle's walls for remeshing (all with --remesh-walls, else
// only a fold, which the fill repairs whatever the options).
class WallTriangles {
 public:
  WallTriangles(const Mesh& mesh, std::uint8_t choosing) : choosing_(choosing) {
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (mesh.tri_ghost[s] == kOwned) by_corners_.emplace_back(sorted({mesh.tri(s)[0], mesh.tri(s)[1], mesh.tri(s)[2]}),
                                                                static_cast<LocalId>(s));
    std::sort(by_corners_.begin(), by_corners_.end());
  }
  LocalId find(const std::array<LocalId, 3>& corners) const {
    const auto key = sorted(corners);
    const auto it = std::lower_bound(by_corners_.begin(), by_corners_.end(), std::make_pair(key, LocalId{-1}));
    return it != by_corners_.end() && it->first == key ? it->second : -1;
  }
  std::uint8_t choosing() const { return choosing_; }

 private:
  std::vector<std::pair<std::array<LocalId, 3>, LocalId>> by_corners_;
  std::uint8_t choosing_;
};

bool has_folded_walls(const Mesh& mesh) {
  const Field* marks = mesh.tri_fields.find(kRemeshMark);
  if (!marks) return false;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (static_cast<int>(marks->value(s)) & kMarkFoldedWall) return true;
  return false;
}

// The hole's wall triangles to remesh: those of a patch connected, within the hole, to a wall
// triangle remesh-mark marked with a choosing bit (the region's record that its walls are to be
// remeshed).
struct ChosenWalls {
  std::vector<std::int32_t> patch;  // per boundary triangle: its patch if chosen, else 0
  std::vector<char> folded;         // per boundary triangle: remesh-mark found it folded
  std::vector<LocalId> mesh_triangles;
  std::vector<std::pair<std::int32_t, int>> orders;  // HoleBoundary::wall_orders
};

ChosenWalls chosen_walls(const Mesh& mesh, const HoleBoundary& boundary, const WallTriangles& walls) {
  ChosenWalls chosen;
  const std::size_t count = boundary.num_triangles();
  chosen.patch.assign(count, 0);
  chosen.folded.assign(count, 0);
  const Field* marks = mesh.tri_fields.find(kRemeshMark);
  if (!marks) return chosen;
  std::vector<LocalId> triangle(count, -1);
  std::vector<std::pair<std::uint64_t, std::int32_t>> edges;
  for (std::size_t t = 0; t < count; ++t) {
    if (boundary.across[t] >= 0) continue;
    const auto* v = &boundary.triangles[3 * t];
    triangle[t] = walls.find({boundary.nodes[v[0]], boundary.nodes[v[1]], boundary.nodes[v[2]]});
    if (triangle[t] < 0) continue;
    for (int k = 0; k < 3; ++k) edges.emplace_back(edge_key(v[k], v[(k + 1) % 3]), static_cast<std::int32_t>(t));
  }
  std::sort(edges.begin(), edges.end());
  UnionFind groups(count);
  for (std::size_t e = 1; e < edges.size(); ++e) {
    const auto s = edges[e - 1].second, t = edges[e].second;
    if (edges[e].first == edges[e - 1].first && mesh.tri_patch[triangle[s]] == mesh.tri_patch[triangle[t]])
      groups.join(static_cast<std::size_t>(s), static_cast<std::size_t>(t));
  }
  std::vector<char> marked(count, 0);
  for (std::size_t t = 0; t < count; ++t)
    if (triangle[t] >= 0 && (static_cast<int>(marks->value(static_cast<std::size_t>(triangle[t]))) & walls.choosing()))
      marked[groups.find(t)] = 1;
  std::map<std::int32_t, int> votes;  // per patch: the mesh's triangles listed as the boundary's, less the others
  for (std::size_t t = 0; t < count; ++t) {
    if (triangle[t] < 0 || !marked[groups.find(t)]) continue;
    chosen.patch[t] = mesh.tri_patch[triangle[t]];
    chosen.folded[t] = (static_cast<int>(marks->value(static_cast<std::size_t>(triangle[t]))) & kMarkFoldedWall) != 0;
    const auto m = mesh.tri(static_cast<std::size_t>(triangle[t]));
    const auto* v = &boundary.triangles[3 * t];
    const LocalId b0 = boundary.nodes[v[0]], b1 = boundary.nodes[v[1]], b2 = boundary.nodes[v[2]];
    const bool same = (m[0] == b0 && m[1] == b1) || (m[0] == b1 && m[1] == b2) || (m[0] == b2 && m[1] == b0);
    votes[chosen.patch[t]] += same ? 1 : -1;
    chosen.mesh_triangles.push_back(triangle[t]);
  }
  for (const auto& [patch, vote] : votes) chosen.orders.emplace_back(patch, vote >= 0 ? 1 : -1);
  return chosen;
}

std::array<std::array<double, 3>, 2> box(const Mesh& mesh, const std::vector<LocalId>& tets) {
  std::array<double, 3> lo = mesh.point(mesh.tet(static_cast<std::size_t>(tets.front()))[0]), hi = lo;
  for (auto t : tets)
    for (auto n : mesh.tet(static_cast<std::size_t>(t)))
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], mesh.coords[3 * n + k]);
        hi[k] = std::max(hi[k], mesh.coords[3 * n + k]);
      }
  return {lo, hi};
}

// The worst lambda and kappa of the hole's tets that were valid: positive, and not overlapping
// another after a motion (RemeshMark's motion bit, where mark set it).
ReplacedQuality replaced_quality(const Mesh& mesh, const std::vector<LocalId>& tets, const Field* marks) {
  ReplacedQuality worst;
  for (auto t : tets) {
    if (marks && (static_cast<int>(marks->value(static_cast<std::size_t>(t))) & (kMarkInvalid | kMarkMotion))) continue;
    const auto v = mesh.tet(static_cast<std::size_t>(t));
    const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]), d = mesh.point(v[3]);
    if (orientation(a, b, c, d) <= 0) continue;
    worst.max_sliver = std::max(worst.max_sliver, sliver(a, b, c, d));
    worst.max_skewness = std::max(worst.max_skewness, skewness(a, b, c, d));
  }
  return worst;
}

// Whether the hole's tets can stay: none inverted or flat, none marked invalid or overlapping.
bool valid_as_it_is(const Mesh& mesh, const std::vector<LocalId>& tets, const Field* marks) {
  return std::all_of(tets.begin(), tets.end(), [&](LocalId t) {
    if (marks && (static_cast<int>(marks->value(static_cast<std::size_t>(t))) & (kMarkInvalid | kMarkMotion)))
      return false;
    const auto v = mesh.tet(static_cast<std::size_t>(t));
    return orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) > 0;
  });
}

std::string replaced_text(const ReplacedQuality& replaced) {
  char text[128];
  std::snprintf(text, sizeof text, "their worst valid tet: lambda %.3g, kappa %.3g", replaced.max_sliver,
                replaced.max_skewness);
  return text;
}

std::string describe(const Mesh& mesh, const Hole& hole) {
  const auto [lo, hi] = box(mesh, hole.tets);
  char text[256];
  std::snprintf(text, sizeof text, "region %lld (%zu tets, box [%g, %g, %g] - [%g, %g, %g])",
                static_cast<long long>(hole.id), hole.tets.size(), lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  return text;
}

using OldCellsSoon = std::shared_future<std::shared_ptr<const OldCells>>;

// The hole's removed tets for the size callback and the interpolation. With threads to spare
// they are indexed on another one while the filler starts: HXT asks for sizes only once it has
// triangulated the hole's boundary points and recovered its triangles (one thread), several
// times longer than the index takes.
OldCellsSoon old_cells_soon(const Mesh& mesh, std::vector<LocalId> tets, std::vector<LocalId> boundary_nodes,
                            int threads) {
  auto build = [&mesh, tets = std::move(tets), nodes = std::move(boundary_nodes)] {
    return std::make_shared<const OldCells>(mesh, tets, nodes);
  };
  if (threads > 1)
    return std::async(std::launch::async, [build = std::move(build)] {
             auto built = build();
             // The index's scratch arrays were freed into this thread's own malloc arena, which
             // keeps their pages unless asked.
             malloc_trim(0);
             return built;
           })
        .share();
  std::promise<std::shared_ptr<const OldCells>> built;
  built.set_value(build());
  return built.get_future().share();
}

// The tets MeshSize implies over `tets`, as split.cpp's host counts a region.
double implied_over(const Mesh& mesh, std::span<const double> node_size, const std::vector<LocalId>& tets) {
  double implied = 0;
  for (auto t : tets) {
    const auto v = mesh.tet(static_cast<std::size_t>(t));
    std::array<Point, 4> corners;
    std::array<double, 4> sizes;
    for (int k = 0; k < 4; ++k) {
      corners[k] = mesh.point(v[k]);
      sizes[k] = node_size[static_cast<std::size_t>(v[k])];
    }
    implied += implied_tets(corners, sizes);
  }
  return implied;
}

// The target edge length inside a hole as remesh-mark will judge it: the spec's, or MeshSize
// blended like any point data.
SizeAt plain_target(const SizeSpec* spec, std::span<const double> node_size, const OldCellsSoon& old) {
  return [spec, node_size, old](const Point& p) {
    if (spec) return spec->at(p);
    double h = 0;
    for (const auto& [node, w] : old.get()->node_weights(p)) h += w * node_size[static_cast<std::size_t>(node)];
    return h;
  };
}

// The target asked of the filler: the plain one, but half the poor tet's edge within two edges
// of a spot where an earlier attempt was poor, never below h / sqrt(sigma). Gmsh's edges
// spread around what it is asked for; asked for h / sigma, the edge of the size criterion,
// many of the spot's tets would fall below it and be cut out again by the next mark.
SizeAt asked_target(const SizeAt& plain, const std::vector<PoorSpot>& finer, double sigma) {
  return [plain, &finer, sigma](const Point& p) {
    double h = plain(p);
    const double floor = h / std::sqrt(sigma);
    for (const auto& s : finer)
      if (std::hypot(p[0] - s.at[0], p[1] - s.at[1], p[2] - s.at[2]) < 2 * s.edge)
        h = std::max(floor, std::min(h, s.edge / 2));
    return h;
  };
}

// The owned tets among `tets`: a hole never takes in a tet another rank owns (remesh-repartition
// gave each region a margin of owned layers for this).
std::vector<LocalId> owned_only(const Mesh& mesh, std::vector<LocalId> tets, bool& dropped) {
  const auto end = std::remove_if(tets.begin(), tets.end(), [&](LocalId t) { return mesh.tet_ghost[t] != kOwned; });
  dropped = dropped || end != tets.end();
  tets.erase(end, tets.end());
  return tets;
}

// Adds owned tets to a hole; a tet of another hole brings that whole hole along.
void grow(std::vector<Hole>& holes, std::size_t index, const std::vector<LocalId>& tets,
          std::vector<std::int32_t>& hole_of) {
  Hole& hole = holes[index];
  for (auto t : tets) {
    const auto other = hole_of[t];
    if (other == static_cast<std::int32_t>(index)) continue;
    if (other < 0) {
      hole_of[t] = static_cast<std::int32_t>(index);
      hole.tets.push_back(t);
      continue;
    }
    Hole& absorbed = holes[other];
    absorbed.alive = false;
    for (auto u : absorbed.tets) hole_of[u] = static_cast<std::int32_t>(index);
    hole.tets.insert(hole.tets.end(), absorbed.tets.begin(), absorbed.tets.end());
    hole.absorbed_holes.push_back(static_cast<std::size_t>(other));
    hole.absorbed.push_back(absorbed.id);
    hole.absorbed.insert(hole.absorbed.end(), absorbed.absorbed.begin(), absorbed.absorbed.end());
    hole.failures.insert(hole.failures.end(), absorbed.failures.begin(), absorbed.failures.end());
    hole.finer.insert(hole.finer.end(), absorbed.finer.begin(), absorbed.finer.end());
    hole.enlargements = std::max(hole.enlargements, absorbed.enlargements);
    hole.seconds += absorbed.seconds;
  }
  std::sort(hole.tets.begin(), hole.tets.end());
}

// Takes the hole back to its best attempt: the tets taken in since go back to where they were
// (the regions absorbed since are holes of their own again, with the fills they had).
void restore_best(std::vector<Hole>& holes, std::size_t index, std::vector<std::int32_t>& hole_of) {
  Hole& hole = holes[index];
  Attempt& best = *hole.best;
  for (auto t : hole.tets) hole_of[t] = -1;
  for (std::size_t k = best.absorbed_holes; k < hole.absorbed_holes.size(); ++k) {
    Hole& released = holes[hole.absorbed_holes[k]];
    released.alive = true;
    hole.seconds -= released.seconds;
    for (auto t : released.tets) hole_of[t] = static_cast<std::int32_t>(hole.absorbed_holes[k]);
  }
  hole.absorbed_holes.resize(best.absorbed_holes);
  hole.absorbed.resize(best.absorbed_ids);
  hole.tets = std::move(best.tets);
  for (auto t : hole.tets) hole_of[t] = static_cast<std::int32_t>(index);
  hole.boundary = std::move(best.boundary);
  hole.filled = std::move(best.filled);
  hole.replaced = best.replaced;
  hole.walls = best.walls;
  hole.old_cells = std::move(best.old_cells);
  hole.acceptance = Acceptance::NoWorse;
  hole.best.reset();
}

// Remeshes the hole's chosen walls (chosen_walls, remesh_walls) into its boundary and `points`.
// A remeshing that fails its checks keeps the walls as they were, the reason in the hole's
// failures.
void remesh_hole_walls(const Mesh& mesh, Hole& hole, std::vector<Point>& points, const WallTriangles& walls,
                       const SizeAt& target, const Geometry* geometry, const WallOptions& options) {
  const auto chosen = chosen_walls(mesh, hole.boundary, walls);
  if (chosen.mesh_triangles.empty()) return;
  try {
    WallReport report;
    auto remeshed = remesh_walls(hole.boundary, points, chosen.patch, target, geometry, options, report, chosen.folded);
    auto remeshed_points = boundary_points(mesh, remeshed);
    if (const auto defect = boundary_defect(remeshed, remeshed_points); !defect.empty())
      throw WallFailure("the new walls: " + defect);
    report.volume_change = (remeshed.volume() - hole.boundary.volume()) / hole.boundary.volume();
    remeshed.replaced_walls = chosen.mesh_triangles;
    remeshed.wall_orders = chosen.orders;
    hole.boundary = std::move(remeshed);
    points = std::move(remeshed_points);
    hole.walls = report;
  } catch (const WallFailure& e) {
    hole.failures.push_back(std::string("walls kept: ") + e.what());
  }
}

// How close to the best attempt's worst tet (relative, both measures) an enlarged fill's worst
// is taken as the same tet again. Exact equality missed the mesher's own bad tets, which come
// back a little different after every enlargement.
constexpr double kStalled = 0.01;
// Rounds of removing pinches and thin faces before a fill is tried anyway (each round takes
// a few tets).
constexpr int kClearingRounds = 8;
// Most places of a hole where the target size is halved after poor fills.
constexpr std::size_t kMaxFinerSpots = 64;
// Boundary triangles (not walls) with a smaller angle are moved out of the way (degrees).
constexpr double kMinInterfaceAngle = 12.0;

// What one attempt at a hole gave.
struct AttemptOutcome {
  std::vector<LocalId> in_the_way;  // pinching or thin-faced tets to take in first: no fill was tried
  std::vector<LocalId> near;        // mesh nodes where the fill failed or was poor
  std::string failure;
  bool valid = false;   // a valid fill, in hole.filled
  // ... whose worst tet the walls force (worst_forced_by_walls), or whose tets past the limits
  // are all near a split region's cut (poor_only_near_cut); no worse either way
  bool forced = false;
};

// Tries a hole until a fill is accepted or the escalation runs out, growing it in between. A
// fill within the limits ends the escalation; so does one whose only tets past them have all
// four corners on walls, or whose worst tet the walls force. When the enlargements run out,
// or one left the worst tet as it was, the best valid attempt is taken if it is no worse than
// what it replaces; otherwise the region stays as it was if it is valid, or fails.
class HoleFilling {
 public:
  struct Context {
    const Mesh& mesh;
    const Csr& node_tets;
    const std::vector<LocalId>& neighbour;
    const HoleFiller& filler;
    const RemeshOptions& options;
    const SizeSpec* spec;
    std::span<const double> node_size;
    const WallTriangles* walls;
    const Geometry* geometry;
  };
  HoleFilling(const Context& context, std::vector<Hole>& holes, std::vector<std::int32_t>& hole_of,
              std::vector<bool>& in_hole)
      : c_(context),
        holes_(holes),
        hole_of_(hole_of),
        in_hole_(in_hole),
        marks_(c_.mesh.tet_fields.find(kRemeshMark)),
        cut_(c_.mesh.node_fields.find(kRegionCut)),
        share_(c_.mesh.tet_fields.find(kCountPerImplied)) {}

  void run(std::size_t index) {
    const auto start = std::chrono::steady_clock::now();
    int clearing_rounds = 0;
    reached_other_rank_ = false;
    while (true) {
      Hole& hole = holes_[index];
      auto outcome = attempt(hole, clearing_rounds < kClearingRounds);
      if (!outcome.in_the_way.empty()) {
        ++clearing_rounds;
        grow(holes_, index, outcome.in_the_way, hole_of_);
        continue;
      }
      if (outcome.valid && accepted(hole, outcome.forced)) break;
      const bool stalled = outcome.valid && keep_as_candidate(hole, outcome);
      hole.failures.push_back(outcome.failure);
      const auto layer = hole.enlargements < c_.options.max_enlarge && !stalled ? enlargement(hole, outcome.near)
                                                                                : std::vector<LocalId>{};
      if (layer.empty()) {
        end_escalation(index, outcome.failure);
        break;
      }
      ++hole.enlargements;
      clearing_rounds = 0;
      grow(holes_, index, layer, hole_of_);
    }
    holes_[index].seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }

 private:
  // Marks the hole's tets in in_hole for as long as it lives.
  class InHole {
   public:
    InHole(std::vector<bool>& in_hole, const std::vector<LocalId>& tets) : in_hole_(in_hole), tets_(tets) {
      for (auto t : tets_) in_hole_[t] = true;
    }
    ~InHole() {
      for (auto t : tets_) in_hole_[t] = false;
    }
    InHole(const InHole&) = delete;
    InHole& operator=(const InHole&) = delete;

   private:
    std::vector<bool>& in_hole_;
    const std::vector<LocalId>& tets_;
  };

  // The hole's boundary, the tets in its way if clearing is still allowed, else a fill.
  AttemptOutcome attempt(Hole& hole, bool may_clear) {
    const InHole marked(in_hole_, hole.tets);
    AttemptOutcome outcome;
    try {
      hole.boundary = hole_faces(c_.mesh, hole.tets, in_hole_, c_.neighbour);
      find_cut(hole.boundary);
      auto points = boundary_points(c_.mesh, hole.boundary);
      if (may_clear) outcome.in_the_way = tets_in_the_way(hole, points);
      if (outcome.in_the_way.empty()) fill(hole, points, outcome);
    } catch (const FillFailure& e) {
      outcome.failure = e.what();
      add_mesh_nodes(hole, e.near, outcome.near);
    } catch (const Error& e) {
      throw RegionFailure(describe(c_.mesh, hole) + ": " + e.what());
    }
    return outcome;
  }

  std::vector<LocalId> tets_in_the_way(const Hole& hole, const std::vector<Point>& points) {
    auto found = pinch_tets(c_.mesh, c_.node_tets, hole.boundary, in_hole_);
    if (found.empty()) found = tets_behind_thin_faces(hole.boundary, points, kMinInterfaceAngle);
    return owned_only(c_.mesh, std::move(found), reached_other_rank_);
  }

  // Walls the motion folded cross each other: they are repaired first (remesh_hole_walls),
  // and the boundary's crossings looked for in what that leaves.
  void fill(Hole& hole, std::vector<Point>& points, AttemptOutcome& outcome) {
    find_shells(hole.boundary, points);
    outcome.failure = boundary_defect(hole.boundary, points, c_.walls == nullptr);
    if (!outcome.failure.empty()) return;
    const auto old = old_cells_soon(c_.mesh, hole.tets, hole.boundary.nodes, c_.filler.threads());
    const auto plain = plain_target(c_.spec, c_.node_size, old);
    hole.walls = WallReport{};
    if (c_.walls) {
      remesh_hole_walls(c_.mesh, hole, points, *c_.walls, plain, c_.geometry, c_.options.walls);
      if (hole.boundary.replaced_walls.empty()) outcome.failure = boundary_defect(hole.boundary, points);
      if (!outcome.failure.empty()) return;
    }
    const auto& limits = c_.options.fill;
    hole.replaced = replaced_quality(c_.mesh, hole.tets, marks_);
    if (!c_.spec) {
      hole.replaced.removed_tets = static_cast<std::int64_t>(hole.tets.size());
      hole.replaced.count_scale = c_.options.count_scale;
      if (share_)
        for (auto t : hole.tets)
          hole.replaced.removed_per_implied = std::max(hole.replaced.removed_per_implied, share_->value(static_cast<std::size_t>(t)));
      if (hole.replaced.removed_per_implied > 0) hole.replaced.removed_implied = implied_over(c_.mesh, c_.node_size, hole.tets);
    }
    const bool may_enlarge = hole.enlargements < c_.options.max_enlarge;
    if (hole.finer.empty()) {
      hole.filled = c_.filler.fill(hole.boundary, points, plain, hole.replaced, may_enlarge);
    } else {
      hole.filled = c_.filler.fill(hole.boundary, points, asked_target(plain, hole.finer, limits.sigma), hole.replaced,
                                   may_enlarge);
      judge_by_target(hole.filled, points, plain, limits.sigma);
    }
    hole.old_cells = old.get();
    outcome.valid = true;
    outcome.forced = !within_limits(hole.filled, limits) &&
                     ((worst_forced_by_walls(hole.filled, hole.boundary, points, limits) &&
                       no_worse(hole.filled, hole.replaced, limits)) ||
                      poor_only_near_cut(hole, points));
  }

  // What is past the limits is what the walls force, or no worse: no enlargement moves a wall
  // node or a wall triangle.
  bool accepted(Hole& hole, bool forced) const {
    if (within_limits(hole.filled, c_.options.fill)) {
      hole.acceptance = Acceptance::Limits;
      return true;
    }
    if (!within_limits_off_walls(hole.filled, c_.options.fill) && !forced) return false;
    hole.acceptance = Acceptance::NoWorse;
    return true;
  }

  // A part of a split region whose only tets past the limits are near the cut (poor_only_near),
  // no worse than what it replaces: the second pass over the cut remeshes those (split.hpp), so
  // enlarging here would only be undone.
  bool poor_only_near_cut(const Hole& hole, std::span<const Point> points) const {
    return !hole.boundary.on_cut.empty() && no_worse(hole.filled, hole.replaced, c_.options.fill) &&
           poor_only_near(hole.filled, points, hole.boundary.on_cut);
  }

  void find_cut(HoleBoundary& boundary) const {
    if (!cut_) return;
    boundary.on_cut.resize(boundary.nodes.size());
    for (std::size_t i = 0; i < boundary.nodes.size(); ++i)
      boundary.on_cut[i] = cut_->value(static_cast<std::size_t>(boundary.nodes[i])) >= 1;
    if (std::none_of(boundary.on_cut.begin(), boundary.on_cut.end(), [](bool b) { return b; })) boundary.on_cut.clear();
  }

  // A valid fill past the limits: where it was poor goes into the outcome and the hole's finer
  // spots, and it becomes the best attempt if it is (an acceptable one before any other, then
  // the least bad). Returns whether escalating further is pointless: the enlargement left the
  // worst tet as it was, within kStalled in both measures, so it did not reach what makes it
  // poor; or the fill is acceptable and already past the size escalation is for.
  bool keep_as_candidate(Hole& hole, AttemptOutcome& outcome) const {
    const auto& limits = c_.options.fill;
    const bool acceptable = no_worse(hole.filled, hole.replaced, limits);
    outcome.failure = "quality: " + quality_text(hole.filled, limits);
    add_mesh_nodes(hole, hole.filled.poor_near, outcome.near);
    // The size callback looks at every spot: a few dozen are what a real fill needs.
    for (const auto& spot : hole.filled.poor_spots)
      if (hole.finer.size() < kMaxFinerSpots) hole.finer.push_back(spot);
    auto about = [](double a, double b) { return std::abs(a - b) <= kStalled * std::max(a, b); };
    const bool stalled = (hole.best && about(hole.filled.max_sliver, hole.best->filled.max_sliver) &&
                          about(hole.filled.max_skewness, hole.best->filled.max_skewness)) ||
                         (acceptable && hole.filled.num_tets() > limits.escalate_up_to);
    const bool counted = count_error(hole.filled, hole.replaced) <= kCountBound;
    const bool best_counted = hole.best && count_error(hole.best->filled, hole.best->replaced) <= kCountBound;
    if (!hole.best || (acceptable && !hole.best->no_worse) ||
        (acceptable == hole.best->no_worse &&
         (acceptable && counted != best_counted ? counted
                                                : badness(hole.filled, limits) < badness(hole.best->filled, limits))))
      hole.best = Attempt{hole.tets,   hole.absorbed_holes.size(), hole.absorbed.size(), hole.boundary,
                          hole.filled, hole.replaced,                acceptable,           hole.walls,
                          hole.old_cells};
    return stalled;
  }

  // The tets an enlargement adds. Where a few tets were poor, the tets around their boundary
  // corners go in (the trouble is local), one node layer more with every enlargement (one
  // layer each time left poor regions poor after three); otherwise, or if there are none left
  // there, a whole layer.
  std::vector<LocalId> enlargement(const Hole& hole, const std::vector<LocalId>& near) {
    const InHole marked(in_hole_, hole.tets);
    auto layer = owned_only(c_.mesh, tets_around_nodes(c_.node_tets, near, in_hole_), reached_other_rank_);
    for (auto t : layer) in_hole_[t] = true;
    for (int ring = 0; ring < hole.enlargements && !layer.empty(); ++ring) {
      std::vector<LocalId> ring_nodes;
      for (auto t : layer)
        for (auto n : c_.mesh.tet(static_cast<std::size_t>(t))) ring_nodes.push_back(n);
      std::sort(ring_nodes.begin(), ring_nodes.end());
      ring_nodes.erase(std::unique(ring_nodes.begin(), ring_nodes.end()), ring_nodes.end());
      const auto more = owned_only(c_.mesh, tets_around_nodes(c_.node_tets, ring_nodes, in_hole_), reached_other_rank_);
      for (auto t : more) in_hole_[t] = true;
      layer.insert(layer.end(), more.begin(), more.end());
    }
    if (layer.empty())
      layer = owned_only(c_.mesh, hole_layer(c_.mesh, c_.node_tets, hole.tets, in_hole_), reached_other_rank_);
    for (auto t : layer) in_hole_[t] = false;
    std::sort(layer.begin(), layer.end());
    return layer;
  }

  // No enlargement is left: the best attempt if it is no worse, else the region as it was if
  // its tets are valid; else the region fails.
  void end_escalation(std::size_t index, const std::string& last_failure) {
    Hole& hole = holes_[index];
    if (hole.best && hole.best->no_worse) {
      restore_best(holes_, index, hole_of_);
      return;
    }
    if (valid_as_it_is(c_.mesh, hole.tets, marks_)) {
      hole.acceptance = Acceptance::KeptAsItWas;
      hole.replaced = replaced_quality(c_.mesh, hole.tets, marks_);
      hole.filled = FilledHole{};
      hole.filled.why = "no valid fill was no worse than these tets";
      hole.best.reset();
      return;
    }
    std::string text = describe(c_.mesh, hole) + ": no valid fill ";
    if (hole.best)
      text = describe(c_.mesh, hole) + ": no fill within the quality limits or no worse than the tets it replaces (" +
             replaced_text(hole.best->replaced) + ") ";
    text += "after " + std::to_string(hole.enlargements) + " enlargements";
    if (reached_other_rank_)
      text += " (an enlargement reached tets owned by another rank: run remesh-repartition with a larger --margin)";
    throw RegionFailure(text + "; last attempt: " + last_failure);
  }

  // The mesh nodes of the boundary nodes `boundary_indices` names.
  static void add_mesh_nodes(const Hole& hole, const std::vector<std::int32_t>& boundary_indices,
                             std::vector<LocalId>& nodes) {
    for (auto i : boundary_indices)
      if (static_cast<std::size_t>(i) < hole.boundary.nodes.size()) nodes.push_back(hole.boundary.nodes[i]);
  }

  const Context& c_;
  std::vector<Hole>& holes_;
  std::vector<std::int32_t>& hole_of_;
  std::vector<bool>& in_hole_;
  const Field* marks_;
  const Field* cut_;    // RegionCut, while a split region's parts are filled
  const Field* share_;  // CountPerImplied, likewise
  bool reached_other_rank_ = false;
};

// Writes what a tet that came out of the fill (new or kept as it was) carries: no mark, no
// region, and its quality in AcceptedQuality if it is past the limits (0 0 otherwise), for
// remesh-mark to leave alone. The arrays are looked up once for all tets, and a tet of a fill
// within the limits is not measured again.
class RemeshedRecord {
 public:
  RemeshedRecord(Mesh& mesh, const FillOptions& options)
      : mesh_(mesh),
        options_(options),
        mark_(mesh.tet_fields.find(kRemeshMark)),
        region_(mesh.tet_fields.find(kRegion)),
        accepted_(mesh.tet_fields.find(kAcceptedQuality)) {}
  void write(std::size_t t, bool known_within_limits) const {
    double lambda = 0, kappa = 0;
    if (!known_within_limits) {
      const auto v = mesh_.tet(t);
      const Point a = mesh_.point(v[0]), b = mesh_.point(v[1]), c = mesh_.point(v[2]), d = mesh_.point(v[3]);
      lambda = sliver(a, b, c, d);
      kappa = skewness(a, b, c, d);
    }
    const bool past = lambda > options_.max_sliver || kappa > options_.max_skewness;
    if (mark_) mark_->set(t, 0, 0);
    if (region_) region_->set(t, 0, -1);
    accepted_->set(t, 0, past ? lambda : 0.0);
    accepted_->set(t, 1, past ? kappa : 0.0);
  }

 private:
  const Mesh& mesh_;
  const FillOptions& options_;
  Field *mark_, *region_, *accepted_;
};

// Puts a hole's new wall triangles in place of those they replace, with the cell data of one
// of them (of the same patch), no mark and no accepted quality. `local`: mesh node of each
// boundary node.
void replace_walls(Mesh& mesh, const HoleBoundary& boundary, const std::vector<LocalId>& local,
                   std::vector<bool>& keep_tri) {
  if (boundary.replaced_walls.empty()) return;
  std::map<std::int32_t, LocalId> model;  // patch -> a replaced triangle
  for (auto s : boundary.replaced_walls) {
    keep_tri[static_cast<std::size_t>(s)] = false;
    model.try_emplace(mesh.tri_patch[static_cast<std::size_t>(s)], s);
  }
  std::vector<std::byte> record(mesh.tri_fields.record_bytes());
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
    const auto patch = boundary.new_wall_patch[t];
    if (patch <= 0) continue;
    const auto* v = &boundary.triangles[3 * t];
    const LocalId a = local[v[0]], b = local[v[1]], c = local[v[2]];
    const auto order = std::find_if(boundary.wall_orders.begin(), boundary.wall_orders.end(),
                                    [patch](const auto& o) { return o.first == patch; });
    if (order == boundary.wall_orders.end() || order->second > 0)
      mesh.tri_nodes.insert(mesh.tri_nodes.end(), {a, b, c});
    else
      mesh.tri_nodes.insert(mesh.tri_nodes.end(), {a, c, b});
    mesh.tri_gid.push_back(-1);
    mesh.tri_ghost.push_back(kOwned);
    mesh.tri_patch.push_back(patch);
    mesh.tri_fields.write_record(static_cast<std::size_t>(model.at(patch)), record.data());
    mesh.tri_fields.append_record(record);
    const std::size_t s = mesh.num_tris() - 1;
    if (Field* mark = mesh.tri_fields.find(kRemeshMark)) mark->set(s, 0, 0);
    if (Field* region = mesh.tri_fields.find(kRegion)) region->set(s, 0, -1);
    if (Field* accepted = mesh.tri_fields.find(kAcceptedQuality)) accepted->set(s, 0, 0.0), accepted->set(s, 1, 0.0);
    // Without --remesh-walls (a fold repaired) sizes are not judged, and there is no such array.
    if (Field* accepted = mesh.tri_fields.find(kAcceptedSize)) accepted->set(s, 0, boundary.new_wall_accepted_size[t]);
    keep_tri.push_back(true);
  }
}

// Whether every tet of `tets` carries the same cell data, but for the arrays RemeshedRecord
// sets anew on every new tet: then each new tet takes that record, and no old tet need be
// found for its centroid.
bool same_cell_data(const Mesh& mesh, const std::vector<LocalId>& tets) {
  for (const auto& f : mesh.tet_fields.fields) {
    if (f.name == kRemeshMark || f.name == kRegion || f.name == kAcceptedQuality) continue;
    const auto first = f.tuple(static_cast<std::size_t>(tets.front()));
    for (auto t : tets) {
      const auto tuple = f.tuple(static_cast<std::size_t>(t));
      if (std::memcmp(tuple.data(), first.data(), first.size()) != 0) return false;
    }
  }
  return true;
}

// Removes the holes' tets and puts their fills in, with data for what is new.
void replace_holes(Mesh& mesh, const std::vector<Hole>& holes, const std::vector<std::int32_t>& hole_of,
                   const FillOptions& options, int threads) {
  std::vector<bool> keep_tet(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) keep_tet[t] = mesh.tet_ghost[t] == kOwned && hole_of[t] < 0;
  std::vector<bool> keep_tri(mesh.num_tris());
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) keep_tri[s] = mesh.tri_ghost[s] == kOwned;
  std::vector<std::byte> record(mesh.tet_fields.record_bytes());
  const RemeshedRecord remeshed(mesh, options);
  for (const auto& hole : holes) {
    if (!hole.alive) continue;
    if (hole.acceptance == Acceptance::KeptAsItWas) {
      for (auto t : hole.tets) {
        keep_tet[t] = true;
        remeshed.write(static_cast<std::size_t>(t), false);
      }
      continue;
    }
    // A hole whose walls were remeshed lost old wall nodes from its boundary after the fill's
    // old tets were located: located again, so that the nearest-node fallback sees only the
    // accepted boundary's nodes.
    std::optional<OldCells> relocated;
    if (!hole.boundary.replaced_walls.empty()) relocated.emplace(mesh, hole.tets, hole.boundary.nodes);
    const OldCells& old = relocated ? *relocated : *hole.old_cells;
    // Where each new node and tet takes its data from: located on `threads` (a million
    // lookups in a large hole), appended in order.
    const auto& wall_points = hole.boundary.wall_points;
    const auto& new_points = hole.filled.new_points;
    std::vector<Weights> weights(wall_points.size() + new_points.size());
    parallel_for(threads, weights.size(), [&](std::size_t begin, std::size_t end, std::size_t) {
      for (std::size_t i = begin; i < end; ++i)
        weights[i] = old.node_weights(i < wall_points.size() ? wall_points[i] : new_points[i - wall_points.size()]);
    });
    std::vector<LocalId> local(hole.boundary.nodes.begin(), hole.boundary.nodes.end());
    for (std::size_t i = 0; i < weights.size(); ++i) {
      const Point& p = i < wall_points.size() ? wall_points[i] : new_points[i - wall_points.size()];
      local.push_back(static_cast<LocalId>(mesh.num_nodes()));
      mesh.coords.insert(mesh.coords.end(), p.begin(), p.end());
      mesh.node_gid.push_back(-1);
      append_interpolated(mesh.node_fields, weights[i]);
    }
    replace_walls(mesh, hole.boundary, local, keep_tri);
    const bool uniform = same_cell_data(mesh, hole.tets);
    const bool fill_within_limits = within_limits(hole.filled, options);
    std::vector<LocalId> source;
    if (uniform) {
      mesh.tet_fields.write_record(static_cast<std::size_t>(hole.tets.front()), record.data());
    } else {
      source.resize(hole.filled.num_tets());
      parallel_for(threads, source.size(), [&](std::size_t begin, std::size_t end, std::size_t) {
        for (std::size_t t = begin; t < end; ++t) {
          Point centroid{0, 0, 0};
          for (int v = 0; v < 4; ++v) {
            const Point corner = mesh.point(local[static_cast<std::size_t>(hole.filled.tets[4 * t + v])]);
            for (int k = 0; k < 3; ++k) centroid[k] += corner[k] / 4;
          }
          source[t] = old.cell_for(centroid);
        }
      });
    }
    for (std::size_t t = 0; t < hole.filled.num_tets(); ++t) {
      for (int v = 0; v < 4; ++v)
        mesh.tet_nodes.push_back(local[static_cast<std::size_t>(hole.filled.tets[4 * t + v])]);
      mesh.tet_gid.push_back(-1);
      mesh.tet_ghost.push_back(kOwned);
      if (!uniform) mesh.tet_fields.write_record(static_cast<std::size_t>(source[t]), record.data());
      mesh.tet_fields.append_record(record);
      keep_tet.push_back(true);
      remeshed.write(mesh.num_tets() - 1, fill_within_limits);
    }
  }
  if (Field* displacement = mesh.node_fields.find(kDisplacement))
    std::fill(displacement->bytes.begin(), displacement->bytes.end(), std::byte{0});
  mesh.keep(keep_tet, keep_tri);
}

// The cell arrays a fill writes, added with zeros where the input has none.
void add_accepted_arrays(Mesh& mesh, bool remesh_walls) {
  if (!accepted_quality(mesh)) {
    mesh.tet_fields.assign(kAcceptedQuality, VTK_DOUBLE, 2, std::vector<double>(2 * mesh.num_tets(), 0.0));
    mesh.tri_fields.assign(kAcceptedQuality, VTK_DOUBLE, 2, std::vector<double>(2 * mesh.num_tris(), 0.0));
  }
  if (remesh_walls && !accepted_size(mesh)) {
    mesh.tet_fields.assign(kAcceptedSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_tets(), 0.0));
    mesh.tri_fields.assign(kAcceptedSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_tris(), 0.0));
  }
}

// One hole per region owned here, by ascending id; hole_of per local tet.
std::vector<Hole> holes_of_regions(const Mesh& mesh, const std::vector<GlobalId>& region,
                                   std::vector<std::int32_t>& hole_of) {
  std::map<GlobalId, std::vector<LocalId>> by_id;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0 && mesh.tet_ghost[t] == kOwned) by_id[region[t]].push_back(static_cast<LocalId>(t));
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0 && mesh.tet_ghost[t] != kOwned && by_id.count(region[t]))
      throw RegionFailure("region " + std::to_string(region[t]) +
                          " is split between ranks (run remesh-repartition first)");
  std::vector<Hole> holes;
  for (auto& [id, tets] : by_id) {
    for (auto t : tets) hole_of[t] = static_cast<std::int32_t>(holes.size());
    Hole hole;
    hole.id = id;
    hole.tets = std::move(tets);
    holes.push_back(std::move(hole));
  }
  return holes;
}

// MeshSize as plain doubles (empty with a spec): the size callback reads four of them for every
// point Gmsh asks about, a type dispatch each through Field::value.
std::vector<double> node_sizes(const Mesh& mesh, const SizeSpec* spec) {
  const Field* mesh_size = mesh.node_fields.find(kMeshSize);
  if (!spec && !mesh_size) throw Error("no size specification given and no point array MeshSize");
  std::vector<double> sizes;
  if (spec) return sizes;
  sizes.resize(mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) sizes[n] = mesh_size->value(n);
  return sizes;
}

// The walls a fill may change: all with --remesh-walls, else only folded ones, which are
// repaired whatever the options; none if there are none.
std::optional<WallTriangles> changeable_walls(const Mesh& mesh, bool remesh_walls) {
  if (remesh_walls) return WallTriangles(mesh, 0xff);
  if (has_folded_walls(mesh)) return WallTriangles(mesh, kMarkFoldedWall);
  return std::nullopt;
}

// The smaller holes first: the filler learns from them how far Gmsh overshoots the target
// here, so that the large ones (most of the fill's time) are not filled twice for size.
std::vector<std::size_t> filling_order(const std::vector<Hole>& holes) {
  std::vector<std::size_t> order(holes.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return holes[a].tets.size() < holes[b].tets.size(); });
  return order;
}

// Every tet's six edges, the removed tets' in the last valid mesh.
EdgeLengths removed_edges(const Mesh& mesh, const std::vector<LocalId>& tets) {
  const Field* disp = displacement_field(mesh);
  std::vector<double> lengths;
  lengths.reserve(6 * tets.size());
  for (auto t : tets) {
    const auto v = mesh.tet(static_cast<std::size_t>(t));
    std::array<Point, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = old_point(mesh, disp, v[k]);
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) lengths.push_back(vec::distance(p[a], p[b]));
  }
  return edge_lengths(std::move(lengths));
}

EdgeLengths created_edges(const Mesh& mesh, const Hole& hole) {
  const auto points = boundary_points(mesh, hole.boundary);
  const FilledHole& f = hole.filled;
  std::vector<double> lengths;
  lengths.reserve(6 * f.num_tets());
  for (std::size_t t = 0; t < f.num_tets(); ++t) {
    const auto* v = &f.tets[4 * t];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b) lengths.push_back(vec::distance(f.point(v[a], points), f.point(v[b], points)));
  }
  return edge_lengths(std::move(lengths));
}

RegionReport report_of(const Mesh& mesh, const Hole& hole) {
  const bool kept = hole.acceptance == Acceptance::KeptAsItWas;
  const FilledHole& f = hole.filled;
  RegionReport r;
  r.id = hole.id;
  r.absorbed = hole.absorbed;
  r.tets_in = static_cast<std::int64_t>(hole.tets.size());
  r.tets_out = kept ? r.tets_in : static_cast<std::int64_t>(f.num_tets());
  r.removed_edges = removed_edges(mesh, hole.tets);
  r.created_edges = kept ? r.removed_edges : created_edges(mesh, hole);
  r.implied_tets = kept ? static_cast<double>(r.tets_in) : f.implied_tets;
  r.new_nodes = static_cast<std::int64_t>(f.new_points.size());
  r.enlargements = hole.enlargements;
  r.wall_triangles = std::count(hole.boundary.across.begin(), hole.boundary.across.end(), -1);
  r.failures = hole.failures;
  r.seconds = hole.seconds;
  r.min_dihedral = f.min_dihedral, r.max_sliver = f.max_sliver, r.max_skewness = f.max_skewness;
  if (kept) {
    r.max_sliver = hole.replaced.max_sliver, r.max_skewness = hole.replaced.max_skewness;
    for (auto t : hole.tets) {
      const auto v = mesh.tet(static_cast<std::size_t>(t));
      r.min_dihedral = std::min(
          r.min_dihedral, dihedral_angles(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])).min);
    }
  }
  r.mean_radius_ratio = f.mean_radius_ratio, r.size_conformity = f.size_conformity;
  r.edge_ratio_mean = f.edge_ratio_mean, r.edge_ratio_spread = f.edge_ratio_spread, r.new_edges = f.new_edges;
  r.size_ratio_mean = f.size_ratio_mean, r.size_ratio_spread = f.size_ratio_spread, r.sized_tets = f.sized_tets;
  r.size_tries = f.size_tries;
  r.acceptance = hole.acceptance;
  r.replaced = hole.replaced;
  r.filler = f.filler, r.algorithm = f.algorithm, r.why = f.why;
  r.walls_remeshed = !kept && !hole.boundary.replaced_walls.empty();
  if (r.walls_remeshed) r.walls = hole.walls;
  const auto [lo, hi] = box(mesh, hole.tets);
  r.lo = lo, r.hi = hi;
  return r;
}

}  // namespace

std::vector<RegionReport> remesh_regions(Mesh& mesh, const std::vector<GlobalId>& region, const RemeshOptions& options,
                                         const SizeSpec* spec, const Geometry* geometry) {
  const HoleFiller filler(options.fill);
  return remesh_regions(mesh, region, options, spec, filler, geometry);
}

std::vector<RegionReport> remesh_regions(Mesh& mesh, const std::vector<GlobalId>& region, const RemeshOptions& options,
                                         const SizeSpec* spec, const HoleFiller& filler, const Geometry* geometry) {
  const auto node_size = node_sizes(mesh, spec);
  add_accepted_arrays(mesh, options.walls.remesh);
  std::vector<std::int32_t> hole_of(mesh.num_tets(), -1);
  auto holes = holes_of_regions(mesh, region, hole_of);
  std::vector<RegionReport> reports;
  if (!holes.empty()) {
    const auto node_tets = node_to_tets(mesh);
    const auto neighbour = face_neighbours(mesh, filler.threads());
    const auto walls = changeable_walls(mesh, options.walls.remesh);
    const HoleFilling::Context context{mesh,    node_tets, neighbour, filler, options, spec, node_size,
                                       walls ? &*walls : nullptr, geometry};
    std::vector<bool> in_hole(mesh.num_tets(), false);
    HoleFilling filling(context, holes, hole_of, in_hole);
    for (auto i : filling_order(holes))
      if (holes[i].alive) filling.run(i);
    for (const auto& hole : holes)
      if (hole.alive) reports.push_back(report_of(mesh, hole));
  }
  replace_holes(mesh, holes, hole_of, options.fill, filler.threads());
  return reports;
}

}  // namespace remesh
