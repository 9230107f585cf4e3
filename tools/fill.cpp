// remesh-fill: the remesh stage. Every rank cuts its regions out and fills the holes with the
// Gmsh library (or CGAL with --filler cgal, Gmsh taking over where CGAL cannot keep the
// boundary or fill well), keeping each hole's boundary exactly; a hole that fails (defective
// boundary, filler error, failed verification) or whose fill has a tet past the quality
// limits grows and is tried again, up to --max-enlarge times. Validity is the only hard gate:
// then the best valid attempt is kept if it is no worse than the tets it replaces. No
// communication while filling: repartition put each region with a margin of --margin layers
// on one rank. A region that still fails stops the run with its id, size and place, and
// nothing is written.
//
// The output is the one intermediate mesh of the cycle: new nodes and tets carry global id -1
// and the ghost layer is gone; remesh-merge numbers them and rebuilds the ghosts.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-fill -i local.pvtu -o filled.pvtu --max-enlarge 3 --stats fill.json
//   mpiexec.mpich -n 2 remesh-fill -i local.pvtu -o filled.pvtu --filler cgal --stats fill.json
#include <cmath>
#include <cstdio>
#include <optional>

#include "colour.hpp"
#include "mark.hpp"
#include "remesh_regions.hpp"
#include "repartition.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  remesh::RemeshOptions options;
  std::string spec_path, algorithm = "hxt", filler = "gmsh";
  return remesh::run_tool(
      argc, argv, {"remesh-fill", "Cut every region out and fill the hole, boundary kept exactly"},
      [&](CLI::App& app) {
        files.declare(app, "repartitioned mesh (.pvtu, with Region), one piece per rank",
                      "filled mesh to write (.pvtu; input of remesh-merge)");
        app.add_option("--size-spec", spec_path, "size specification (JSON); default: the mesh's MeshSize");
        app.add_option("--max-enlarge", options.max_enlarge, "node layers a failing region may grow by")
            ->capture_default_str()
            ->check(CLI::Range(0, 20));
        app.add_option("--filler", filler,
                       "hole filler: gmsh (graded sizes) or cgal (one size per hole; Gmsh where it fails)")
            ->capture_default_str()
            ->check(CLI::IsMember({"gmsh", "cgal"}));
        app.add_option("--algorithm", algorithm, "Gmsh 3D algorithm: hxt (fast) or delaunay (deterministic)")
            ->capture_default_str()
            ->check(CLI::IsMember({"hxt", "delaunay"}));
        app.add_option("--max-sliver", options.fill.max_sliver, "sliver value lambda a fill aims to stay within")
            ->capture_default_str()
            ->check(CLI::Range(1.0, 1e6));
        app.add_option("--max-skewness", options.fill.max_skewness, "skewness kappa a fill aims to stay within")
            ->capture_default_str()
            ->check(CLI::Range(1.0, 1e6));
        app.add_option("--sigma", options.fill.sigma,
                       "size relaxation factor of remesh-mark: finer spots stay within it, conformity is judged by it")
            ->capture_default_str()
            ->check(CLI::Range(1.0, 100.0));
        app.add_option("--size-factor", options.fill.size_factor,
                       "fraction of the target size asked of Gmsh (it makes longer edges than asked)")
            ->capture_default_str()
            ->check(CLI::Range(0.1, 2.0));
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        options.fill.filler = filler == "cgal" ? remesh::Filler::Cgal : remesh::Filler::Gmsh;
        options.fill.algorithm = algorithm == "hxt" ? remesh::FillAlgorithm::Hxt : remesh::FillAlgorithm::Delaunay;
        auto spec = remesh::load_size_spec(spec_path, comm);
        remesh::Mesh mesh =
            files.read(run, remesh::PieceCount::OnePerRank, remesh::Validation::Full, spec ? &*spec : nullptr);
        if (spec) spec->attach(mesh, comm);
        if (!mesh.tet_fields.find(remesh::kRegion))
          throw remesh::CollectiveError(files.input + ": no cell array Region (run remesh-colour first)");
        const auto region = remesh::region_ids(mesh);
        remesh::check_input(files.input, [&] { remesh::verify_regions_local(mesh, region, comm); });
        if (spec || !mesh.node_fields.find(remesh::kMeshSize)) {
          run.phase("size");
          remesh::assign_mesh_size(mesh, comm, spec ? &*spec : nullptr);
        }

        run.phase("fill");
        std::vector<remesh::RegionReport> reports;
        std::string error;
        try {
          reports = remesh::remesh_regions(mesh, region, options, spec ? &*spec : nullptr);
        } catch (const remesh::Error& e) {
          error = files.input + ": " + e.what();
        }
        comm.raise_if_any(error);
        files.write(run, mesh);

        std::int64_t tets_in = 0, tets_out = 0, new_nodes = 0, enlargements = 0;
        double seconds = 0, min_dihedral = 180, max_sliver = 1, max_skewness = 1, radius_ratio = 0, conforming = 0;
        std::int64_t by_cgal = 0, no_worse = 0;
        double no_worse_sliver = 1, no_worse_skewness = 1, replaced_sliver = 1, replaced_skewness = 1;
        double edge_ratio = 0, edge_squares = 0;
        std::int64_t new_edges = 0;
        for (const auto& r : reports) seconds += r.seconds;
        std::vector<remesh::Json> items;
        for (const auto& [rank, r] : remesh::gather_reports(reports, comm)) {
          tets_in += r.tets_in;
          tets_out += r.tets_out;
          new_nodes += r.new_nodes;
          enlargements += r.enlargements;
          min_dihedral = std::min(min_dihedral, r.min_dihedral);
          max_sliver = std::max(max_sliver, r.max_sliver);
          max_skewness = std::max(max_skewness, r.max_skewness);
          radius_ratio += r.mean_radius_ratio * static_cast<double>(r.tets_out);
          conforming += r.size_conformity * static_cast<double>(r.tets_out);
          by_cgal += r.filler == remesh::Filler::Cgal;
          // Pooled over every region's new edges: mean and standard deviation.
          const double edges = static_cast<double>(r.new_edges);
          new_edges += r.new_edges;
          edge_ratio += r.edge_ratio_mean * edges;
          edge_squares += (r.edge_ratio_spread * r.edge_ratio_spread + r.edge_ratio_mean * r.edge_ratio_mean) * edges;
          if (r.acceptance == remesh::Acceptance::NoWorse) {
            ++no_worse;
            no_worse_sliver = std::max(no_worse_sliver, r.max_sliver);
            no_worse_skewness = std::max(no_worse_skewness, r.max_skewness);
            replaced_sliver = std::max(replaced_sliver, r.replaced.max_sliver);
            replaced_skewness = std::max(replaced_skewness, r.replaced.max_skewness);
          }
          remesh::Json item;
          item["id"] = r.id;
          item["rank"] = rank;
          item["absorbed"] = r.absorbed;
          item["tets_in"] = r.tets_in;
          item["tets_out"] = r.tets_out;
          item["new_nodes"] = r.new_nodes;
          item["retries"] = r.enlargements;
          item["wall_triangles"] = r.wall_triangles;
          item["failures"] = r.failures;
          item["seconds"] = r.seconds;
          item["min_dihedral_deg"] = r.min_dihedral;
          item["max_lambda"] = r.max_sliver;
          item["max_kappa"] = r.max_skewness;
          item["mean_radius_ratio"] = r.mean_radius_ratio;
          item["size_conformity"] = r.size_conformity;
          item["edge_ratio_mean"] = r.edge_ratio_mean;
          item["edge_ratio_spread"] = r.edge_ratio_spread;
          item["new_edges"] = r.new_edges;
          item["accepted"] = remesh::acceptance_name(r.acceptance);
          if (r.acceptance == remesh::Acceptance::NoWorse) {
            item["replaced_max_lambda"] = r.replaced.max_sliver;
            item["replaced_max_kappa"] = r.replaced.max_skewness;
          }
          item["filler"] = remesh::filler_name(r.filler);
          item["why"] = r.why;
          item["algorithm"] = r.filler == remesh::Filler::Cgal               ? "cgal"
                              : r.algorithm == remesh::FillAlgorithm::Hxt ? "hxt"
                                                                         : "delaunay";
          item["min"] = std::vector<double>(r.lo.begin(), r.lo.end());
          item["max"] = std::vector<double>(r.hi.begin(), r.hi.end());
          items.push_back(item);
        }
        const double busiest = comm.max(seconds);
        remesh::Json stats;
        stats["filler"] = filler;
        stats["algorithm"] = algorithm;
        stats["regions_filled_by_cgal"] = by_cgal;
        stats["regions"] = static_cast<std::int64_t>(items.size());
        stats["regions_within_limits"] = static_cast<std::int64_t>(items.size()) - no_worse;
        stats["regions_accepted_no_worse"] = no_worse;
        stats["no_worse_max_lambda"] = no_worse_sliver;
        stats["no_worse_max_kappa"] = no_worse_skewness;
        stats["no_worse_replaced_max_lambda"] = replaced_sliver;
        stats["no_worse_replaced_max_kappa"] = replaced_skewness;
        stats["tets_in"] = tets_in;
        stats["tets_out"] = tets_out;
        stats["new_nodes"] = new_nodes;
        stats["retries"] = enlargements;
        stats["fill_seconds_busiest_rank"] = busiest;
        stats["new_tets_per_second_per_rank"] = busiest > 0 ? static_cast<double>(tets_out) / comm.size() / busiest : 0.0;
        stats["min_dihedral_deg"] = min_dihedral;
        stats["max_lambda"] = max_sliver;
        stats["max_kappa"] = max_skewness;
        stats["mean_radius_ratio"] = tets_out > 0 ? radius_ratio / static_cast<double>(tets_out) : 0.0;
        stats["size_conformity"] = tets_out > 0 ? conforming / static_cast<double>(tets_out) : 0.0;
        const double pooled = new_edges > 0 ? edge_ratio / static_cast<double>(new_edges) : 0.0;
        stats["new_edges"] = new_edges;
        stats["edge_ratio_mean"] = pooled;
        stats["edge_ratio_spread"] =
            new_edges > 0 ? std::sqrt(std::max(0.0, edge_squares / static_cast<double>(new_edges) - pooled * pooled)) : 0.0;
        stats["region_list"] = items;
        run.write_stats(files.stats, stats);
        char line[512];
        const std::string by = filler == "cgal" ? " (" + std::to_string(by_cgal) + " by cgal)" : "";
        std::string accepted;
        if (no_worse > 0) {
          char text[200];
          std::snprintf(text, sizeof text,
                        "; %lld within the limits, %lld accepted no worse (their worst lambda %.2f, kappa %.2f; "
                        "replaced %.2f, %.2f)",
                        static_cast<long long>(items.size()) - static_cast<long long>(no_worse),
                        static_cast<long long>(no_worse), no_worse_sliver, no_worse_skewness, replaced_sliver,
                        replaced_skewness);
          accepted = text;
        }
        std::snprintf(line, sizeof line,
                      "%zu regions filled%s: %lld tets removed, %lld created, %lld new nodes, %lld retries; "
                      "min dihedral %.1f deg, max lambda %.2f, max kappa %.2f%s",
                      items.size(), by.c_str(), static_cast<long long>(tets_in), static_cast<long long>(tets_out),
                      static_cast<long long>(new_nodes), static_cast<long long>(enlargements), min_dihedral,
                      max_sliver, max_skewness, accepted.c_str());
        run.say(line);
      });
}
