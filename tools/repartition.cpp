// remesh-repartition: afterwards every region lies wholly on one rank (verified before
// writing) and the ranks are balanced in tets, nodes and remeshing work (libremesh/
// repartition.cpp says how, with PT-Scotch). A region larger than a fair share of the work
// goes to one rank and is reported; a mesh without regions is passed through. Each region is
// planned with a margin of --margin node layers around it, so that remesh-fill can enlarge it
// on the same rank (regions whose margins touch go to one rank together, unless --own-margins).
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-repartition -i coloured.pvtu -o local.pvtu --stats repartition.json
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::RepartitionStageOptions options;
  return remesh::run_tool(
      argc, argv, {"remesh-repartition", "Put every region on one rank, balanced"},
      [&](CLI::App& app) {
        files.declare(app, "coloured mesh (.pvtu, with Region), one piece per rank", "repartitioned mesh to write (.pvtu)");
        remesh::declare_repartition_flags(app, options);
        app.add_flag("--own-margins", options.own_margins,
                     "each region keeps a margin of its own, nearest region first, instead of regions whose margins "
                     "touch going to one rank together (the last pass over the cuts, whose tets are valid as they are)");
      },
      [&](remesh::ToolRun& run) {
        remesh::validate(options);
        remesh::Mesh mesh = files.read(run);
        const auto report =
            remesh::check_input(files.input, [&] { return remesh::repartition_stage(mesh, run.comm(), options, &run.clock()); });
        files.finish(run, mesh, report);
      });
}
