#include <catch2/catch.hpp>

#include <algorithm>
#include <map>

#include <nlohmann/json.hpp>

#include "check.hpp"
#include "cycle.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "move.hpp"
#include "partition.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

Mesh demo_mesh(const Comm& comm) {
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  return mesh;
}

// One step of the store's drop: it inverts tets next to the store from the first step on.
RigidMotion drop(double centre_z) {
  return RigidMotion{3, {0, 0, -0.05}, 1.5, {0, 1, 0}, {1.5, 0, centre_z}, 0.0, {}};
}

CycleOptions deterministic() {
  CycleOptions options;
  options.fill.fill.algorithm = FillAlgorithm::Delaunay;  // HXT differs from run to run
  return options;
}

}  // namespace

TEST_CASE("every stage's mesh in the cycle is the one its tool makes from the last tool's file",
          "[Parallel][cycle]") {
  Comm comm;
  const auto folder = test::scratch_folder(comm, "cycle-files");
  Mesh moved = demo_mesh(comm);
  move_patch(moved, drop(0.0), comm);
  write_pvtu(moved, folder + "/moved.pvtu", comm);
  const auto options = deterministic();
  // One filler per path, as one process per path: a filler starts each fill from the size
  // factor its earlier fills measured.
  HoleFiller filler(options.fill.fill), filler_of_the_tool(options.fill.fill);

  // In memory, from the mesh as a tool reads it.
  Mesh mesh = read_pvtu(folder + "/moved.pvtu", comm, PieceCount::OnePerRank);
  std::vector<std::pair<std::string, std::uint64_t>> in_memory;
  run_cycle(mesh, comm, options, nullptr, filler, nullptr, [&](const CycleStage& stage, Mesh& now) {
    in_memory.emplace_back(stage.name, content_digest(now, comm));
  });
  // Six stages, five more over the cut where a region was split (on more than one rank), and
  // five more again where that pass split too.
  REQUIRE((in_memory.size() == 6 || (comm.size() > 1 && (in_memory.size() == 11 || in_memory.size() == 16))));

  // Through files, as the tools run: each stage reads what the one before wrote.
  std::string previous = folder + "/moved.pvtu";
  auto through_file = [&](const std::string& name, Validation validation, auto&& stage) {
    Mesh read = read_pvtu(previous, comm, PieceCount::OnePerRank, validation);
    stage(read);
    previous = folder + "/" + name + ".pvtu";
    write_pvtu(read, previous, comm);
    return content_digest(read_pvtu(previous, comm, PieceCount::OnePerRank, Validation::Unnumbered), comm);
  };
  MarkOptions marking = options.mark;
  marking.motion = true;
  std::vector<std::pair<std::string, std::uint64_t>> by_files;
  auto pass = [&](const std::string& prefix, const RepartitionStageOptions& repartition) {
    by_files.emplace_back(prefix + "colour", through_file(prefix + "colour", Validation::Full,
                                                          [&](Mesh& m) { colour_stage(m, comm); }));
    by_files.emplace_back(prefix + "repartition", through_file(prefix + "repartition", Validation::Full, [&](Mesh& m) {
                            repartition_stage(m, comm, repartition);
                          }));
    by_files.emplace_back(prefix + "fill", through_file(prefix + "fill", Validation::Full, [&](Mesh& m) {
                            fill_stage(m, comm, options.fill, nullptr, filler_of_the_tool);
                          }));
    by_files.emplace_back(prefix + "merge", through_file(prefix + "merge", Validation::Unnumbered,
                                                         [&](Mesh& m) { merge_stage(m, comm); }));
  };
  by_files.emplace_back("mark", through_file("mark", Validation::Full, [&](Mesh& m) { mark_stage(m, comm, marking, nullptr); }));
  pass("", options.repartition);
  RepartitionStageOptions last = options.repartition;  // remesh-repartition --split-above 0 --own-margins
  last.split.split_above = 0;
  last.own_margins = true;
  for (const auto& [prefix, repartition] : {std::pair{"cut-", options.repartition}, std::pair{"cut2-", last}}) {
    if (!read_pvtu(previous, comm, PieceCount::OnePerRank).node_fields.find(kRegionCut)) break;
    const std::string mark = std::string(prefix) + "mark";
    by_files.emplace_back(mark, through_file(mark, Validation::Full, [&](Mesh& m) { near_cuts_stage(m, comm); }));
    pass(prefix, repartition);
  }
  by_files.emplace_back("balance", through_file("balance", Validation::Full,
                                                [&](Mesh& m) { balance_stage(m, comm, options.balance); }));
  CHECK(in_memory == by_files);
}

TEST_CASE("three motion and cycle steps in memory stay valid; the regions do not depend on the rank count",
          "[Parallel][cycle]") {
  Comm comm;
  Comm self(MPI_COMM_SELF);
  const auto options = deterministic();
  HoleFiller filler(options.fill.fill);
  // The regions of the first step, by tet id, as one rank alone finds them.
  std::map<GlobalId, std::int64_t> alone;
  if (comm.rank() == 0) {
    Mesh mesh = demo_mesh(self);
    move_patch(mesh, drop(0.0), self);
    run_cycle(mesh, self, options, nullptr, filler, nullptr, [&](const CycleStage& stage, Mesh& now) {
      if (stage.name != "colour") return;
      const auto region = region_ids(now);
      alone = test::by_global_id(now, self, [&](std::size_t t) { return region[t]; });
    });
  }
  Mesh mesh = demo_mesh(comm);
  double centre_z = 0;
  for (int step = 1; step <= 3; ++step) {
    move_patch(mesh, drop(centre_z), comm);
    centre_z -= 0.05;
    std::vector<std::string> names;
    std::map<GlobalId, std::int64_t> regions;
    const auto stages = run_cycle(mesh, comm, options, nullptr, filler, nullptr, [&](const CycleStage& stage, Mesh& now) {
      names.push_back(stage.name);
      if (stage.name != "colour") return;
      const auto region = region_ids(now);
      regions = test::by_global_id(now, comm, [&](std::size_t t) { return region[t]; });
    });
    const std::vector<std::string> one_pass{"mark", "colour", "repartition", "fill", "merge", "balance"};
    const std::vector<std::string> with_cut{"mark",      "colour",     "repartition",     "fill",     "merge", "cut-mark",
                                            "cut-colour", "cut-repartition", "cut-fill", "cut-merge", "balance"};
    auto with_two_cuts = with_cut;
    with_two_cuts.insert(with_two_cuts.end() - 1,
                         {"cut2-mark", "cut2-colour", "cut2-repartition", "cut2-fill", "cut2-merge"});
    CHECK((names == one_pass || names == with_cut || names == with_two_cuts));
    CHECK(check_mesh(mesh, comm).valid());
    if (step == 1 && comm.rank() == 0) CHECK(regions == alone);
    // The fill's intermediate state does not escape: every entity numbered, ghosts rebuilt.
    CHECK(std::count(mesh.tet_gid.begin(), mesh.tet_gid.end(), -1) == 0);
    CHECK(std::count(mesh.node_gid.begin(), mesh.node_gid.end(), -1) == 0);
  }
}

TEST_CASE("where the pass over a cut splits again, a last pass goes over its cuts without splitting",
          "[Parallel][cycle]") {
  Comm comm;
  if (comm.size() == 1) return;  // nothing is split on one rank
  auto options = deterministic();
  options.repartition.split.min_tets = 0;  // the demo's regions are far smaller than worth splitting
  options.repartition.split.min_parts = 2;
  HoleFiller filler(options.fill.fill);
  Mesh mesh = demo_mesh(comm);
  move_patch(mesh, drop(0.0), comm);
  std::map<std::string, int> regions_cut;
  run_cycle(mesh, comm, options, nullptr, filler, nullptr, [&](const CycleStage& stage, Mesh&) {
    const auto stats = nlohmann::json::parse(stage.report.stats.dump());
    if (!stats.contains("split_regions")) return;
    int& cut = regions_cut[stage.name];
    for (const auto& s : stats["split_regions"]) cut += s["parts"].get<int>() > 1;
  });
  // The pass over the first cut is most of the first pass's region, so it is split too.
  REQUIRE(regions_cut["repartition"] > 0);
  REQUIRE(regions_cut["cut-repartition"] > 0);
  REQUIRE(regions_cut.count("cut2-repartition") == 1);
  CHECK(regions_cut["cut2-repartition"] == 0);
  CHECK(check_mesh(mesh, comm).valid());
  CHECK_FALSE(mesh.node_fields.find(kRegionCut));
}
