#pragma once
// One remeshing cycle in one process, on the mesh in memory: mark -> colour -> repartition ->
// fill -> merge -> balance (libremesh/stages), straight to balance when mark finds nothing
// (mesh motion alone). What the separate tools do through files, with the same functions, so
// that a stage's mesh here is the mesh its tool would write (remesh-cycle --keep).
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "comm.hpp"
#include "fill.hpp"
#include "mesh.hpp"
#include "sizing.hpp"
#include "stages.hpp"
#include "stopwatch.hpp"
#include "topology.hpp"

namespace remesh {

struct CycleOptions {
  MarkOptions mark;  // the intersection check runs whenever the mesh has Displacement
  RepartitionStageOptions repartition;
  RemeshOptions fill;
  BalanceOptions balance;
};
void validate(const CycleOptions& options);

struct CycleStage {
  std::string name;  // "mark", "colour", "repartition", "fill", "merge", "balance"
  StageReport report;
  double seconds = 0;  // wall, the slowest rank
};

// Called after each stage with the mesh as that stage left it. Collective.
using StageDone = std::function<void(const CycleStage& stage, Mesh& mesh)>;

// Every stage run_cycle may run, in order: the passes over a split region's cuts are
// "cut-mark" to "cut-merge", then "cut2-mark" to "cut2-merge".
std::vector<std::string> cycle_stage_names();

// Runs the cycle on `mesh` (a valid distributed mesh with ghosts; `spec` attached to it, or
// null for the mesh's MeshSize). `filler` is the run's one hole filler, made from
// options.fill.fill. Returns the stages run, in order. Collective; a stage's failure is a
// CollectiveError naming the stage.
// With options.fill.walls.remesh, mark judges wall triangles by size too, and `geometry` is the
// CAD new wall nodes are put on (or null: the old walls). `halos`: the mesh's, if the reader
// built them (read_pvtu), so that mark does not build them again.
std::vector<CycleStage> run_cycle(Mesh& mesh, const Comm& comm, const CycleOptions& options, const SizeSpec* spec,
                                  HoleFiller& filler, Stopwatch* clock = nullptr, const StageDone& done = {},
                                  Geometry* geometry = nullptr, std::optional<Halos> halos = std::nullopt);

}  // namespace remesh
