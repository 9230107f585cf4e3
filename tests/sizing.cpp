#include <catch2/catch.hpp>

#include <filesystem>
#include <cstring>
#include <fstream>
#include <unistd.h>

#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "sizing.hpp"
#include "support.hpp"

using namespace remesh;
namespace fs = std::filesystem;

TEST_CASE("sources blend from their size to the default and the smallest wins", "[sizing]") {
  const auto spec = SizeSpec::parse(R"({"default": 1.0, "sources": [
      {"type": "point", "at": [0, 0, 0], "size": 0.1, "inner": 1, "outer": 3},
      {"type": "segment", "from": [10, 0, 0], "to": [10, 10, 0], "size": 0.2, "inner": 0, "outer": 2},
      {"type": "box", "min": [-1, -1, 20], "max": [1, 1, 22], "size": 0.3, "inner": 0.5, "outer": 1.5}]})",
                                    "spec.json");
  REQUIRE(spec.sources.size() == 3);
  CHECK(spec.at({0.5, 0, 0}) == Approx(0.1));
  CHECK(spec.at({2, 0, 0}) == Approx(0.55));  // half way from inner 1 to outer 3
  CHECK(spec.at({0, 0, 3}) == Approx(1.0));
  CHECK(spec.at({11, 5, 0}) == Approx(0.2 + 0.5 * 0.8));
  CHECK(spec.at({10, 12, 0}) == Approx(1.0));  // past the segment's end
  CHECK(spec.at({0, 0, 21}) == Approx(0.3));   // inside the box
  CHECK(spec.at({0, 1.5, 21}) == Approx(0.3)); // within inner of its face
  CHECK(spec.at({0, 2.5, 21}) == Approx(1.0));
  CHECK(spec.at({100, 100, 100}) == Approx(1.0));
}

TEST_CASE("bad size specifications name the file and the field", "[sizing]") {
  CHECK_THROWS_WITH(SizeSpec::parse("{}", "s.json"), "s.json: size specification: missing field 'default'");
  CHECK_THROWS_WITH(SizeSpec::parse(R"({"default": -1})", "s.json"),
                    Catch::Contains("s.json") && Catch::Contains("'default' must be positive"));
  CHECK_THROWS_WITH(SizeSpec::parse(R"({"default": 1, "sources": [{"type": "point", "at": [0,0,0], "size": 1, "inner": 0}]})",
                                    "s.json"),
                    "s.json: sources[0]: missing field 'outer'");
  CHECK_THROWS_WITH(SizeSpec::parse(R"({"default": 1, "sources": [{"type": "point", "at": [0,0,0], "size": -2, "inner": 0, "outer": 1}]})",
                                    "s.json"),
                    Catch::Contains("sources[0]: 'size' must be positive"));
  CHECK_THROWS_WITH(SizeSpec::parse(R"({"default": 1, "sources": [{"type": "sphere"}]})", "s.json"),
                    Catch::Contains("unknown type 'sphere'"));
  CHECK_THROWS_WITH(SizeSpec::parse(R"({"default": 1, "sources": [{"type": "patch", "patch": 1.5, "size": 1, "inner": 0, "outer": 1}]})",
                                    "s.json"),
                    Catch::Contains("sources[0]: 'patch' must be a patch id"));
  CHECK_THROWS_WITH(SizeSpec::parse("{\"default\": ", "s.json"), Catch::Contains("s.json: not valid JSON"));
  CHECK_THROWS_WITH(SizeSpec::load("/nonexistent/spec.json"), Catch::Contains("cannot open"));
}

TEST_CASE("a background mesh is interpolated linearly inside and ignored outside", "[sizing]") {
  Comm self(MPI_COMM_SELF);
  const auto folder = fs::temp_directory_path() / ("remesh-test-sizing-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  Mesh cube = test::cube_mesh(2, self);
  // Size 0.1 + 0.2 x: linear, so interpolation must reproduce it exactly.
  Field& t = cube.node_fields.fields[0];
  for (std::size_t n = 0; n < cube.num_nodes(); ++n) {
    const double v = 0.1 + 0.2 * cube.coords[3 * n];
    std::memcpy(t.bytes.data() + n * sizeof(double), &v, sizeof v);
  }
  t.name = "h";
  write_pvtu(cube, folder / "bg.pvtu", self);
  std::ofstream(folder / "spec.json") << R"({"default": 5, "background": {"file": "bg_0.vtu", "array": "h"}})";
  const auto spec = SizeSpec::load(folder / "spec.json");
  CHECK(spec.at({0.3, 0.7, 0.2}) == Approx(0.16));
  CHECK(spec.at({1, 1, 1}) == Approx(0.3));
  CHECK(spec.at({1.5, 0.5, 0.5}) == Approx(5.0));
  std::ofstream(folder / "bad.json") << R"({"default": 5, "background": {"file": "bg_0.vtu", "array": "nope"}})";
  CHECK_THROWS_WITH(SizeSpec::load(folder / "bad.json"), Catch::Contains("no point array 'nope'"));
  fs::remove_all(folder);
}

TEST_CASE("a patch source follows its patch where the mesh has it, on any rank count", "[Parallel][sizing]") {
  const Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  auto spec = SizeSpec::parse(
      R"({"default": 1, "sources": [{"type": "patch", "patch": 1, "size": 0.1, "inner": 0.1, "outer": 0.5}]})",
      "s.json");
  CHECK_THROWS_WITH(spec.at({0.5, 0.5, 0.5}), Catch::Contains("before SizeSpec::attach"));
  spec.attach(mesh, comm);  // patch 1 is the side x = 0
  CHECK(spec.at({0.05, 0.5, 0.5}) == Approx(0.1));
  CHECK(spec.at({0.3, 0.5, 0.5}) == Approx(0.1 + 0.5 * 0.9));
  CHECK(spec.at({-0.3, 0.2, 0.7}) == Approx(0.1 + 0.5 * 0.9));  // outside the cube, in front of the side
  CHECK(spec.at({0.9, 0.5, 0.5}) == Approx(1.0));
  // The body moves: the spacing goes with it once the spec sees the mesh again.
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) mesh.coords[3 * n] += 2.0;
  spec.attach(mesh, comm);
  CHECK(spec.at({2.05, 0.5, 0.5}) == Approx(0.1));
  CHECK(spec.at({0.05, 0.5, 0.5}) == Approx(1.0));
  auto missing = SizeSpec::parse(
      R"({"default": 1, "sources": [{"type": "patch", "patch": 9, "size": 0.1, "inner": 0.1, "outer": 0.5}]})",
      "s.json");
  CHECK_THROWS_WITH(missing.attach(mesh, comm), "s.json: patch 9 has no boundary triangles in the mesh");
}

TEST_CASE("the tets a volume implies: a regular tet at its own edge is 1 / kFilledTetShape", "[sizing]") {
  const double h = 0.3;
  const double regular = h * h * h / (6 * std::sqrt(2.0));
  CHECK(implied_tets(regular, h) == Approx(1 / kFilledTetShape));
  CHECK(implied_tets(8 * regular, 2 * h) == Approx(1 / kFilledTetShape));  // the same shape, twice the size
  CHECK(implied_tets(regular, h / 2) == Approx(8 / kFilledTetShape));      // half the spacing: 8 times as many
  // Over a tet's corners: its signed volume at the mean of their sizes.
  const std::array<Point, 4> corners{Point{0, 0, 0}, Point{h, 0, 0}, Point{h / 2, h * std::sqrt(3.0) / 2, 0},
                                     Point{h / 2, h * std::sqrt(3.0) / 6, h * std::sqrt(2.0 / 3)}};
  CHECK(implied_tets(corners, {h, h, h, h}) == Approx(1 / kFilledTetShape));
  CHECK(implied_tets(corners, {0.5 * h, 1.5 * h, h, h}) == Approx(1 / kFilledTetShape));
  CHECK(implied_tets(corners, {h / 2, h / 2, h / 2, h / 2}) == Approx(8 / kFilledTetShape));
  const std::array<Point, 4> inverted{corners[1], corners[0], corners[2], corners[3]};
  CHECK(implied_tets(inverted, {h, h, h, h}) == Approx(-1 / kFilledTetShape));
}
