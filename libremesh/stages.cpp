#include "stages.hpp"

#include <vtkType.h>

#include <algorithm>

#include "balance.hpp"
#include "cad_match.hpp"
#include "check.hpp"
#include "colour.hpp"
#include "cores.hpp"
#include "format.hpp"
#include "geometry.hpp"
#include "merge.hpp"
#include "migrate.hpp"

namespace remesh {

namespace {

void drop_field(FieldSet& set, const char* name) {
  auto& fields = set.fields;
  fields.erase(std::remove_if(fields.begin(), fields.end(), [&](const Field& f) { return f.name == name; }), fields.end());
}

// Drops RegionCut and CountPerImplied: the cut they tell of is gone, or was gone over.
void drop_split_arrays(Mesh& mesh) {
  drop_field(mesh.node_fields, kRegionCut);
  drop_field(mesh.tet_fields, kCountPerImplied);
  drop_field(mesh.tri_fields, kCountPerImplied);
}

// This rank's owned tets in a region: what it will remesh.
std::int64_t owned_region_tets(const Mesh& mesh, const std::vector<GlobalId>& region) {
  std::int64_t count = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) count += mesh.tet_ghost[t] == kOwned && region[t] >= 0;
  return count;
}

void phase(Stopwatch* clock, const std::string& name) {
  if (clock) clock->phase(name);
}

void require_range(const OptionRange& range, double value) {
  if (!(value >= range.lo && value <= range.hi))
    throw OptionError(format("--%s: %g is not in %s", range.option, value, range_text(range).c_str()));
}

void require_array(const Mesh& mesh, const char* array, const char* stage_before) {
  if (!mesh.tet_fields.find(array))
    throw CollectiveError(std::string("no cell array ") + array + " (run " + stage_before + " first)");
}

// The fill's figures from every rank's region reports: the totals, each region, and the
// busiest rank's seconds. Collective.
StageReport fill_report(const std::vector<RegionReport>& reports, const Comm& comm, const RemeshOptions& options,
                        int threads) {
  double seconds = 0;
  for (const auto& r : reports) seconds += r.seconds;
  const double busiest = comm.max(seconds);
  RegionTotals totals;
  std::vector<Json> regions;
  for (const auto& [rank, r] : gather_reports(reports, comm)) {
    totals.add(r);
    regions.push_back(to_json(r, rank));
  }
  StageReport report;
  Json& stats = report.stats;
  stats["filler"] = filler_name(options.fill.filler);
  stats["algorithm"] = algorithm_name(options.fill.algorithm);
  totals.put(stats, options.walls.remesh);
  stats["fill_seconds_busiest_rank"] = busiest;
  stats["large_hole_threads_per_rank"] = comm.allgather(static_cast<std::int64_t>(threads));
  stats["new_tets_per_second_per_rank"] =
      busiest > 0 ? static_cast<double>(totals.tets_out()) / comm.size() / busiest : 0.0;
  stats["region_list"] = regions;
  report.summary = totals.summary(options.fill.filler == Filler::Cgal, options.walls.remesh);
  return report;
}

}  // namespace

std::string range_text(const OptionRange& range) { return format("[%g, %g]", range.lo, range.hi); }

void validate(const MarkOptions& options) {
  require_range(ranges::min_angle, options.min_angle);
  require_range(ranges::max_sliver, options.max_sliver);
  require_range(ranges::max_skewness, options.max_skewness);
  require_range(ranges::sigma, options.sigma);
  if (options.grow_loops) require_range(ranges::grow, *options.grow_loops);
  if (options.max_volume_change) require_range(ranges::max_volume_change, *options.max_volume_change);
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

StageReport near_cuts_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock, Topology* topology) {
  phase(clock, "mark near cuts");
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const std::int64_t marked = mark_near_cuts(mesh, kNearCutLayers, comm, topo);
  StageReport report;
  report.stats["tets"] = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  report.stats["marked"] = marked;
  report.summary = format("marked %lld tets around the cuts of split regions", static_cast<long long>(marked));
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
  require_range(ranges::tolerance, options.plan.tolerance);
  require_range(ranges::margin, options.margin);
  require_range(ranges::split_above, options.split.split_above);
  require_range(ranges::split_min_parts, options.split.min_parts);
  require_range(ranges::split_min_tets, static_cast<double>(options.split.min_tets));
}

namespace {

// The split's figures and lines; the regions it cut get their new ids in Region, the cut's
// nodes RegionCut (the array is dropped when nothing was cut, so it always tells this split)
// and their tets CountPerImplied (the tets of an earlier split keep theirs).
void record_split(Mesh& mesh, const SplitResult& split, StageReport& report) {
  if (split.regions_cut() > 0) {
    store_regions(mesh, split.region);
    mesh.node_fields.assign(kRegionCut, VTK_DOUBLE, 1, split.cut_node);
    auto ratio = split.removed_per_implied;
    if (const Field* carried = mesh.tet_fields.find(kCountPerImplied))
      for (std::size_t t = 0; t < ratio.size(); ++t)
        if (ratio[t] == 0) ratio[t] = carried->value(t);
    mesh.tet_fields.assign(kCountPerImplied, VTK_DOUBLE, 1, ratio);
    mesh.tri_fields.assign(kCountPerImplied, VTK_DOUBLE, 1, std::vector<double>(mesh.num_tris(), 0.0));
    move_cut_nodes(mesh, split.moved);
  } else {
    drop_field(mesh.node_fields, kRegionCut);  // a CountPerImplied stays for the second pass's fills
  }
  std::vector<Json> items;
  for (const auto& s : split.splits) {
    Json item;
    item["region"] = s.region;
    item["tets"] = s.tets;
    item["parts"] = s.parts;
    item["largest_cluster"] = s.largest_cluster;
    item["tries"] = s.tries;
    if (!s.why.empty()) item["not_split_because"] = s.why;
    items.push_back(item);
    report.notes.push_back(s.parts > 1 ? format("region %lld (%lld tets with its margin) split into %d parts "
                                                "(cut %d time%s); %lld tets around tangled or poor ones stay together",
                                                static_cast<long long>(s.region), static_cast<long long>(s.tets), s.parts,
                                                s.tries, s.tries == 1 ? "" : "s", static_cast<long long>(s.largest_cluster))
                                       : format("region %lld (%lld tets with its margin) not split: %s",
                                                static_cast<long long>(s.region), static_cast<long long>(s.tets),
                                                s.why.c_str()));
  }
  report.stats["split_regions"] = items;
  report.stats["cut_faces"] = split.cut_faces;
}

}  // namespace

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
  const auto planned = options.margin == 0 ? region
                       : options.own_margins ? regions_with_own_margins(mesh, region, options.margin, comm, &topo)
                                             : regions_with_margin(mesh, region, options.margin, comm, &topo);
  const int parts = options.plan.parts > 0 ? options.plan.parts : comm.size();
  if (options.split.split_above > 0) phase(clock, "split");
  const auto split = split_oversized_regions(mesh, region, planned, parts, options.split, comm, topo);
  record_split(mesh, split, report);
  if (options.split.split_above > 0) phase(clock, "plan");
  const auto plan = plan_repartition(mesh, split.planned, comm, options.plan, &topo);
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
  const int cut = split.regions_cut();
  report.summary = format("every region on one rank (%s plan, %lld tets moved%s); imbalance: tets %.3f, nodes %.3f, work %.3f",
                          plan.method.c_str(), static_cast<long long>(plan.moving),
                          cut > 0 ? format(", %d regions split", cut).c_str() : "", plan.tet_imbalance,
                          plan.node_imbalance, plan.work_imbalance);
  return report;
}

namespace {

// Fills without a spec keep the mesh at its ReferenceTets, set here the first time: each aims
// at the tets it removes times the reference over the tets now, within kMaxCountScale either
// way (most of a drift is undone over a few steps, and no fill strays far from its count).
constexpr double kMaxCountScale = 1.1;
double count_scale(Mesh& mesh, const Comm& comm) {
  const std::int64_t now = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  if (mesh.reference_tets <= 0) mesh.reference_tets = now;
  return std::clamp(static_cast<double>(mesh.reference_tets) / static_cast<double>(now), 1 / kMaxCountScale,
                    kMaxCountScale);
}

}  // namespace

void validate(const RemeshOptions& options) {
  require_range(ranges::max_enlarge, options.max_enlarge);
  require_range(ranges::max_sliver, options.fill.max_sliver);
  require_range(ranges::max_skewness, options.fill.max_skewness);
  require_range(ranges::sigma, options.fill.sigma);
  require_range(ranges::size_factor, options.fill.size_factor);
  require_range(ranges::fill_threads, options.fill.threads);
  require_range(ranges::feature_angle, options.walls.feature_angle);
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
  filler.start_stage();
  RemeshOptions scaled = options;
  if (!spec) scaled.count_scale = count_scale(mesh, comm);
  const auto reports = comm.agree([&] { return remesh_regions(mesh, region, scaled, spec, filler, geometry); });
  if (topology) topology->invalidate();

  StageReport report = fill_report(reports, comm, options, threads);
  if (cad) {
    report.stats["cad"] = cad->json();
    report.notes.push_back(cad->summary(geometry->file().string()));
  }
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

void validate(const BalanceOptions& options) { require_range(ranges::threshold, options.threshold); }

StageReport balance_stage(Mesh& mesh, const Comm& comm, const BalanceOptions& options, Stopwatch* clock,
                          Topology* topology) {
  validate(options);
  phase(clock, "balance");
  drop_split_arrays(mesh);  // the cycle is over, and with it any cut's second pass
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
