#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "check.hpp"
#include "io.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"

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

TEST_CASE("a distributed mesh round-trips through .pvtu bitwise", "[Parallel][io]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "io-roundtrip");
  Mesh mesh = distributed_cube(3, comm);
  mesh.history = {"first run"};
  mesh.patch_names = {"1=inlet", "2=wall"};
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

TEST_CASE("an output never replaces its input and a rewrite replaces the old output", "[Parallel][io]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "io-replace");
  const Mesh mesh = distributed_cube(2, comm);
  const fs::path out = fs::path(folder) / "a.pvtu";
  write_pvtu(mesh, out, comm);
  const fs::path b = fs::path(folder) / "b.pvtu";
  CHECK_THROWS_WITH(check_outputs({out}, out, {}, comm), Catch::Contains("overwrite the input"));
  CHECK_NOTHROW(check_outputs({out}, b, fs::path(folder) / "b.json", comm));
  // A piece of the input named as the output, a piece named by the output's pieces, the
  // --stats file on an input or on the output, a size spec's file: all refused before any work.
  const fs::path piece = fs::path(folder) / "a_0.vtu";
  CHECK_THROWS_WITH(check_outputs({piece}, fs::path(folder) / "a.pvtu", {}, comm), Catch::Contains("its piece a_0.vtu would overwrite the input"));
  CHECK_THROWS_WITH(check_outputs({out}, b, piece, comm), Catch::Contains("--stats file would overwrite the input"));
  CHECK_THROWS_WITH(check_outputs({out}, b, b, comm), Catch::Contains("is also"));
  CHECK_THROWS_WITH(check_outputs({out, fs::path(folder) / "b_0.vtu"}, b, {}, comm), Catch::Contains("overwrite the input"));
  // Where nothing can be written: a directory in the way, a folder that does not exist.
  CHECK_THROWS_WITH(check_outputs({out}, b, folder, comm), Catch::Contains("is a directory"));
  CHECK_THROWS_WITH(check_outputs({out}, fs::path(folder) / "no" / "c.pvtu", {}, comm), Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(check_outputs({out}, b, fs::path(folder) / "no" / "s.json", comm), Catch::Contains("does not exist"));
  CHECK_THROWS_WITH(check_outputs({out}, fs::path(folder) / "c.vtu", {}, comm), Catch::Contains("must end in .pvtu"));
  write_pvtu(mesh, out, comm);  // same name again: replaced whole
  CHECK(content_digest(read_pvtu(out, comm, PieceCount::OnePerRank), comm) == content_digest(mesh, comm));
}

TEST_CASE("piece paths must stay inside the folder of the .pvtu", "[io]") {
  const fs::path folder = fs::temp_directory_path() / ("remesh-test-io-paths-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  for (const std::string source : {"../escape.vtu", "/etc/passwd", "sub/../../x.vtu"}) {
    std::ofstream(folder / "bad.pvtu") << "<?xml version=\"1.0\"?>\n<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\">"
                                          "<PUnstructuredGrid GhostLevel=\"1\"><Piece Source=\""
                                       << source << "\"/></PUnstructuredGrid></VTKFile>\n";
    CHECK_THROWS_WITH(pvtu_pieces(folder / "bad.pvtu"), Catch::Contains("leaves the folder"));
  }
  CHECK_THROWS_WITH(pvtu_pieces(folder / "missing.pvtu"), Catch::Contains("cannot open"));
  fs::remove_all(folder);
}

TEST_CASE("a piece count that does not match the ranks is refused", "[Parallel][io]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "io-count");
  const fs::path out = fs::path(folder) / "one.pvtu";
  Comm self(MPI_COMM_SELF);
  if (comm.rank() == 0) write_pvtu(test::cube_mesh(1, self), out, self);
  comm.barrier();
  if (comm.size() == 1) {
    CHECK_NOTHROW(read_pvtu(out, comm, PieceCount::OnePerRank));
  } else {
    CHECK_THROWS_WITH(read_pvtu(out, comm, PieceCount::OnePerRank), Catch::Contains("has 1 pieces but the tool runs on"));
    const Mesh any = read_pvtu(out, comm, PieceCount::Any);
    CHECK(comm.sum(static_cast<std::int64_t>(any.num_tets())) == 6);
  }
}
