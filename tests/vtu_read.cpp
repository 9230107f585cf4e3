#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "support.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"

using namespace remesh;
namespace fs = std::filesystem;

TEST_CASE("piece paths must stay inside the folder of the .pvtu", "[vtu_read]") {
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

TEST_CASE("a piece count that does not match the ranks is refused", "[Parallel][vtu_read]") {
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
