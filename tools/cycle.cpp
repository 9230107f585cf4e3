// remesh-cycle: one whole remeshing cycle in one MPI run, the production path of a batch job's
// time step: mark -> colour -> repartition -> fill -> merge -> balance on the mesh in memory
// (straight to balance when nothing is marked), the same library calls as the separate tools.
// The intersection check runs when the input has Displacement. One line per stage as its tool
// prints it, the stats of every stage in one JSON (`stages`, then timings and memory). With
// --keep DIR, each stage's mesh is also written as DIR/<stage>.pvtu, the same content as its
// tool writes from the same input (RemeshHistory aside); without it only OUT is written.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-cycle -i moved.pvtu -o next.pvtu --size-spec spec.json --stats cycle.json
//   mpiexec.mpich -n 2 remesh-cycle -i store.pvtu -o next.pvtu --size-spec finer.json --remesh-walls --geometry store.geo
#include <cstdio>
#include <filesystem>

#include "cycle.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  std::string spec_path, keep;
  remesh::CycleOptions options;
  remesh::MarkFlags mark_flags;
  remesh::FillFlags fill_flags;
  return remesh::run_tool(
      argc, argv, {"remesh-cycle", "One remeshing cycle in one run: mark, colour, repartition, fill, merge, balance"},
      [&](CLI::App& app) {
        files.declare(app, "moved distributed mesh (.pvtu), one piece per rank", "next mesh to write (.pvtu)");
        app.add_option("--keep", keep, "also write every stage's mesh as DIR/<stage>.pvtu");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        mark_flags.declare(app, options.mark);
        app.get_option("--max-sliver")->description(
            remesh::in_range("sliver value lambda: marked past it, fills aim within it", remesh::ranges::max_sliver));
        app.get_option("--max-skewness")->description(
            remesh::in_range("skewness kappa: marked past it, fills aim within it", remesh::ranges::max_skewness));
        remesh::declare_repartition_flags(app, options.repartition);
        fill_flags.declare(app, options.fill);
        remesh::declare_balance_flags(app, options.balance);
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        const auto& mark = options.mark;
        mark_flags.apply(options.mark);
        fill_flags.apply(options.fill);
        auto& fill = options.fill.fill;
        fill.max_sliver = mark.max_sliver;
        fill.max_skewness = mark.max_skewness;
        fill.sigma = mark.sigma;
        remesh::validate(options);

        auto spec = remesh::load_size_spec(spec_path, comm);
        const auto stages = remesh::cycle_stage_names();
        if (!keep.empty()) {
          comm.agree([&] {
            if (comm.rank() == 0) std::filesystem::create_directories(keep);
          }, keep + ": cannot create the folder: ");
          for (const auto& stage : stages)
            remesh::check_outputs(files.inputs(spec ? &*spec : nullptr), keep + "/" + stage + ".pvtu", "", comm);
        }
        remesh::Halos halos;
        remesh::Mesh mesh =
            files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr, &halos);
        const auto geometry = remesh::load_geometry(fill_flags.geometry, comm);
        remesh::HoleFiller hole_filler(fill);
        remesh::Json stage_stats;
        const auto done = [&](const remesh::CycleStage& stage, remesh::Mesh& now) {
          for (const auto& note : stage.report.notes) run.say(note);
          if (comm.rank() == 0) std::printf("remesh-%s: %s\n", stage.name.c_str(), stage.report.summary.c_str());
          std::fflush(stdout);
          auto stats = stage.report.stats;
          stats["seconds"] = stage.seconds;
          stage_stats[stage.name] = stats;
          if (keep.empty()) return;
          run.record(now);
          remesh::write_pvtu(now, keep + "/" + stage.name + ".pvtu", comm, {files.compress});
          now.history.pop_back();
        };
        remesh::check_input(files.input, [&] {
          if (spec) spec->attach(mesh, comm);
          remesh::run_cycle(mesh, comm, options, spec ? &*spec : nullptr, hole_filler, &run.clock(), done,
                            geometry.get(), std::move(halos));
        });
        files.write(run, mesh);
        remesh::Json stats;
        stats["stages"] = stage_stats;
        run.write_stats(files.stats, stats);
      });
}
