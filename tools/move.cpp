// remesh-move: a prescribed motion standing in for the flow solver's. Moves one boundary
// patch rigidly (rotation about a point, then translation) and the volume nodes within the
// decay distance with a weight falling smoothly from 1 to 0 (libremesh/move.hpp); nodes of
// other walls stay, those of --slide planes follow within them. Writes Displacement. Large
// motions tangle the mesh on purpose: that is what the cycle repairs.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-move -i store.pvtu -o moved.pvtu --patch 3 --translate 0 0 -0.12
//     --rotate 6 0 1 0 --about 1.5 0 0   (one line)
#include <cstdio>

#include "check.hpp"
#include "move.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::RigidMotion motion;
  std::vector<double> translate, rotate, about;
  return remesh::run_tool(
      argc, argv, {"remesh-move", "Move a boundary patch and the volume near it"},
      [&](CLI::App& app) {
        files.declare(app, "distributed mesh (.pvtu), one piece per rank", "moved mesh to write (.pvtu)");
        app.add_option("--patch", motion.patch, "boundary patch id to move")->required();
        app.add_option("--translate", translate, "DX DY DZ")->expected(3);
        app.add_option("--rotate", rotate, "DEG AX AY AZ: degrees about the axis (AX, AY, AZ)")->expected(4);
        app.add_option("--about", about, "X Y Z: the point the rotation turns about")->expected(3);
        app.add_option("--decay", motion.decay, "distance over which the volume's motion fades to 0")
            ->capture_default_str()
            ->check(CLI::NonNegativeNumber);
        app.add_option("--slide", motion.slide,
                       "PATCH...: planar patches (symmetry planes) whose nodes follow the motion within their plane; "
                       "nodes of other walls never move");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        if (!translate.empty()) motion.translate = {translate[0], translate[1], translate[2]};
        if (!rotate.empty()) {
          motion.degrees = rotate[0];
          motion.axis = {rotate[1], rotate[2], rotate[3]};
          if (rotate[1] == 0 && rotate[2] == 0 && rotate[3] == 0)
            throw remesh::CollectiveError("--rotate: the axis must not be zero");
        }
        if (!about.empty()) motion.about = {about[0], about[1], about[2]};
        remesh::Mesh mesh = files.read(run);
        std::int64_t on_patch = 0;
        for (std::size_t s = 0; s < mesh.num_tris(); ++s) on_patch += mesh.tri_patch[s] == motion.patch;
        if (comm.sum(on_patch) == 0)
          throw remesh::CollectiveError(files.input + ": no boundary triangle has patch " + std::to_string(motion.patch));
        run.phase("move");
        const auto result = remesh::move_patch(mesh, motion, comm);
        const std::int64_t inverted = remesh::count_inverted(mesh, comm);
        files.write(run, mesh);
        remesh::Json stats;
        stats["patch_nodes"] = result.patch_nodes;
        stats["moved_nodes"] = result.moved_nodes;
        stats["held_nodes"] = result.held_nodes;
        stats["slid_nodes"] = result.slid_nodes;
        stats["max_displacement"] = result.max_displacement;
        stats["inverted_tets"] = inverted;
        run.write_stats(files.stats, stats);
        char line[320];
        std::snprintf(line, sizeof line,
                      "moved %lld nodes (%lld on patch %d, %lld slid in their plane), %lld held on other walls, "
                      "max displacement %.4g, %lld inverted tets",
                      static_cast<long long>(result.moved_nodes), static_cast<long long>(result.patch_nodes),
                      motion.patch, static_cast<long long>(result.slid_nodes), static_cast<long long>(result.held_nodes),
                      result.max_displacement, static_cast<long long>(inverted));
        run.say(line);
      });
}
