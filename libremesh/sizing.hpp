#pragma once
// The prescribed mesh spacing: a size specification file, replicated on every rank as the
// paper does. The size at a point is the smallest of the default, every source, and the
// background mesh where it covers the point.
//
// Format (JSON):
//   {
//     "default": 0.5,
//     "sources": [
//       {"type": "point",   "at": [x, y, z],                 "size": 0.05, "inner": 0.2, "outer": 1.5},
//       {"type": "segment", "from": [x, y, z], "to": [x, y, z], "size": 0.05, "inner": 0.1, "outer": 1.0},
//       {"type": "box",     "min": [x, y, z], "max": [x, y, z], "size": 0.1,  "inner": 0.0, "outer": 0.5},
//       {"type": "patch",   "patch": 3,                      "size": 0.05, "inner": 0.05, "outer": 4.0}
//     ],
//     "background": {"file": "bg.vtu", "array": "MeshSize"}
//   }
// A source gives `size` within distance `inner` of its shape (0 inside a box), the default
// beyond `outer`, and blends linearly between. A patch source measures the distance to the
// boundary triangles of that patch where they are now, so its spacing moves with a moving body
// (Gmsh's Distance + Threshold fields); it needs the mesh: SizeSpec::attach. The background is a serial .vtu of tets with a
// point array of sizes, interpolated linearly inside its tets and ignored outside them; a
// relative path is taken from the spec file's folder.
#include <array>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "comm.hpp"
#include "locate.hpp"
#include "mesh.hpp"
#include "predicates.hpp"
#include "surface_distance.hpp"

namespace remesh {

// The size criterion (paper section 3), one function for remesh-mark and for the fill's size
// conformity so that the two agree by construction: a tet's mean edge length over h, the mean
// of the target sizes at its four corners. A tet is off size when the ratio is outside
// [1 / sigma, sigma].
double size_ratio(const std::array<Point, 4>& corners, const std::array<double, 4>& corner_sizes);
// The same for a wall triangle (remesh-mark with --remesh-walls, and the wall remeshing).
double triangle_size_ratio(const std::array<Point, 3>& corners, const std::array<double, 3>& corner_sizes);
inline bool off_size(double ratio, double sigma) { return !(ratio <= sigma && ratio * sigma >= 1); }

// The number of tets a mesh at spacing h has per volume: a fill keeps the resolution it
// replaces when it makes as many tets as its hole implies (docs/design.md, "Size"). Measured on
// the filler's own tets, whose volume is on average kFilledTetShape of the regular tet of their
// mean edge (Gmsh's optimised meshes; TetGen's and unoptimised ones are close: docs/design.md).
constexpr double kFilledTetShape = 0.78;
// The tets a volume implies at spacing h: volume / (kFilledTetShape * regular tet volume).
double implied_tets(double volume, double h);
// The tets a tet's signed volume implies at the mean of its corners' sizes: how a split
// region's host and its parts' fills both count a region, so that the parts add up to it.
double implied_tets(const std::array<Point, 4>& corners, const std::array<double, 4>& corner_sizes);

struct SizeSource {
  enum class Shape { Spot, Segment, Box, Patch };  // Spot: a point source
  Shape shape = Shape::Spot;
  Point a{}, b{};  // point: a; segment: a to b; box: min a, max b
  std::int32_t patch = -1;
  std::shared_ptr<const SurfaceDistance> surface;  // a patch's triangles, from SizeSpec::attach
  double size = 0, inner = 0, outer = 0;

  // The distance from p, or `limit` if that is nearer.
  double distance(const Point& p, double limit) const;
  // The size this source asks for at p, given the default beyond its reach, where it is below
  // `below` (the smallest size the other sources ask for); `below` or more elsewhere. Knowing
  // `below` bounds a patch's nearest-triangle search.
  double at(const Point& p, double default_size, double below) const;
};

// A tet mesh with a size per node.
class BackgroundMesh {
 public:
  BackgroundMesh(std::vector<double> coords, std::vector<std::int32_t> tets, std::vector<double> sizes);
  // Linear interpolation in the containing tet; nothing outside the mesh.
  std::optional<double> at(const Point& p) const;

 private:
  std::vector<std::int32_t> tets_;
  std::vector<double> sizes_;
  TetLocator locator_;
};

struct SizeSpec {
  std::string file;             // where it was read from, for messages
  std::string background_file;  // the background mesh's file, if any
  double default_size = 0;
  std::vector<SizeSource> sources;
  std::optional<BackgroundMesh> background;

  double at(const Point& p) const;
  // The files it was read from: the spec and its background mesh (a tool must not write them).
  std::vector<std::filesystem::path> files() const;

  // Gives the patch sources the mesh's boundary triangles of their patch, from every rank.
  // Collective; throws CollectiveError if a patch has no triangles. Needed again after the mesh moved.
  void attach(const Mesh& mesh, const Comm& comm);

  // Throws Error naming the file and the field at fault.
  static SizeSpec load(const std::filesystem::path& file);
  static SizeSpec parse(const std::string& text, const std::filesystem::path& file);
};

}  // namespace remesh
