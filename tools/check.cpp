// remesh-check: is a distributed mesh valid (positive volumes, conforming, boundary faces and
// triangles one-to-one, pieces and ghosts consistent), and how good is it (the paper's quality
// measures, dihedral angles)? Exit 0 valid, 1 invalid.
//
// Sample run (CI runs it, tests/CMakeLists.txt):
//   mpiexec.mpich -n 2 remesh-check -i store.pvtu --stats check.json
#include <cstdio>

#include "check.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  std::string input, stats_path;
  remesh::QualityThresholds limits;
  return remesh::run_tool(
      argc, argv, {"remesh-check", "Check a distributed mesh and report its quality"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "distributed mesh (.pvtu), one piece per rank")->required();
        app.add_option("--stats", stats_path, "write figures and histograms as JSON");
        app.add_option("--min-angle", limits.min_angle, "boundary triangle minimum angle, degrees")->capture_default_str();
        app.add_option("--max-sliver", limits.max_sliver, "sliver value lambda threshold")->capture_default_str();
        app.add_option("--max-skewness", limits.max_skewness, "skewness kappa threshold")->capture_default_str();
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        run.phase("read");
        remesh::check_outputs({input}, {}, stats_path, comm);
        const remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        run.phase("check");
        const auto report = remesh::check_mesh(mesh, comm, limits);
        auto stats = report.to_json();
        char digest[24];
        std::snprintf(digest, sizeof digest, "%016llx",
                      static_cast<unsigned long long>(remesh::content_digest(mesh, comm)));
        stats["content_digest"] = digest;  // the same for the same global mesh, on any rank count
        run.write_stats(stats_path, stats);
        for (const auto& line : report.examples) run.say("problem: " + line);
        const auto& q = report.quality;
        char line[512];
        std::snprintf(line, sizeof line,
                      "%lld nodes, %lld tets, %lld boundary triangles; dihedral %.2f-%.2f deg, max sliver %.3g, "
                      "max skewness %.3g, min triangle angle %.2f deg; past thresholds: %lld sliver, %lld skewness, "
                      "%lld angle",
                      static_cast<long long>(report.nodes), static_cast<long long>(report.owned_tets),
                      static_cast<long long>(report.owned_triangles), q.min_dihedral, q.max_dihedral, q.max_sliver,
                      q.max_skewness, q.min_angle, static_cast<long long>(q.poor_sliver),
                      static_cast<long long>(q.poor_skewness), static_cast<long long>(q.poor_angle));
        run.say(line + remesh::patch_list(mesh));
        if (!report.valid())
          throw remesh::CollectiveError(input + ": invalid mesh: " + std::to_string(report.problems) + " problems");
        run.say("valid");
      });
}
