#include <catch2/catch.hpp>

#include <algorithm>
#include <map>

#include "colour.hpp"
#include "mark.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

std::map<GlobalId, std::int64_t> colour_with(const char* spec_text, const Comm& comm, int n, Mesh* keep = nullptr) {
  const auto spec = SizeSpec::parse(spec_text, "spec.json");
  Mesh mesh = comm.size() == 1 && keep == nullptr ? test::cube_mesh(n, comm) : test::split_cube(n, comm);
  MarkOptions options;
  options.grow_loops = 0;
  mark(mesh, comm, options, &spec);
  const auto colouring = colour_regions(mesh, marked_tets(mesh), comm);
  // Ghost copies carry their owner's colour.
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) CHECK((colouring.region[t] >= 0) == (marks->value(t) != 0));
  auto out = test::by_global_id(mesh, comm, [&](std::size_t t) { return colouring.region[t]; });
  if (keep) *keep = std::move(mesh);
  return out;
}

// Two off-size spots in opposite corners, and a slab through the middle of the cube.
const char* kCorners = R"({"default": 0.3, "sources": [
    {"type": "point", "at": [0, 0, 0], "size": 0.01, "inner": 0.3, "outer": 0.31},
    {"type": "point", "at": [1, 1, 1], "size": 0.01, "inner": 0.3, "outer": 0.31}]})";
const char* kSlab = R"({"default": 0.3, "sources": [
    {"type": "box", "min": [0.3, -1, -1], "max": [0.7, 2, 2], "size": 0.01, "inner": 0.02, "outer": 0.03}]})";

}  // namespace

TEST_CASE("regions are the same sets with the same ids on any rank count", "[Parallel][colour]") {
  Comm comm;
  Comm self(MPI_COMM_SELF);
  for (const char* spec : {kCorners, kSlab}) {
    const auto here = colour_with(spec, comm, 6);
    std::map<GlobalId, std::int64_t> reference;
    if (comm.rank() == 0) reference = colour_with(spec, self, 6);
    if (comm.rank() == 0) CHECK(here == reference);
    // Each id is the smallest tet id of its region.
    std::map<std::int64_t, GlobalId> smallest;
    for (const auto& [tet, region] : here)
      if (region >= 0 && !smallest.count(region)) smallest[region] = tet;
    for (const auto& [region, tet] : smallest) CHECK(region == tet);
  }
}

TEST_CASE("two corner spots make two regions and a slab through the cube makes one", "[Parallel][colour]") {
  Comm comm;
  Mesh mesh;
  colour_with(kCorners, comm, 6, &mesh);
  const auto corners = summarise_regions(mesh, colour_regions(mesh, marked_tets(mesh), comm).region, comm);
  REQUIRE(corners.size() == 2);
  CHECK(corners[0].tets == corners[1].tets);  // the cube is symmetric
  CHECK(corners[0].lo[0] == 0.0);
  CHECK(corners[1].hi[0] == 1.0);

  colour_with(kSlab, comm, 6, &mesh);
  const auto colouring = colour_regions(mesh, marked_tets(mesh), comm);
  const auto slab = summarise_regions(mesh, colouring.region, comm);
  REQUIRE(slab.size() == 1);
  CHECK(slab[0].lo[1] == 0.0);
  CHECK(slab[0].hi[2] == 1.0);
}
