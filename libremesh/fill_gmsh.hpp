#pragma once
// The Gmsh backend of the hole filler: each shell of the hole boundary a discrete surface and
// surface loop, one volume, meshed at the target size through Gmsh's size callback, then
// optimised where poor. The boundary comes back bitwise (measured in DESIGN.md).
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

 private:
  FilledHole sized_attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                           FillAlgorithm algorithm, const ReplacedQuality& replaced) const;
  FilledHole attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                     FillAlgorithm algorithm, double size_factor) const;
  FillOptions options_;
  std::unique_ptr<GmshSession> session_;
};

}  // namespace remesh
