#pragma once
// The CAD model the walls were meshed from (paper section 4: new wall nodes lie on the CAD
// surfaces, new nodes of feature curves on the CAD curves). Read by Gmsh (its OpenCASCADE
// kernel for .step/.brep, its own parser for .geo); a mesh's Patch id is the id of a
// physical surface of the file. Lives in a Gmsh model of its own beside the hole fills'.
//
// OpenCASCADE projects onto a face's untrimmed surface (measured on data/store.geo: a point at
// the store's nose went onto the plane of a tail fin, 2.5 m away along the fin's plane), and
// its projection and inverse mapping are slow near the nose's degenerate pole. So a fine
// triangulation of the CAD (curvature-adapted, Gmsh's own surface mesher, made on the first
// query) says which face and curve a point is nearest to, and serves the remeshing's many
// intermediate projections; the exact projection onto that one face or curve comes last.
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "predicates.hpp"
#include "surface_distance.hpp"

namespace remesh {

class GmshSession;

class Geometry {
 public:
  // Throws Error naming the file if Gmsh cannot read it or it has no physical surface.
  explicit Geometry(const std::filesystem::path& file);
  ~Geometry();
  Geometry(const Geometry&) = delete;
  Geometry& operator=(const Geometry&) = delete;

  const std::filesystem::path& file() const { return file_; }
  // Throws Error naming the file and the first patch id without a physical surface.
  void check_patches(std::span<const std::int32_t> patches) const;

  // The nearest point of the patch's CAD surfaces: on their fine triangulation, or `exact`ly
  // on the face that triangulation finds nearest.
  Point on_surface(std::int32_t patch, const Point& p, bool exact) const;
  // The same on the CAD curves between a surface of `patch` and one of `other` (the same
  // patch: curves between two of its surfaces); none if there are none.
  std::optional<Point> on_curve(std::int32_t patch, std::int32_t other, const Point& p, bool exact) const;
  // Whether the edge from a to b lies along a CAD curve (its ends on one, its midpoint within
  // a tenth of its length of it): the mesh's own feature edges, which a dihedral angle cannot
  // tell where the mesh is coarse for the curvature (the store's nose: 80 degrees between
  // neighbouring triangles of one smooth face).
  bool along_curve(const Point& a, const Point& b) const;

 private:
  struct Patch {
    std::int32_t id = 0;
    std::vector<int> surfaces;
    std::vector<std::vector<int>> curves;  // per surface, its boundary curves (tags >= 0)
  };
  struct Reference {  // a patch's fine triangulation, each triangle's face
    std::unique_ptr<SurfaceDistance> triangles;
    std::vector<int> face;
  };
  struct CurveReference {
    std::vector<Point> nodes;  // segments (2k, 2k + 1)
    std::vector<int> curve;    // per segment
  };
  const Patch& patch(std::int32_t id) const;
  void triangulate() const;
  // OpenCASCADE's projection of p onto the entity, if it is within `within` of `near` (the
  // triangulation's), else `near`.
  Point exact(int dim, int tag, const Point& p, const Point& near, double within) const;
  // The nearest point of a curve's triangulation, its distance and the segment's length.
  struct OnCurve {
    double distance;
    Point at;
    double segment;
  };
  OnCurve nearest_on_curve(int curve, const Point& p) const;
  // The curves between a surface of `id` and one of `other` (two of its own when the same).
  const std::vector<int>& shared_curves(std::int32_t id, std::int32_t other) const;

  std::filesystem::path file_;
  std::string model_;
  std::unique_ptr<GmshSession> session_;
  std::vector<Patch> patches_;
  double size_ = 0;  // the model's box diagonal
  mutable bool triangulated_ = false;
  mutable std::map<std::int32_t, Reference> surfaces_;
  mutable std::map<int, std::vector<Point>> curves_;  // per curve tag: its segments' ends
  mutable std::map<std::pair<std::int32_t, std::int32_t>, std::vector<int>> shared_curves_;
};

}  // namespace remesh
