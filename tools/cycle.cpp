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
#include <cstdio>
#include <filesystem>

#include "cycle.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  std::string spec_path, keep, algorithm = "hxt", filler = "gmsh";
  remesh::CycleOptions options;
  bool no_quality = false, no_invalid = false, no_size = false;
  double volume_change = 0;
  return remesh::run_tool(
      argc, argv, {"remesh-cycle", "One remeshing cycle in one run: mark, colour, repartition, fill, merge, balance"},
      [&](CLI::App& app) {
        files.declare(app, "moved distributed mesh (.pvtu), one piece per rank", "next mesh to write (.pvtu)");
        app.add_option("--keep", keep, "also write every stage's mesh as DIR/<stage>.pvtu");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        auto& mark = options.mark;
        app.add_option("--max-volume-change", volume_change, "mark tets whose volume changed by more than this fraction");
        app.add_flag("--no-quality", no_quality, "skip the quality criteria");
        app.add_flag("--no-invalid", no_invalid, "skip the non-positive volume criterion");
        app.add_flag("--no-size", no_size, "skip the size deviation criterion");
        app.add_option("--min-angle", mark.min_angle, "boundary triangle minimum angle, degrees")->capture_default_str();
        app.add_option("--max-sliver", mark.max_sliver, "sliver value lambda: marked past it, fills aim within it")
            ->capture_default_str();
        app.add_option("--max-skewness", mark.max_skewness, "skewness kappa: marked past it, fills aim within it")
            ->capture_default_str();
        app.add_option("--sigma", mark.sigma, "size relaxation factor")->capture_default_str();
        app.add_option("--grow", mark.grow_loops, "growing/smoothing loops")->capture_default_str();
        app.add_option("--margin", options.repartition.margin, "node layers kept around each region on its rank")
            ->capture_default_str();
        app.add_option("--tolerance", options.repartition.plan.tolerance, "imbalance accepted without repair")
            ->capture_default_str();
        app.add_option("--max-enlarge", options.fill.max_enlarge, "node layers a failing region may grow by")
            ->capture_default_str();
        app.add_option("--filler", filler, "hole filler: gmsh or cgal")
            ->capture_default_str()
            ->check(CLI::IsMember({"gmsh", "cgal"}));
        app.add_option("--algorithm", algorithm, "Gmsh 3D algorithm: hxt or delaunay")
            ->capture_default_str()
            ->check(CLI::IsMember({"hxt", "delaunay"}));
        app.add_option("--size-factor", options.fill.fill.size_factor, "fraction of the target size asked of Gmsh")
            ->capture_default_str();
        app.add_option("--threshold", options.balance.threshold, "imbalance above which the mesh is rebalanced")
            ->capture_default_str();
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        auto& mark = options.mark;
        mark.quality = !no_quality;
        mark.invalid = !no_invalid;
        mark.size = !no_size;
        if (volume_change != 0) mark.max_volume_change = volume_change;
        auto& fill = options.fill.fill;
        fill.filler = filler == "cgal" ? remesh::Filler::Cgal : remesh::Filler::Gmsh;
        fill.algorithm = algorithm == "hxt" ? remesh::FillAlgorithm::Hxt : remesh::FillAlgorithm::Delaunay;
        fill.max_sliver = mark.max_sliver;
        fill.max_skewness = mark.max_skewness;
        fill.sigma = mark.sigma;
        remesh::validate(options);

        auto spec = remesh::load_size_spec(spec_path, comm);
        const std::vector<std::string> stages{"mark", "colour", "repartition", "fill", "merge", "balance"};
        if (!keep.empty()) {
          comm.agree([&] {
            if (comm.rank() == 0) std::filesystem::create_directories(keep);
          }, keep + ": cannot create the folder: ");
          for (const auto& stage : stages)
            remesh::check_outputs(files.inputs(spec ? &*spec : nullptr), keep + "/" + stage + ".pvtu", "", comm);
        }
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        const remesh::HoleFiller hole_filler(fill);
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
          remesh::run_cycle(mesh, comm, options, spec ? &*spec : nullptr, hole_filler, &run.clock(), done);
        });
        files.write(run, mesh);
        remesh::Json stats;
        stats["stages"] = stage_stats;
        run.write_stats(files.stats, stats);
      });
}
