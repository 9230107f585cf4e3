// remesh-mark: find every tet that must be remeshed (paper section 3) and write the
// RemeshMark bits (1 quality, 2 invalid, 4 size deviation, 8 motion, 16 grown) on the tets and
// MeshSize on the nodes.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-mark -i store.pvtu -o marked.pvtu --size-spec spec.json --stats mark.json
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  std::string spec_path;
  remesh::MarkOptions options;
  bool no_quality = false, no_invalid = false, no_size = false;
  double volume_change = 0;
  return remesh::run_tool(
      argc, argv, {"remesh-mark", "Mark the tets to remesh: quality, validity, size, motion"},
      [&](CLI::App& app) {
        files.declare(app, "distributed mesh (.pvtu), one piece per rank", "marked mesh to write (.pvtu)");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        app.add_flag("--motion", options.motion, "check for tets intersecting after the motion (needs Displacement)");
        app.add_option("--max-volume-change", volume_change, "mark tets whose volume changed by more than this fraction");
        app.add_flag("--no-quality", no_quality, "skip the quality criteria");
        app.add_flag("--no-invalid", no_invalid, "skip the non-positive volume criterion");
        app.add_flag("--no-size", no_size, "skip the size deviation criterion");
        app.add_option("--min-angle", options.min_angle, "boundary triangle minimum angle, degrees")->capture_default_str();
        app.add_option("--max-sliver", options.max_sliver, "sliver value lambda threshold")->capture_default_str();
        app.add_option("--max-skewness", options.max_skewness, "skewness kappa threshold")->capture_default_str();
        app.add_option("--sigma", options.sigma, "size relaxation factor")->capture_default_str();
        app.add_option("--grow", options.grow_loops, "growing/smoothing loops")->capture_default_str();
      },
      [&](remesh::ToolRun& run) {
        options.quality = !no_quality;
        options.invalid = !no_invalid;
        options.size = !no_size;
        if (volume_change != 0) options.max_volume_change = volume_change;
        remesh::validate(options);
        auto spec = remesh::load_size_spec(spec_path, run.comm());
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        const auto report = remesh::check_input(files.input, [&] {
          if (spec) spec->attach(mesh, run.comm());
          return remesh::mark_stage(mesh, run.comm(), options, spec ? &*spec : nullptr, &run.clock());
        });
        files.finish(run, mesh, report);
      });
}
