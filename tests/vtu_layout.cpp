#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "support.hpp"
#include "vtu_layout.hpp"
#include "vtu_write.hpp"

using namespace remesh;
namespace fs = std::filesystem;

namespace {

std::string slurp(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), {}};
}

void spit(const fs::path& file, const std::string& bytes) { std::ofstream(file, std::ios::binary) << bytes; }

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  return text.replace(at, from.size(), to);
}

}  // namespace

TEST_CASE("a piece whose appended data does not match its header is refused before VTK reads it", "[vtu_layout]") {
  const fs::path folder = fs::temp_directory_path() / ("remesh-test-vtu-layout-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  Comm self(MPI_COMM_SELF);
  write_pvtu(test::cube_mesh(2, self), folder / "cube.pvtu", self);
  const fs::path piece = folder / "cube_0.vtu";
  const std::string good = slurp(piece);
  CHECK_NOTHROW(check_appended_layout(piece));

  const fs::path bad = folder / "bad.vtu";
  spit(bad, good.substr(0, good.size() - 100));
  CHECK_THROWS_WITH(check_appended_layout(bad), Catch::Contains("bad.vtu") && Catch::Contains("truncated"));
  spit(bad, replaced(good, "header_type=\"UInt64\"", "header_type=\"UInt32\""));
  CHECK_THROWS_WITH(check_appended_layout(bad), Catch::Contains("header_type"));
  spit(bad, replaced(good, "header_type=\"UInt64\"", "header_type=\"Int9\""));
  CHECK_THROWS_WITH(check_appended_layout(bad), Catch::Contains("unknown header_type \"Int9\""));
  spit(bad, replaced(good, "byte_order=\"LittleEndian\"", "byte_order=\"BigEndian\""));
  CHECK_THROWS_WITH(check_appended_layout(bad), Catch::Contains("little-endian files only"));
  spit(bad, "<?xml version=\"1.0\"?>\n<Other/>\n");
  CHECK_THROWS_WITH(check_appended_layout(bad), Catch::Contains("no VTKFile element"));
  fs::remove_all(folder);
}
