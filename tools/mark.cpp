// remesh-mark: find every tet that must be remeshed (paper section 3) and write the
// RemeshMark bits (1 quality, 2 invalid, 4 size deviation, 8 motion, 16 grown) on the tets and
// MeshSize on the nodes; with --remesh-walls, wall triangles off the target size are marked too
// (RemeshMark on the triangle and on its tet), for remesh-fill --remesh-walls. With
// --near-cuts only the tets around the cuts of regions remesh-repartition split (64, and 16
// around them), for the second pass over them (pipelines/remesh-cycle.sh).
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-mark -i store.pvtu -o marked.pvtu --size-spec spec.json --stats mark.json
//   mpiexec.mpich -n 2 remesh-mark -i store.pvtu -o marked.pvtu --size-spec finer.json --remesh-walls
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  std::string spec_path;
  remesh::MarkOptions options;
  remesh::MarkFlags flags;
  bool near_cuts = false;
  return remesh::run_tool(
      argc, argv, {"remesh-mark", "Mark the tets to remesh: quality, validity, size, motion"},
      [&](CLI::App& app) {
        files.declare(app, "distributed mesh (.pvtu), one piece per rank", "marked mesh to write (.pvtu)");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        app.add_flag("--motion", options.motion, "check for tets intersecting after the motion (needs Displacement)");
        app.add_flag("--remesh-walls", options.walls,
                     "judge wall triangles by size too, for a remesh-fill --remesh-walls (which remeshes them)");
        app.add_flag("--near-cuts", near_cuts,
                     "mark only the tets around the cuts of the regions remesh-repartition split (RegionCut), "
                     "for the second pass over them after remesh-merge");
        flags.declare(app, options);
      },
      [&](remesh::ToolRun& run) {
        flags.apply(options);
        remesh::validate(options);
        auto spec = remesh::load_size_spec(spec_path, run.comm());
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        const auto report = remesh::check_input(files.input, [&] {
          if (near_cuts) return remesh::near_cuts_stage(mesh, run.comm(), &run.clock());
          if (spec) spec->attach(mesh, run.comm());
          return remesh::mark_stage(mesh, run.comm(), options, spec ? &*spec : nullptr, &run.clock());
        });
        files.finish(run, mesh, report);
      });
}
