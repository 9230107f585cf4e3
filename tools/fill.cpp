// remesh-fill: the remesh stage. Every rank cuts its regions out and fills the holes with the
// Gmsh library (HXT, then Delaunay, then CGAL where neither fills it; or CGAL first with
// --filler cgal, Gmsh taking over where CGAL cannot keep the boundary or fill well), keeping
// each hole's boundary exactly; a hole that fails (defective
// boundary, filler error, failed verification) or whose fill has a tet past the quality
// limits grows and is tried again, up to --max-enlarge times. Validity is the only hard gate:
// then the best valid attempt is kept if it is no worse than the tets it replaces. No
// communication while filling: repartition put each region with a margin of --margin layers
// on one rank. A region that still fails stops the run with its id, size and place, and
// nothing is written. With --remesh-walls, the walls of regions whose wall triangles
// remesh-mark marked (run it with --remesh-walls too) are remeshed first, at the target size,
// feature curves and the edges shared with what stays kept (libremesh/walls.hpp).
//
// The output is the one intermediate mesh of the cycle: new nodes and tets carry global id -1
// and the ghost layer is gone; remesh-merge numbers them and rebuilds the ghosts.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-fill -i local.pvtu -o filled.pvtu --max-enlarge 3 --stats fill.json
//   mpiexec.mpich -n 2 remesh-fill -i local.pvtu -o filled.pvtu --filler cgal --stats fill.json
//   mpiexec.mpich -n 2 remesh-fill -i local.pvtu -o filled.pvtu --remesh-walls --geometry store.geo
#include "stages.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::RemeshOptions options;
  remesh::FillFlags flags;
  std::string spec_path;
  return remesh::run_tool(
      argc, argv, {"remesh-fill", "Cut every region out and fill the hole, boundary kept exactly"},
      [&](CLI::App& app) {
        files.declare(app, "repartitioned mesh (.pvtu, with Region), one piece per rank",
                      "filled mesh to write (.pvtu; input of remesh-merge)");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        flags.declare(app, options);
        app.add_option("--max-sliver", options.fill.max_sliver, remesh::in_range("sliver value lambda a fill aims to stay within", remesh::ranges::max_sliver))
            ->capture_default_str();
        app.add_option("--max-skewness", options.fill.max_skewness, remesh::in_range("skewness kappa a fill aims to stay within", remesh::ranges::max_skewness))
            ->capture_default_str();
        app.add_option("--sigma", options.fill.sigma,
                       remesh::in_range("size relaxation factor of remesh-mark: finer spots stay within it, "
                                        "conformity is judged by it",
                                        remesh::ranges::sigma))
            ->capture_default_str();
      },
      [&](remesh::ToolRun& run) {
        flags.apply(options);
        remesh::validate(options);
        auto spec = remesh::load_size_spec(spec_path, run.comm());
        remesh::Mesh mesh = files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        const auto geometry = remesh::load_geometry(flags.geometry, run.comm());
        remesh::HoleFiller hole_filler(options.fill);
        const auto report = remesh::check_input(files.input, [&] {
          if (spec) spec->attach(mesh, run.comm());
          return remesh::fill_stage(mesh, run.comm(), options, spec ? &*spec : nullptr, hole_filler, &run.clock(),
                                    false, nullptr, geometry.get());
        });
        files.finish(run, mesh, report);
      });
}
