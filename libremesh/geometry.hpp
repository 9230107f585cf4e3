#pragma once
// The CAD model the walls were meshed from (paper section 4: new wall nodes lie on the CAD
// surfaces, new nodes of feature curves on the CAD curves). Read by Gmsh: OpenCASCADE for
// .step/.stp, .iges/.igs and .brep, Gmsh's own parser for .geo. Lives in a Gmsh model of its
// own beside the hole fills'.
//
// Which faces a mesh patch lies on, and the CAD's unit, come from the match (cad_match.hpp), or
// until then from the file's physical surfaces (a group's id is a Patch id) at scale 1. A patch
// without faces is no concern of the CAD's: the walls code serves it from its own triangles.
//
// No surface mesh of the CAD is made: Gmsh's surface mesher can run without end on faces it
// cannot recover edges of (degenerate edges of exported tip caps, seen). A point goes onto a
// face by Gauss-Newton on the face's own parametrisation, started from the nearest of a fixed
// number of samples of it; curves are sampled into polylines the same way. The cost per face
// and per curve is bounded, and a projection that fails is reported to the caller as none.
// OpenCASCADE's own projection is not used: it is far slower per point, and projects onto the
// untrimmed surface all the same.
#include <array>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "predicates.hpp"

namespace remesh {

class GmshSession;

// A point on a CAD face or curve (mesh coordinates), how far from the point it was asked for
// and which entity.
struct OnCad {
  Point at;
  double distance = 0;
  int entity = -1;
};

class Geometry {
 public:
  // Throws Error naming the file if Gmsh cannot read it or it has no surface.
  explicit Geometry(const std::filesystem::path& file);
  ~Geometry();
  Geometry(const Geometry&) = delete;
  Geometry& operator=(const Geometry&) = delete;

  const std::filesystem::path& file() const { return file_; }
  std::span<const int> faces() const { return face_tags_; }
  // The faces of each physical surface of the file, by its id (empty if it has none).
  const std::map<std::int32_t, std::vector<int>>& groups() const { return groups_; }
  // The CAD's box diagonal, and the box's low and high corners, in CAD units.
  double size() const { return size_; }
  const std::array<Point, 2>& extent() const { return extent_; }
  // A face's bounding box (at least; mesh units): its low and high corners.
  std::array<Point, 2> box(int face) const;
  // Whether the face is a plane through the origin: it holds the same walls at any scale, so
  // walls on it say nothing of the CAD's unit.
  bool scale_free(int face) const { return this->face(face).scale_free; }

  // Mesh units per CAD unit, and the faces of each patch the CAD serves.
  void assign(double scale, std::map<std::int32_t, std::vector<int>> patch_faces);
  double scale() const { return scale_; }
  bool covers(std::int32_t patch) const { return patch_faces_.count(patch) > 0; }
  const std::map<std::int32_t, std::vector<int>>& patch_faces() const { return patch_faces_; }

  // The nearest point of the given faces (mesh coordinates), nearer faces by their boxes
  // first; where the untrimmed surfaces of two or more pass about as near, the nearest whose
  // trimmed face holds its point. None if no face could be projected onto.
  std::optional<OnCad> nearest_face(std::span<const int> faces, const Point& p) const;
  // The nearest point of one face if it lies on the trimmed face, else none.
  std::optional<OnCad> on_trimmed_face(int face, const Point& p) const;
  // The same on the patch's faces; none if the CAD does not cover it or projection failed.
  std::optional<Point> on_surface(std::int32_t patch, const Point& p) const;
  // The nearest point of the CAD curves between a face of `patch` and one of `other` (the
  // same patch: curves between two of its faces); none if there are none or both failed.
  std::optional<Point> on_curve(std::int32_t patch, std::int32_t other, const Point& p) const;
  // Whether the edge from a to b lies along a CAD curve (its ends on one, its midpoint within
  // a tenth of its length of it): the mesh's own feature edges, which a dihedral angle cannot
  // tell where the mesh is coarse for the curvature (80 degrees between neighbouring triangles
  // of one smooth face at a store's nose).
  bool along_curve(const Point& a, const Point& b) const;
  // The faces of the patch whose trimmed face holds p within `within` (mesh units, plus the
  // CAD's rounding).
  std::vector<int> faces_at(std::int32_t patch, const Point& p, double within) const;
  // Where two solids meet without a CAD curve between them (a wing put into a fuselage as a
  // separate body): two faces, one from each end's list (faces_at), sharing no curve, that the
  // edge from a to b lies on both of, its midpoint within a tenth of its length of each; none
  // if there are no such faces.
  std::optional<std::array<int, 2>> junction(std::span<const int> at_a, std::span<const int> at_b, const Point& a,
                                             const Point& b) const;
  // The point of the intersection of two faces nearest p, by Newton steps onto the line where
  // their tangent planes meet; none if a projection failed, the faces are about tangent there,
  // or it did not converge.
  std::optional<Point> on_junction(const std::array<int, 2>& faces, const Point& p) const;

 private:
  struct Box {
    Point lo, hi;
    double distance(const Point& p) const;  // 0 inside
  };
  struct Face {
    int tag = 0;
    Box box;
    std::array<double, 2> lo{}, hi{};  // parameter bounds
    std::vector<int> curves;
    bool scale_free = false;
    mutable std::vector<Point> samples;  // made at first use
    mutable std::vector<std::array<double, 2>> sample_uv;
  };
  struct Curve {
    int tag = 0;
    Box box;
    double lo = 0, hi = 0;
    mutable std::vector<Point> samples;  // a polyline, made at first use
    mutable std::vector<double> sample_t;
  };
  struct Foot {  // a projection onto a face, with its parameters
    OnCad on;
    std::array<double, 2> uv;
  };
  void read_entities();
  const Face& face(int tag) const;
  const Curve& curve(int tag) const;
  const Curve* find_curve(int tag) const;
  void sample(const Face& f) const;
  void sample(const Curve& c) const;
  // Projections in CAD coordinates, none if Gmsh failed.
  std::optional<Foot> onto(const Face& f, const Point& q) const;
  std::optional<OnCad> onto(const Curve& c, const Point& q) const;
  // Gauss-Newton from (parameters, at) towards q on the entity of dimension N: `direction`
  // gives the step in the parameters (none: stop); a step is halved until it brings the point
  // nearer, within [lo, hi]. Returns the distance left; parameters and at are where it ends.
  template <std::size_t N, class Direction>
  double descend(int tag, const Point& q, std::array<double, N>& parameters, Point& at, const std::array<double, N>& lo,
                 const std::array<double, N>& hi, const Direction& direction) const;
  bool holds(const Face& f, const std::array<double, 2>& uv) const;  // on the trimmed face
  const std::vector<int>& shared_curves(std::int32_t patch, std::int32_t other) const;
  Point to_cad(const Point& p) const { return {p[0] / scale_, p[1] / scale_, p[2] / scale_}; }
  Point to_mesh(const Point& q) const { return {q[0] * scale_, q[1] * scale_, q[2] * scale_}; }

  std::filesystem::path file_;
  std::string model_;
  std::unique_ptr<GmshSession> session_;
  double size_ = 0;
  std::array<Point, 2> extent_{};
  std::vector<int> face_tags_;
  std::vector<Face> faces_;    // by tag order
  std::vector<Curve> curves_;  // by tag order
  std::map<std::int32_t, std::vector<int>> groups_;
  double scale_ = 1;
  std::map<std::int32_t, std::vector<int>> patch_faces_;
  mutable std::map<std::pair<std::int32_t, std::int32_t>, std::vector<int>> shared_curves_;
};

}  // namespace remesh
