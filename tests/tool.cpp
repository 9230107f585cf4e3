#include <catch2/catch.hpp>

#include <filesystem>

#include "check.hpp"
#include "support.hpp"
#include "tool.hpp"

using namespace remesh;
namespace fs = std::filesystem;

TEST_CASE("an output never replaces its input and a rewrite replaces the old output", "[Parallel][tool]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "io-replace");
  const Mesh mesh = test::split_cube(2, comm);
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
