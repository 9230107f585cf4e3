// remesh-mark: find every tet that must be remeshed (paper section 3) and write the
// RemeshMark bits (1 quality, 2 invalid, 4 size deviation, 8 motion, 16 grown) on the tets and
// MeshSize on the nodes.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-mark -i store.pvtu -o marked.pvtu --size-spec spec.json --stats mark.json
#include <cstdio>
#include <optional>

#include "mark.hpp"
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
        app.add_option("--max-volume-change", volume_change, "mark tets whose volume changed by more than this fraction")
            ->check(CLI::PositiveNumber);
        app.add_flag("--no-quality", no_quality, "skip the quality criteria");
        app.add_flag("--no-invalid", no_invalid, "skip the non-positive volume criterion");
        app.add_flag("--no-size", no_size, "skip the size deviation criterion");
        app.add_option("--min-angle", options.min_angle, "boundary triangle minimum angle, degrees")->capture_default_str();
        app.add_option("--max-sliver", options.max_sliver, "sliver value lambda threshold")->capture_default_str();
        app.add_option("--max-skewness", options.max_skewness, "skewness kappa threshold")->capture_default_str();
        app.add_option("--sigma", options.sigma, "size relaxation factor")->capture_default_str()->check(CLI::Range(1.0, 100.0));
        app.add_option("--grow", options.grow_loops, "growing/smoothing loops")->capture_default_str()->check(CLI::Range(0, 3));
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        options.quality = !no_quality;
        options.invalid = !no_invalid;
        options.size = !no_size;
        if (volume_change > 0) options.max_volume_change = volume_change;

        auto spec = remesh::load_size_spec(spec_path, comm);
        std::string error;
        remesh::Mesh mesh =
            files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        if (spec) spec->attach(mesh, comm);
        if ((options.motion || options.max_volume_change) && !mesh.node_fields.find(remesh::kDisplacement))
          error = files.input + ": --motion and --max-volume-change need the point array Displacement (motion "
                                "since the last valid mesh)";
        comm.raise_if_any(error);

        const auto counts = remesh::mark(mesh, comm, options, spec ? &*spec : nullptr, &run.clock());
        // MeshSize travels with the mesh whatever criteria ran.
        if (!options.size) remesh::assign_mesh_size(mesh, comm, spec ? &*spec : nullptr);
        files.write(run, mesh);

        const std::int64_t tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
        remesh::Json stats;
        stats["tets"] = tets;
        stats["marked"] = counts.marked;
        stats["quality"] = counts.quality;
        stats["invalid"] = counts.invalid;
        stats["size"] = counts.size;
        stats["motion"] = counts.motion;
        stats["grown"] = counts.grown;
        stats["intersection_tests"] = counts.intersection_tests;
        stats["intersecting_pairs"] = counts.intersecting_pairs;
        stats["intersection_rounds"] = counts.rounds;
        run.write_stats(files.stats, stats);
        char line[320];
        std::snprintf(line, sizeof line,
                      "marked %lld of %lld tets: quality %lld, invalid %lld, size %lld, motion %lld, grown %lld "
                      "(%lld intersecting pairs, %lld rounds)",
                      static_cast<long long>(counts.marked), static_cast<long long>(tets),
                      static_cast<long long>(counts.quality), static_cast<long long>(counts.invalid),
                      static_cast<long long>(counts.size), static_cast<long long>(counts.motion),
                      static_cast<long long>(counts.grown), static_cast<long long>(counts.intersecting_pairs),
                      static_cast<long long>(counts.rounds));
        run.say(line);
      });
}
