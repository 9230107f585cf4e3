#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "check.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"

using namespace remesh;
namespace fs = std::filesystem;

namespace {
Mesh distributed_cube(int n, const Comm& comm) {
  Mesh mesh = test::cube_mesh(n, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  return mesh;
}

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}
}  // namespace

TEST_CASE("a distributed mesh round-trips through .pvtu bitwise", "[Parallel][vtu_write]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "io-roundtrip");
  Mesh mesh = distributed_cube(3, comm);
  mesh.history = {"first run"};
  mesh.patch_names = {"1=inlet", "2=wall"};
  mesh.reference_tets = 1234;
  const fs::path out = fs::path(folder) / "cube.pvtu";
  write_pvtu(mesh, out, comm);
  comm.barrier();

  // Complete, and no temporary left behind.
  for (const auto& entry : fs::directory_iterator(folder))
    CHECK(entry.path().filename().string().find(".tmp") == std::string::npos);
  const auto pieces = pvtu_pieces(out);
  REQUIRE(pieces.size() == static_cast<std::size_t>(comm.size()));
  CHECK(slurp(pieces[0]).find("format=\"appended\"") != std::string::npos);
  CHECK(slurp(pieces[0]).find("encoding=\"raw\"") != std::string::npos);

  const Mesh back = read_pvtu(out, comm, PieceCount::OnePerRank);
  CHECK(back.coords == mesh.coords);
  CHECK(back.node_gid == mesh.node_gid);
  CHECK(back.tet_nodes == mesh.tet_nodes);
  CHECK(back.tet_gid == mesh.tet_gid);
  CHECK(back.tet_ghost == mesh.tet_ghost);
  CHECK(back.tri_nodes == mesh.tri_nodes);
  CHECK(back.tri_gid == mesh.tri_gid);
  CHECK(back.tri_patch == mesh.tri_patch);
  CHECK(back.tri_ghost == mesh.tri_ghost);
  CHECK(back.reference_tets == 1234);
  REQUIRE(back.node_fields.same_layout(mesh.node_fields));
  REQUIRE(back.tet_fields.same_layout(mesh.tet_fields));
  CHECK(back.node_fields.fields[0].bytes == mesh.node_fields.fields[0].bytes);
  CHECK(back.tet_fields.fields[0].bytes == mesh.tet_fields.fields[0].bytes);
  CHECK(back.tri_fields.fields[0].bytes == mesh.tri_fields.fields[0].bytes);
  CHECK(back.history == mesh.history);
  CHECK(back.patch_names == mesh.patch_names);

  // Read on any rank count for redistribution: ghosts dropped, owned content intact.
  const Mesh any = read_pvtu(out, comm, PieceCount::Any);
  CHECK(content_digest(any, comm) == content_digest(mesh, comm));
  CHECK(any.num_tets() == any.num_owned_tets());
}
