#pragma once
// The six stages of a remeshing cycle as library calls on a mesh in memory: mark -> colour ->
// repartition -> fill -> merge -> balance. Each takes the mesh, the communicator and its
// options, checks that the mesh is fit for it (the arrays the stage before writes), does its
// work and returns a report: the line a tool prints and the figures it writes as --stats.
// The separate tools (tools/) and remesh-cycle (libremesh/cycle) are both thin callers of
// these, so the two paths cannot drift apart. All collective; every error is a
// CollectiveError, raised on every rank. `topology`: the caller's topology of the mesh as it
// is (remesh-cycle shares one across the stages), else each stage builds its own; a stage
// that changes the mesh invalidates it.
#include <string>
#include <vector>

#include "comm.hpp"
#include "json.hpp"
#include "mark.hpp"
#include "merge.hpp"
#include "mesh.hpp"
#include "remesh_regions.hpp"
#include "repartition.hpp"
#include "sizing.hpp"
#include "split.hpp"
#include "stopwatch.hpp"

namespace remesh {

struct StageReport {
  std::string summary;             // one line: what the stage did
  std::vector<std::string> notes;  // more lines worth a user's eye (a region too large for a fair share)
  Json stats;                      // the stage's figures; a tool adds its timings and memory
};

// Options checked by the library, not the command line: each validate() throws OptionError
// naming the option (the flag of the same name) and the range it must be in. The ranges are
// listed once, here; the tools' --help shows them (range_text).
struct OptionRange {
  const char* option;  // the flag, without its dashes
  double lo, hi;
};
namespace ranges {
inline constexpr OptionRange min_angle{"min-angle", 0, 60}, max_sliver{"max-sliver", 1, 1e6},
    max_skewness{"max-skewness", 1, 1e6}, sigma{"sigma", 1, 100}, grow{"grow", 0, kMaxRoom},
    max_volume_change{"max-volume-change", 1e-12, 1e6}, tolerance{"tolerance", 1, 10}, margin{"margin", 0, 20},
    max_enlarge{"max-enlarge", 0, 20}, size_factor{"size-factor", 0.1, 2}, fill_threads{"fill-threads", 0, 1024},
    feature_angle{"feature-angle", 1, 179}, threshold{"threshold", 1, 100}, split_above{"split-above", 0, 100},
    split_min_parts{"split-min-parts", 2, 1024}, split_min_tets{"split-min-tets", 0, 1e15};
}  // namespace ranges
std::string range_text(const OptionRange& range);  // "[lo, hi]"
void validate(const MarkOptions& options);

StageReport mark_stage(Mesh& mesh, const Comm& comm, const MarkOptions& options, const SizeSpec* spec,
                       Stopwatch* clock = nullptr, Topology* topology = nullptr);

// The second pass over the cuts of split regions (split.hpp): RemeshMark on the tets within
// kNearCutLayers node layers of a RegionCut node, and on them alone. Balance drops RegionCut.
constexpr int kNearCutLayers = 1;
StageReport near_cuts_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock = nullptr, Topology* topology = nullptr);

StageReport colour_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock = nullptr, Topology* topology = nullptr);

struct RepartitionStageOptions {
  RepartitionOptions plan;
  // Node layers kept around each region on its rank, so that the fill's enlargements stay there.
  int margin = 3;
  // Each region keeps a margin of its own (regions_with_own_margins) instead of regions whose
  // margins touch going to one rank together: for the last pass over the cuts, whose regions
  // lie along them close to each other and are valid as they are.
  bool own_margins = false;
  SplitOptions split;
};
void validate(const RepartitionStageOptions& options);

StageReport repartition_stage(Mesh& mesh, const Comm& comm, const RepartitionStageOptions& options,
                              Stopwatch* clock = nullptr, Topology* topology = nullptr);

void validate(const RemeshOptions& options);

// Leaves the mesh without ghosts and with the new entities' global ids -1 (merge_stage's
// input). `filler`: the one filler (Gmsh session) of the run. MeshSize is set from the spec
// (or computed where missing) first, unless `mesh_size_current`: it already holds the spec's
// sizes at every node (mark set them from the same spec on the same points). `geometry`: the
// CAD for options.walls, matched to the mesh's patches here (options.cad, cad_match.hpp); the
// match is a note of the report and its "cad" figures.
StageReport fill_stage(Mesh& mesh, const Comm& comm, const RemeshOptions& options, const SizeSpec* spec,
                       HoleFiller& filler, Stopwatch* clock = nullptr, bool mesh_size_current = false,
                       Topology* topology = nullptr, Geometry* geometry = nullptr);

// Numbers the fill's new entities, rebuilds the ghosts and checks what the cycle changed and
// every interface between ranks (changed_scope; remesh-check checks everything): an invalid
// mesh is an error. `from`: merge_filled's.
StageReport merge_stage(Mesh& mesh, const Comm& comm, Stopwatch* clock = nullptr, Topology* topology = nullptr,
                        FilledPieces from = FilledPieces::Read);

struct BalanceOptions {
  double threshold = 1.10;  // imbalance (max / mean of owned tets or nodes) above which to repartition
  bool force = false;       // repartition whatever the imbalance
};
void validate(const BalanceOptions& options);

StageReport balance_stage(Mesh& mesh, const Comm& comm, const BalanceOptions& options, Stopwatch* clock = nullptr,
                          Topology* topology = nullptr);

}  // namespace remesh
