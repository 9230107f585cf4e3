#include "fill_gmsh.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <exception>
#include <mutex>
#include <optional>
#include <string>

#include "fill_repair.hpp"
#include "gmsh_session.hpp"

namespace remesh {

namespace {

constexpr int kGmshTriangle = 2;
constexpr int kGmshTetrahedron = 4;

// Throws the model away whatever happens, so a failed attempt leaves nothing behind; a kept
// model (a Geometry's) stays.
struct ModelScope {
  ModelScope() { gmsh::model::add("hole"); }
  ~ModelScope() {
    try {
      gmsh::model::mesh::removeSizeCallback();
      if (GmshSession::models_kept()) {
        gmsh::model::setCurrent("hole");
        gmsh::model::remove();
      } else {
        gmsh::clear();
      }
    } catch (...) {
    }
  }
};

double box_diagonal(std::span<const Point> points) {
  Point lo = points.front(), hi = points.front();
  for (const auto& p : points)
    for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
  return std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]);
}

void fail_on_logged_error() {
  if (const auto error = GmshSession::first_error(); !error.empty()) throw FillFailure("Gmsh: " + error);
}

// The volume mesh Gmsh holds now, in the boundary's numbering, with its quality.
FilledHole extract(const HoleBoundary& boundary, std::span<const Point> points, int threads) {
  std::vector<std::size_t> tet_tags, tet_node_tags, node_tags;
  std::vector<double> xyz, parametric;
  gmsh::model::mesh::getElementsByType(kGmshTetrahedron, tet_tags, tet_node_tags, -1);
  gmsh::model::mesh::getNodes(node_tags, xyz, parametric, -1, -1, false, false);
  if (tet_tags.empty()) {
    throw FillFailure("Gmsh made no tets");
  }
  FilledHole filled;
  FillNumbering numbering(points, filled);
  std::size_t max_tag = 0;
  for (auto tag : node_tags) max_tag = std::max(max_tag, tag);
  std::vector<std::int32_t> index_of_tag(max_tag + 1, -1);
  for (std::size_t k = 0; k < node_tags.size(); ++k)
    index_of_tag[node_tags[k]] = numbering.index(Point{xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]});
  filled.tets.reserve(tet_node_tags.size());
  for (auto tag : tet_node_tags) {
    if (tag > max_tag || index_of_tag[tag] < 0) throw FillFailure("Gmsh returned a tet on an unknown node");
    filled.tets.push_back(index_of_tag[tag]);
  }
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  // Gmsh's tets all have one orientation; make it ours.
  if (orientation(point(filled.tets[0]), point(filled.tets[1]), point(filled.tets[2]), point(filled.tets[3])) < 0)
    for (std::size_t t = 0; t < filled.num_tets(); ++t) std::swap(filled.tets[4 * t + 2], filled.tets[4 * t + 3]);
  measure_fill(filled, boundary, points, threads);
  return filled;
}

// Gmsh's optimiser threshold (its quality measure) for the second, slower pass.
constexpr double kThoroughThreshold = 0.5;
// HXT's own optimiser (Gmsh's Mesh.Optimize) is left out on a hole with fewer boundary
// triangles than this whose replaced tets include one past kDegenerateSliver: tets no mesher
// improves, of an input we did not make, on which it spins (hxtSPR_opti, seen by gdb); the
// mending does its work there. Left out on every small hole instead, the separation's fills
// took twice as long and marked more again each step (the mending stops at the limits, HXT's
// optimiser goes past them); left out on large holes too, they kept worse tets and took
// longer (docs/design.md has the figures).
constexpr std::size_t kHxtOptimiserFrom = 20000;
constexpr double kDegenerateSliver = 1000;
// Threads (use_threads) are for holes of this many boundary triangles: below, a fill is too
// short for threads to pay for themselves.
constexpr std::size_t kThreadedFrom = 20000;
// A fill may make this many more or fewer tets than it is to make (target_tets: those it
// removes, or those its target implies) before it is asked again with a corrected size factor
// (each attempt costs as much as the first): the resolution it replaces is kept within 10%
// with the fill's own variation. Judged when it has at least this many tets with a new corner
// (fewer say more about the boundary than about Gmsh's sizing; holes of a few hundred tets,
// left uncorrected, came back with far fewer tets: docs/design.md, "Size").
constexpr double kCountTolerance = 0.05;
constexpr std::int64_t kTetsToJudgeSize = 50;
// Gmsh's sizes follow the factor as factor^a, a depending on the hole (thin holes, whose tets
// are mostly on their boundary, follow it least; docs/design.md, "Size"): the first correction
// assumes a = kFirstExponent, the next one uses the a the two attempts measured.
constexpr double kFirstExponent = 0.7;
constexpr int kMaxSizeCorrections = 3;
constexpr double kMinSizeFactor = 0.25, kMaxSizeFactor = 2.0;
// The factor a fill starts from is learned from the earlier fills (learn()) with at least this
// many tets with four new corners: a small hole's count follows the factor weakly (most of its
// tets are on its boundary, which Gmsh cannot change), so it needs a low factor to make its
// count, which taught the large holes after it far too many tets (docs/design.md, "Size").
constexpr std::int64_t kInnerTetsToLearn = 2000;

// How much larger than asked the fill's tets with a new corner came out, judged by their
// count: (their count / the count that would give the hole its target_tets, the tets with four
// boundary corners counted as they are)^(-1/3); 0 when too few of them say it.
double density_ratio(const FilledHole& filled, double target) {
  const auto sized = static_cast<double>(filled.sized_tets);
  const double wanted = target - static_cast<double>(filled.num_tets() - filled.sized_tets);
  if (filled.sized_tets < kTetsToJudgeSize || wanted <= 0) return 0;
  return std::cbrt(wanted / sized);
}

// badness() of the tets with a corner off the walls.
double badness_off_walls(const FilledHole& filled, const FillOptions& options) {
  return std::max(filled.max_sliver_off_walls / options.max_sliver,
                  filled.max_skewness_off_walls / options.max_skewness);
}

}  // namespace

GmshFiller::GmshFiller(FillOptions options)
    : options_(options), session_(std::make_unique<GmshSession>()) {
  options_.threads = std::max(options.threads, 1);
  GmshSession::log_errors_instead_of_throwing();
  gmsh::option::setNumber("Mesh.MeshSizeFromPoints", 0);
  gmsh::option::setNumber("Mesh.MeshSizeFromCurvature", 0);
  // The size inside a hole is the target's alone: extended from the boundary too, Gmsh takes
  // the smaller of the two, so a hole whose boundary is finer than its target (where a moving
  // body's spacing has left) could not come out coarser at any factor (docs/design.md, "Size").
  gmsh::option::setNumber("Mesh.MeshSizeExtendFromBoundary", 0);
}

GmshFiller::~GmshFiller() = default;

FilledHole GmshFiller::fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                            const ReplacedQuality& replaced) const {
  if (options_.algorithm != FillAlgorithm::Hxt)
    return sized_attempt(boundary, points, size, options_.algorithm, replaced, 1);
  FilledHole first;
  try {
    first = hxt_fill(boundary, points, size, replaced);
  } catch (const FillFailure& hxt) {
    // On the store separation, "HXT 3D mesh failed" on holes that Delaunay fills.
    try {
      return sized_attempt(boundary, points, size, FillAlgorithm::Delaunay, replaced, 1);
    } catch (const FillFailure& delaunay) {
      throw FillFailure(std::string(hxt.what()) + "; by Delaunay: " + delaunay.what());
    }
  }
  // A large fill that is no worse than what it replaces is not worth Delaunay's slower one
  // (FillOptions::escalate_up_to), nor one poor only where a second pass remeshes anyway
  // (poor_only_near). A small one is: even where HXT's only poor tets have four wall corners,
  // Delaunay's fill may not make those tets at all.
  if (within_limits(first, options_) ||
      ((first.num_tets() > options_.escalate_up_to || poor_only_near(first, points, boundary.on_cut)) &&
       no_worse(first, replaced, options_)))
    return first;
  // HXT's fills vary from run to run and Delaunay's differ from them: a hole whose HXT fill
  // was poor often fills well by Delaunay, cheaper than enlarging.
  try {
    auto second = sized_attempt(boundary, points, size, FillAlgorithm::Delaunay, replaced, 1);
    return better_fill(first, second, options_);
  } catch (const FillFailure&) {
    return first;
  }
}

FilledHole GmshFiller::hxt_fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                                const ReplacedQuality& replaced) const {
  if (options_.threads == 1 || boundary.num_triangles() < kThreadedFrom)
    return sized_attempt(boundary, points, size, FillAlgorithm::Hxt, replaced, 1);
  // HXT on several threads now and then returns a mesh with gaps, which then went to Delaunay,
  // three times slower on large holes. attempt() closes such gaps; where that does not make
  // the fill valid, one thread's HXT is tried before Delaunay.
  const auto start = std::chrono::steady_clock::now();
  const double factor = first_factor(FillAlgorithm::Hxt);
  try {
    return sized_attempt(boundary, points, size, FillAlgorithm::Hxt, replaced, options_.threads);
  } catch (const FillFailure& e) {
    // The failed try stays on record (no tets): a region's time is otherwise unexplained.
    SizeTry failed{factor, 0, 0, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                   0, 0, options_.threads};
    std::snprintf(failed.failure.data(), failed.failure.size(), "%s", e.what());
    auto filled = sized_attempt(boundary, points, size, FillAlgorithm::Hxt, replaced, 1);
    filled.size_tries.insert(filled.size_tries.begin(), failed);
    return filled;
  }
}

FilledHole GmshFiller::sized_attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                                     FillAlgorithm algorithm, const ReplacedQuality& replaced, int threads) const {
  // How far Gmsh's edges overshoot its size callback depends on the hole (with one factor for
  // all, holes of other meshes came out with far fewer tets than the demo's): ask again,
  // corrected by the tets the latest fill made against those it was to make. A corrected
  // fill within the limits is kept if the kept one was not, or if its count is closer; one
  // past them if the kept one was too and it is no worse than the tets it replaces or than the
  // kept one, or if the kept one's count is off by more than kCountBound and it is closer and
  // no worse. Judged by the whole fill, a stray sliver decided the size of a hole, which then
  // changed from run to run.
  const double factor = first_factor(algorithm);
  const bool hxt_optimiser =
      boundary.num_triangles() >= kHxtOptimiserFrom || replaced.max_sliver <= kDegenerateSliver;
  std::vector<SizeTry> tries;
  // A correction aims past the target by half the tolerance, on the far side from the attempt
  // it corrects: aimed at the target itself, a correction from above stopped just inside the
  // band's top and one from below just inside its bottom, so where a run's first fills all
  // erred one way its accepted fills did too (docs/design.md, "Size").
  double steer = 0;
  auto timed_attempt = [&](double at) {
    const auto start = std::chrono::steady_clock::now();
    auto filled = attempt(boundary, points, size, algorithm, at, hxt_optimiser, threads);
    const double target = target_tets(filled, replaced), ratio = density_ratio(filled, target);
    const double past = static_cast<double>(filled.num_tets()) > target ? -kCountTolerance / 2 : kCountTolerance / 2;
    steer = density_ratio(filled, target * (1 + past));
    tries.push_back({at, static_cast<double>(filled.num_tets()) / target, ratio,
                     std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(),
                     static_cast<std::int64_t>(filled.num_tets()), filled.closed_gaps, threads});
    learn(algorithm, filled, at, ratio);
    return filled;
  };
  auto kept = timed_attempt(factor);
  // The latest attempt steers the next one, kept or not: a correction past the limits that is
  // dropped still says how Gmsh's sizes followed the factor.
  double at = factor, ratio = tries.back().density_ratio;
  double exponent = kFirstExponent, previous_at = 0, previous_ratio = 0;
  for (int correction = 0; correction < kMaxSizeCorrections; ++correction) {
    if (ratio == 0 || steer == 0 || count_error(kept, replaced) <= kCountTolerance) break;
    if (previous_at > 0 && previous_at != at && previous_ratio != ratio)
      exponent = std::clamp(std::log(previous_ratio / ratio) / std::log(previous_at / at), 0.5, 1.5);
    const double next = std::clamp(at / std::pow(steer, 1 / exponent), kMinSizeFactor, kMaxSizeFactor);
    if (next == at) break;
    FilledHole corrected;
    try {
      corrected = timed_attempt(next);
    } catch (const FillFailure&) {
      break;
    }
    previous_at = at, previous_ratio = ratio;
    at = next, ratio = tries.back().density_ratio;
    const bool closer = count_error(corrected, replaced) < count_error(kept, replaced);
    bool keep = false;
    if (within_limits(corrected, options_))
      keep = !within_limits(kept, options_) || closer;
    else if (!within_limits(kept, options_))
      keep = no_worse(corrected, replaced, options_) ||
             badness_off_walls(corrected, options_) <= badness_off_walls(kept, options_);
    else
      keep = count_error(kept, replaced) > kCountBound && closer && no_worse(corrected, replaced, options_);
    if (keep) kept = std::move(corrected);
  }
  kept.size_tries = std::move(tries);
  return kept;
}

double GmshFiller::first_factor(FillAlgorithm algorithm) const {
  const auto a = static_cast<std::size_t>(algorithm);
  if (learned_weight_[a] == 0) return options_.size_factor;
  return std::clamp(std::exp(learned_log_factor_[a] / learned_weight_[a]), kMinSizeFactor, kMaxSizeFactor);
}

void GmshFiller::learn(FillAlgorithm algorithm, const FilledHole& filled, double factor, double ratio) const {
  if (filled.inner_sized_tets < kInnerTetsToLearn || ratio <= 0) return;
  const auto a = static_cast<std::size_t>(algorithm);
  const auto weight = static_cast<double>(filled.inner_sized_tets);
  learned_log_factor_[a] += weight * std::log(factor / std::pow(ratio, 1 / kFirstExponent));
  learned_weight_[a] += weight;
}

FilledHole GmshFiller::attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                               FillAlgorithm algorithm, double size_factor, bool hxt_optimiser, int threads,
                               bool mend_spots) const {
  auto poor = [&](const FilledHole& f) { return !within_limits(f, options_); };
  // Our mending instead of Gmsh's optimisers: they cost half a generation and left HXT's worst
  // tet as it was or worse, where the node relaxation and the spot fills took it within the
  // limits; run again where the mending had not done it, they took minutes on large holes.
  // The spot fills themselves keep them.
  auto filled = mesh_hole(boundary, points, size, algorithm, size_factor, hxt_optimiser, threads, !mend_spots);
  // HXT on several threads now and then leaves a gap between the threads' parts of the hole
  // (a small cavity between two new nodes): filling the gap's spot again costs milliseconds,
  // where refilling the hole on one thread costs another whole fill. A gap shows in the volume
  // first; one that does not fails the verification and is closed then (below).
  const bool threaded = threads > 1 && boundary.num_triangles() >= kThreadedFrom;
  auto close = [&] {
    return close_gaps(
        filled, boundary, points,
        [&](const HoleBoundary& spot, std::span<const Point> at, int round) {
          return fill_spot(spot, at, size, algorithm, size_factor, round);
        },
        options_.threads);
  };
  if (threaded && !(volume_mismatch(boundary, points, filled) <= kSameVolume)) filled.closed_gaps = close();
  if (mend_spots && poor(filled)) mend(filled, boundary, points, size, algorithm, size_factor);
  filled.algorithm = algorithm;
  filled.filler = Filler::Gmsh;
  try {
    finish_fill(filled, boundary, points, size, options_);
  } catch (const FillFailure&) {
    // Some of HXT's gaps have no volume: the fill fails the verification ("the fill's outer
    // faces are not the hole's boundary triangles") with the volume right. Their open faces are
    // closed the same way, and the fill verified again.
    if (!threaded) throw;
    const int closed = close();
    if (closed == 0) throw;
    filled.closed_gaps += closed;
    if (mend_spots && poor(filled)) mend(filled, boundary, points, size, algorithm, size_factor);
    finish_fill(filled, boundary, points, size, options_);
  }
  return filled;
}

void GmshFiller::mend(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                      const SizeAt& size, FillAlgorithm algorithm, double size_factor) const {
  relax_poor_nodes(filled, boundary, points, options_.max_sliver, options_.max_skewness, options_.threads);
  if (within_limits(filled, options_)) return;
  repair_poor_spots(filled, boundary, points, options_,
                    [&](const HoleBoundary& spot, std::span<const Point> at, int round) {
                      return fill_spot(spot, at, size, algorithm, size_factor, round);
                    });
}

FilledHole GmshFiller::fill_spot(const HoleBoundary& spot, std::span<const Point> points, const SizeAt& size,
                                 FillAlgorithm algorithm, double size_factor, int round) const {
  // In the mending's first round, a spot of an HXT fill goes to HXT first, with Gmsh's
  // optimisers where poor but never HXT's own (hxtSPR_opti can run for minutes on one small
  // spot of a degenerate input): HXT's fixed cost per spot is a fraction of Delaunay's, most
  // of which is Gmsh setting up its point insertion. Delaunay where HXT's is still poor, and
  // for the later rounds' larger spots: with HXT in every round, some fills stayed past the
  // limits and were filled again whole by Delaunay. A Delaunay fill's spots are Delaunay's
  // only, so that its fills stay the same in every run.
  std::optional<FilledHole> quick;
  if (algorithm == FillAlgorithm::Hxt && round == 0) {
    try {
      quick = attempt(spot, points, size, FillAlgorithm::Hxt, size_factor, /*hxt_optimiser=*/false, /*threads=*/1,
                      /*mend_spots=*/false);
      if (within_limits(*quick, options_)) return std::move(*quick);
    } catch (const FillFailure&) {
    }
  }
  try {
    auto delaunay = attempt(spot, points, size, FillAlgorithm::Delaunay, size_factor, /*hxt_optimiser=*/true,
                            /*threads=*/1, /*mend_spots=*/false);
    if (quick) return std::move(better_fill(delaunay, *quick, options_));
    return delaunay;
  } catch (const FillFailure&) {
    if (quick) return std::move(*quick);
    throw;
  }
}

FilledHole GmshFiller::mesh_hole(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                                 FillAlgorithm algorithm, double size_factor, bool hxt_optimiser, int threads,
                                 bool gmsh_optimisers) const {
  const std::size_t boundary_nodes = boundary.num_nodes();
  gmsh::option::setNumber("Mesh.Algorithm3D", algorithm == FillAlgorithm::Hxt ? 10 : 1);
  // For Delaunay, Mesh.Optimize is Gmsh's optimiser after generation, which the spot fills keep.
  gmsh::option::setNumber("Mesh.Optimize", algorithm == FillAlgorithm::Hxt && !hxt_optimiser ? 0 : 1);
  gmsh::option::setNumber("General.NumThreads", boundary.num_triangles() >= kThreadedFrom ? threads : 1);
  FilledHole filled;
  auto poor = [&](const FilledHole& f) { return !within_limits(f, options_); };
  {
    ModelScope model;
    try {
      // Each shell its own discrete surface and surface loop, the outer one first: with all
      // shells in one loop Gmsh's Delaunay meshes the inside of an inner body. A node goes to
      // the first shell that uses it; triangles of other shells may refer to it.
      std::vector<int> owner(boundary_nodes, -1), loops;
      for (std::size_t s = 0; s < boundary.num_shells(); ++s) {
        const int surface = static_cast<int>(s) + 1;
        gmsh::model::addDiscreteEntity(2, surface);
        std::vector<std::size_t> tags, triangle_nodes;
        std::vector<double> coord;
        for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
          if (boundary.shell[t] != static_cast<std::int32_t>(s)) continue;
          for (int k = 0; k < 3; ++k) {
            const auto n = boundary.triangles[3 * t + k];
            triangle_nodes.push_back(static_cast<std::size_t>(n) + 1);
            if (owner[n] >= 0) continue;
            owner[n] = surface;
            tags.push_back(static_cast<std::size_t>(n) + 1);
            coord.insert(coord.end(), points[n].begin(), points[n].end());
          }
        }
        gmsh::model::mesh::addNodes(2, surface, tags, coord);
        gmsh::model::mesh::addElementsByType(surface, kGmshTriangle, {}, triangle_nodes);
        loops.push_back(gmsh::model::geo::addSurfaceLoop({surface}));
      }
      gmsh::model::geo::addVolume(loops);
      gmsh::model::geo::synchronize();
      // An exception from the size callback must not unwind through Gmsh's mesher: it left Gmsh
      // unable to mesh for the rest of the process ("made no tets" for every later hole). The
      // first one is kept and rethrown once Gmsh has returned; meanwhile every size
      // asked is the hole's extent, so that Gmsh ends soon.
      const double factor = size_factor, extent = box_diagonal(points);
      std::atomic<bool> size_failed{false};
      std::exception_ptr size_error;  // the first, set under the lock
      std::mutex size_error_lock;
      gmsh::model::mesh::setSizeCallback([&](int, int, double x, double y, double z) {
        if (size_failed.load(std::memory_order_relaxed)) return extent;
        try {
          return factor * size(Point{x, y, z});
        } catch (...) {
          const std::lock_guard<std::mutex> hold(size_error_lock);
          if (!size_error) size_error = std::current_exception();
          size_failed = true;
          return extent;
        }
      });
      GmshSession::clear_log();
      gmsh::model::mesh::generate(3);
      if (size_failed) std::rethrow_exception(size_error);
      fail_on_logged_error();
      filled = extract(boundary, points, options_.threads);
      // Poor tets left by the default optimisation (slivers where the target size is much finer
      // than the boundary): first relocate nodes (cheap), then optimise with a
      // higher threshold (about ten times slower, so only where needed).
      if (gmsh_optimisers && poor(filled)) {
        gmsh::model::mesh::optimize("Relocate3D");
        fail_on_logged_error();
        filled = extract(boundary, points, options_.threads);
      }
      if (gmsh_optimisers && poor(filled)) {
        double threshold = 0;
        gmsh::option::getNumber("Mesh.OptimizeThreshold", threshold);
        gmsh::option::setNumber("Mesh.OptimizeThreshold", kThoroughThreshold);
        gmsh::model::mesh::optimize("");
        gmsh::option::setNumber("Mesh.OptimizeThreshold", threshold);
        fail_on_logged_error();
        filled = extract(boundary, points, options_.threads);
      }
    } catch (const FillFailure&) {
      throw;
    } catch (const std::string& e) {
      throw FillFailure("Gmsh: " + e);
    } catch (const std::exception& e) {
      throw FillFailure(std::string("Gmsh: ") + e.what());
    }
  }
  return filled;
}

}  // namespace remesh
