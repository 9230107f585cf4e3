#include "check.hpp"

#include <algorithm>
#include <limits>
#include <sstream>
#include <unordered_map>

#include "adjacency.hpp"
#include "cores.hpp"
#include "halo.hpp"
#include "predicates.hpp"
#include "quality.hpp"

namespace remesh {

void Histogram::add(double value) {
  if (counts.size() != edges.size()) counts.assign(edges.size(), 0);
  std::size_t bin = 0;
  while (bin + 1 < edges.size() && !(value < edges[bin + 1])) ++bin;
  ++counts[bin];
}

void Histogram::absorb(const Histogram& other) {
  if (counts.size() != edges.size()) counts.assign(edges.size(), 0);
  for (std::size_t k = 0; k < other.counts.size() && k < counts.size(); ++k) counts[k] += other.counts[k];
}

void Histogram::reduce(const Comm& comm) {
  if (counts.size() != edges.size()) counts.assign(edges.size(), 0);
  for (auto& c : counts) c = comm.sum(c);
}

Json Histogram::to_json() const {
  Json out;
  out["bin_lower_edges"] = edges;
  out["counts"] = counts;
  return out;
}

namespace {

std::string where(const Mesh& mesh, LocalId n) {
  std::ostringstream s;
  s.precision(9);
  const auto p = mesh.point(n);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

std::string tet_name(const Mesh& mesh, std::size_t t) {
  std::ostringstream s;
  s << "tet " << mesh.tet_gid[t] << " (nodes";
  for (auto n : mesh.tet(t)) s << " " << mesh.node_gid[n];
  s << ") at " << where(mesh, mesh.tet(t)[0]);
  return s.str();
}

class Problems {
 public:
  explicit Problems(std::size_t keep) : keep_(keep) {}
  std::size_t keep() const { return keep_; }
  void add(const std::string& text) {
    if (examples_.size() < keep_) examples_.push_back(text);
    ++count_;
  }
  // Another's problems after this one's (a block of a parallel loop, in block order).
  void absorb(const Problems& later) {
    for (const auto& text : later.examples_)
      if (examples_.size() < keep_) examples_.push_back(text);
    count_ += later.count_;
  }
  std::int64_t count() const { return count_; }
  const std::vector<std::string>& examples() const { return examples_; }

 private:
  std::size_t keep_;
  std::int64_t count_ = 0;
  std::vector<std::string> examples_;
};

// Whether a tet or a triangle is to be looked at: all of them without a scope; with one, the
// tets in it and the triangles on a node of such a tet.
class Scope {
 public:
  Scope(const Mesh& mesh, std::span<const std::uint8_t> tets) : tets_(tets) {
    if (tets_.empty()) return;
    node_in_.assign(mesh.num_nodes(), 0);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (tets_[t])
        for (auto n : mesh.tet(t)) node_in_[n] = 1;
  }
  bool whole() const { return tets_.empty(); }
  bool tet(std::size_t t) const { return tets_.empty() || tets_[t]; }
  bool node(LocalId n) const { return tets_.empty() || node_in_[n]; }
  bool tri(const Mesh& mesh, std::size_t s) const {
    if (tets_.empty()) return true;
    for (auto n : mesh.tri(s))
      if (node_in_[n]) return true;
    return false;
  }
  // For a part of the mesh: the face neighbours check_faces() asks about, across the faces of
  // the tets in scope and behind the triangles in scope (faces of the nodes flagged here).
  std::vector<LocalId> face_neighbours(const Mesh& mesh, int threads) const {
    auto nodes = node_in_;
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (tri(mesh, s))
        for (auto n : mesh.tri(s)) nodes[n] = 1;
    return remesh::face_neighbours(mesh, nodes, threads);
  }

 private:
  std::span<const std::uint8_t> tets_;
  std::vector<std::uint8_t> node_in_;
};

// check_faces() for the faces of one tet.
void check_tet_faces(const Mesh& mesh, const std::vector<LocalId>& neighbour, const std::vector<std::uint8_t>& covered,
                     const Scope& scope, std::size_t t, Problems& problems) {
  if (mesh.tet_ghost[t] != kOwned || !scope.tet(t)) return;
  for (int f = 0; f < 4; ++f) {
    const LocalId other = neighbour[4 * t + f];
    if (other == kNonManifold) {
      problems.add("face " + std::to_string(f) + " of " + tet_name(mesh, t) + " is shared by three or more tets");
    } else if (other == kNoNeighbour) {
      if (covered[4 * t + f] == 0)
        problems.add("face " + std::to_string(f) + " of " + tet_name(mesh, t) +
                     " has no neighbour and no boundary triangle");
    } else if (mesh.tet_ghost[other] != kOwned || !scope.tet(static_cast<std::size_t>(other)) ||
               t < static_cast<std::size_t>(other)) {
      // A face between two owned tets in scope is looked at once, from the first of them (both
      // sides' exact signs doubled the cost of the check's largest part).
      const auto face = tet_face(mesh, t, f);
      const LocalId mine = mesh.tet(t)[f];
      LocalId theirs = -1;
      for (auto n : mesh.tet(static_cast<std::size_t>(other)))
        if (n != face[0] && n != face[1] && n != face[2]) theirs = n;
      const auto a = mesh.point(face[0]), b = mesh.point(face[1]), c = mesh.point(face[2]);
      const int s_mine = orientation(a, b, c, mesh.point(mine));
      const int s_theirs = orientation(a, b, c, mesh.point(theirs));
      if (s_mine == 0 || s_theirs == 0 || s_mine == s_theirs)
        problems.add("face " + std::to_string(f) + " of " + tet_name(mesh, t) + " and tet " +
                     std::to_string(mesh.tet_gid[other]) + " do not lie on opposite sides of it");
    }
  }
}

// Every triangle a face of exactly one tet, every tet face shared by exactly two tets on
// opposite sides or covered by a triangle; the tets' faces looked at on `threads`.
void check_faces(const Mesh& mesh, const Csr& around, const std::vector<LocalId>& neighbour, const Scope& scope,
                 int threads, Problems& problems) {
  // Which tet face each triangle covers, and how many triangles cover each face.
  std::vector<std::uint8_t> covered(4 * mesh.num_tets(), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (!scope.tri(mesh, s)) continue;
    const auto v = mesh.tri(s);
    int face = -1;
    const LocalId t = find_tet_with_face(mesh, around, {v[0], v[1], v[2]}, &face);
    if (t < 0) {
      if (mesh.tri_ghost[s] == kOwned)
        problems.add("triangle " + std::to_string(mesh.tri_gid[s]) + " at " + where(mesh, v[0]) +
                     " is not a face of any tet");
      continue;
    }
    if (++covered[4 * static_cast<std::size_t>(t) + face] == 2 && mesh.tet_ghost[t] == kOwned)
      problems.add("boundary face of " + tet_name(mesh, static_cast<std::size_t>(t)) +
                   " is covered by more than one triangle");
    if (mesh.tri_ghost[s] == kOwned && neighbour[4 * static_cast<std::size_t>(t) + face] >= 0)
      problems.add("triangle " + std::to_string(mesh.tri_gid[s]) + " at " + where(mesh, v[0]) +
                   " lies on an interior face");
  }
  problems.absorb(parallel_reduce(
      threads, mesh.num_tets(), Problems(problems.keep()),
      [&](std::size_t begin, std::size_t end, Problems& found) {
        for (std::size_t t = begin; t < end; ++t) check_tet_faces(mesh, neighbour, covered, scope, t, found);
      },
      [](Problems& all, const Problems& found) { all.absorb(found); }));
}

// Every tet around a node of an owned tet must be here: compare the local count of tets
// around such a node with the number of owners' tets around it, summed at the node's home.
void check_ghost_layer(const Mesh& mesh, const Csr& around, const Comm& comm, const Scope& scope,
                       Problems& problems) {
  struct Note {
    GlobalId gid;
    std::int64_t owned;
  };
  std::vector<std::int64_t> owned_around(mesh.num_nodes(), 0);
  std::vector<bool> touches_owned(mesh.num_nodes(), false);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      for (auto n : mesh.tet(t)) {
        ++owned_around[n];
        touches_owned[n] = true;
      }
  std::vector<std::vector<Note>> notes(comm.size());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (owned_around[n] > 0 && scope.node(static_cast<LocalId>(n)))
      notes[home_rank(mesh.node_gid[n], comm.size())].push_back({mesh.node_gid[n], owned_around[n]});
  const auto at_home = comm.exchange(notes);
  std::unordered_map<GlobalId, std::int64_t> total;
  for (const auto& note : at_home.data) total[note.gid] += note.owned;
  std::vector<std::vector<Note>> answers(comm.size());
  for (int r = 0; r < comm.size(); ++r)
    for (const auto& note : at_home.from(r)) answers[r].push_back({note.gid, total[note.gid]});
  const auto back = comm.exchange(answers);
  std::unordered_map<GlobalId, LocalId> local;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) local.emplace(mesh.node_gid[n], static_cast<LocalId>(n));
  for (const auto& note : back.data) {
    const LocalId n = local.at(note.gid);
    const auto here = static_cast<std::int64_t>(around.row(n).size());
    if (here != note.owned)
      problems.add("ghost layer of piece " + std::to_string(comm.rank()) + " at node " + std::to_string(note.gid) +
                   " " + where(mesh, n) + ": " + std::to_string(here) + " tets present, " +
                   std::to_string(note.owned) + " exist");
  }
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] == kOwned || !scope.tet(t)) continue;
    bool shares = false;
    for (auto n : mesh.tet(t)) shares = shares || touches_owned[n];
    if (!shares)
      problems.add("ghost " + tet_name(mesh, t) + " in piece " + std::to_string(comm.rank()) +
                   " shares no node with an owned tet");
  }
}

QualityStats measure_quality(const Mesh& mesh, const QualityThresholds& limits, const Comm& comm, const Scope& scope,
                             int threads, Problems& problems) {
  QualityStats q;
  q.dihedral.edges = {0, 5, 10, 15, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110, 120, 135, 150, 165, 175};
  q.sliver.edges = {1, 1.25, 1.5, 2, 3, 5, 10, 100, 1e4};
  q.skewness.edges = {1, 1.25, 1.5, 2, 3, 5, 10, 100, 1e4};
  q.angle.edges = {0, 1, 5, 10, 20, 30, 40, 50, 60};
  // The tets on `threads`, each block's figures and problems kept apart and added in block order.
  QualityStats empty = q;
  empty.min_volume = std::numeric_limits<double>::infinity();
  using Part = std::pair<QualityStats, Problems>;
  auto [measured, found] = parallel_reduce(
      threads, mesh.num_tets(), Part{empty, Problems(problems.keep())},
      [&](std::size_t begin, std::size_t end, Part& block) {
        auto& [part, block_problems] = block;
        for (std::size_t t = begin; t < end; ++t) {
          if (mesh.tet_ghost[t] != kOwned || !scope.tet(t)) continue;
          const auto v = mesh.tet(t);
          const auto a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]), d = mesh.point(v[3]);
          ++part.tets;
          part.min_volume = std::min(part.min_volume, signed_volume(a, b, c, d));
          part.volume += signed_volume(a, b, c, d);
          if (orientation(a, b, c, d) <= 0) {
            ++part.non_positive;
            block_problems.add(tet_name(mesh, t) + " has non-positive volume");
          }
          const double lambda = sliver(a, b, c, d), kappa = skewness(a, b, c, d);
          const auto dihedral = dihedral_angles(a, b, c, d);
          part.max_sliver = std::max(part.max_sliver, lambda);
          part.max_skewness = std::max(part.max_skewness, kappa);
          part.min_dihedral = std::min(part.min_dihedral, dihedral.min);
          part.max_dihedral = std::max(part.max_dihedral, dihedral.max);
          part.poor_sliver += lambda > limits.max_sliver;
          part.poor_skewness += kappa > limits.max_skewness;
          part.sliver.add(lambda);
          part.skewness.add(kappa);
          part.dihedral.add(dihedral.min);
        }
      },
      [](Part& into, const Part& block) {
        auto& [stats, all_problems] = into;
        const auto& [part, block_problems] = block;
        stats.tets += part.tets;
        stats.min_volume = std::min(stats.min_volume, part.min_volume);
        stats.volume += part.volume;
        stats.non_positive += part.non_positive;
        stats.max_sliver = std::max(stats.max_sliver, part.max_sliver);
        stats.max_skewness = std::max(stats.max_skewness, part.max_skewness);
        stats.min_dihedral = std::min(stats.min_dihedral, part.min_dihedral);
        stats.max_dihedral = std::max(stats.max_dihedral, part.max_dihedral);
        stats.poor_sliver += part.poor_sliver;
        stats.poor_skewness += part.poor_skewness;
        stats.sliver.absorb(part.sliver);
        stats.skewness.absorb(part.skewness);
        stats.dihedral.absorb(part.dihedral);
        all_problems.absorb(block_problems);
      });
  q = std::move(measured);
  problems.absorb(found);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_ghost[s] != kOwned || !scope.tri(mesh, s)) continue;
    const auto v = mesh.tri(s);
    const double angle = triangle_min_angle(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]));
    ++q.triangles;
    q.min_angle = std::min(q.min_angle, angle);
    q.poor_angle += angle < limits.min_angle;
    q.angle.add(angle);
  }
  q.tets = comm.sum(q.tets);
  q.triangles = comm.sum(q.triangles);
  q.min_volume = comm.min(q.min_volume);
  q.volume = comm.sum(q.volume);
  q.min_dihedral = comm.min(q.min_dihedral);
  q.max_dihedral = comm.max(q.max_dihedral);
  q.min_angle = comm.min(q.min_angle);
  q.max_sliver = comm.max(q.max_sliver);
  q.max_skewness = comm.max(q.max_skewness);
  q.poor_angle = comm.sum(q.poor_angle);
  q.poor_sliver = comm.sum(q.poor_sliver);
  q.poor_skewness = comm.sum(q.poor_skewness);
  q.non_positive = comm.sum(q.non_positive);
  for (Histogram* h : {&q.dihedral, &q.sliver, &q.skewness, &q.angle}) h->reduce(comm);
  return q;
}

}  // namespace

CheckReport check_mesh(const Mesh& mesh, const Comm& comm, const QualityThresholds& thresholds,
                       std::size_t examples_per_rank, Topology* topology, std::span<const std::uint8_t> scope_tets) {
  if (!scope_tets.empty() && scope_tets.size() != mesh.num_tets())
    throw Error("check scope: " + std::to_string(scope_tets.size()) + " flags for " +
                std::to_string(mesh.num_tets()) + " tets");
  Problems problems(examples_per_rank);
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const auto& around = topo.node_tets();
  const Scope scope(mesh, scope_tets);
  // A cycle's check is of what it changed, most of it on the rank that filled the largest
  // region: that rank takes the cores of the ranks that wait for it.
  std::int64_t in_scope = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) in_scope += mesh.tet_ghost[t] == kOwned && scope.tet(t);
  const int threads = threads_for_work(comm, in_scope);
  CheckReport report;
  report.whole_mesh = scope.whole();
  report.quality = measure_quality(mesh, thresholds, comm, scope, threads, problems);
  report.checked_tets = report.quality.tets;
  std::vector<LocalId> scoped;
  if (!scope.whole()) scoped = scope.face_neighbours(mesh, threads);
  check_faces(mesh, around, scope.whole() ? topo.face_neighbours() : scoped, scope, threads, problems);
  check_ghost_layer(mesh, around, comm, scope, problems);

  const Halo& nodes = topo.node_halo();
  std::int64_t owned_nodes = 0;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) owned_nodes += nodes.owned(n, comm);
  report.nodes = comm.sum(owned_nodes);
  report.owned_tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  report.ghost_tets = comm.sum(static_cast<std::int64_t>(mesh.num_tets() - mesh.num_owned_tets()));
  report.owned_triangles = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tris()));
  report.problems = comm.sum(problems.count());

  std::vector<std::vector<char>> text(comm.size());
  for (const auto& line : problems.examples()) {
    text[0].insert(text[0].end(), line.begin(), line.end());
    text[0].push_back('\n');
  }
  const auto gathered = comm.exchange(text);
  if (comm.rank() == 0) {
    std::istringstream s(std::string(gathered.data.begin(), gathered.data.end()));
    for (std::string line; std::getline(s, line);) report.examples.push_back(line);
  }
  return report;
}

std::vector<std::uint8_t> changed_scope(const Mesh& mesh, const Comm& comm, GlobalId first_new_cell,
                                        Topology& topology) {
  std::vector<std::uint8_t> node_in(mesh.num_nodes(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_gid[t] >= first_new_cell || mesh.tet_ghost[t] != kOwned)
      for (auto n : mesh.tet(t)) node_in[n] = 1;
  // A node another rank put in is in here too, so that every rank counts the same tets around it.
  topology.node_halo().reduce(comm, node_in, [](std::uint8_t a, std::uint8_t b) { return std::max(a, b); });
  std::vector<std::uint8_t> scope(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (auto n : mesh.tet(t)) scope[t] |= node_in[n];
  return scope;
}

Json CheckReport::to_json() const {
  Json out;
  out["valid"] = valid();
  out["problems"] = problems;
  out["problem_examples"] = examples;
  out["nodes"] = nodes;
  out["tets"] = owned_tets;
  out["scope"] = whole_mesh ? "whole mesh" : "what the cycle changed, and the interfaces between ranks";
  out["checked_tets"] = checked_tets;
  out["ghost_tets"] = ghost_tets;
  out["boundary_triangles"] = owned_triangles;
  auto& q = out["quality"];
  q["min_volume"] = quality.min_volume;
  q["volume"] = quality.volume;
  q["non_positive_volume"] = quality.non_positive;
  q["min_dihedral_deg"] = quality.min_dihedral;
  q["max_dihedral_deg"] = quality.max_dihedral;
  q["min_triangle_angle_deg"] = quality.min_angle;
  q["max_sliver"] = quality.max_sliver;
  q["max_skewness"] = quality.max_skewness;
  q["triangles_below_min_angle"] = quality.poor_angle;
  q["tets_above_max_sliver"] = quality.poor_sliver;
  q["tets_above_max_skewness"] = quality.poor_skewness;
  auto& h = out["histograms"];
  h["min_dihedral_deg"] = quality.dihedral.to_json();
  h["sliver"] = quality.sliver.to_json();
  h["skewness"] = quality.skewness.to_json();
  h["triangle_min_angle_deg"] = quality.angle.to_json();
  return out;
}

std::int64_t count_inverted(const Mesh& mesh, const Comm& comm) {
  std::int64_t count = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const auto v = mesh.tet(t);
    count += orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) <= 0;
  }
  return comm.sum(count);
}

std::int64_t orient_tets(Mesh& mesh) {
  std::int64_t flipped = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    LocalId* v = mesh.tet_nodes.data() + 4 * t;
    if (orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) < 0) {
      std::swap(v[2], v[3]);
      ++flipped;
    }
  }
  return flipped;
}

namespace {
std::uint64_t mix(std::uint64_t h, std::uint64_t v) {
  h ^= v + 0x9e3779b97f4a7c15ULL + (h << 6) + (h >> 2);
  return h * 0xff51afd7ed558ccdULL;
}
std::uint64_t mix_bytes(std::uint64_t h, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t k = 0; k < n; ++k) h = mix(h, b[k]);
  return h;
}
}  // namespace

std::uint64_t content_digest(const Mesh& mesh, const Comm& comm) {
  std::uint64_t sum = 0;
  auto node_part = [&](std::uint64_t h, LocalId n) {
    h = mix(h, static_cast<std::uint64_t>(mesh.node_gid[n]));
    h = mix_bytes(h, &mesh.coords[3 * n], 3 * sizeof(double));
    for (const auto& f : mesh.node_fields.fields) h = mix_bytes(h, f.tuple(n).data(), f.tuple_bytes());
    return h;
  };
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    std::uint64_t h = mix(1, static_cast<std::uint64_t>(mesh.tet_gid[t]));
    for (auto n : mesh.tet(t)) h = node_part(h, n);
    for (const auto& f : mesh.tet_fields.fields) h = mix_bytes(h, f.tuple(t).data(), f.tuple_bytes());
    sum += h;  // a sum: independent of the order and the rank the tet is on
  }
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_ghost[s] != kOwned) continue;
    std::uint64_t h = mix(2, static_cast<std::uint64_t>(mesh.tri_gid[s]));
    h = mix(h, static_cast<std::uint64_t>(mesh.tri_patch[s]));
    for (auto n : mesh.tri(s)) h = node_part(h, n);
    for (const auto& f : mesh.tri_fields.fields) h = mix_bytes(h, f.tuple(s).data(), f.tuple_bytes());
    sum += h;
  }
  std::uint64_t total = 0;
  MPI_Allreduce(&sum, &total, 1, MPI_UINT64_T, MPI_SUM, comm.raw());
  return total;
}

}  // namespace remesh
