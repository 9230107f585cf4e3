// remesh-bench-mark: the speed of each marking criterion alone, per rank, and of the
// intersection check after a prescribed store motion. Driven by bench/mark.
//   mpiexec.mpich -n 2 build/bench/remesh-bench-mark -i mesh.pvtu [--stats FILE.json]
#include <cstdio>

#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "mark.hpp"
#include "move.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  std::string input, stats;
  return remesh::run_tool(
      argc, argv, {"remesh-bench-mark", "Time each marking criterion"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "distributed mesh (.pvtu)")->required();
        app.add_option("--stats", stats, "write the figures as JSON");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        run.phase("read");
        const remesh::Mesh original = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        run.clock().stop();
        const auto owned = static_cast<double>(original.num_owned_tets());
        remesh::Json figures;
        std::vector<remesh::Json> criteria;
        auto timed = [&](const std::string& name, auto&& work) {
          remesh::Mesh mesh = original;
          comm.barrier();
          const double start = MPI_Wtime();
          const std::int64_t marked = work(mesh);
          const double seconds = comm.max(MPI_Wtime() - start);
          const double rate = comm.min(owned / seconds);
          char line[256];
          std::snprintf(line, sizeof line, "%-13s %8.3f s  %10.0f tets/s per rank (slowest rank)  %lld marked",
                        name.c_str(), seconds, rate, static_cast<long long>(marked));
          run.say(line);
          remesh::Json one;
          one["criterion"] = name;
          one["seconds"] = seconds;
          one["tets_per_second_per_rank"] = rate;
          one["marked"] = marked;
          criteria.push_back(one);
        };
        auto only = [&](auto set) {
          return [set, &comm](remesh::Mesh& mesh) {
            remesh::MarkOptions o;
            o.quality = o.invalid = o.size = false;
            o.grow_loops = 0;
            set(o);
            return remesh::mark(mesh, comm, o, nullptr).marked;
          };
        };
        timed("quality", only([](remesh::MarkOptions& o) { o.quality = true; }));
        timed("invalid", only([](remesh::MarkOptions& o) { o.invalid = true; }));
        timed("size", only([](remesh::MarkOptions& o) { o.size = true; }));
        timed("grow (2)", only([](remesh::MarkOptions& o) { o.quality = true, o.grow_loops = 2; }));
        // The store (patch 3) down 0.12 and pitched 6 degrees: the tangle the tests use.
        remesh::Mesh moved = original;
        remesh::move_patch(moved, remesh::RigidMotion{3, {0, 0, -0.12}, 6.0, {0, 1, 0}, {1.5, 0, 0}, 0.0, {}}, comm);
        comm.barrier();
        const double start = MPI_Wtime();
        remesh::MarkCounts counts;
        const auto hit = remesh::intersecting_tets(moved, comm, &counts);
        const double seconds = comm.max(MPI_Wtime() - start);
        std::int64_t found = 0;
        for (std::size_t t = 0; t < moved.num_tets(); ++t) found += hit[t] && moved.tet_ghost[t] == remesh::kOwned;
        char line[256];
        std::snprintf(line, sizeof line, "intersection  %8.3f s  %lld tets overlap, %lld exact tests, %lld pairs, %lld rounds",
                      seconds, static_cast<long long>(comm.sum(found)), static_cast<long long>(counts.intersection_tests),
                      static_cast<long long>(counts.intersecting_pairs), static_cast<long long>(counts.rounds));
        run.say(line);
        figures["criteria"] = criteria;
        figures["walk"]["seconds"] = seconds;
        figures["walk"]["tets_overlapping"] = comm.sum(found);
        figures["walk"]["exact_tests"] = counts.intersection_tests;
        figures["walk"]["pairs"] = counts.intersecting_pairs;
        figures["walk"]["rounds"] = counts.rounds;
        run.write_stats(stats, figures);
      });
}
