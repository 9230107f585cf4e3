// remesh-bench-repartition: imbalance of tets, nodes and work, and planning time, for 2 to 64
// parts (PT-Scotch partitions into more parts than there are ranks), with synthetic regions:
// many small ones (one tet in 1000, scattered by a hash of its id, and the tets sharing a node with it) and one large one
// (every tet with its centroid in a box around the store). Driven by bench/repartition.
//   mpiexec.mpich -n 2 build/bench/remesh-bench-repartition -i store.pvtu [--stats FILE.json]
#include <cstdio>

#include "adjacency.hpp"
#include "colour.hpp"
#include "halo.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "repartition.hpp"
#include "tool.hpp"

namespace {

// splitmix64: seeds spread through the mesh, not along Gmsh's numbering.
std::uint64_t scattered(remesh::GlobalId id) {
  std::uint64_t x = static_cast<std::uint64_t>(id) + 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::vector<bool> many_small(const remesh::Mesh& mesh, const remesh::Comm& comm) {
  std::vector<bool> node_hit(mesh.num_nodes(), false);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (scattered(mesh.tet_gid[t]) % 1000 == 0)
      for (auto n : mesh.tet(t)) node_hit[n] = true;
  std::vector<std::uint8_t> marked(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (auto n : mesh.tet(t)) marked[t] = marked[t] || node_hit[n];
  remesh::build_tet_halo(mesh, comm, remesh::build_node_halo(mesh, comm)).sync(comm, marked);
  return {marked.begin(), marked.end()};
}

std::vector<bool> one_large(const remesh::Mesh& mesh) {
  std::vector<bool> marked(mesh.num_tets(), false);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    double c[3] = {0, 0, 0};
    for (auto n : mesh.tet(t))
      for (int k = 0; k < 3; ++k) c[k] += mesh.coords[3 * n + k] / 4;
    marked[t] = c[0] > -0.3 && c[0] < 3.3 && c[1] > -0.6 && c[1] < 0.6 && c[2] > -0.6 && c[2] < 0.3;
  }
  return marked;
}

}  // namespace

int main(int argc, char** argv) {
  std::string input, stats;
  return remesh::run_tool(
      argc, argv, {"remesh-bench-repartition", "Repartition balance for 2-64 parts"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "distributed mesh (.pvtu)")->required();
        app.add_option("--stats", stats, "write the figures as JSON");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        const remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        std::vector<remesh::Json> plans;
        for (const std::string scenario : {"many small regions", "one large region"}) {
          const auto marked = scenario == "one large region" ? one_large(mesh) : many_small(mesh, comm);
          const auto colouring = remesh::colour_regions(mesh, marked, comm);
          const auto regions = remesh::summarise_regions(mesh, colouring.region, comm);
          std::int64_t work = 0;
          for (const auto& r : regions) work += r.tets;
          run.say("--- " + scenario + ": " + std::to_string(regions.size()) + " regions, " + std::to_string(work) +
                  " tets in them");
          run.say(" parts  method     tets    nodes   work    seconds  (other plan's worst)");
          for (int parts : {2, 4, 8, 16, 32, 64}) {
            remesh::RepartitionOptions options;
            options.parts = parts;
            comm.barrier();
            const double start = MPI_Wtime();
            const auto plan = remesh::plan_repartition(mesh, colouring.region, comm, options);
            const double seconds = comm.max(MPI_Wtime() - start);
            char line[160];
            std::snprintf(line, sizeof line, "%6d  %-9s %6.3f  %6.3f  %6.3f  %8.3f  (%.3f)", parts, plan.method.c_str(),
                          plan.tet_imbalance, plan.node_imbalance, plan.work_imbalance, seconds, plan.other_worst);
            run.say(line);
            remesh::Json one;
            one["scenario"] = scenario;
            one["regions"] = regions.size();
            one["region_tets"] = work;
            one["parts"] = parts;
            one["method"] = plan.method;
            one["tet_imbalance"] = plan.tet_imbalance;
            one["node_imbalance"] = plan.node_imbalance;
            one["work_imbalance"] = plan.work_imbalance;
            one["seconds"] = seconds;
            one["other_plan_worst"] = plan.other_worst;
            plans.push_back(one);
          }
        }
        remesh::Json figures;
        figures["plans"] = plans;
        run.write_stats(stats, figures);
      });
}
