// remesh-merge: stitches remesh-fill's output into one consistent distributed mesh: global ids
// for the nodes and cells the fill created (above every id in use, ranges claimed by prefix
// sums in rank order, so the same for a given input and rank count), the ghost layer rebuilt,
// pieces checked against each other, and the whole mesh checked as remesh-check does before
// anything is written.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-merge -i filled.pvtu -o merged.pvtu --stats merge.json
#include <cstdio>

#include "check.hpp"
#include "merge.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  return remesh::run_tool(
      argc, argv, {"remesh-merge", "Number the filled holes' entities and rebuild the ghost layer"},
      [&](CLI::App& app) {
        files.declare(app, "filled mesh (.pvtu, remesh-fill's output), one piece per rank", "merged mesh to write (.pvtu)");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Unnumbered);
        run.phase("merge");
        remesh::MergeCounts counts;
        try {
          counts = remesh::merge_filled(mesh, comm);
        } catch (const remesh::CollectiveError& e) {
          throw remesh::CollectiveError(files.input + ": " + e.what());
        }
        run.phase("check");
        const auto report = remesh::check_mesh(mesh, comm);
        for (const auto& line : report.examples) run.say("problem: " + line);
        if (!report.valid())
          throw remesh::CollectiveError(files.input + ": the merged mesh is invalid: " +
                                        std::to_string(report.problems) + " problems; nothing written");
        files.write(run, mesh);
        remesh::Json stats;
        stats["new_nodes"] = counts.new_nodes;
        stats["new_cells"] = counts.new_cells;
        stats["check"] = report.to_json();
        run.write_stats(files.stats, stats);
        char line[256];
        std::snprintf(line, sizeof line, "%lld new nodes and %lld new cells numbered; %lld nodes, %lld tets, valid",
                      static_cast<long long>(counts.new_nodes), static_cast<long long>(counts.new_cells),
                      static_cast<long long>(report.nodes), static_cast<long long>(report.owned_tets));
        run.say(line);
      });
}
