#pragma once
// Is a distributed mesh valid, and how good is it? Validity as remesh-check defines it:
// positive volumes (exact), conforming faces, boundary faces matched one-to-one by triangles,
// and pieces consistent (ghost layer complete and correct). Shared-node coordinates and
// owned-id uniqueness are already enforced when a mesh is read (read_pvtu).
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "comm.hpp"
#include "json.hpp"
#include "mesh.hpp"
#include "topology.hpp"

namespace remesh {

struct QualityThresholds {
  double min_angle = 1.0;  // degrees: boundary triangles below are poor
  double max_sliver = 5.0;
  double max_skewness = 10.0;
};

struct Histogram {
  std::vector<double> edges;  // bin k holds values in [edges[k], edges[k+1]); last bin open
  std::vector<std::int64_t> counts;
  void add(double value);
  void absorb(const Histogram& other);  // adds its counts (the same edges)
  void reduce(const Comm& comm);
  Json to_json() const;
};

struct QualityStats {
  std::int64_t tets = 0, triangles = 0;
  double volume = 0;  // sum of the owned tets' signed volumes
  double min_volume = 0, min_dihedral = 180, max_dihedral = 0;
  double min_angle = 180, max_sliver = 1, max_skewness = 1;
  std::int64_t poor_angle = 0, poor_sliver = 0, poor_skewness = 0, non_positive = 0;
  Histogram dihedral, sliver, skewness, angle;
};

struct CheckReport {
  std::int64_t nodes = 0, owned_tets = 0, ghost_tets = 0, owned_triangles = 0;
  bool whole_mesh = true;        // false: only a scope was checked (changed_scope)
  std::int64_t checked_tets = 0;  // owned tets looked at; the quality figures are theirs
  std::int64_t problems = 0;          // global count
  std::vector<std::string> examples;  // on rank 0: the first problems of each rank
  QualityStats quality;
  bool valid() const { return problems == 0; }
  Json to_json() const;
};

// `topology`: the caller's topology of this mesh state, else one is built. `scope`: per local
// tet (ghosts included), whether to look at it, as changed_scope makes it; empty, the whole
// mesh. Collective.
CheckReport check_mesh(const Mesh& mesh, const Comm& comm, const QualityThresholds& thresholds = {},
                       std::size_t examples_per_rank = 10, Topology* topology = nullptr,
                       std::span<const std::uint8_t> scope = {});

// What a cycle can have made invalid, for check_mesh's scope: the tets with an id at or above
// `first_new_cell` (what the fill made, as merge numbered it), and every tet sharing a node with
// one of them or with a ghost tet (the faces around the fill, and every interface between
// ranks). The rest is as it was in a mesh that was valid and is not looked at again (the
// whole mesh's check was the cycle's largest stage). The same on every copy. Collective.
std::vector<std::uint8_t> changed_scope(const Mesh& mesh, const Comm& comm, GlobalId first_new_cell,
                                        Topology& topology);

// Global number of owned tets with non-positive volume (exact predicate). Collective.
std::int64_t count_inverted(const Mesh& mesh, const Comm& comm);

// Reorders the nodes of owned and ghost tets with negative volume so they become positive.
// Returns how many were flipped on this rank.
std::int64_t orient_tets(Mesh& mesh);

// Order-independent digest of the owned content of a distributed mesh: every owned tet and
// triangle with its id, its nodes' ids and coordinates, and all arrays' bytes (RemeshHistory
// not included). Equal digests mean the same global mesh, whatever the partition and the
// local order. Collective.
std::uint64_t content_digest(const Mesh& mesh, const Comm& comm);

}  // namespace remesh
