// remesh-merge: stitches remesh-fill's output into one consistent distributed mesh: global ids
// for the nodes and cells the fill created (above every id in use, ranges claimed by prefix
// sums in rank order, so the same for a given input and rank count), the ghost layer rebuilt,
// pieces checked against each other, and what the fill made, the tets around it and every
// interface between ranks checked as remesh-check checks a whole mesh, before anything is
// written.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-merge -i filled.pvtu -o merged.pvtu --stats merge.json
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  return remesh::run_tool(
      argc, argv, {"remesh-merge", "Number the filled holes' entities and rebuild the ghost layer"},
      [&](CLI::App& app) {
        files.declare(app, "filled mesh (.pvtu, remesh-fill's output), one piece per rank", "merged mesh to write (.pvtu)");
      },
      [&](remesh::ToolRun& run) {
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Unnumbered);
        const auto report =
            remesh::check_input(files.input, [&] { return remesh::merge_stage(mesh, run.comm(), &run.clock()); });
        files.finish(run, mesh, report);
      });
}
