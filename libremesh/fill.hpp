#pragma once
// Filling one hole with tets by the Gmsh library, the boundary kept exactly: every boundary
// triangle becomes a face of one new tet and no boundary node moves or is added. Every fill
// is verified here before anyone uses it; a fill that fails verification is a failure.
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

struct FillOptions {
  FillAlgorithm algorithm = FillAlgorithm::Hxt;
  // Gmsh makes edges longer than its size callback asks (31-59% on test holes); asked for this
  // fraction of the target, refilling the demo's holes at their own MeshSize gives about as
  // many tets as were removed (0.7: +30%, 0.85: -9%, 1.0: -26%).
  double size_factor = 0.8;
  double max_sliver = 5.0;  // a fill with a worse tet fails (lambda, DESIGN.md)
  double max_skewness = 10.0;
};

struct FilledHole {
  std::vector<Point> new_points;   // inside the hole
  std::vector<std::int32_t> tets;  // 4 per tet, positive: index i < boundary nodes is boundary node i,
                                   // otherwise new_points[i - boundary nodes]
  double min_dihedral = 180, max_sliver = 1, max_skewness = 1;
  FillAlgorithm algorithm = FillAlgorithm::Hxt;  // the one that made this fill
  std::size_t num_tets() const { return tets.size() / 4; }
};

// A place where a fill was poor: a poor tet's centroid and its mean edge length.
struct PoorSpot {
  Point at{};
  double edge = 0;
};

// Why the fill failed: the message says what (Gmsh's error, the check that did not pass).
// When poor tets are what failed: `near`, their corners on the boundary (indices into
// HoleBoundary::nodes), where an enlargement helps most, and `spots`, where a finer target
// size helps (tets with all four corners on the boundary, which no optimiser can mend).
struct FillFailure : Error {
  explicit FillFailure(const std::string& what, std::vector<std::int32_t> near_nodes = {},
                       std::vector<PoorSpot> poor_spots = {})
      : Error(what), near(std::move(near_nodes)), spots(std::move(poor_spots)) {}
  std::vector<std::int32_t> near;
  std::vector<PoorSpot> spots;
};

using SizeAt = std::function<double(const Point&)>;

// Why `filled` is not an exact fill of `boundary`, or "": all tets positive (exact), every
// boundary triangle the face of exactly one tet with the same orientation, every other face
// shared by two tets in opposite orientation, and the volume equal to the hole's.
std::string fill_defect(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled);

class GmshSession;

// One Gmsh session for the holes of a rank (Gmsh is a process-wide singleton: one filler at
// a time).
class HoleFiller {
 public:
  explicit HoleFiller(FillOptions options);
  ~HoleFiller();
  HoleFiller(const HoleFiller&) = delete;
  HoleFiller& operator=(const HoleFiller&) = delete;

  // Fills a hole whose boundary passed boundary_defect(); `size` is the target edge length.
  // Throws FillFailure when Gmsh fails, the result fails fill_defect(), or a tet is worse
  // than the options' quality limits (with HXT, after Delaunay was tried as well).
  FilledHole fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size) const;

 private:
  FilledHole attempt(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                     FillAlgorithm algorithm) const;
  FillOptions options_;
  std::unique_ptr<GmshSession> session_;
};

}  // namespace remesh
