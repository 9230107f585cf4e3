// remesh-split: a serial mesh (.vtu, Gmsh .msh 2.2/4.1, CGNS) or a .pvtu with any number of pieces
// -> one piece per rank, partitioned with PT-Scotch on the tet dual graph, with global ids and
// the ghost layer. Ids come from the input, never from the partition.
//
// Sample run (CI runs it, tests/CMakeLists.txt):
//   mpiexec.mpich -n 2 remesh-split -i data/store.msh -o store.pvtu --stats split.json
#include "check.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  std::string input, output, stats_path;
  bool orient = false, compress = false;
  return remesh::run_tool(
      argc, argv, {"remesh-split", "Partition a mesh into one piece per rank, with ghosts"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "mesh: .msh, .cgns, .vtu or .pvtu")->required();
        app.add_option("-o,--output", output, "distributed mesh to write (.pvtu)")->required();
        app.add_flag("--orient", orient, "flip tets numbered the wrong way round (negative volume)");
        app.add_option("--stats", stats_path, "write figures as JSON");
        app.add_flag("--compress", compress, "zlib-compress the pieces");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::check_outputs({input}, output, stats_path, comm);
        run.phase("read");
        remesh::Mesh mesh = remesh::read_any(input, comm);
        const std::int64_t flipped = orient ? comm.sum(remesh::orient_tets(mesh)) : 0;
        const std::int64_t inverted = remesh::count_inverted(mesh, comm);

        run.phase("spread");
        remesh::migrate(mesh, remesh::parts_along_curve(mesh, comm), comm);
        run.phase("partition");
        const auto part = remesh::partition_tets(mesh, comm);
        run.phase("migrate");
        remesh::migrate(mesh, part, comm);

        run.phase("write");
        run.record(mesh);
        remesh::write_pvtu(mesh, output, comm, {compress});

        const auto per_rank = comm.allgather(static_cast<std::int64_t>(mesh.num_owned_tets()));
        const auto ghosts = comm.sum(static_cast<std::int64_t>(mesh.num_tets() - mesh.num_owned_tets()));
        std::int64_t total = 0;
        for (auto n : per_rank) total += n;
        const double balance = remesh::imbalance(per_rank);
        remesh::Json stats;
        stats["tets"] = total;
        stats["ghost_tets"] = ghosts;
        stats["tets_per_piece"] = per_rank;
        stats["imbalance"] = balance;
        stats["inverted_tets"] = inverted;
        stats["flipped_tets"] = flipped;
        run.write_stats(stats_path, stats);
        char line[256];
        std::snprintf(line, sizeof line, "%lld tets on %d pieces, imbalance %.3f, %lld ghost tets, %lld inverted%s",
                      static_cast<long long>(total), comm.size(), balance, static_cast<long long>(ghosts),
                      static_cast<long long>(inverted),
                      orient ? (", " + std::to_string(flipped) + " flipped").c_str() : "");
        run.say(line + remesh::patch_list(mesh));
      });
}
