#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "check.hpp"
#include "error.hpp"
#include "import.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "vtu_read.hpp"

using namespace remesh;
namespace fs = std::filesystem;

TEST_CASE("a .msh imports spread over the ranks as the mesh read whole", "[Parallel][import]") {
  Comm comm;
  const fs::path file = fs::path(REMESH_DATA_DIR) / "store.msh";
  const Mesh whole = read_serial(file, comm);
  const auto reference = content_digest(whole, comm);
  const std::size_t default_batch = ImportOptions{}.batch_bytes;
  for (const std::size_t batch : {std::size_t{1} << 18, default_batch}) {  // a dozen batches, and one
    INFO("batch of " << batch << " bytes");
    Mesh mesh = import_file(file, comm, {batch});
    CHECK(content_digest(mesh, comm) == reference);
    CHECK(mesh.patch_names == whole.patch_names);
    CHECK(mesh.num_owned_tets() == mesh.num_tets());
    CHECK_NOTHROW(triangle_tets(mesh));
    // Gmsh writes the triangles before the tets, so the announced count is exact by then.
    const auto per_rank = comm.allgather(static_cast<std::int64_t>(mesh.num_tets()));
    CHECK(imbalance(per_rank) < 1.01);
    migrate(mesh, partition_tets(mesh, comm), comm);
    CHECK(content_digest(mesh, comm) == reference);
    CHECK(check_mesh(mesh, comm).valid());
  }
}

namespace {

// An msh 2.2 file of `nodes` and `elements` with the patch name 7=wall, written by rank 0 under
// a name every rank agrees on.
fs::path write_msh(const std::string& label, const std::string& nodes, const std::string& elements, const Comm& comm) {
  const std::string pid = comm.broadcast(std::to_string(::getpid()), 0);
  const fs::path file = fs::temp_directory_path() /
                        ("remesh-import-" + label + "-" + std::to_string(comm.size()) + "-" + pid + ".msh");
  if (comm.rank() == 0)
    std::ofstream(file) << "$MeshFormat\n2.2 0 8\n$EndMeshFormat\n$PhysicalNames\n1\n2 7 \"wall\"\n$EndPhysicalNames\n"
                        << nodes << elements;
  comm.barrier();
  return file;
}

const std::string kNodes = "$Nodes\n5\n10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n50 1 1 1\n$EndNodes\n";
const std::string kElements =
    "$Elements\n3\n100 2 2 7 5 10 30 20\n200 4 2 0 9 10 20 30 40\n201 4 2 0 9 20 50 30 40\n$EndElements\n";

}  // namespace

TEST_CASE("a hand-written msh 2.2 file imports on any rank count", "[Parallel][import]") {
  Comm comm;
  const fs::path file = write_msh("good", kNodes, kElements, comm);
  const Mesh mesh = import_file(file, comm, {64});
  if (comm.rank() == 0) fs::remove(file);
  CHECK(comm.sum(static_cast<std::int64_t>(mesh.num_tets())) == 2);
  CHECK(comm.sum(static_cast<std::int64_t>(mesh.num_tris())) == 1);
  CHECK(mesh.patch_names == std::vector<std::string>{"7=wall"});
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    CHECK(mesh.tri_patch[s] == 7);
    CHECK(mesh.node_gid[mesh.tri(s)[1]] == 30);  // the file's corner order, not sorted
  }
  CHECK_NOTHROW(triangle_tets(mesh));
}

TEST_CASE("a broken msh file ends every rank with one line naming it", "[Parallel][import]") {
  Comm comm;
  const std::vector<std::tuple<std::string, std::string, std::string, std::string>> cases = {
      {"twice", "$Nodes\n5\n10 0 0 0\n20 1 0 0\n30 0 1 0\n40 0 0 1\n20 1 1 1\n$EndNodes\n", kElements,
       "node 20 appears twice"},
      {"unknown", kNodes, "$Elements\n1\n200 4 2 0 9 10 20 30 60\n$EndElements\n", "unknown node 60"},
      {"off", kNodes, "$Elements\n2\n100 2 2 7 5 10 20 50\n200 4 2 0 9 10 20 30 40\n$EndElements\n",
       "boundary triangle 100 is not a face of any tet"},
      {"ids", kNodes, "$Elements\n2\n200 2 2 7 5 10 30 20\n200 4 2 0 9 10 20 30 40\n$EndElements\n",
       "element 200 appears twice"},
      {"truncated", kNodes, "$Elements\n3\n100 2 2 7 5 10 30 20\n200 4 2 0 9 10 20", "ends inside"},
      {"empty", kNodes, "$Elements\n1\n100 2 2 7 5 10 30 20\n$EndElements\n", "contains no tetrahedra"},
      {"flat", kNodes, "$Elements\n1\n200 4 2 0 9 10 20 20 40\n$EndElements\n", "repeats node"},
  };
  for (const auto& [label, nodes, elements, message] : cases) {
    INFO(label);
    const fs::path file = write_msh(label, nodes, elements, comm);
    CHECK_THROWS_AS(import_file(file, comm, {64}), CollectiveError);
    CHECK_THROWS_WITH(import_file(file, comm, {64}), Catch::Contains(file.string()) && Catch::Contains(message));
    comm.barrier();
    if (comm.rank() == 0) fs::remove(file);
  }
}
