#include "geometry.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <fstream>

#include "error.hpp"
#include "fill.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

const std::string kStore = std::string(REMESH_DATA_DIR) + "/store.geo";

double gap(const Point& a, const Point& b) { return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]); }

std::string error_of(const std::function<void()>& work) {
  try {
    work();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("geometry: points go onto the patch's CAD faces and curves, not onto their untrimmed surfaces") {
  const Geometry store(kStore);
  store.check_patches(std::vector<std::int32_t>{1, 2, 3});
  // The store's cylinder (radius 0.17 about the x axis), from outside and from inside.
  CHECK(gap(store.on_surface(3, {1.5, 0.19, 0}, true), {1.5, 0.17, 0}) < 1e-7);
  CHECK(gap(store.on_surface(3, {1.5, 0, -0.16}, true), {1.5, 0, -0.17}) < 1e-7);
  // Near the nose tip the nearest face is the nose's, although the tail fins' planes, extended,
  // pass nearer (OpenCASCADE projects onto those too): on the half-ellipsoid (semi-axes 0.8 and
  // 0.17 about (0.8, 0, 0)).
  const Point nose = store.on_surface(3, {0.02, 0.03, 0.01}, true);
  const double on_ellipsoid =
      std::pow((nose[0] - 0.8) / 0.8, 2) + std::pow(nose[1] / 0.17, 2) + std::pow(nose[2] / 0.17, 2);
  CHECK(on_ellipsoid == Approx(1).margin(1e-4));
  CHECK(gap(nose, {0.02, 0.03, 0.01}) < 0.02);
  // The far field's x = -6 face; the fine triangulation alone is as good there (a plane).
  CHECK(gap(store.on_surface(1, {-5.9, 1, 2}, true), {-6, 1, 2}) < 1e-9);
  CHECK(gap(store.on_surface(1, {-5.9, 1, 2}, false), {-6, 1, 2}) < 1e-9);
  // An edge of the wing box (patch 2: x from -1, z from 0.70 to 0.86), between two of its faces.
  const auto edge = store.on_curve(2, 2, {-0.99, 1.0, 0.71}, true);
  REQUIRE(edge);
  CHECK(gap(*edge, {-1, 1.0, 0.70}) < 1e-7);
  CHECK(store.along_curve({-1, 0.5, 0.70}, {-1, 0.6, 0.70}));
  CHECK_FALSE(store.along_curve({-1, 0.5, 0.70}, {-0.9, 0.5, 0.70}));  // across the wing's lower face
  // No curve between the far field and the store.
  CHECK_FALSE(store.on_curve(1, 3, {0, 0, 0}, true));
}

TEST_CASE("geometry: a file Gmsh cannot read, or without the mesh's patches, is a one-line error naming it") {
  CHECK(error_of([] { Geometry("no/such/file.step"); }).find("no/such/file.step: no such file") == 0);
  const auto folder = test::scratch_folder(Comm(), "geometry");
  {
    std::ofstream(folder + "/broken.step") << "ISO-10303-21;\nthis is not STEP\n";
    std::ofstream(folder + "/no-physicals.geo") << "SetFactory(\"OpenCASCADE\");\nBox(1) = {0, 0, 0, 1, 1, 1};\n";
  }
  const auto broken = error_of([&] { Geometry(folder + "/broken.step"); });
  CHECK(broken.find(folder + "/broken.step: cannot be read as geometry") == 0);
  CHECK(broken.find('\n') == std::string::npos);
  CHECK(error_of([&] { Geometry(folder + "/no-physicals.geo"); }).find("no physical surface") != std::string::npos);
  const Geometry store(kStore);
  const auto missing = error_of([&] { store.check_patches(std::vector<std::int32_t>{1, 4}); });
  CHECK(missing == kStore + ": no physical surface 4 for the mesh's Patch 4 (its physical surfaces: 1, 2, 3)");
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
  CHECK(gap(store.on_surface(3, {1.5, 0.19, 0}, true), {1.5, 0.17, 0}) < 1e-7);
}
