#pragma once
// The Gmsh backend of the hole filler: each shell of the hole boundary a discrete surface and
// surface loop, one volume, meshed at the target size through Gmsh's size callback; where
// poor, mended (nodes relaxed, poor spots filled again). The boundary comes back bitwise
// (measured in DESIGN.md).
#include <array>
#include <memory>
#include <span>

#include "fill.hpp"

namespace remesh {

class GmshSession;

class GmshFiller {
 public:
  explicit GmshFiller(FillOptions options);
  ~GmshFiller();
  GmshFiller(const GmshFiller&) = delete;
  GmshFiller& operator=(const GmshFiller&) = delete;

  // The fill, finished (finish_fill()), within the quality limits (the tets on four wall
  // nodes aside) or the better of HXT's and Delaunay's when HXT's was not. `replaced`: the
  // quality of the tets it replaces. Throws FillFailure when Gmsh fails or its fill is not valid.
  FilledHole fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                  const ReplacedQuality& replaced = {}) const;
  // Threads, >= 1: Gmsh's for holes of kThreadedFrom boundary triangles or more, and the loops'
  // that measure, mend and verify the fills.
  void use_threads(int threads) { options_.threads = threads; }
  // The first fill from now on starts from FillOptions::size_factor again.
  void forget_learned() const { learned_log_factor_ = {}, learned_weight_ = {}; }

 private:
  // HXT's fill on options_.threads, and on one thread where that failed.
  FilledHole hxt_fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                      const ReplacedQuality& replaced) const;
  FilledHole sized_attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                           FillAlgorithm algorithm, const ReplacedQuality& replaced, int threads) const;
  // One fill at one size factor, finished. `hxt_optimiser`: HXT runs its own optimisation
  // (Delaunay ignores it); `threads` for a hole of kThreadedFrom boundary triangles or more.
  // `mend_spots`: a poor fill is mended (below); without it (the spot fills themselves) Gmsh's
  // optimisers work on it instead.
  FilledHole attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                     FillAlgorithm algorithm, double size_factor, bool hxt_optimiser, int threads,
                     bool mend_spots = true) const;
  // The node relaxation, then the poor spots filled again (fill_repair.hpp); `algorithm`: the
  // fill's.
  void mend(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
            FillAlgorithm algorithm, double size_factor) const;
  // One spot of a fill by `algorithm` filled again, in the mending's `round`.
  FilledHole fill_spot(const HoleBoundary& spot, std::span<const Point> points, const SizeAt& size,
                       FillAlgorithm algorithm, double size_factor, int round) const;
  // Gmsh's mesh of the hole, extracted and measured; `gmsh_optimisers`: where poor, Gmsh's
  // Relocate3D and a second optimisation at a higher threshold.
  FilledHole mesh_hole(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                       FillAlgorithm algorithm, double size_factor, bool hxt_optimiser, int threads,
                       bool gmsh_optimisers) const;
  // The size factor a fill by `algorithm` starts from: FillOptions::size_factor for the first
  // one, then the factor the fills so far say would have hit the target (learn()).
  double first_factor(FillAlgorithm algorithm) const;
  // One whole fill's factor and the density ratio it gave against its target (density_ratio),
  // weighted by its tets with four new corners: those alone follow the size asked of Gmsh, so
  // a fill with few of them does not teach.
  void learn(FillAlgorithm algorithm, const FilledHole& filled, double factor, double ratio) const;
  FillOptions options_;
  // Per algorithm, over the fills learn() saw: the sum of count * log(factor / ratio), and of count.
  mutable std::array<double, 2> learned_log_factor_{}, learned_weight_{};
  std::unique_ptr<GmshSession> session_;
};

}  // namespace remesh
