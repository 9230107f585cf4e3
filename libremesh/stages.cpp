#include "stages.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "balance.hpp"
#include "cad_match.hpp"
#include "check.hpp"
#include "colour.hpp"
#include "cores.hpp"
#include "geometry.hpp"
#include "merge.hpp"
#include "migrate.hpp"

namespace remesh {

namespace {

// This rank's owned tets in a region: what it will remesh.
std::int64_t owned_region_tets(const Mesh& mesh, const std::vector<GlobalId>& region) {
  std::int64_t count = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) count += mesh.tet_ghost[t] == kOwned && region[t] >= 0;
  return count;
}

void phase(Stopwatch* clock, const std::string& name) {
  if (clock) clock->phase(name);
}

void require_range(const std::string& option, double value, double lo, double hi) {
  if (!(value >= lo && value <= hi)) {
    char text[200];
    std::snprintf(text, sizeof text, "--%s: %g is not in [%g, %g]", option.c_str(), value, lo, hi);
    throw OptionError(text);
  }
}

void require_array(const Mesh& mesh, const char* array, const char* stage_before) {
  if (!mesh.tet_fields.find(array))
    throw CollectiveError(std::string("no cell array ") + array + " (run " + stage_before + " first)");
}

// A ratio's mean and standard deviation pooled over regions from theirs.
struct PooledRatio {
  double sum = 0, squares = 0;
  std::int64_t count = 0;
  void add(double mean, double spread, std::int64_t n) {
    const auto weight = static_cast<double>(n);
    sum += mean * weight;
    squares += (spread * spread + mean * mean) * weight;
    count += n;
  }
  double mean() const { return count > 0 ? sum / static_cast<double>(count) : 0.0; }
  double spread() const {
    return count > 0 ? std::sqrt(std::max(0.0, squares / static_cast<double>(count) - mean() * mean())) : 0.0;
  }
};

std::string format(const char* pattern, auto... values) {
  char text[640];
  std::snprintf(text, sizeof text, pattern, values...);
  return text;
}

}  // namespace

void validate(const MarkOptions& options) {
  require_range("min-angle", options.min_angle, 0.0, 60.0);
  require_range("max-sliver", options.max_sliver, 1.0, 1e6);
  require_range("max-skewness", options.max_skewness, 1.0, 1e6);
  require_range("sigma", options.sigma, 1.0, 100.0);
  if (options.grow_loops) require_range("grow", *options.grow_loops, 0, kMaxRoom);
  if (options.max_volume_change) require_range("max-volume-change", *options.max_volume_change, 1e-12, 1e6);
}

StageReport mark_stage(Mesh& mesh, const Comm& comm, const MarkOptions& options, const SizeSpec* spec,
                       Stopwatch* clock, Topology* topology) {
  validate(options);
  if ((options.motion || options.max_volume_change) && !mesh.node_fields.find(kDisplacement))
    throw CollectiveError(
        "--motion and --max-volume-change need the point array Displacement (motion since the last valid mesh)");
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const auto counts = mark(mesh, comm, options, spec, clock, &topo);
  // MeshSize travels with the mesh whatever criteria ran.
  if (!options.size) assign_mesh_size(mesh, comm, spec, &topo);

  const std::int64_t tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  StageReport report;
  report.stats["tets"] = tets;
  report.stats["marked"] = counts.marked;
  report.stats["marked_for_a_reason"] = counts.marked - counts.grown;  // the rest is room around them
  report.stats["quality"] = counts.quality;
  report.stats["invalid"] = counts.invalid;
  report.stats["size"] = counts.size;
  report.stats["motion"] = counts.motion;
  report.stats["grown"] = counts.grown;
  if (options.walls) report.stats["wall_triangles"] = counts.wall_triangles;
  report.stats["folded_walls"] = counts.folded_walls;
  report.stats["intersection_tests"] = counts.intersection_tests;
  report.stats["intersection_tests_shipped"] = counts.intersection_tests_shipped;
  report.stats["intersecting_pairs"] = counts.intersecting_pairs;
  report.stats["intersection_rounds"] = counts.rounds;
  // What the walk costs, to compare meshes and motions: per pair tested and per moved tet.
  report.stats["moved_tets"] = counts.moved_tets;
  report.stats["intersection_seconds"] = counts.intersection_seconds;
  report.stats["intersection_microseconds_per_test"] =
      counts.intersection_tests > 0 ? 1e6 * counts.intersection_seconds / static_cast<double>(counts.intersection_tests)
                                    : 0.0;
  report.stats["intersection_microseconds_per_moved_tet"] =
      counts.moved_tets > 0 ? 1e6 * counts.intersection_seconds / static_cast<double>(counts.moved_tets) : 0.0;
  report.summary = format(
      "marked %lld of %lld tets: quality %lld, invalid %lld, size %lld, motion %lld, grown %lld "
      "(%lld intersecting pairs, %lld rounds)%s",
      static_cast<long long>(counts.marked), static_cast<long long>(tets), static_cast<long long>(counts.quality),
      static_cast<long long>(counts.invalid), static_cast<long long>(counts.size),
      static_cast<long long>(counts.motion), static_cast<long long>(counts.grown),
      static_cast<long long>(counts.intersecting_pairs), static_cast<long long>(counts.rounds),
      counts.folded_walls > 0
          ? format("; %lld wall triangles folded by the motion", static_cast<long long>(counts.folded_walls)).c_str()
          : "");
  return report;
}

StageReport colour_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock, Topology* topology) {
  require_array(mesh, kRemeshMark, "remesh-mark");
  phase(clock, "colour");
  const auto colouring = colour_regions(mesh, marked_tets(mesh), comm, topology);
  store_regions(mesh, colouring.region);
  const auto regions = summarise_regions(mesh, colouring.region, comm);

  std::int64_t largest = 0, marked = 0;
  std::vector<Json> items;
  for (const auto& r : regions) {
    largest = std::max(largest, r.tets);
    marked += r.tets;
    Json item;
    item["id"] = r.id;
    item["tets"] = r.tets;
    item["min"] = std::vector<double>(r.lo.begin(), r.lo.end());
    item["max"] = std::vector<double>(r.hi.begin(), r.hi.end());
    items.push_back(item);
  }
  StageReport report;
  report.stats["regions"] = static_cast<std::int64_t>(regions.size());
  report.stats["marked_tets"] = marked;
  report.stats["largest_region_tets"] = largest;
  report.stats["rounds"] = colouring.rounds;
  report.stats["region_list"] = items;
  report.summary = format("%zu regions, %lld marked tets, largest region %lld tets (%lld rounds)", regions.size(),
                          static_cast<long long>(marked), static_cast<long long>(largest),
                          static_cast<long long>(colouring.rounds));
  return report;
}

void validate(const RepartitionStageOptions& options) {
  require_range("tolerance", options.plan.tolerance, 1.0, 10.0);
  require_range("margin", options.margin, 0, 20);
}

StageReport repartition_stage(Mesh& mesh, const Comm& comm, const RepartitionStageOptions& options,
                              Stopwatch* clock, Topology* topology) {
  validate(options);
  require_array(mesh, kRegion, "remesh-colour");
  phase(clock, "plan");
  auto region = region_ids(mesh);
  StageReport report;
  if (comm.sum(owned_region_tets(mesh, region)) == 0) {
    report.stats["regions"] = 0;
    report.summary = "no region: mesh passed through unchanged";
    return report;
  }
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const auto planned = options.margin > 0 ? regions_with_margin(mesh, region, options.margin, comm, &topo) : region;
  const auto plan = plan_repartition(mesh, planned, comm, options.plan, &topo);
  phase(clock, "migrate");
  topo.invalidate(migrate(mesh, plan.part, comm));
  verify_regions_local(mesh, region_ids(mesh), comm);

  report.stats["method"] = plan.method;
  report.stats["tets_per_rank"] = plan.tets;
  report.stats["nodes_per_rank"] = plan.nodes;
  report.stats["work_per_rank"] = plan.work;
  report.stats["tet_imbalance"] = plan.tet_imbalance;
  report.stats["node_imbalance"] = plan.node_imbalance;
  report.stats["work_imbalance"] = plan.work_imbalance;
  report.stats["tets_moving"] = plan.moving;
  report.stats["oversized_regions"] = plan.oversized;
  for (auto id : plan.oversized)
    report.notes.push_back("region " + std::to_string(id) +
                           " is larger than a fair share of the work: one rank remeshes it");
  report.summary = format("every region on one rank (%s plan, %lld tets moved); imbalance: tets %.3f, nodes %.3f, work %.3f",
                          plan.method.c_str(), static_cast<long long>(plan.moving), plan.tet_imbalance,
                          plan.node_imbalance, plan.work_imbalance);
  return report;
}

void validate(const RemeshOptions& options) {
  require_range("max-enlarge", options.max_enlarge, 0, 20);
  require_range("max-sliver", options.fill.max_sliver, 1.0, 1e6);
  require_range("max-skewness", options.fill.max_skewness, 1.0, 1e6);
  require_range("sigma", options.fill.sigma, 1.0, 100.0);
  require_range("size-factor", options.fill.size_factor, 0.1, 2.0);
  require_range("fill-threads", options.fill.threads, 0, 1024);
  require_range("feature-angle", options.walls.feature_angle, 1.0, 179.0);
}

StageReport fill_stage(Mesh& mesh, const Comm& comm, const RemeshOptions& options, const SizeSpec* spec,
                       HoleFiller& filler, Stopwatch* clock, bool mesh_size_current, Topology* topology,
                       Geometry* geometry) {
  validate(options);
  require_array(mesh, kRegion, "remesh-colour");
  std::optional<CadMatch> cad;
  if (geometry) {
    phase(clock, "cad match");
    cad = match_cad(*geometry, mesh, comm, options.cad);
  }
  phase(clock, "size");
  const auto region = region_ids(mesh);
  verify_regions_local(mesh, region, comm);
  if (!mesh_size_current && (spec || !mesh.node_fields.find(kMeshSize))) assign_mesh_size(mesh, comm, spec, topology);
  phase(clock, "fill");
  const int threads =
      options.fill.threads > 0 ? options.fill.threads : threads_for_work(comm, owned_region_tets(mesh, region));
  filler.use_threads(threads);
  const auto reports = comm.agree([&] { return remesh_regions(mesh, region, options, spec, filler, geometry); });
  if (topology) topology->invalidate();

  std::int64_t tets_in = 0, tets_out = 0, new_nodes = 0, enlargements = 0;
  double seconds = 0, min_dihedral = 180, max_sliver = 1, max_skewness = 1, radius_ratio = 0, conforming = 0;
  std::int64_t by_cgal = 0, no_worse = 0;
  double no_worse_sliver = 1, no_worse_skewness = 1, replaced_sliver = 1, replaced_skewness = 1;
  PooledRatio edge_ratio, size_ratio;
  for (const auto& r : reports) seconds += r.seconds;
  std::vector<Json> items;
  std::int64_t kept = 0, kept_tets = 0;
  double kept_sliver = 1, kept_skewness = 1;
  std::int64_t wall_regions = 0, walls_in = 0, walls_out = 0;
  double wall_distance = 0, wall_shift = 0, wall_conforming = 0, wall_min_ratio = 0, wall_max_ratio = 0;
  double wall_volume_change = 0;
  std::int64_t unfolded = 0;
  for (const auto& [rank, r] : gather_reports(reports, comm)) {
    Json item;
    item["id"] = r.id;
    item["rank"] = rank;
    item["absorbed"] = r.absorbed;
    item["tets_in"] = r.tets_in;
    item["tets_out"] = r.tets_out;
    item["retries"] = r.enlargements;
    item["wall_triangles"] = r.wall_triangles;
    item["failures"] = r.failures;
    item["seconds"] = r.seconds;
    item["min_dihedral_deg"] = r.min_dihedral;
    item["max_lambda"] = r.max_sliver;
    item["max_kappa"] = r.max_skewness;
    item["accepted"] = acceptance_name(r.acceptance);
    item["why"] = r.why;
    item["min"] = std::vector<double>(r.lo.begin(), r.lo.end());
    item["max"] = std::vector<double>(r.hi.begin(), r.hi.end());
    if (r.acceptance == Acceptance::KeptAsItWas) {  // nothing removed or made: not in the fill's figures
      ++kept;
      kept_tets += r.tets_in;
      enlargements += r.enlargements;
      kept_sliver = std::max(kept_sliver, r.max_sliver);
      kept_skewness = std::max(kept_skewness, r.max_skewness);
      items.push_back(item);
      continue;
    }
    tets_in += r.tets_in;
    tets_out += r.tets_out;
    new_nodes += r.new_nodes;
    enlargements += r.enlargements;
    min_dihedral = std::min(min_dihedral, r.min_dihedral);
    max_sliver = std::max(max_sliver, r.max_sliver);
    max_skewness = std::max(max_skewness, r.max_skewness);
    radius_ratio += r.mean_radius_ratio * static_cast<double>(r.tets_out);
    conforming += r.size_conformity * static_cast<double>(r.tets_out);
    by_cgal += r.filler == Filler::Cgal;
    edge_ratio.add(r.edge_ratio_mean, r.edge_ratio_spread, r.new_edges);
    size_ratio.add(r.size_ratio_mean, r.size_ratio_spread, r.sized_tets);
    if (r.acceptance == Acceptance::NoWorse) {
      ++no_worse;
      no_worse_sliver = std::max(no_worse_sliver, r.max_sliver);
      no_worse_skewness = std::max(no_worse_skewness, r.max_skewness);
      replaced_sliver = std::max(replaced_sliver, r.replaced.max_sliver);
      replaced_skewness = std::max(replaced_skewness, r.replaced.max_skewness);
    }
    item["new_nodes"] = r.new_nodes;
    item["mean_radius_ratio"] = r.mean_radius_ratio;
    item["size_conformity"] = r.size_conformity;
    item["edge_ratio_mean"] = r.edge_ratio_mean;
    item["edge_ratio_spread"] = r.edge_ratio_spread;
    item["new_edges"] = r.new_edges;
    item["size_ratio_mean"] = r.size_ratio_mean;
    item["size_ratio_spread"] = r.size_ratio_spread;
    item["sized_tets"] = r.sized_tets;
    std::vector<Json> tries;
    for (const auto& t : r.size_tries) {
      Json one;
      one["size_factor"] = t.factor;
      one["size_ratio"] = t.ratio;
      one["inner_size_ratio"] = t.inner_ratio;
      one["tets"] = t.tets;
      one["seconds"] = t.seconds;
      one["closed_gaps"] = t.closed_gaps;
      one["threads"] = t.threads;
      if (t.failure[0] != 0) one["failure"] = std::string(t.failure.data());
      tries.push_back(one);
    }
    item["size_tries"] = tries;
    if (r.acceptance == Acceptance::NoWorse) {
      item["replaced_max_lambda"] = r.replaced.max_sliver;
      item["replaced_max_kappa"] = r.replaced.max_skewness;
    }
    item["filler"] = filler_name(r.filler);
    item["algorithm"] = r.filler == Filler::Cgal ? "cgal" : r.algorithm == FillAlgorithm::Hxt ? "hxt" : "delaunay";
    if (r.walls_remeshed) {
      const auto& w = r.walls;
      item["wall_triangles_replaced"] = w.old_triangles;
      item["wall_triangles_made"] = w.new_triangles;
      item["wall_nodes_made"] = w.new_nodes;
      item["wall_max_distance"] = w.max_distance;
      item["wall_max_shift"] = w.max_shift;
      item["wall_size_conformity"] = w.size_conformity;
      item["wall_size_ratio_range"] = std::vector<double>{w.min_size_ratio, w.max_size_ratio};
      item["volume_change"] = w.volume_change;
      item["wall_cad_fallbacks"] = w.cad_fallbacks;
      item["wall_unfolded_patches"] = w.unfolded_patches;
      unfolded += w.unfolded_patches;
      wall_min_ratio = wall_regions == 0 ? w.min_size_ratio : std::min(wall_min_ratio, w.min_size_ratio);
      wall_max_ratio = std::max(wall_max_ratio, w.max_size_ratio);
      ++wall_regions;
      walls_in += w.old_triangles;
      walls_out += w.new_triangles;
      wall_distance = std::max(wall_distance, w.max_distance);
      wall_shift = std::max(wall_shift, w.max_shift);
      wall_conforming += w.size_conformity * static_cast<double>(w.new_triangles);
      wall_volume_change = std::max(wall_volume_change, std::abs(w.volume_change));
    }
    items.push_back(item);
  }
  const double busiest = comm.max(seconds);
  const auto regions = static_cast<std::int64_t>(items.size());
  StageReport report;
  Json& stats = report.stats;
  stats["filler"] = filler_name(options.fill.filler);
  stats["algorithm"] = options.fill.algorithm == FillAlgorithm::Hxt ? "hxt" : "delaunay";
  stats["regions_filled_by_cgal"] = by_cgal;
  stats["regions"] = regions;
  stats["regions_within_limits"] = regions - no_worse - kept;
  stats["regions_accepted_no_worse"] = no_worse;
  stats["regions_kept_as_they_were"] = kept;
  stats["kept_tets"] = kept_tets;
  stats["kept_max_lambda"] = kept_sliver;
  stats["kept_max_kappa"] = kept_skewness;
  stats["no_worse_max_lambda"] = no_worse_sliver;
  stats["no_worse_max_kappa"] = no_worse_skewness;
  stats["no_worse_replaced_max_lambda"] = replaced_sliver;
  stats["no_worse_replaced_max_kappa"] = replaced_skewness;
  stats["tets_in"] = tets_in;
  stats["tets_out"] = tets_out;
  stats["new_nodes"] = new_nodes;
  stats["retries"] = enlargements;
  stats["fill_seconds_busiest_rank"] = busiest;
  stats["large_hole_threads_per_rank"] = comm.allgather(static_cast<std::int64_t>(threads));
  stats["new_tets_per_second_per_rank"] = busiest > 0 ? static_cast<double>(tets_out) / comm.size() / busiest : 0.0;
  stats["min_dihedral_deg"] = min_dihedral;
  stats["max_lambda"] = max_sliver;
  stats["max_kappa"] = max_skewness;
  stats["mean_radius_ratio"] = tets_out > 0 ? radius_ratio / static_cast<double>(tets_out) : 0.0;
  stats["size_conformity"] = tets_out > 0 ? conforming / static_cast<double>(tets_out) : 0.0;
  stats["new_edges"] = edge_ratio.count;
  stats["edge_ratio_mean"] = edge_ratio.mean();
  stats["edge_ratio_spread"] = edge_ratio.spread();
  stats["sized_tets"] = size_ratio.count;
  stats["size_ratio_mean"] = size_ratio.mean();
  stats["size_ratio_spread"] = size_ratio.spread();
  if (options.walls.remesh || wall_regions > 0) {
    stats["wall_regions"] = wall_regions;
    stats["wall_unfolded_patches"] = unfolded;
    stats["wall_triangles_replaced"] = walls_in;
    stats["wall_triangles_made"] = walls_out;
    stats["wall_max_distance"] = wall_distance;
    stats["wall_max_shift"] = wall_shift;
    stats["wall_size_conformity"] = walls_out > 0 ? wall_conforming / static_cast<double>(walls_out) : 1.0;
    stats["wall_size_ratio_range"] = std::vector<double>{wall_min_ratio, wall_max_ratio};
    stats["max_volume_change"] = wall_volume_change;
  }
  if (cad) {
    stats["cad"] = cad->json();
    report.notes.push_back(cad->summary(geometry->file().string()));
  }
  stats["region_list"] = items;

  const std::string by =
      options.fill.filler == Filler::Cgal ? " (" + std::to_string(by_cgal) + " by cgal)" : std::string();
  std::string accepted =
      no_worse == 0 && kept == 0
          ? std::string()
          : format("; %lld within the limits, %lld accepted no worse (their worst lambda %.2f, kappa %.2f; "
                   "replaced %.2f, %.2f)",
                   static_cast<long long>(regions - no_worse - kept), static_cast<long long>(no_worse),
                   no_worse_sliver, no_worse_skewness, replaced_sliver, replaced_skewness);
  if (kept > 0)
    accepted += format(", %lld kept as they were (%lld tets, worst lambda %.2f, kappa %.2f)",
                       static_cast<long long>(kept), static_cast<long long>(kept_tets), kept_sliver, kept_skewness);
  report.summary = format(
      "%zu regions filled%s: %lld tets removed, %lld created, %lld new nodes, %lld retries; "
      "min dihedral %.1f deg, max lambda %.2f, max kappa %.2f%s",
      items.size(), by.c_str(), static_cast<long long>(tets_in), static_cast<long long>(tets_out),
      static_cast<long long>(new_nodes), static_cast<long long>(enlargements), min_dihedral, max_sliver, max_skewness,
      accepted.c_str());
  // Without --remesh-walls the only walls a fill changes are folded ones it repaired.
  if (options.walls.remesh || wall_regions > 0)
    report.summary += format("; %s in %lld regions: %lld triangles replaced by %lld%s",
                             options.walls.remesh ? "walls remeshed" : "folded walls repaired",
                             static_cast<long long>(wall_regions), static_cast<long long>(walls_in),
                             static_cast<long long>(walls_out),
                             options.walls.remesh ? "" : " (walls changed only to restore validity)");
  return report;
}

StageReport merge_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock, Topology* topology, FilledPieces from) {
  phase(clock, "merge");
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const auto counts = merge_filled(mesh, comm, &topo, from);
  phase(clock, "check");
  const auto scope = changed_scope(mesh, comm, counts.first_new_cell, topo);
  const auto check = check_mesh(mesh, comm, {}, 10, &topo, scope);
  if (!check.valid())
    throw CollectiveError("the merged mesh is invalid: " + std::to_string(check.problems) + " problems" +
                          (check.examples.empty() ? std::string() : ", the first: " + check.examples.front()));
  StageReport report;
  // A new node's solution fields are interpolated from the old cells; every other node keeps its own.
  const double interpolated = check.nodes > 0 ? static_cast<double>(counts.new_nodes) / check.nodes : 0.0;
  report.stats["new_nodes"] = counts.new_nodes;
  report.stats["new_cells"] = counts.new_cells;
  report.stats["interpolated_fraction"] = interpolated;
  report.stats["check"] = check.to_json();
  report.summary = format("%lld new nodes and %lld new cells numbered; %lld nodes (%.2f%% interpolated), %lld tets, valid",
                          static_cast<long long>(counts.new_nodes), static_cast<long long>(counts.new_cells),
                          static_cast<long long>(check.nodes), 100 * interpolated,
                          static_cast<long long>(check.owned_tets));
  return report;
}

void validate(const BalanceOptions& options) { require_range("threshold", options.threshold, 1.0, 100.0); }

StageReport balance_stage(Mesh& mesh, const Comm& comm, const BalanceOptions& options, Stopwatch* clock,
                          Topology* topology) {
  validate(options);
  phase(clock, "balance");
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const MeshBalance before = measure_balance(mesh, comm, &topo);
  const bool repartition = options.force || before.worst() > options.threshold;
  MeshBalance after = before;
  if (repartition) {
    phase(clock, "rebalance");
    rebalance(mesh, comm, &topo);
    after = measure_balance(mesh, comm, &topo);
  }
  StageReport report;
  report.stats["repartitioned"] = repartition;
  report.stats["tets_per_rank_before"] = before.tets;
  report.stats["nodes_per_rank_before"] = before.nodes;
  report.stats["tets_per_rank_after"] = after.tets;
  report.stats["nodes_per_rank_after"] = after.nodes;
  report.stats["tet_imbalance_before"] = before.tet_imbalance;
  report.stats["node_imbalance_before"] = before.node_imbalance;
  report.stats["tet_imbalance_after"] = after.tet_imbalance;
  report.stats["node_imbalance_after"] = after.node_imbalance;
  report.summary = format("imbalance tets %.3f -> %.3f, nodes %.3f -> %.3f (%s)", before.tet_imbalance,
                          after.tet_imbalance, before.node_imbalance, after.node_imbalance,
                          repartition ? "repartitioned" : "below the threshold: passed through");
  return report;
}

}  // namespace remesh
