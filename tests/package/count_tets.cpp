// Reads a mesh through the installed library and prints its tets over all ranks.
#include <cstdio>

#include "comm.hpp"
#include "vtu_read.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: count-tets MESH\n");
    return 2;
  }
  remesh::MpiSession session(argc, argv);
  const remesh::Comm comm;
  const auto mesh = remesh::read_any(argv[1], comm);
  const auto tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  if (comm.rank() == 0) std::printf("%lld\n", static_cast<long long>(tets));
  return 0;
}
