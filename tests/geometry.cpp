#include "geometry.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <fstream>
#include <random>

#include "error.hpp"
#include "fill.hpp"
#include "gmsh_session.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

const std::string kStore = std::string(REMESH_DATA_DIR) + "/store.geo";
const std::string kWingFuselage = std::string(REMESH_SHARED_CAD_DIR) + "/wing_fuselage.step";
const std::string kBlade = std::string(REMESH_SHARED_CAD_DIR) + "/turbine_blade_T106.step";

double gap(const Point& a, const Point& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

// Points on the faces of a CAD, from Gmsh's own evaluation of each face's parametrisation at
// random parameters inside the trimmed face, with the unit normal there: an account of where
// the faces are that shares nothing with Geometry's projection.
struct OnFace {
  int face;
  Point at;
  Point normal;
};

std::vector<OnFace> points_on_faces(const std::string& file, int per_face) {
  std::vector<OnFace> out;
  gmsh::model::add("truth");
  gmsh::open(file);
  gmsh::vectorpair faces;
  gmsh::model::getEntities(faces, 2);
  std::mt19937 random(7);
  std::uniform_real_distribution<double> unit(0.05, 0.95);
  for (const auto& [dim, tag] : faces) {
    std::vector<double> lo, hi;
    gmsh::model::getParametrizationBounds(2, tag, lo, hi);
    for (int k = 0, tries = 0; k < per_face && tries < 40 * per_face; ++tries) {
      const std::vector<double> uv{lo[0] + (hi[0] - lo[0]) * unit(random), lo[1] + (hi[1] - lo[1]) * unit(random)};
      if (gmsh::model::isInside(2, tag, uv) == 0) continue;
      std::vector<double> xyz, n;
      gmsh::model::getValue(2, tag, uv, xyz);
      gmsh::model::getNormal(tag, uv, n);
      if (n.size() != 3 || !std::isfinite(n[0] + n[1] + n[2])) continue;
      out.push_back({tag, {xyz[0], xyz[1], xyz[2]}, {n[0], n[1], n[2]}});
      ++k;
    }
  }
  gmsh::model::remove();
  return out;
}

}  // namespace

TEST_CASE("geometry: points go onto the patch's CAD faces and curves, not onto their untrimmed surfaces") {
  const Geometry store(kStore);
  REQUIRE(store.covers(1));
  REQUIRE(store.covers(3));
  CHECK_FALSE(store.covers(4));
  // The store's cylinder (radius 0.17 about the x axis), from outside and from inside.
  CHECK(gap(*store.on_surface(3, {1.5, 0.19, 0}), {1.5, 0.17, 0}) < 1e-9);
  CHECK(gap(*store.on_surface(3, {1.5, 0, -0.16}), {1.5, 0, -0.17}) < 1e-9);
  // Near the nose tip the nearest face is the nose's, although the tail fins' planes, extended,
  // pass nearer: on the half-ellipsoid (semi-axes 0.8 and 0.17 about (0.8, 0, 0)).
  const Point nose = *store.on_surface(3, {0.02, 0.03, 0.01});
  const double on_ellipsoid =
      std::pow((nose[0] - 0.8) / 0.8, 2) + std::pow(nose[1] / 0.17, 2) + std::pow(nose[2] / 0.17, 2);
  CHECK(on_ellipsoid == Approx(1).margin(1e-9));
  CHECK(gap(nose, {0.02, 0.03, 0.01}) < 0.02);
  // The far field's x = -6 face.
  CHECK(gap(*store.on_surface(1, {-5.9, 1, 2}), {-6, 1, 2}) < 1e-12);
  // An edge of the wing box (patch 2: x from -1, z from 0.70 to 0.86), between two of its faces.
  const auto edge = store.on_curve(2, 2, {-0.99, 1.0, 0.71});
  REQUIRE(edge);
  CHECK(gap(*edge, {-1, 1.0, 0.70}) < 1e-9);
  CHECK(store.along_curve({-1, 0.5, 0.70}, {-1, 0.6, 0.70}));
  CHECK_FALSE(store.along_curve({-1, 0.5, 0.70}, {-0.9, 0.5, 0.70}));  // across the wing's lower face
  // No curve between the far field and the store; nothing for a patch the CAD does not cover.
  CHECK_FALSE(store.on_curve(1, 3, {0, 0, 0}));
  CHECK_FALSE(store.on_surface(4, {0, 0, 0}));
}

TEST_CASE("geometry: a STEP file from elsewhere, its points found again from off its faces") {
  // OpenCASCADE reads both in millimetres; the wing-fuselage is two solids of B-spline,
  // revolved and planar faces, the blade a surface model with a thin trailing edge.
  for (const auto& file : {kWingFuselage, kBlade}) {
    INFO(file);
    Geometry cad(file);
    CHECK(cad.groups().empty());
    const std::vector<int> all(cad.faces().begin(), cad.faces().end());
    REQUIRE(all.size() >= 8);
    const GmshSession session;
    const auto truth = points_on_faces(file, 12);
    REQUIRE(truth.size() > 10 * all.size());
    // Off the face along its normal by a small fraction of the CAD, then back onto it.
    const double off = 2e-4 * cad.size();
    double worst = 0, worst_face = 0;
    std::int64_t wrong_face = 0;
    const auto start = std::chrono::steady_clock::now();
    for (const auto& t : truth) {
      const Point p{t.at[0] + off * t.normal[0], t.at[1] + off * t.normal[1], t.at[2] + off * t.normal[2]};
      const auto found = cad.nearest_face(all, p);
      REQUIRE(found);
      worst = std::max(worst, gap(found->at, t.at));
      worst_face = std::max(worst_face, std::abs(found->distance - off));
      wrong_face += found->entity != t.face && gap(found->at, t.at) > 1e-6 * cad.size();
    }
    const double per_point = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() /
                             static_cast<double>(truth.size());
    CHECK(wrong_face == 0);
    CHECK(worst < 1e-7 * cad.size());
    CHECK(worst_face < 1e-7 * cad.size());
    CHECK(per_point < 0.05);  // bounded: a projection is not a search over the whole CAD
  }
}

TEST_CASE("geometry: a file Gmsh cannot read, or with no surface, is a one-line error naming it") {
  CHECK(test::error_of([] { Geometry("no/such/file.step"); }).find("no/such/file.step: no such file") == 0);
  const auto folder = test::scratch_folder(Comm(), "geometry");
  {
    std::ofstream(folder + "/broken.step") << "ISO-10303-21;\nthis is not STEP\n";
    std::ofstream(folder + "/points.geo") << "Point(1) = {0, 0, 0};\nPoint(2) = {1, 0, 0};\nLine(1) = {1, 2};\n";
    std::ofstream(folder + "/no-physicals.geo") << "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 1, 1};\n";
    std::ofstream(folder + "/empty.step");
  }
  const auto broken = test::error_of([&] { Geometry(folder + "/broken.step"); });
  CHECK(broken.find(folder + "/broken.step: cannot be read as geometry") == 0);
  CHECK(broken.find('\n') == std::string::npos);
  CHECK(test::error_of([&] { Geometry(folder + "/points.geo"); }) ==
        folder + "/points.geo: cannot be read as geometry: it has no surface");
  CHECK(test::error_of([&] {
          Geometry(folder + "/empty.step");
        }).find(folder + "/empty.step: cannot be read as geometry") == 0);
  const Geometry box(folder + "/no-physicals.geo");  // readable; its faces are matched to walls
  CHECK(box.groups().empty());
  CHECK(box.faces().size() == 6);
  CHECK_FALSE(box.covers(1));
}

TEST_CASE("geometry: the CAD stays loaded while hole fills come and go") {
  const Geometry store(kStore);
  const auto hole = test::cut_hole(4, 0.0, 0.3, Comm());
  {
    const HoleFiller filler{FillOptions{}};
    const auto filled = filler.fill(
        hole.boundary, hole.points, [](const Point&) { return 0.2; }, ReplacedQuality{}, false);
    CHECK(filled.num_tets() > 0);
  }
  CHECK(gap(*store.on_surface(3, {1.5, 0.19, 0}), {1.5, 0.17, 0}) < 1e-9);
}

TEST_CASE("geometry: where two solids meet without a CAD curve, edges along it and points onto it") {
  // A rod (radius 0.1, along y) put through a fuselage (radius 0.3, along x) as a separate
  // solid, as wing_fuselage.step holds its wing: their intersection is no curve of the CAD.
  const auto folder = test::scratch_folder(Comm(), "geometry-junction");
  std::ofstream(folder + "/rod.geo") << "SetFactory(\"OpenCASCADE\");\n"
                                        "Cylinder(1) = {-1, 0, 0, 2, 0, 0, 0.3};\n"
                                        "Cylinder(2) = {0, -0.7, 0, 0, 1.4, 0, 0.1};\n";
  Geometry cad(folder + "/rod.geo");
  std::vector<int> faces(cad.faces().begin(), cad.faces().end());
  cad.assign(1, {{2, faces}});
  // The intersection at the rod's angle phi: x = 0.1 cos, z = 0.1 sin, y^2 + z^2 = 0.09.
  auto junction_at = [](double phi) {
    const double z = 0.1 * std::sin(phi);
    return Point{0.1 * std::cos(phi), std::sqrt(0.09 - z * z), z};
  };
  auto off_rod = [](const Point& p) { return std::abs(std::hypot(p[0], p[2]) - 0.1); };
  auto off_fuselage = [](const Point& p) { return std::abs(std::hypot(p[1], p[2]) - 0.3); };
  int found = 0;
  auto along = [&](const Point& a, const Point& b) {
    return cad.junction(cad.faces_at(2, a, 1e-6), cad.faces_at(2, b, 1e-6), a, b);
  };
  for (double phi = 0.1; phi < 6.2; phi += 0.5) {
    const Point a = junction_at(phi), b = junction_at(phi + 0.3);
    CHECK(cad.faces_at(2, a, 1e-6).size() == 2);
    const auto faces_met = along(a, b);
    REQUIRE(faces_met);
    CHECK((*faces_met)[0] != (*faces_met)[1]);
    // The chord's midpoint, pushed off both, comes back onto the line they meet along.
    const Point mid{(a[0] + b[0]) / 2 + 0.01, (a[1] + b[1]) / 2 + 0.01, (a[2] + b[2]) / 2};
    const auto on = cad.on_junction(*faces_met, mid);
    REQUIRE(on);
    CHECK(off_rod(*on) < 1e-9);
    CHECK(off_fuselage(*on) < 1e-9);
    CHECK(gap(*on, mid) < 0.05);
    ++found;
  }
  CHECK(found == 13);
  // An edge on the rod alone, or one across the junction, is none.
  CHECK_FALSE(along({0.1, 0.4, 0}, {0, 0.45, 0.1}));
  CHECK_FALSE(along(junction_at(0.5), {0.1 * std::cos(0.5), 0.45, 0.1 * std::sin(0.5)}));
}
