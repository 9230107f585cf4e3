// remesh-balance: measure the imbalance (max/mean over ranks) of owned tets and of owned
// nodes; above the threshold, or when the input has another piece count than there are ranks,
// repartition with PT-Scotch and migrate; otherwise pass the mesh through unchanged.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-balance -i merged.pvtu -o next.pvtu --threshold 1.10
#include <cstdio>

#include "balance.hpp"
#include "io.hpp"
#include "migrate.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  double threshold = 1.10;
  return remesh::run_tool(
      argc, argv, {"remesh-balance", "Rebalance a distributed mesh when its imbalance is too large"},
      [&](CLI::App& app) {
        files.declare(app, "distributed mesh (.pvtu), any number of pieces", "balanced mesh to write (.pvtu)");
        app.add_option("--threshold", threshold, "imbalance (max/mean) above which the mesh is repartitioned")
            ->capture_default_str()
            ->check(CLI::Range(1.0, 100.0));
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        std::string error;
        std::size_t pieces = 0;
        try {
          pieces = remesh::pvtu_pieces(files.input).size();
        } catch (const remesh::Error& e) {
          error = e.what();
        }
        comm.raise_if_any(error);
        const bool same_count = pieces == static_cast<std::size_t>(comm.size());
        remesh::Mesh mesh = files.read(run, same_count ? remesh::PieceCount::OnePerRank : remesh::PieceCount::Any);
        if (!same_count) remesh::rebuild_ghosts(mesh, comm);
        const remesh::MeshBalance before = remesh::measure_balance(mesh, comm);
        const bool repartition = !same_count || before.worst() > threshold;
        remesh::MeshBalance after = before;
        if (repartition) {
          run.phase("rebalance");
          remesh::rebalance(mesh, comm);
          after = remesh::measure_balance(mesh, comm);
        }
        files.write(run, mesh);

        remesh::Json stats;
        stats["repartitioned"] = repartition;
        stats["input_pieces"] = static_cast<std::int64_t>(pieces);
        stats["tets_per_rank_before"] = before.tets;
        stats["nodes_per_rank_before"] = before.nodes;
        stats["tets_per_rank_after"] = after.tets;
        stats["nodes_per_rank_after"] = after.nodes;
        stats["tet_imbalance_before"] = before.tet_imbalance;
        stats["node_imbalance_before"] = before.node_imbalance;
        stats["tet_imbalance_after"] = after.tet_imbalance;
        stats["node_imbalance_after"] = after.node_imbalance;
        run.write_stats(files.stats, stats);
        char line[256];
        std::snprintf(line, sizeof line, "imbalance tets %.3f -> %.3f, nodes %.3f -> %.3f (%s)", before.tet_imbalance,
                      after.tet_imbalance, before.node_imbalance, after.node_imbalance,
                      repartition ? "repartitioned" : "below the threshold: passed through");
        run.say(line);
      });
}
