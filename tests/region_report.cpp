#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "region_report.hpp"

using namespace remesh;

namespace {

// Every field set, and set apart from its default and from the other ranks' reports.
RegionReport made_on(int rank, int k) {
  const double x = 1 + rank + 0.25 * k;
  RegionReport r;
  r.id = 100 * rank + k;
  r.absorbed = {r.id + 1, r.id + 2};
  r.tets_in = 11 + rank, r.tets_out = 12 + rank, r.new_nodes = 13 + rank, r.enlargements = 2 + k;
  r.implied_tets = 11.5 * x, r.removed_edges = {x, 2 * x, 3 * x}, r.created_edges = {4 * x, 5 * x, 6 * x};
  r.wall_triangles = 14 + rank;
  r.failures = {"first failure on rank " + std::to_string(rank), ""};
  r.seconds = x, r.min_dihedral = 2 * x, r.max_sliver = 3 * x, r.max_skewness = 4 * x;
  r.mean_radius_ratio = 0.5 / x, r.size_conformity = 0.25 / x, r.edge_ratio_mean = 5 * x;
  r.edge_ratio_spread = 6 * x, r.new_edges = 15 + rank, r.size_ratio_mean = 7 * x, r.size_ratio_spread = 8 * x;
  r.sized_tets = 16 + rank;
  SizeTry tried;
  tried.factor = x, tried.count_ratio = 2 * x, tried.density_ratio = 3 * x, tried.seconds = 4 * x, tried.tets = 17 + rank;
  tried.closed_gaps = 1 + rank, tried.threads = 2 + rank;
  tried.failure[0] = 'f', tried.failure[1] = static_cast<char>('0' + rank);
  r.size_tries = {tried, SizeTry{}};
  r.acceptance = Acceptance::NoWorse;
  r.replaced = ReplacedQuality{9 * x, 10 * x, 18 + rank};
  r.filler = Filler::Cgal;
  r.algorithm = FillAlgorithm::Delaunay;
  r.why = "why on rank " + std::to_string(rank);
  r.lo = {x, 2 * x, 3 * x}, r.hi = {4 * x, 5 * x, 6 * x};
  r.walls_remeshed = true;
  r.walls.old_triangles = 18 + rank, r.walls.new_triangles = 19 + rank, r.walls.new_nodes = 20 + rank;
  r.walls.max_distance = 11 * x, r.walls.max_shift = 12 * x, r.walls.size_conformity = 0.125 / x;
  r.walls.min_size_ratio = 13 * x, r.walls.max_size_ratio = 14 * x, r.walls.volume_change = 15 * x;
  r.walls.cad_fallbacks = 21 + rank, r.walls.unfolded_patches = 22 + rank;
  return r;
}

}  // namespace

TEST_CASE("a region's report comes to rank 0 with every field as it was made", "[Parallel][region_report]") {
  const Comm comm;
  const std::vector<RegionReport> here{made_on(comm.rank(), 0), made_on(comm.rank(), 1)};
  const auto gathered = gather_reports(here, comm);
  if (comm.rank() != 0) {
    CHECK(gathered.empty());
    return;
  }
  REQUIRE(gathered.size() == 2 * static_cast<std::size_t>(comm.size()));
  for (const auto& [rank, report] : gathered) {
    const int k = static_cast<int>(report.id - 100 * rank);
    REQUIRE((k == 0 || k == 1));
    CHECK(report == made_on(rank, k));
  }
}

TEST_CASE("a region's JSON names every field with the value it has", "[region_report]") {
  // The JSON writes ten significant digits: the ratios below 1 are not dyadic.
  const auto r = made_on(1, 1);
  const auto j = nlohmann::json::parse(to_json(r, 1).dump());
  CHECK(j["rank"] == 1);
  CHECK(j["id"] == r.id);
  CHECK(j["absorbed"] == std::vector<GlobalId>(r.absorbed));
  CHECK(j["tets_in"] == r.tets_in);
  CHECK(j["tets_out"] == r.tets_out);
  CHECK(j["new_nodes"] == r.new_nodes);
  CHECK(j["retries"] == r.enlargements);
  CHECK(j["wall_triangles"] == r.wall_triangles);
  CHECK(j["failures"] == std::vector<std::string>(r.failures));
  CHECK(j["seconds"] == r.seconds);
  CHECK(j["min_dihedral_deg"] == r.min_dihedral);
  CHECK(j["max_lambda"] == r.max_sliver);
  CHECK(j["max_kappa"] == r.max_skewness);
  CHECK(j["mean_radius_ratio"].get<double>() == Approx(r.mean_radius_ratio));
  CHECK(j["size_conformity"].get<double>() == Approx(r.size_conformity));
  CHECK(j["edge_ratio_mean"] == r.edge_ratio_mean);
  CHECK(j["edge_ratio_spread"] == r.edge_ratio_spread);
  CHECK(j["new_edges"] == r.new_edges);
  CHECK(j["size_ratio_mean"] == r.size_ratio_mean);
  CHECK(j["size_ratio_spread"] == r.size_ratio_spread);
  CHECK(j["sized_tets"] == r.sized_tets);
  CHECK(j["implied_tets"] == r.implied_tets);
  CHECK(j["removed_edges"]["p10"] == r.removed_edges.p10);
  CHECK(j["removed_edges"]["mean"] == r.removed_edges.mean);
  CHECK(j["created_edges"]["p90"] == r.created_edges.p90);
  CHECK(j["replaced"]["removed_tets"] == r.replaced.removed_tets);
  REQUIRE(j["size_tries"].size() == 2);
  const auto& tried = j["size_tries"][0];
  CHECK(tried["size_factor"] == r.size_tries[0].factor);
  CHECK(tried["count_ratio"] == r.size_tries[0].count_ratio);
  CHECK(tried["density_ratio"] == r.size_tries[0].density_ratio);
  CHECK(tried["seconds"] == r.size_tries[0].seconds);
  CHECK(tried["tets"] == r.size_tries[0].tets);
  CHECK(tried["closed_gaps"] == r.size_tries[0].closed_gaps);
  CHECK(tried["threads"] == r.size_tries[0].threads);
  CHECK(tried["failure"] == "f1");
  CHECK(j["size_tries"][1]["failure"] == "");
  CHECK(j["accepted"] == "no worse");
  CHECK(j["replaced"]["max_lambda"] == r.replaced.max_sliver);
  CHECK(j["replaced"]["max_kappa"] == r.replaced.max_skewness);
  CHECK(j["filler"] == "cgal");
  CHECK(j["algorithm"] == "delaunay");
  CHECK(j["why"] == r.why);
  CHECK(j["min"] == std::vector<double>(r.lo.begin(), r.lo.end()));
  CHECK(j["max"] == std::vector<double>(r.hi.begin(), r.hi.end()));
  CHECK(j["walls_remeshed"] == true);
  const auto& w = j["walls"];
  CHECK(w["triangles_replaced"] == r.walls.old_triangles);
  CHECK(w["triangles_made"] == r.walls.new_triangles);
  CHECK(w["nodes_made"] == r.walls.new_nodes);
  CHECK(w["max_distance"] == r.walls.max_distance);
  CHECK(w["max_shift"] == r.walls.max_shift);
  CHECK(w["size_conformity"].get<double>() == Approx(r.walls.size_conformity));
  CHECK(w["min_size_ratio"] == r.walls.min_size_ratio);
  CHECK(w["max_size_ratio"] == r.walls.max_size_ratio);
  CHECK(w["volume_change"] == r.walls.volume_change);
  CHECK(w["cad_fallbacks"] == r.walls.cad_fallbacks);
  CHECK(w["unfolded_patches"] == r.walls.unfolded_patches);
  // Top level: 33 fields and the rank; nothing listed twice or left out.
  CHECK(j.size() == 34);
}

TEST_CASE("the totals keep a region kept as it was out of the fill's figures", "[region_report]") {
  RegionTotals totals;
  auto filled = made_on(0, 0);
  filled.walls_remeshed = false;
  auto kept = made_on(0, 1);
  kept.acceptance = Acceptance::KeptAsItWas;
  totals.add(filled);
  totals.add(kept);
  Json stats;
  totals.put(stats, false);
  const auto j = nlohmann::json::parse(stats.dump());
  CHECK(j["regions"] == 2);
  CHECK(j["regions_accepted_no_worse"] == 1);
  CHECK(j["regions_kept_as_they_were"] == 1);
  CHECK(j["regions_within_limits"] == 0);
  CHECK(j["kept_tets"] == kept.tets_in);
  CHECK(j["tets_in"] == filled.tets_in);
  CHECK(j["tets_out"] == filled.tets_out);
  CHECK(j["retries"] == filled.enlargements + kept.enlargements);
  CHECK(j["max_lambda"] == filled.max_sliver);
  CHECK(j["kept_max_lambda"] == kept.max_sliver);
  CHECK(j["no_worse_replaced_max_kappa"] == filled.replaced.max_skewness);
  CHECK(!j.contains("wall_regions"));  // no walls asked for or remeshed
  CHECK(totals.summary(false, false).rfind("2 regions filled: ", 0) == 0);
}

TEST_CASE("the totals give created per removed and per implied, and their range over large regions",
          "[region_report]") {
  RegionTotals totals;
  auto region = [](std::int64_t in, std::int64_t out, double implied) {
    RegionReport r;
    r.tets_in = in, r.tets_out = out, r.implied_tets = implied;
    return r;
  };
  totals.add(region(1000, 950, 1000));
  totals.add(region(4000, 4400, 4200));
  totals.add(region(100, 60, 90));  // too small to be in the range: mostly its boundary's tets
  Json stats;
  totals.put(stats, false);
  const auto j = nlohmann::json::parse(stats.dump());
  CHECK(j["implied_tets"] == 5290.0);
  CHECK(j["created_per_removed"].get<double>() == Approx(5410.0 / 5100));
  CHECK(j["created_per_implied"].get<double>() == Approx(5410.0 / 5290));
  CHECK(j["large_regions"] == 2);
  CHECK(j["large_created_per_removed_range"][0].get<double>() == Approx(0.95));
  CHECK(j["large_created_per_removed_range"][1].get<double>() == Approx(1.1));
  CHECK(totals.summary(false, false).find("5410 created (1.06 per removed, 1.02 of what the target implies)") !=
        std::string::npos);
}
