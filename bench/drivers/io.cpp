// remesh-bench-io: read a distributed mesh and write it back, timing both and measuring each
// rank's memory. Driven by bench/io; not a stage of the cycle.
//   mpiexec.mpich -n 2 build/bench/remesh-bench-io -i mesh.pvtu -o copy.pvtu [--stats FILE.json]
#include <algorithm>
#include <cstdio>

#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  std::string input, output, stats;
  return remesh::run_tool(
      argc, argv, {"remesh-bench-io", "Time reading and writing a distributed mesh"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "distributed mesh (.pvtu)")->required();
        app.add_option("-o,--output", output, "copy to write (.pvtu)")->required();
        app.add_option("--stats", stats, "write the figures as JSON");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        const std::int64_t baseline = remesh::current_rss_bytes();
        run.phase("read");
        remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        const std::int64_t after_read = remesh::current_rss_bytes();
        run.phase("write");
        remesh::write_pvtu(mesh, output, comm);
        run.clock().stop();
        const auto tets = comm.allgather(static_cast<std::int64_t>(mesh.num_tets()));
        const auto held = comm.allgather(after_read - baseline);
        const auto peak = comm.allgather(remesh::peak_rss_bytes() - baseline);
        const auto base = comm.allgather(baseline);
        for (int r = 0; r < comm.size(); ++r) {
          char line[256];
          std::snprintf(line, sizeof line,
                        "rank %d: %lld local tets; mesh held %.1f MB (%.0f B/tet); peak above start %.1f MB "
                        "(%.0f B/tet); start %.1f MB",
                        r, static_cast<long long>(tets[r]), held[r] / 1048576.0,
                        double(held[r]) / double(std::max<std::int64_t>(tets[r], 1)), peak[r] / 1048576.0,
                        double(peak[r]) / double(std::max<std::int64_t>(tets[r], 1)), base[r] / 1048576.0);
          run.say(line);
        }
        remesh::Json figures;
        figures["local_tets"] = tets;
        figures["held_bytes"] = held;
        figures["peak_bytes_above_start"] = peak;
        figures["start_bytes"] = base;
        run.write_stats(stats, figures);
      });
}
