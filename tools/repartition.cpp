// remesh-repartition: afterwards every region lies wholly on one rank (verified before
// writing) and the ranks are balanced in tets, nodes and remeshing work (libremesh/
// repartition.cpp says how, with PT-Scotch). A region larger than a fair share of the work
// goes to one rank and is reported; a mesh without regions is passed through. Each region is
// planned with a margin of --margin node layers around it, so that remesh-fill can enlarge it
// on the same rank (regions whose margins touch go to one rank together).
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-repartition -i coloured.pvtu -o local.pvtu --stats repartition.json
#include <cstdio>

#include "colour.hpp"
#include "migrate.hpp"
#include "repartition.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::RepartitionOptions options;
  int margin = 3;
  return remesh::run_tool(
      argc, argv, {"remesh-repartition", "Put every region on one rank, balanced"},
      [&](CLI::App& app) {
        files.declare(app, "coloured mesh (.pvtu, with Region), one piece per rank", "repartitioned mesh to write (.pvtu)");
        app.add_option("--tolerance", options.tolerance, "imbalance (max/mean) accepted without repair")
            ->capture_default_str()
            ->check(CLI::Range(1.0, 10.0));
        app.add_option("--margin", margin,
                       "node layers kept around each region on its rank, for remesh-fill's enlargements "
                       "(as many as the enlargements a region may need)")
            ->capture_default_str()
            ->check(CLI::Range(0, 20));
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::Mesh mesh = files.read(run);
        if (!mesh.tet_fields.find(remesh::kRegion))
          throw remesh::CollectiveError(files.input + ": no cell array Region (run remesh-colour first)");
        auto region = remesh::region_ids(mesh);
        std::int64_t marked = 0;
        for (std::size_t t = 0; t < mesh.num_tets(); ++t) marked += mesh.tet_ghost[t] == remesh::kOwned && region[t] >= 0;
        remesh::Json stats;
        if (comm.sum(marked) == 0) {
          files.write(run, mesh);
          stats["regions"] = 0;
          run.write_stats(files.stats, stats);
          run.say("no region: mesh passed through unchanged");
          return;
        }
        run.phase("plan");
        const auto planned = margin > 0 ? remesh::regions_with_margin(mesh, region, margin, comm) : region;
        const auto plan = remesh::plan_repartition(mesh, planned, comm, options);
        run.phase("migrate");
        remesh::migrate(mesh, plan.part, comm);
        region = remesh::region_ids(mesh);
        remesh::check_input(files.input, [&] { remesh::verify_regions_local(mesh, region, comm); });
        files.write(run, mesh);

        stats["method"] = plan.method;
        stats["tets_per_rank"] = plan.tets;
        stats["nodes_per_rank"] = plan.nodes;
        stats["work_per_rank"] = plan.work;
        stats["tet_imbalance"] = plan.tet_imbalance;
        stats["node_imbalance"] = plan.node_imbalance;
        stats["work_imbalance"] = plan.work_imbalance;
        stats["oversized_regions"] = plan.oversized;
        run.write_stats(files.stats, stats);
        for (auto id : plan.oversized)
          run.say("region " + std::to_string(id) + " is larger than a fair share of the work: one rank remeshes it");
        char line[256];
        std::snprintf(line, sizeof line,
                      "every region on one rank (%s plan); imbalance: tets %.3f, nodes %.3f, work %.3f", plan.method.c_str(),
                      plan.tet_imbalance, plan.node_imbalance, plan.work_imbalance);
        run.say(line);
      });
}
