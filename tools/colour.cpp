// remesh-colour: the face-connected regions of marked tets, with ids that do not depend on the
// rank count (the smallest GlobalCellIds in each region), written as the cell array Region.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-colour -i marked.pvtu -o coloured.pvtu --stats colour.json
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  return remesh::run_tool(
      argc, argv, {"remesh-colour", "Find the connected regions of marked tets"},
      [&](CLI::App& app) {
        files.declare(app, "marked mesh (.pvtu, with RemeshMark), one piece per rank", "coloured mesh to write (.pvtu)");
      },
      [&](remesh::ToolRun& run) {
        remesh::Mesh mesh = files.read(run);
        const auto report = remesh::check_input(files.input, [&] { return remesh::colour_stage(mesh, run.comm(), &run.clock()); });
        files.finish(run, mesh, report);
      });
}
