// remesh-export: a distributed mesh (.pvtu, any number of pieces) -> one CGNS file for a flow
// solver or another tool (cgns.hpp: one zone, a TRI_3 section, BC_t and family per patch, named
// as the patch). Rank 0 writes; the others send it their part in bounded chunks.
//
// Sample run (CI runs it, tests/CMakeLists.txt):
//   mpiexec.mpich -n 2 remesh-export -i store.pvtu -o store.cgns
#include "cgns.hpp"
#include "tool.hpp"
#include "vtu_read.hpp"

int main(int argc, char** argv) {
  std::string input, output, stats_path;
  return remesh::run_tool(
      argc, argv, {"remesh-export", "Write a distributed mesh as one CGNS file"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "distributed mesh (.pvtu)")->required();
        app.add_option("-o,--output", output, "CGNS file to write (.cgns)")->required();
        app.add_option("--stats", stats_path, "write figures as JSON");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::check_outputs({input}, output, stats_path, comm, remesh::MeshOutput::Cgns);
        run.phase("read");
        const remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::Any);
        run.phase("write");
        remesh::write_cgns(mesh, output, comm);
        const auto tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
        const auto triangles = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tris()));
        remesh::Json stats;
        stats["tets"] = tets;
        stats["boundary_triangles"] = triangles;
        stats["patches"] = mesh.patch_names;
        run.write_stats(stats_path, stats);
        run.say(std::to_string(tets) + " tets, " + std::to_string(triangles) + " boundary triangles" +
                remesh::patch_list(mesh) + " written to " + output);
      });
}
