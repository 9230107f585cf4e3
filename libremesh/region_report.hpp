#pragma once
// What became of one region in the fill stage: its report, the stage's totals over all of
// them, the transport of reports to rank 0 and their --stats JSON. Every record here lists its
// fields once (each_field in the .cpp), with the name the JSON gives them; the transport and
// the JSON both walk that list, so a field added to it reaches both.
#include <array>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "comm.hpp"
#include "fill.hpp"
#include "json.hpp"
#include "mesh.hpp"
#include "walls.hpp"

namespace remesh {

// How a region's fill was accepted: every tet within the quality limits, or the best valid
// attempt, no worse than the tets it replaced; or no fill was, and the region's tets, all
// valid, stay as they were (a far-field floor region whose every fill had a worse tet than
// the mesher's own on the same wall triangles).
enum class Acceptance { Limits, NoWorse, KeptAsItWas };
const char* acceptance_name(Acceptance acceptance);  // "limits", "no worse", "kept as it was"

// A set of edges' lengths: 10th percentile, mean, 90th percentile (0 for none).
struct EdgeLengths {
  double p10 = 0, mean = 0, p90 = 0;
  bool operator==(const EdgeLengths&) const = default;
};
// The lengths of the tets' edges, each edge once per tet it is in (the tets' own sizes).
EdgeLengths edge_lengths(std::vector<double> lengths);

struct RegionReport {
  GlobalId id = -1;
  std::vector<GlobalId> absorbed;  // regions an enlargement reached and filled with this one
  std::int64_t tets_in = 0;        // removed, enlargement included
  std::int64_t tets_out = 0, new_nodes = 0;
  double implied_tets = 0;  // what the target implies for the hole (FilledHole::implied_tets)
  // The edges of the removed tets in the last valid mesh and of the new tets.
  EdgeLengths removed_edges, created_edges;
  int enlargements = 0;
  std::int64_t wall_triangles = 0;  // of the final hole's boundary: 0 for a hole in free volume
  std::vector<std::string> failures;  // why each failed attempt failed
  double seconds = 0;
  double min_dihedral = 180, max_sliver = 1, max_skewness = 1;
  double mean_radius_ratio = 1, size_conformity = 1;  // of the accepted fill (fill.hpp)
  double edge_ratio_mean = 0, edge_ratio_spread = 0;  // new edges against the target (fill.hpp)
  std::int64_t new_edges = 0;
  double size_ratio_mean = 0, size_ratio_spread = 0;  // new tets by the size criterion (fill.hpp)
  std::int64_t sized_tets = 0;
  std::vector<SizeTry> size_tries;  // of the accepted fill (fill.hpp)
  Acceptance acceptance = Acceptance::Limits;  // KeptAsItWas: tets_in == tets_out, the same tets
  ReplacedQuality replaced;  // of the removed tets, when the fill was past the limits
  Filler filler = Filler::Gmsh;                  // the backend of the accepted fill
  FillAlgorithm algorithm = FillAlgorithm::Hxt;  // its Gmsh algorithm, if Gmsh made it
  std::string why;                               // why that backend (FilledHole::why)
  std::array<double, 3> lo{}, hi{};  // box of the filled hole
  bool walls_remeshed = false;
  WallReport walls;  // when they were
  bool operator==(const RegionReport&) const = default;
};

// Every rank's reports on rank 0 (with the rank that filled each), sorted by region id; empty
// elsewhere. Collective.
std::vector<std::pair<int, RegionReport>> gather_reports(const std::vector<RegionReport>& reports, const Comm& comm);

// One region in the fill's --stats region_list: every field by its name, and the rank.
Json to_json(const RegionReport& report, int rank);

// The fill stage's figures over all regions. A region kept as it was removed and made
// nothing: it is counted apart and not in the fill's tets, quality and size figures.
class RegionTotals {
 public:
  void add(const RegionReport& r);
  // The stage's --stats members (the region list aside); the walls' with --remesh-walls
  // (`walls_asked`) or when a fold was repaired.
  void put(Json& stats, bool walls_asked) const;
  // The stage's summary line; `cgal_asked`: --filler cgal.
  std::string summary(bool cgal_asked, bool walls_asked) const;
  std::int64_t regions() const { return regions_; }
  std::int64_t tets_out() const { return tets_out_; }
  std::int64_t wall_regions() const { return wall_regions_; }

 private:
  // A ratio's mean and standard deviation pooled over regions from theirs.
  struct PooledRatio {
    double sum = 0, squares = 0;
    std::int64_t count = 0;
    void add(double mean, double spread, std::int64_t n);
    double mean() const;
    double spread() const;
  };
  // Regions of this many removed tets or more, whose created / removed the stats give as a range
  // (smaller ones are mostly their boundary's tets).
  static constexpr std::int64_t kLargeRegion = 1000;
  std::int64_t regions_ = 0, tets_in_ = 0, tets_out_ = 0, new_nodes_ = 0, enlargements_ = 0, by_cgal_ = 0;
  double implied_ = 0;
  std::int64_t large_regions_ = 0;
  double large_ratio_lo_ = 0, large_ratio_hi_ = 0;
  double min_dihedral_ = 180, max_sliver_ = 1, max_skewness_ = 1, radius_ratio_ = 0, conforming_ = 0;
  PooledRatio edge_ratio_, size_ratio_;
  std::int64_t no_worse_ = 0;
  double no_worse_sliver_ = 1, no_worse_skewness_ = 1, replaced_sliver_ = 1, replaced_skewness_ = 1;
  std::int64_t kept_ = 0, kept_tets_ = 0;
  double kept_sliver_ = 1, kept_skewness_ = 1;
  std::int64_t wall_regions_ = 0, walls_in_ = 0, walls_out_ = 0, unfolded_ = 0;
  double wall_distance_ = 0, wall_shift_ = 0, wall_conforming_ = 0, wall_min_ratio_ = 0, wall_max_ratio_ = 0;
  double wall_volume_change_ = 0;
};

}  // namespace remesh
