#pragma once
// Filling one hole with tets, the boundary kept exactly: every boundary triangle becomes a face
// of one new tet and no boundary node moves or is added. Two backends, each in its own file:
// the Gmsh library (fill_gmsh, the default: it keeps every valid boundary and grades the size)
// and CGAL's Delaunay triangulation with tetrahedral remeshing (fill_cgal: only where the
// boundary can be recovered by flips, at one size per hole). Every fill, whichever backend
// made it, is verified and measured here before anyone uses it. Validity is the only gate: a
// fill that fails verification is a failure; a valid fill past the quality limits is returned
// with its poor places named, and the caller decides (remesh_regions: enlarge, or keep the
// best valid attempt when it is no worse than what it replaces).
#include <algorithm>
#include <array>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "error.hpp"
#include "hole.hpp"
#include "predicates.hpp"

namespace remesh {

enum class FillAlgorithm {
  Hxt,       // Gmsh's Mesh.Algorithm3D = 10: fast; results may vary from run to run
  Delaunay,  // Mesh.Algorithm3D = 1: slower, deterministic
};
const char* algorithm_name(FillAlgorithm algorithm);  // "hxt", "delaunay"

enum class Filler { Gmsh, Cgal };
const char* filler_name(Filler filler);  // "gmsh", "cgal"

struct FillOptions {
  Filler filler = Filler::Gmsh;  // CGAL falls back to Gmsh on a hole it cannot fill well
  FillAlgorithm algorithm = FillAlgorithm::Hxt;
  // Gmsh makes edges longer than its size callback asks, so it is asked for this fraction of
  // the target; each large fill is then corrected by the tets it made against those it was to
  // make (fill_gmsh). This is the first fill's factor: later fills by the same filler start
  // from the factor the earlier large ones measured (how far Gmsh overshoots depends on the
  // case; docs/design.md).
  double size_factor = 0.7;
  // The quality a fill aims at (lambda, kappa, DESIGN.md): past them a fill is escalated
  // (optimised, refilled by the other algorithm, enlarged), never rejected for that alone.
  double max_sliver = 5.0;
  double max_skewness = 10.0;
  // The marker's size relaxation factor (MarkOptions::sigma): a tet conforms to the target h
  // when its mean edge is within [h / sigma, sigma h], and a fill's finer spots never ask for
  // less than h / sigma, so that the next mark does not cut them out again.
  double sigma = 1.9;
  // A fill of more tets than this that is past the limits but no worse than what it replaces
  // is taken as it is: neither filled again by Delaunay nor enlarged, each of which refills the
  // whole hole to change a few tets. Such a fill at the corrected size is also preferred to
  // one within the limits at the wrong size.
  std::size_t escalate_up_to = 100000;
  // Threads of a rank's fills: Gmsh's for a hole of 20,000+ boundary triangles (HXT meshes in
  // parallel), and those of the loops that measure, mend and verify a fill (cores.hpp: fills of
  // more than a block of tets); 0: as many as the rank's share of its node's fill work gives it
  // (threads_for_work): while one rank fills a large region the ranks done with theirs wait
  // without holding their cores (Comm::wait_for_all), so the cores of the other ranks on its
  // node can help fill it.
  int threads = 0;
  int cgal_iterations = 3;  // of CGAL's remeshing (DESIGN.md: 1 leaves slivers; 5 gave lambda 19 on a
                            // demo hole where 3 gave 9)
};

// One whole fill of a hole at one size factor (GmshFiller's size correction): the factor, its
// tets over the tets it was to make (fill_gmsh target_tets), how much larger than asked its
// tets came out by their count (density_ratio; 1: as many as it was to make), its tets, its
// seconds (mending and measuring included), the gaps it closed and the threads it had. A try
// that failed has no tets (HXT on several threads, filled again on one).
struct SizeTry {
  double factor = 0, count_ratio = 0, density_ratio = 0, seconds = 0;
  std::int64_t tets = 0;
  int closed_gaps = 0;  // FilledHole::closed_gaps
  int threads = 1;
  // Why a try that made no fill failed, cut short: a fixed array, as a region's report goes
  // between ranks as bytes.
  std::array<char, 160> failure{};
  bool operator==(const SizeTry&) const = default;
};

// A place where a fill was poor: a poor tet's centroid and its mean edge length.
struct PoorSpot {
  Point at{};
  double edge = 0;
};

struct FilledHole {
  std::vector<Point> new_points;   // inside the hole
  std::vector<std::int32_t> tets;  // 4 per tet, positive: index i < boundary nodes is boundary node i,
                                   // otherwise new_points[i - boundary nodes]
  // Where a tet corner is: a boundary node's point (of `boundary_points`) or a new point.
  const Point& point(std::int32_t i, std::span<const Point> boundary_points) const {
    const auto boundary_nodes = static_cast<std::int32_t>(boundary_points.size());
    return i < boundary_nodes ? boundary_points[static_cast<std::size_t>(i)]
                              : new_points[static_cast<std::size_t>(i - boundary_nodes)];
  }
  double min_dihedral = 180, max_sliver = 1, max_skewness = 1;
  // The worst lambda and kappa of the tets that have a corner off the hole's walls: a tet with
  // all four corners on kept wall triangles' nodes is what the wall discretisation allows
  // (sharp edges, thin gaps), and no volume fill can move those nodes.
  double max_sliver_off_walls = 1, max_skewness_off_walls = 1;
  double mean_radius_ratio = 1;
  double size_conformity = 1;  // fraction of tets whose mean edge is within [h / sigma, sigma h]
  // New edges (at least one new node) measured against the target at their midpoint: the mean
  // of length / target and its standard deviation; 0 when the fill has no new node.
  double edge_ratio_mean = 0, edge_ratio_spread = 0;
  std::int64_t new_edges = 0;
  // The tets with a new corner by the size criterion (sizing.hpp: each tet's mean edge over its
  // corners' target, as remesh-mark judges it): the mean and standard deviation of that ratio.
  // It weighs edges by the tets around them, so it follows the tet count; the edges' mean does
  // not (edges on target can come with many more tets than the fill replaced).
  double size_ratio_mean = 0, size_ratio_spread = 0;
  std::int64_t sized_tets = 0;
  // The tets the target implies for the hole (sizing.hpp implied_tets over the fill's tets):
  // a fill keeps the resolution when it makes about that many.
  double implied_tets = 0;
  // The tets with four new corners: those alone follow the size asked of Gmsh, where tets on
  // the boundary take the boundary's edges too.
  std::int64_t inner_sized_tets = 0;
  std::vector<SizeTry> size_tries;  // the whole fills that led to this one, in order (Gmsh)
  int closed_gaps = 0;              // spots filled again where the mesher had left gaps (close_gaps)
  // Past the limits (finish_fill): the poor tets' corners on the boundary (indices into
  // HoleBoundary::nodes), where an enlargement helps most, and `poor_spots`, where a finer
  // target helps (poor tets with all four corners on the boundary, which no optimiser mends).
  std::vector<std::int32_t> poor_near;
  std::vector<PoorSpot> poor_spots;
  std::vector<std::size_t> poor_tets;  // the tets past the limits (finish_fill)
  Filler filler = Filler::Gmsh;                  // the backend that made this fill
  FillAlgorithm algorithm = FillAlgorithm::Hxt;  // Gmsh's algorithm, when Gmsh made it
  std::string why;                               // why that backend: the choice, or a fallback's cause
  std::size_t num_tets() const { return tets.size() / 4; }
};

// Whether every tet of the fill is within the options' quality limits.
bool within_limits(const FilledHole& filled, const FillOptions& options);
// Whether every tet with a corner off the walls is: no enlargement moves a wall node.
bool within_limits_off_walls(const FilledHole& filled, const FillOptions& options);
// Whether every tet past the limits has a corner among the boundary nodes `held` (indices
// into the hole's points, HoleBoundary::on_cut) or shares a node with a tet that has: the
// second pass over a cut remeshes that far (kNearCutLayers) anyway.
bool poor_only_near(const FilledHole& filled, std::span<const Point> points, const std::vector<bool>& held);
// Whether the fill's worst tet can no longer get better: some tets past the limits are forced
// (all four corners on the hole's walls, or standing on a wall triangle whose best tet is past
// the limits itself, within 10% of that best: best_badness_on; every fill puts one tet on each
// kept wall triangle, so no enlargement helps there), and every other tet past the limits is
// no worse than the worst of those.
bool worst_forced_by_walls(const FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                           const FillOptions& options);

// The worst lambda and kappa among a hole's removed tets that were valid (positive, and not
// overlapping another after a motion); 1 when there were none.
struct ReplacedQuality {
  double max_sliver = 1, max_skewness = 1;
  // The removed tets' count where the fill is to keep it (no size spec: the target is the
  // mesh's own spacing, which gives the fill its grading); 0: the fill makes the count its
  // target implies (FilledHole::implied_tets). Pulled towards the implied count, a zone
  // remeshed every step drifted with the spacing its moving nodes dragged along (docs/design.md).
  std::int64_t removed_tets = 0;
  // The fill makes removed_tets times this: the mesh's ReferenceTets over its tets now
  // (fill_stage), so that the fills' own errors, each within its tolerance, do not add up over
  // a run (docs/design.md, "Size").
  double count_scale = 1;
  // In a part of a split region (CountPerImplied, split.hpp): the fill makes removed_implied
  // times this (times count_scale) instead of removed_tets, the whole region's count shared out
  // by spacing; 0 elsewhere.
  double removed_per_implied = 0;
  // The tets MeshSize implies over the removed tets, each at the mean of its corners', as the
  // split's host measured the region: the parts' counts then add up to the region's. Measured
  // over each fill's own tets instead, they added up to more, and most parts were filled twice
  // for size (docs/design.md, "Split").
  double removed_implied = 0;
  bool operator==(const ReplacedQuality&) const = default;
};
// The tets a fill is to make: those it removes (times count_scale) where it keeps their count,
// or its share of a split region's (removed_per_implied times removed_implied), else those its
// target implies; and how far off that its count is (relative).
double target_tets(const FilledHole& filled, const ReplacedQuality& replaced);
double count_error(const FilledHole& filled, const ReplacedQuality& replaced);
// A fill within the limits gives way to one past them (no worse than the tets it replaces)
// only when its count is more than this far off; of two fills past them that are no worse,
// one within it is taken first: kept for their quality alone, fills far over their count grew
// a mesh remeshed around a moving body, once by much in a single step (docs/design.md, "Size").
constexpr double kCountBound = 0.1;
// Whether a valid fill is no worse than the tets it replaces: its tets with a corner off the
// walls within the limits or within the worst valid tet removed, whichever is larger.
bool no_worse(const FilledHole& filled, const ReplacedQuality& replaced, const FillOptions& options);
// How far the fill's worst tet is past the limits, as a multiple of them (<= 1 within them):
// of two valid fills of a hole the lower is the better.
double badness(const FilledHole& filled, const FillOptions& options);
// The better of two valid fills (the first on a tie).
FilledHole& better_fill(FilledHole& a, FilledHole& b, const FillOptions& options);
// "worst tet of the fill has lambda L, kappa K (limits ...)", for messages.
std::string quality_text(const FilledHole& filled, const FillOptions& options);

// Why no valid fill came out: the message says what (Gmsh's error, the check that did not
// pass). `near`: boundary corners (indices into HoleBoundary::nodes) where an enlargement
// helps, when the failure knows them.
struct FillFailure : Error {
  explicit FillFailure(const std::string& what, std::vector<std::int32_t> near_nodes = {})
      : Error(what), near(std::move(near_nodes)) {}
  std::vector<std::int32_t> near;
};

using SizeAt = std::function<double(const Point&)>;

// Judges the fill against the target `size` rather than the one it was asked for (finer where
// earlier attempts were poor): its size_conformity, the fraction of its tets that remesh-mark's
// size criterion (size_ratio, off_size) passes, and its implied_tets.
void judge_by_target(FilledHole& filled, std::span<const Point> points, const SizeAt& size, double sigma);

// Why `filled` is not an exact fill of `boundary`, or "": all tets positive (exact), every
// boundary triangle the face of exactly one tet with the same orientation, every other face
// shared by two tets in opposite orientation, and the volume equal to the hole's.
std::string fill_defect(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled,
                        int threads = 1);

// |volume of the fill's tets - the hole's| / the hole's: past kSameVolume, the fill leaves part
// of the hole empty (or overlaps itself). One pass over the tets, no face matched: how a gap
// (gap_faces) is noticed without the cost of fill_defect.
constexpr double kSameVolume = 1e-9;
double volume_mismatch(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled);

// The faces of the fill's tets that neither another of its tets nor a boundary triangle covers:
// the walls of gaps a mesher left inside the hole (HXT on several threads does now and then).
// Each as its tet has it, so its normal points into the gap. None when a face of the fill is
// shared by more than two tets (no gap: fill_defect names that).
std::vector<std::array<std::int32_t, 3>> gap_faces(const HoleBoundary& boundary, const FilledHole& filled,
                                                   int threads = 1);

// For the backends: the fill's worst dihedral angle, sliver value and skewness (over all tets
// and over those off the walls), and its mean radius ratio. `threads`: cores.hpp's loops, here
// and below (the same figures on any number).
void measure_fill(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, int threads = 1);

// For the backends: lowers the worst sliver value of the tets around each new node of a poor
// tet by moving that node towards the centroid of its neighbours or towards the apex of the
// regular tet on the poor tet's opposite face, where every tet around it stays positive
// (exact); then measure_fill() if it moved any (`filled` comes measured). What Gmsh's
// optimisers leave are mostly tets with three corners on the boundary and a new node too
// close to it.
void relax_poor_nodes(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, double max_sliver,
                      double max_skewness, int threads = 1);

// For the backends: takes a fill as it came out of a mesher, measured by measure_fill(); where
// it is past the quality limits, relaxes the new nodes of poor tets and names the poor places;
// measures its sizes against `size`. Throws FillFailure if it fails fill_defect().
void finish_fill(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                 const FillOptions& options);

// For the backends, whose meshers renumber nodes: a mesher's node in the fill's numbering, the
// boundary node at exactly its coordinates (bitwise) or else a new point, appended to
// `filled.new_points` on first sight.
class FillNumbering {
 public:
  FillNumbering(std::span<const Point> points, FilledHole& filled);
  std::int32_t index(const Point& p);

 private:
  std::span<const Point> points_;
  FilledHole& filled_;
  std::vector<std::int32_t> by_position_;
};

class GmshFiller;

// The filler of a rank's holes: the chosen backend, the other behind it. Holds the one Gmsh
// session of the process (Gmsh is a process-wide singleton: one filler at a time).
class HoleFiller {
 public:
  explicit HoleFiller(FillOptions options);
  ~HoleFiller();
  HoleFiller(const HoleFiller&) = delete;
  HoleFiller& operator=(const HoleFiller&) = delete;

  // Fills a hole whose boundary passed boundary_defect(); `size` is the target edge length,
  // `replaced` the quality of the tets the fill replaces (a fill no worse than them may trade
  // quality for size, see GmshFiller). Returns the best valid fill its backends made, within
  // the quality limits or not; throws
  // FillFailure when none made a valid one. With CGAL and `may_enlarge`, interface triangles
  // CGAL could not recover are such a failure (their corners in `near`, where an enlargement
  // takes tets in) rather than a reason to use Gmsh; Gmsh fills what CGAL could not on the
  // last attempt, at once when wall triangles are lost (no enlargement changes a wall), and
  // whenever CGAL's fill is poor. With Gmsh, CGAL fills what neither of Gmsh's algorithms
  // could, and the corners of the interface triangles it loses are such a failure's `near`.
  FilledHole fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                  const ReplacedQuality& replaced = {}, bool may_enlarge = false) const;
  // The threads of the fills from now on (FillOptions::threads, resolved), >= 1.
  void use_threads(int threads);
  // What the fills learned of Gmsh's sizes is forgotten: every fill stage starts from
  // FillOptions::size_factor, so that a stage makes the same fills in remesh-cycle as in its
  // own tool.
  void start_stage() const;
  int threads() const { return std::max(options_.threads, 1); }

 private:
  FilledHole cgal_after_gmsh(const FillFailure& gmsh, const HoleBoundary& boundary, std::span<const Point> points,
                             const SizeAt& size) const;
  FillOptions options_;
  std::unique_ptr<GmshFiller> gmsh_;
};

}  // namespace remesh
