#include "cycle.hpp"

#include <chrono>
#include <iterator>
#include <string>

namespace remesh {

void validate(const CycleOptions& options) {
  validate(options.mark);
  validate(options.repartition);
  validate(options.fill);
  validate(options.balance);
}

namespace {

// The passes over the cuts of the regions the repartition split: the tets around them
// remeshed as regions of their own, so that nothing shows where a cut ran. The first may split
// again (around many cuts its region is most of the split region's, docs/design.md "Split");
// the last never does: a part's fill accepts poor tets next to its cut because a later pass
// remeshes them, and after the last there is none.
constexpr int kCutPasses = 2;
constexpr const char* kPassStages[] = {"mark", "colour", "repartition", "fill", "merge"};

std::string cut_pass_prefix(int pass) { return pass == 1 ? "cut-" : "cut" + std::to_string(pass) + "-"; }

template <class Stage>
void remesh_near_cuts(Mesh& mesh, const Comm& comm, const CycleOptions& options, const SizeSpec* spec,
                      HoleFiller& filler, Stopwatch* clock, Topology& topology, Geometry* geometry, Stage&& stage) {
  for (int pass = 1; pass <= kCutPasses && mesh.node_fields.find(kRegionCut); ++pass) {
    const std::string name = cut_pass_prefix(pass);
    RepartitionStageOptions repartition = options.repartition;
    if (pass == kCutPasses) {
      repartition.split.split_above = 0;
      repartition.own_margins = true;  // its regions lie along the cuts, and their margins joined them
    }
    stage(name + "mark", [&] { return near_cuts_stage(mesh, comm, clock, &topology); });
    stage(name + "colour", [&] { return colour_stage(mesh, comm, clock, &topology); });
    stage(name + "repartition", [&] { return repartition_stage(mesh, comm, repartition, clock, &topology); });
    stage(name + "fill",
          [&] { return fill_stage(mesh, comm, options.fill, spec, filler, clock, true, &topology, geometry); });
    stage(name + "merge", [&] { return merge_stage(mesh, comm, clock, &topology, FilledPieces::InMemory); });
  }
}

}  // namespace

std::vector<std::string> cycle_stage_names() {
  std::vector<std::string> names(std::begin(kPassStages), std::end(kPassStages));
  for (int pass = 1; pass <= kCutPasses; ++pass)
    for (const char* stage : kPassStages) names.push_back(cut_pass_prefix(pass) + stage);
  names.push_back("balance");
  return names;
}

std::vector<CycleStage> run_cycle(Mesh& mesh, const Comm& comm, const CycleOptions& options, const SizeSpec* spec,
                                  HoleFiller& filler, Stopwatch* clock, const StageDone& done,
                                  Geometry* geometry, std::optional<Halos> halos) {
  validate(options);
  std::vector<CycleStage> stages;
  auto stage = [&](const std::string& name, auto&& work) {
    const auto start = std::chrono::steady_clock::now();
    CycleStage finished;
    finished.name = name;
    try {
      finished.report = work();
    } catch (const OptionError&) {
      throw;
    } catch (const CollectiveError& e) {
      throw CollectiveError(name + ": " + e.what());
    }
    if (clock) clock->stop();  // the stage's last phase is printed before its summary
    finished.seconds = comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    stages.push_back(std::move(finished));
    if (done) done(stages.back(), mesh);
  };

  // Mark, colour and repartition's plan see the same tets, as do merge's check and balance.
  Topology topology = halos ? Topology(mesh, comm, std::move(*halos)) : Topology(mesh, comm);
  MarkOptions mark = options.mark;
  mark.motion = mark.motion || mesh.node_fields.find(kDisplacement) != nullptr;
  mark.walls = mark.walls || options.fill.walls.remesh;
  std::int64_t marked = 0;
  stage("mark", [&] {
    auto report = mark_stage(mesh, comm, mark, spec, clock, &topology);
    std::int64_t here = 0;
    if (const Field* marks = mesh.tet_fields.find(kRemeshMark))
      for (std::size_t t = 0; t < mesh.num_tets(); ++t)
        here += mesh.tet_ghost[t] == kOwned && marks->value(t) != 0;
    marked = comm.sum(here);
    return report;
  });
  if (marked > 0) {
    stage("colour", [&] { return colour_stage(mesh, comm, clock, &topology); });
    stage("repartition", [&] { return repartition_stage(mesh, comm, options.repartition, clock, &topology); });
    // Mark left MeshSize from this spec on these points (repartition moves nodes, not points).
    stage("fill", [&] { return fill_stage(mesh, comm, options.fill, spec, filler, clock, true, &topology, geometry); });
    stage("merge", [&] { return merge_stage(mesh, comm, clock, &topology, FilledPieces::InMemory); });
    if (mesh.node_fields.find(kRegionCut)) remesh_near_cuts(mesh, comm, options, spec, filler, clock, topology, geometry, stage);
  }
  stage("balance", [&] { return balance_stage(mesh, comm, options.balance, clock, &topology); });
  return stages;
}

}  // namespace remesh
