// remesh-balance: measure the imbalance (max/mean over ranks) of owned tets and of owned
// nodes; above the threshold, or when the input has another piece count than there are ranks,
// repartition with PT-Scotch and migrate; otherwise pass the mesh through unchanged.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-balance -i merged.pvtu -o next.pvtu --threshold 1.10
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::BalanceOptions options;
  return remesh::run_tool(
      argc, argv, {"remesh-balance", "Rebalance a distributed mesh when its imbalance is too large"},
      [&](CLI::App& app) {
        files.declare(app, "distributed mesh (.pvtu), any number of pieces", "balanced mesh to write (.pvtu)");
        remesh::declare_balance_flags(app, options);
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::validate(options);
        const std::size_t pieces = comm.agree([&] { return remesh::pvtu_pieces(files.input).size(); });
        // Another piece count than ranks: read round-robin, and always repartition.
        options.force = pieces != static_cast<std::size_t>(comm.size());
        remesh::Mesh mesh = files.read(run, options.force ? remesh::PieceCount::Any : remesh::PieceCount::OnePerRank);
        if (options.force) remesh::rebuild_ghosts(mesh, comm);
        auto report = remesh::check_input(files.input, [&] { return remesh::balance_stage(mesh, comm, options, &run.clock()); });
        report.stats["input_pieces"] = static_cast<std::int64_t>(pieces);
        files.finish(run, mesh, report);
      });
}
