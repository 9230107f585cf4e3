// The marked tets of each region to be split are gathered on its host (the lowest rank holding
// part of it) as their tet graph with node ids and points: the rank that would have filled the
// whole region would have held all of its mesh, so this is less than that rank held before.
// The host cuts it serially, while the other ranks wait without holding a core (steps 0-4):
//
// 0. Relocate: the motion tangled the region, and a face between tangled tets is no place for
//    a cut that two fills keep. The nodes only the region's marked tets use (movable: no tet
//    that stays has them) are put where a smooth deformation of the last valid mesh puts them:
//    their point before the motion plus the harmonic extension of the pinned nodes'
//    displacement (relocated_points). A marked tet is safe to cut next to when it is
//    positively oriented there; a deformation of a valid mesh with every tet positive and its
//    boundary kept is valid, so the faces between safe tets do not cross.
// 1. Contract: every tet not safe joins the marked tets within kCoreRoom node layers of it;
//    Scotch sees each such cluster as one vertex, so every face between two vertices has safe
//    tets on both sides, and the part holding a cluster can enlarge its fill there.
// 2. Cut the contracted graph into parts of about equal work (Scotch, vertex weight: the tets a
//    cluster removes and those its fill is to make, set_fill_work).
// 3. Unpinch: at every node and edge of a cut face, a part's tets around it must be face-
//    connected around it, and, inside the region, so must the other tets; the fill would
//    otherwise need tets of another rank to mend its boundary. A pinched spot goes whole to one
//    part (settle), round after round, up to kMaxUnpinchRounds; the tets around the spots
//    still pinched then become unsafe, and the region is cut again: contracted again (step 1),
//    each cluster goes whole to the part that held most of its work, and the unpinching starts
//    over from there (Scotch runs once per region).
// 4. Check, exactly, that no cut face at the relocated points meets the region's surface or
//    another cut face in more than a shared node or edge (where tets left unsafe meet); the tets
//    at such a face become unsafe and the region is cut again, as in step 3. After
//    kMaxCutRounds cuts that still pinch or cross, the region stays whole.
// 5. Where the tets are, the margin tets go to the part of the nearest marked tet (breadth
//    first over faces, in id order).
// The cut's nodes are moved to their relocated points on every rank (their Displacement by as
// much), so both fills see the same valid faces. A region whose walls are remeshed (a node on a
// marked wall triangle) is not cut: a wall patch is remeshed by the one fill holding it.
#include "split.hpp"

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <span>
#include <set>
#include <tuple>
#include <unordered_map>

#include "format.hpp"
#include "halo.hpp"
#include "intersect.hpp"
#include "mark.hpp"
#include "partition.hpp"
#include "predicates.hpp"
#include "quality.hpp"
#include "repartition.hpp"
#include "sizing.hpp"
#include "union_find.hpp"

namespace remesh {

namespace {

constexpr std::int64_t kNone = -1, kOutside = -2;  // across a face: no tet; a tet not marked in the region
constexpr int kMaxUnpinchRounds = 10;
constexpr int kCoreRoom = 1;
constexpr int kMaxCutRounds = 4;
constexpr int kMaxSolverIterations = 1000;
constexpr double kSolverTolerance = 1e-6;  // relative residual: the cut needs valid faces, not an exact solution
// Why a region over the threshold was left whole, as the hosts tell the other ranks.
enum Outcome : std::int64_t { kCut = 0, kPinched = 1, kWallsChanged = 2, kCrossing = 3 };
std::string outcome_text(std::int64_t outcome) {
  const auto tries = " in " + std::to_string(kMaxCutRounds) + " tries";
  if (outcome == kPinched) return "its cut still pinched a part" + tries;
  if (outcome == kCrossing) return "its cut still crossed the region's surface or itself" + tries;
  if (outcome == kWallsChanged) return "its walls are remeshed, and a cut would reach them";
  return "";
}

// What each rank sends a region's host: its marked tets of the region, and their nodes. A
// record names a node or a neighbour by its place among the records that reach the host (its
// sender's, and its place in the sender's list), which the host reads off directly, where
// looking their global ids up took most of its time before the cut.
struct TetRecord {
  GlobalId region = -1, gid = -1;  // the planned region
  std::array<std::int32_t, 4> node{};  // corner k: its place in the sender's node records
  // The tet across face f, if marked in the region: its owner and its place in the owner's
  // tet records; else kNone or kOutside (as the place).
  std::array<std::int32_t, 4> across_rank{}, across{};
  double carried_ratio = 0;  // CountPerImplied
};
struct NodeRecord {
  GlobalId region = -1, gid = -1;
  Point now{}, before{};  // before: in the last valid mesh
  double mesh_size = 0;   // 0 where the mesh has none
  std::int64_t movable = 0;
};
// What the host answers: per tet sent, in the sender's order; and per cut node, to every rank.
// The margin tets get their parts where they are (spread_parts_to_margins).
struct TetAnswer {
  GlobalId region = -1, planned = -1;
  double removed_per_implied = 0;
};
struct CutNode {
  GlobalId gid = -1;
  Point at{};
};
// A region's outcome, to every rank.
struct SplitOutcome {
  GlobalId region = -1;
  std::int64_t parts = 1, cut_faces = 0, outcome = 0, core = 0, tries = 0;
  GlobalId unreached_part = -1;  // when cut: the part of the margin tets no face path reaches
};

// The marked tets of one planned region on its host, in global id order.
struct RegionGraph {
  std::vector<GlobalId> gid;
  std::vector<std::size_t> record;    // per tet: its place among the records gathered here
  std::vector<GlobalId> node;         // 4 per tet
  std::vector<std::uint32_t> corner;  // 4 per tet: node_index of node
  std::vector<std::int64_t> across;   // 4 per tet: index of the tet across face f, kNone or kOutside
  std::vector<std::uint8_t> safe;     // the cut may run next to it (mark_safe)
  std::vector<std::int64_t> work;     // Scotch's vertex weight: the fill's predicted work (set_fill_work)
  std::vector<double> carried_ratio;  // CountPerImplied from an earlier split this cycle, else 0
  // Its nodes, by global id: where they are, where they were in the last valid mesh, and
  // whether only the region's marked tets use them (then the cut may move them).
  std::vector<GlobalId> node_ids;  // sorted
  std::vector<Point> now, before;
  std::vector<std::uint8_t> movable;
  std::vector<double> mesh_size;  // MeshSize, 0 where the mesh has none
  std::size_t size() const { return gid.size(); }
  std::size_t node_index(GlobalId id) const {
    return static_cast<std::size_t>(std::lower_bound(node_ids.begin(), node_ids.end(), id) - node_ids.begin());
  }
  bool inside(std::size_t t, int f) const { return across[4 * t + f] >= 0; }
};

// A gathered record's planned region, global id and place among the records: sorted, they
// give each region's records in id order.
struct RecordKey {
  GlobalId region = -1, gid = -1;
  std::size_t index = 0;
  bool operator<(const RecordKey& o) const { return std::tie(region, gid, index) < std::tie(o.region, o.gid, o.index); }
};

template <class Record>
std::vector<RecordKey> keys_by_region(std::span<const Record> records) {
  std::vector<RecordKey> keys(records.size());
  for (std::size_t i = 0; i < records.size(); ++i) keys[i] = {records[i].region, records[i].gid, i};
  std::sort(keys.begin(), keys.end());
  return keys;
}

// The records of the region keys[first] belongs to: [first, the end of its run).
std::span<const RecordKey> run_of(std::span<const RecordKey> keys, std::size_t first) {
  std::size_t end = first;
  while (end < keys.size() && keys[end].region == keys[first].region) ++end;
  return keys.subspan(first, end - first);
}

// The records gathered on a host, and per record its place in the region graph built from it.
struct Gathered {
  const Received<TetRecord>& tets;
  const Received<NodeRecord>& nodes;
  std::vector<std::int64_t> tet_in_graph, node_in_graph;
  std::vector<int> sender;  // per tet record
};

Gathered gathered_records(const Received<TetRecord>& tets, const Received<NodeRecord>& nodes) {
  Gathered out{tets, nodes, std::vector<std::int64_t>(tets.data.size(), -1),
               std::vector<std::int64_t>(nodes.data.size(), -1), std::vector<int>(tets.data.size(), 0)};
  for (std::size_t r = 0; r + 1 < tets.offset.size(); ++r)
    std::fill(out.sender.begin() + static_cast<std::ptrdiff_t>(tets.offset[r]),
              out.sender.begin() + static_cast<std::ptrdiff_t>(tets.offset[r + 1]), static_cast<int>(r));
  return out;
}

// `tets` and `nodes`: one region's keys, from keys_by_region.
RegionGraph region_graph(Gathered& gathered, std::span<const RecordKey> tets, std::span<const RecordKey> nodes) {
  RegionGraph g;
  const auto& records = gathered.tets.data;
  // A node sent by several ranks is movable only if every one of them says so.
  for (const auto& key : nodes) {
    const auto& r = gathered.nodes.data[key.index];
    if (g.node_ids.empty() || g.node_ids.back() != r.gid) {
      g.node_ids.push_back(r.gid);
      g.now.push_back(r.now);
      g.before.push_back(r.before);
      g.movable.push_back(r.movable != 0);
      g.mesh_size.push_back(r.mesh_size);
    } else {
      g.movable.back() = g.movable.back() && r.movable != 0;
    }
    gathered.node_in_graph[key.index] = static_cast<std::int64_t>(g.node_ids.size() - 1);
  }
  g.gid.reserve(tets.size());
  g.record.reserve(tets.size());
  g.corner.reserve(4 * tets.size());
  for (const auto& key : tets) {
    const auto& r = records[key.index];
    gathered.tet_in_graph[key.index] = static_cast<std::int64_t>(g.gid.size());
    g.gid.push_back(r.gid);
    g.record.push_back(key.index);
    const auto first_node = gathered.nodes.offset[static_cast<std::size_t>(gathered.sender[key.index])];
    for (const auto place : r.node) {
      const auto node = gathered.node_in_graph[first_node + static_cast<std::size_t>(place)];
      g.corner.push_back(static_cast<std::uint32_t>(node));
    }
    g.carried_ratio.push_back(r.carried_ratio);
  }
  g.node.resize(g.corner.size());
  for (std::size_t c = 0; c < g.corner.size(); ++c) g.node[c] = g.node_ids[g.corner[c]];
  g.safe.assign(g.size(), 0);
  g.across.reserve(4 * tets.size());
  const auto tet_at = [&](std::int32_t rank, std::int32_t place) {
    const auto first = gathered.tets.offset[static_cast<std::size_t>(rank)];
    return gathered.tet_in_graph[first + static_cast<std::size_t>(place)];
  };
  for (const auto& key : tets) {
    const auto& r = records[key.index];
    for (int f = 0; f < 4; ++f)
      g.across.push_back(r.across[f] < 0 ? r.across[f] : tet_at(r.across_rank[f], r.across[f]));
  }
  for (std::size_t t = 0; t < g.size(); ++t)
    for (int f = 0; f < 4; ++f)
      if (!g.inside(t, f))
        for (int k = 0; k < 3; ++k) g.movable[g.corner[4 * t + kTetFaces[f][k]]] = 0;
  return g;
}

// Where the cut puts the region's movable nodes: the last valid mesh, deformed by the harmonic
// extension (graph Laplacian over the marked tets' edges, conjugate gradients) of the pinned
// nodes' displacement. The last valid mesh had no tangle, and a smooth deformation of it
// mostly keeps its tets positive where the motion tangled them: the cut can then run through
// the tangled core on faces that are valid again. Pinned nodes stay where they are.
std::vector<Point> relocated_points(const RegionGraph& g) {
  const std::size_t n = g.node_ids.size();
  std::vector<std::int64_t> unknown(n, -1);
  std::size_t unknowns = 0;
  for (std::size_t i = 0; i < n; ++i)
    if (g.movable[i]) unknown[i] = static_cast<std::int64_t>(unknowns++);
  std::vector<Point> out = g.now;
  if (unknowns == 0) return out;
  // Each edge once, as (smaller node index << 32 | larger): sorted, the pairs in order.
  std::vector<std::uint64_t> edge_keys;
  for (std::size_t t = 0; t < g.size(); ++t) {
    const auto* v = &g.corner[4 * t];
    for (int a = 0; a < 4; ++a)
      for (int b = a + 1; b < 4; ++b)
        if (g.movable[v[a]] || g.movable[v[b]])
          edge_keys.push_back(std::uint64_t{std::min(v[a], v[b])} << 32 | std::max(v[a], v[b]));
  }
  std::sort(edge_keys.begin(), edge_keys.end());
  edge_keys.erase(std::unique(edge_keys.begin(), edge_keys.end()), edge_keys.end());
  // The system: degree times d_i less the movable neighbours' d_j equals the pinned ones' sum.
  std::vector<double> degree(unknowns, 0.0);
  std::vector<std::array<double, 3>> rhs(unknowns, {0, 0, 0});
  std::vector<std::pair<std::size_t, std::size_t>> coupled;
  for (const auto key : edge_keys) {
    const std::size_t a = key >> 32, b = key & 0xffffffffu;
    for (const auto& [i, j] : {std::pair{a, b}, std::pair{b, a}}) {
      if (!g.movable[i]) continue;
      const auto row = static_cast<std::size_t>(unknown[i]);
      degree[row] += 1;
      if (g.movable[j]) {
        coupled.emplace_back(row, static_cast<std::size_t>(unknown[j]));
      } else {
        for (int c = 0; c < 3; ++c) rhs[row][c] += g.now[j][c] - g.before[j][c];
      }
    }
  }
  // Rows of the coupling, each row's entries in the order found.
  std::vector<std::size_t> row_start(unknowns + 1, 0);
  for (const auto& [i, j] : coupled) ++row_start[i + 1];
  std::partial_sum(row_start.begin(), row_start.end(), row_start.begin());
  std::vector<std::uint32_t> column(coupled.size());
  {
    std::vector<std::size_t> at(row_start.begin(), row_start.end() - 1);
    for (const auto& [i, j] : coupled) column[at[i]++] = static_cast<std::uint32_t>(j);
  }
  // The three coordinates' systems share the matrix: they are solved side by side, one pass
  // over it per iteration for all three, each until its own residual is small enough.
  using Triple = std::array<double, 3>;
  const auto apply = [&](const std::vector<Triple>& x, std::vector<Triple>& y) {
    for (std::size_t i = 0; i < unknowns; ++i) {
      Triple sum;
      for (int c = 0; c < 3; ++c) sum[c] = degree[i] * x[i][c];
      for (std::size_t e = row_start[i]; e < row_start[i + 1]; ++e)
        for (int c = 0; c < 3; ++c) sum[c] -= x[column[e]][c];
      y[i] = sum;
    }
  };
  std::vector<Triple> x(unknowns, Triple{}), r = rhs, p = rhs, q(unknowns);
  Triple rr{}, bb{};
  for (std::size_t i = 0; i < unknowns; ++i)
    for (int c = 0; c < 3; ++c) rr[c] += r[i][c] * r[i][c];
  bb = rr;
  const auto converged = [&](int c) { return rr[c] <= kSolverTolerance * kSolverTolerance * bb[c]; };
  for (int iteration = 0; iteration < kMaxSolverIterations && !(converged(0) && converged(1) && converged(2));
       ++iteration) {
    apply(p, q);
    Triple pq{}, next{};
    for (std::size_t i = 0; i < unknowns; ++i)
      for (int c = 0; c < 3; ++c) pq[c] += p[i][c] * q[i][c];
    std::array<bool, 3> active{};
    for (int c = 0; c < 3; ++c) active[c] = !converged(c);
    for (std::size_t i = 0; i < unknowns; ++i)
      for (int c = 0; c < 3; ++c) {
        if (!active[c]) continue;
        const double alpha = rr[c] / pq[c];
        x[i][c] += alpha * p[i][c];
        r[i][c] -= alpha * q[i][c];
        next[c] += r[i][c] * r[i][c];
      }
    for (std::size_t i = 0; i < unknowns; ++i)
      for (int c = 0; c < 3; ++c)
        if (active[c]) p[i][c] = r[i][c] + next[c] / rr[c] * p[i][c];
    for (int c = 0; c < 3; ++c)
      if (active[c]) rr[c] = next[c];
  }
  for (std::size_t i = 0; i < n; ++i)
    if (g.movable[i])
      for (int c = 0; c < 3; ++c) out[i][c] = g.before[i][c] + x[static_cast<std::size_t>(unknown[i])][c];
  return out;
}

// Which tets the cut may run next to: those positively oriented at `points`.
void mark_safe(RegionGraph& g, const std::vector<Point>& points) {
  for (std::size_t t = 0; t < g.size(); ++t) {
    std::array<Point, 4> p;
    for (int k = 0; k < 4; ++k) p[k] = points[g.corner[4 * t + k]];
    g.safe[t] = orientation(p[0], p[1], p[2], p[3]) > 0;
  }
}

// Corner position of node `n` in tet t, or -1.
int corner(const RegionGraph& g, std::size_t t, GlobalId n) {
  for (int k = 0; k < 4; ++k)
    if (g.node[4 * t + k] == n) return k;
  return -1;
}

// Per local node, the planned region whose marked tets alone use it (the cut may move it:
// nothing else has it as a corner), else kNone. Every tet using an owned tet's node is here as
// a ghost, so a node's owner sees all of its tets.
std::vector<GlobalId> movable_nodes(const Mesh& mesh, const std::vector<GlobalId>& region,
                                    const std::vector<GlobalId>& planned) {
  constexpr GlobalId kUnseen = -3;
  std::vector<GlobalId> in(mesh.num_nodes(), kUnseen);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const GlobalId key = region[t] >= 0 ? planned[t] : kNone;
    for (auto n : mesh.tet(t)) in[n] = in[n] == kUnseen || in[n] == key ? key : kNone;
  }
  for (auto n : mesh.tri_nodes) in[n] = kNone;
  for (auto& id : in) id = std::max(id, kNone);
  return in;
}

// Per node of the graph, the marked tets around it, in tet order.
struct NodeStar {
  std::vector<std::size_t> first;  // per node, into tets, and their end
  std::vector<std::size_t> tets;
  std::span<const std::size_t> of(std::size_t node) const {
    return {tets.data() + first[node], first[node + 1] - first[node]};
  }
};

NodeStar marked_star(const RegionGraph& g) {
  NodeStar star;
  star.first.assign(g.node_ids.size() + 1, 0);
  for (const auto c : g.corner) ++star.first[c + 1];
  std::partial_sum(star.first.begin(), star.first.end(), star.first.begin());
  star.tets.resize(g.corner.size());
  std::vector<std::size_t> at(star.first.begin(), star.first.end() - 1);
  for (std::size_t c = 0; c < g.corner.size(); ++c) star.tets[at[g.corner[c]]++] = c / 4;
  return star;
}

// Steps 1-3 on one region, with the tets' safety as it stands (one try of cut_region).
class RegionCutter {
 public:
  RegionCutter(const RegionGraph& g, const NodeStar& star, int parts)
      : g_(g), star_(star), parts_(parts), vertex_of_(g.size(), -1), part_(g.size(), -1) {
    contract();
  }

  // The marked tets of the largest cluster: what one part must take whole.
  std::int64_t largest_cluster() const {
    std::size_t most = 0;
    for (const auto& m : members_) most = std::max(most, m.size());
    return static_cast<std::int64_t>(most);
  }

  // Part per tet, or empty if a part is still pinched (at the tets of still_pinched()). From
  // Scotch's parts of the contracted graph, or, given the parts of the try before (`earlier`),
  // from those, each cluster whole to the part holding most of its work: the tets that try
  // left unsafe are few, and a Scotch run of the whole region for each try took most of the
  // host's time (docs/design.md, "Split").
  std::vector<int> cut(const std::vector<int>& earlier) {
    if (earlier.empty()) {
      const auto vertex_part = partition_local_graph(contracted_graph(), parts_);
      for (std::size_t t = 0; t < g_.size(); ++t) part_[t] = vertex_part[static_cast<std::size_t>(vertex_of_[t])];
    } else {
      for (const auto& m : members_) {
        int to = earlier[m.front()];
        if (m.size() > 1) {
          std::map<int, std::int64_t> work_in;
          for (auto t : m) work_in[earlier[t]] += g_.work[t];
          to = std::max_element(work_in.begin(), work_in.end(),
                                [](const auto& a, const auto& b) { return a.second < b.second; })->first;
        }
        for (auto t : m) part_[t] = to;
      }
    }
    bool pinched = true;
    for (int round = 0; round < kMaxUnpinchRounds && pinched; ++round) pinched = unpinch();
    if (pinched) return {};
    return part_;
  }

  const std::vector<std::size_t>& still_pinched() const { return pinched_; }
  const std::vector<int>& parts() const { return part_; }

 private:
  // Step 1. An unsafe tet takes the marked tets within kCoreRoom node layers of it into its
  // cluster: the part holding it can then enlarge its fill that far without reaching the cut
  // (a tangled part cut next to its core failed there).
  void contract() {
    UnionFind sets(g_.size());
    std::vector<std::size_t> front;
    std::vector<bool> reached(g_.size(), false);
    for (std::size_t t = 0; t < g_.size(); ++t)
      if (!g_.safe[t]) front.push_back(t), reached[t] = true;
    for (int layer = 0; layer < kCoreRoom && !front.empty(); ++layer) {
      std::vector<std::size_t> next;
      for (auto t : front)
        for (int k = 0; k < 4; ++k)
          for (auto u : star_.of(g_.corner[4 * t + k])) {
            sets.join(t, u);
            if (!reached[u]) reached[u] = true, next.push_back(u);
          }
      front = std::move(next);
    }
    std::vector<std::int64_t> root_vertex(g_.size(), -1);
    for (std::size_t t = 0; t < g_.size(); ++t) {
      auto& v = root_vertex[sets.find(t)];
      if (v < 0) {
        v = static_cast<std::int64_t>(members_.size());
        members_.emplace_back();
      }
      vertex_of_[t] = v;
      members_[static_cast<std::size_t>(v)].push_back(t);
    }
  }

  // The graph of step 2: a vertex per cluster, each vertex's neighbours in id order, weighted
  // by the faces between them.
  LocalGraph contracted_graph() const {
    LocalGraph graph;
    graph.offsets.assign(members_.size() + 1, 0);
    std::vector<std::int64_t> others;
    for (std::size_t v = 0; v < members_.size(); ++v) {
      others.clear();
      for (auto t : members_[v])
        for (int f = 0; f < 4; ++f) {
          if (!g_.inside(t, f)) continue;
          const auto other = vertex_of_[static_cast<std::size_t>(g_.across[4 * t + f])];
          if (other != static_cast<std::int64_t>(v)) others.push_back(other);
        }
      std::sort(others.begin(), others.end());
      for (std::size_t k = 0; k < others.size();) {
        std::size_t end = k;
        while (end < others.size() && others[end] == others[k]) ++end;
        graph.edges.push_back(others[k]);
        graph.edge_weights.push_back(static_cast<std::int64_t>(end - k));
        k = end;
      }
      graph.offsets[v + 1] = static_cast<std::int64_t>(graph.edges.size());
    }
    for (const auto& m : members_) {
      std::int64_t work = 0;
      for (auto t : m) work += g_.work[t];
      graph.vertex_weights.push_back(work);
    }
    return graph;
  }

  bool cut_face(std::size_t t, int f) const {
    return g_.inside(t, f) && part_[static_cast<std::size_t>(g_.across[4 * t + f])] != part_[t];
  }

  // Face-connected pieces of `tets` (all containing the nodes `around`) through faces that
  // contain those nodes; `inside` says which tets count.
  template <class Inside>
  std::vector<std::vector<std::size_t>> pieces(const std::vector<std::size_t>& tets, std::span<const GlobalId> around,
                                                Inside&& inside) const {
    std::vector<std::size_t> chosen;
    for (auto t : tets)
      if (inside(t)) chosen.push_back(t);
    UnionFind sets(chosen.size());
    for (std::size_t i = 0; i < chosen.size(); ++i) {
      const auto t = chosen[i];
      for (int f = 0; f < 4; ++f) {
        bool on_face = true;
        for (auto n : around) on_face = on_face && corner(g_, t, n) != f;
        const auto a = g_.across[4 * t + f];
        if (!on_face || a < 0) continue;
        const auto j = std::find(chosen.begin(), chosen.end(), static_cast<std::size_t>(a));
        if (j != chosen.end()) sets.join(i, static_cast<std::size_t>(j - chosen.begin()));
      }
    }
    std::map<std::size_t, std::vector<std::size_t>> by_root;
    for (std::size_t i = 0; i < chosen.size(); ++i) by_root[sets.find(i)].push_back(chosen[i]);
    std::vector<std::vector<std::size_t>> out;
    for (auto& [root, members] : by_root) out.push_back(std::move(members));
    std::stable_sort(out.begin(), out.end(), [](const auto& a, const auto& b) { return a.size() > b.size(); });
    return out;
  }

  // Whether every face around the nodes `around` has a marked tet across it: the whole star
  // is to be filled, so its tets outside one part must be one piece too.
  bool interior(const std::vector<std::size_t>& tets, std::span<const GlobalId> around) const {
    for (auto t : tets)
      for (int f = 0; f < 4; ++f) {
        bool on_face = true;
        for (auto n : around) on_face = on_face && corner(g_, t, n) != f;
        if (on_face && !g_.inside(t, f)) return false;
      }
    return true;
  }

  // The marked tets around `around` (a node, or an edge's two nodes).
  std::vector<std::size_t> star(std::span<const GlobalId> around) const {
    std::vector<std::size_t> out;
    for (auto t : star_.of(g_.node_index(around[0]))) {
      bool all = true;
      for (auto n : around) all = all && corner(g_, t, n) >= 0;
      if (all) out.push_back(t);
    }
    return out;
  }

  // A part pinched at `around` (a node, or an edge's two nodes): its tets there make more than
  // one piece, or (inside the region) the other tets do. Then every tet there goes to the part
  // of the heaviest contracted vertex there, which leaves no cut at that spot and never moves
  // a large cluster (moving pieces one by one went back and forth between a node and an edge).
  // Returns whether anything moved.
  bool settle(std::span<const GlobalId> around) {
    const auto tets = star(around);
    std::set<int> parts;
    for (auto t : tets) parts.insert(part_[t]);
    if (parts.size() < 2) return false;
    bool pinched = false;
    for (auto p : parts) {
      pinched = pinched || pieces(tets, around, [&](std::size_t t) { return part_[t] == p; }).size() > 1 ||
                (around.size() == 1 && interior(tets, around) &&
                 pieces(tets, around, [&](std::size_t t) { return part_[t] != p; }).size() > 1);
      if (pinched) break;
    }
    if (!pinched) return false;
    pinched_.insert(pinched_.end(), tets.begin(), tets.end());
    std::size_t heaviest = tets.front();
    for (auto t : tets)
      if (members_[static_cast<std::size_t>(vertex_of_[t])].size() >
          members_[static_cast<std::size_t>(vertex_of_[heaviest])].size())
        heaviest = t;
    const int to = part_[heaviest];
    for (auto t : tets)
      for (auto u : members_[static_cast<std::size_t>(vertex_of_[t])]) part_[u] = to;
    return true;
  }

  // Step 3, one round over the nodes and edges of the cut faces: returns whether anything was
  // pinched (and moved).
  bool unpinch() {
    pinched_.clear();
    std::set<GlobalId> nodes;
    std::set<std::pair<GlobalId, GlobalId>> edges;
    for (std::size_t t = 0; t < g_.size(); ++t) {
      for (int f = 0; f < 4; ++f) {
        if (!cut_face(t, f)) continue;
        std::array<GlobalId, 3> face{};
        for (int k = 0; k < 3; ++k) face[k] = g_.node[4 * t + kTetFaces[f][k]];
        std::sort(face.begin(), face.end());
        nodes.insert(face.begin(), face.end());
        edges.insert({{face[0], face[1]}, {face[0], face[2]}, {face[1], face[2]}});
      }
    }
    bool moved = false;
    for (auto n : nodes) moved = settle(std::span<const GlobalId>(&n, 1)) || moved;
    for (const auto& [a, b] : edges) {
      const std::array<GlobalId, 2> pair{a, b};
      moved = settle(pair) || moved;
    }
    return moved;
  }

  const RegionGraph& g_;
  const NodeStar& star_;
  int parts_;
  std::vector<std::int64_t> vertex_of_;  // contracted vertex per tet
  std::vector<std::vector<std::size_t>> members_;
  std::vector<int> part_;
  std::vector<std::size_t> pinched_;  // the tets around the spots the last round found pinched
};

// The tets on both sides of every cut face that meets the region's surface (its faces to the
// tets that stay, to its margin and its walls) or another cut face in more than a shared node
// or edge, at `points`: a fill could not keep such a face.
std::vector<std::size_t> tets_at_crossing_cuts(const RegionGraph& g, const std::vector<int>& part,
                                               const std::vector<Point>& points) {
  std::vector<std::int32_t> triangles;
  std::vector<std::pair<std::size_t, std::size_t>> cut_sides;  // per triangle: the tets of a cut face
  constexpr std::size_t kSurface = static_cast<std::size_t>(-1);
  for (std::size_t t = 0; t < g.size(); ++t) {
    for (int f = 0; f < 4; ++f) {
      const bool inside = g.inside(t, f);
      const auto a = g.across[4 * t + f];
      if (inside && (part[static_cast<std::size_t>(a)] == part[t] || static_cast<std::size_t>(a) < t)) continue;
      for (int k = 0; k < 3; ++k)
        triangles.push_back(static_cast<std::int32_t>(g.corner[4 * t + kTetFaces[f][k]]));
      cut_sides.emplace_back(t, inside ? static_cast<std::size_t>(a) : kSurface);
    }
  }
  std::vector<std::size_t> out;
  for (const auto& [i, j] : surface_self_intersections(points, triangles, triangles.size()))
    for (const auto k : {i, j}) {
      const auto& [t, other] = cut_sides[static_cast<std::size_t>(k)];
      if (other == kSurface) continue;
      out.push_back(t);
      out.push_back(other);
    }
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

// Region and planned ids of a cut region's tets, and the nodes of its cut faces.
struct CutIds {
  std::vector<GlobalId> region, planned;  // per tet of the graph
  GlobalId unreached_part = -1;           // the planned id of part 0, else of the first part
  std::vector<GlobalId> cut_nodes;
  std::int64_t cut_faces = 0;
  int parts = 0;
};

CutIds ids_of_parts(const RegionGraph& g, const std::vector<int>& part) {
  CutIds ids;
  ids.region.assign(g.size(), -1);
  ids.planned.assign(g.size(), -1);
  UnionFind pieces(g.size());
  std::map<int, GlobalId> part_id;
  for (std::size_t t = 0; t < g.size(); ++t) {
    part_id.emplace(part[t], g.gid[t]);  // tets are in id order: the first is the smallest
    for (int f = 0; f < 4; ++f) {
      if (!g.inside(t, f)) continue;
      const auto a = static_cast<std::size_t>(g.across[4 * t + f]);
      if (part[a] == part[t]) {
        pieces.join(t, a);
      } else if (t < a) {
        ++ids.cut_faces;
        for (int k = 0; k < 3; ++k) ids.cut_nodes.push_back(g.node[4 * t + kTetFaces[f][k]]);
      }
    }
  }
  for (std::size_t t = 0; t < g.size(); ++t) {
    ids.region[t] = g.gid[pieces.find(t)];
    ids.planned[t] = part_id.at(part[t]);
  }
  const auto first = part_id.find(0);
  ids.unreached_part = first != part_id.end() ? first->second : part_id.begin()->second;
  std::sort(ids.cut_nodes.begin(), ids.cut_nodes.end());
  ids.cut_nodes.erase(std::unique(ids.cut_nodes.begin(), ids.cut_nodes.end()), ids.cut_nodes.end());
  ids.parts = static_cast<int>(part_id.size());
  return ids;
}

// Per marked tet, the tets its target implies (sizing.hpp implied_tets over its corners at
// `points`); empty without MeshSize.
std::vector<double> implied_per_tet(const RegionGraph& g, const std::vector<Point>& points) {
  std::vector<double> implied(g.size());
  for (std::size_t t = 0; t < g.size(); ++t) {
    std::array<Point, 4> corners;
    std::array<double, 4> sizes;
    for (int k = 0; k < 4; ++k) {
      const auto i = g.corner[4 * t + k];
      corners[k] = points[i];
      sizes[k] = g.mesh_size[i];
      if (sizes[k] <= 0) return {};
    }
    implied[t] = implied_tets(corners, sizes);
  }
  return implied;
}

// The region's marked tets per tet its target implies, or 0 without MeshSize. Each part's fill
// makes its own implied count times this (ReplacedQuality::removed_per_implied): together the
// parts make the whole region's count at one spacing, as its one fill would have, where each
// part keeping its own count (the old mesh is coarse where the body moved to and fine where it
// left) needed two or three tries at the spacing. In the second pass over a cut, the first
// split's figure that its tets carry (the fill passes cell arrays on to its tets): the first
// pass's tets at a cut are as coarse as the frozen faces, and keeping their count kept that.
double removed_per_implied(const RegionGraph& g, const std::vector<double>& implied) {
  double carried = 0;
  std::int64_t carrying = 0;
  for (std::size_t t = 0; t < g.size(); ++t)
    if (g.carried_ratio[t] > 0) carried += g.carried_ratio[t], ++carrying;
  if (carrying > 0) return carried / static_cast<double>(carrying);
  const double total = std::accumulate(implied.begin(), implied.end(), 0.0);
  return total > 0 ? static_cast<double>(g.size()) / total : 0.0;
}

// Each tet's share of its part's fill work: itself, removed, and the tets the fill is to make
// for it (its implied count times `ratio`). Parts of equal tets make very different counts
// where the target spacing differs across the region from the old one, and the fills' work
// spread with them (docs/design.md, "Split"). Scotch's weights are 32-bit integers, in units
// of a sixteenth of a tet's work while the region's total fits.
void set_fill_work(RegionGraph& g, const std::vector<double>& implied, double ratio) {
  std::vector<double> work(g.size(), 1.0);
  if (!implied.empty() && ratio > 0)
    for (std::size_t t = 0; t < g.size(); ++t) work[t] += implied[t] * ratio;
  const double total = std::accumulate(work.begin(), work.end(), 0.0);
  const double unit = std::clamp(std::floor(1e9 / std::max(total, 1.0)), 1.0, 16.0);
  g.work.resize(g.size());
  for (std::size_t t = 0; t < g.size(); ++t) g.work[t] = std::max<std::int64_t>(1, std::llround(unit * work[t]));
}

struct RegionCut {
  Outcome outcome = kCut;
  std::vector<int> part;      // per tet, when cut
  std::vector<Point> points;  // per node of the graph: where the cut puts it
  std::int64_t core = 0;      // the largest cluster of the last try
  int tries = 0;
  double removed_per_implied = 0;
};

// Steps 0-4 on one region. The tets at a spot still pinched after the unpinching, or at a
// crossing cut face, become unsafe (they join a cluster) and the region is cut again.
// `walls_changed`: a tet of the region, margin included, has a node on a marked wall triangle.
RegionCut cut_region(RegionGraph& g, int parts, bool walls_changed) {
  RegionCut cut;
  if (walls_changed) {
    cut.outcome = kWallsChanged;
    return cut;
  }
  cut.points = relocated_points(g);
  const auto implied = implied_per_tet(g, cut.points);
  cut.removed_per_implied = removed_per_implied(g, implied);
  set_fill_work(g, implied, cut.removed_per_implied);
  mark_safe(g, cut.points);
  const auto star = marked_star(g);
  std::vector<int> earlier;
  for (int round = 0; round < kMaxCutRounds; ++round) {
    RegionCutter cutter(g, star, parts);
    cut.tries = round + 1;
    cut.core = cutter.largest_cluster();
    cut.part = cutter.cut(earlier);
    cut.outcome = cut.part.empty() ? kPinched : kCrossing;
    const auto unsafe = cut.part.empty() ? cutter.still_pinched() : tets_at_crossing_cuts(g, cut.part, cut.points);
    if (unsafe.empty()) {
      cut.outcome = kCut;
      return cut;
    }
    for (auto t : unsafe) g.safe[t] = 0;
    earlier = cutter.parts();
  }
  cut.part.clear();
  return cut;
}

// The regions of `to_cut` with a tet, margin included, on a marked wall triangle: a marked wall
// triangle is remeshed with the wall patch around it, by the one fill whose region holds it,
// so such a region is not cut. Collective.
std::set<GlobalId> regions_on_changed_walls(const Mesh& mesh, const std::vector<GlobalId>& planned,
                                            const std::unordered_map<GlobalId, std::pair<int, int>>& to_cut,
                                            const Comm& comm) {
  std::vector<GlobalId> ids;
  for (const auto& [id, host_parts] : to_cut) ids.push_back(id);
  std::sort(ids.begin(), ids.end());
  std::vector<std::uint8_t> on_changed_wall(mesh.num_nodes(), 0);
  if (const Field* wall_marks = mesh.tri_fields.find(kRemeshMark))
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (wall_marks->value(s) != 0)
        for (auto n : mesh.tri(s)) on_changed_wall[n] = 1;
  std::vector<std::int64_t> touches(ids.size(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned || !to_cut.count(planned[t])) continue;
    const auto v = mesh.tet(t);
    if (std::none_of(v.begin(), v.end(), [&](LocalId n) { return on_changed_wall[n] != 0; })) continue;
    touches[static_cast<std::size_t>(std::lower_bound(ids.begin(), ids.end(), planned[t]) - ids.begin())] = 1;
  }
  touches = comm.sum(std::move(touches));
  std::set<GlobalId> out;
  for (std::size_t i = 0; i < ids.size(); ++i)
    if (touches[i] > 0) out.insert(ids[i]);
  return out;
}

// Step 5, where the tets are: a margin tet of a cut region joins the part of the tet across
// its face that the parts reached first, the one with the smallest id if several reached it
// in the same round (as a breadth-first walk over the region's faces in id order would);
// those no face path inside the region reaches join `unreached_part`'s part. A round reaches
// at least one tet or is the last. Collective.
void spread_parts_to_margins(const Mesh& mesh, const std::vector<GlobalId>& planned,
                             const std::unordered_map<GlobalId, GlobalId>& unreached_part, SplitResult& result,
                             const Comm& comm, Topology& topology) {
  const auto& neighbour = topology.face_neighbours();
  const Halo& halo = topology.tet_halo();
  std::vector<GlobalId> part(mesh.num_tets(), -1);
  std::vector<std::size_t> waiting;  // owned margin tets not reached yet
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (!unreached_part.count(planned[t])) continue;
    if (result.region[t] >= 0) {
      part[t] = result.planned[t];
    } else if (mesh.tet_ghost[t] == kOwned) {
      waiting.push_back(t);
    }
  }
  for (std::int64_t reached = 1; comm.sum(reached) > 0;) {
    std::vector<std::pair<std::size_t, GlobalId>> joins;
    for (auto t : waiting) {
      GlobalId from = -1, part_from = -1;
      for (int k = 0; k < 4; ++k) {
        const LocalId n = neighbour[4 * t + k];
        if (n < 0 || planned[n] != planned[t] || part[n] < 0) continue;
        if (from < 0 || mesh.tet_gid[n] < from) from = mesh.tet_gid[n], part_from = part[n];
      }
      if (part_from >= 0) joins.emplace_back(t, part_from);
    }
    for (const auto& [t, p] : joins) part[t] = p;
    waiting.erase(std::remove_if(waiting.begin(), waiting.end(), [&](std::size_t t) { return part[t] >= 0; }),
                  waiting.end());
    halo.sync(comm, part);
    reached = static_cast<std::int64_t>(joins.size());
  }
  for (auto t : waiting) part[t] = unreached_part.at(planned[t]);
  halo.sync(comm, part);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (result.region[t] < 0 && part[t] >= 0) result.planned[t] = part[t];
}

}  // namespace

int SplitResult::regions_cut() const {
  return static_cast<int>(std::count_if(splits.begin(), splits.end(), [](const RegionSplit& s) { return s.parts > 1; }));
}

SplitResult split_oversized_regions(const Mesh& mesh, const std::vector<GlobalId>& region,
                                    const std::vector<GlobalId>& planned, int parts, const SplitOptions& options,
                                    const Comm& comm, Topology& topology) {
  SplitResult result{region, planned, std::vector<double>(mesh.num_nodes(), 0.0), {}, std::vector<double>(mesh.num_tets(), 0.0), {}, 0};
  if (parts <= 1 || options.split_above <= 0) return result;
  const auto infos = region_infos(mesh, planned, comm);
  std::int64_t total = 0;
  for (const auto& r : infos) total += r.tets;
  const double mean = static_cast<double>(total) / parts;
  std::unordered_map<GlobalId, std::pair<int, int>> to_cut;  // id -> host, parts
  for (const auto& r : infos)
    if (static_cast<double>(r.tets) > options.split_above * mean && r.tets >= options.min_tets) {
      const int k = std::max(2, static_cast<int>(std::lround(static_cast<double>(r.tets) / mean)));
      if (k < options.min_parts) {
        result.splits.push_back({r.id, r.tets, 1, format("%d parts would not pay for the cut (--split-min-parts %d)", k,
                                                         options.min_parts)});
        continue;
      }
      to_cut.emplace(r.id, std::make_pair(r.host, k));
      result.splits.push_back({r.id, r.tets, 1, {}});
    }
  if (to_cut.empty()) return result;

  // Gather each region's marked tets on its host.
  const auto& neighbour = topology.face_neighbours();
  const auto walls_changed = regions_on_changed_walls(mesh, planned, to_cut, comm);
  const auto movable_in = movable_nodes(mesh, region, planned);
  const Field* displacement = displacement_field(mesh);
  const Field* mesh_size = mesh.node_fields.find(kMeshSize);
  const Field* carried = mesh.tet_fields.find(kCountPerImplied);
  std::vector<std::vector<TetRecord>> send(comm.size());
  std::vector<std::vector<NodeRecord>> send_nodes(comm.size());
  std::vector<std::vector<LocalId>> sent(comm.size());
  const Halo& halo = topology.tet_halo();
  const auto host_of = [&](std::size_t t) {
    if (mesh.tet_ghost[t] != kOwned || region[t] < 0) return -1;
    const auto it = to_cut.find(planned[t]);
    return it == to_cut.end() ? -1 : it->second.first;
  };
  // Each sent tet's place in its owner's list for the host, on its ghosts too.
  std::vector<std::int32_t> place(mesh.num_tets(), -1);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (const int host = host_of(t); host >= 0) {
      place[t] = static_cast<std::int32_t>(sent[host].size());
      sent[host].push_back(static_cast<LocalId>(t));
    }
  halo.sync(comm, place);
  // The region a node was last sent for, and its place then: a node between two regions' tets
  // may go twice, which the host's merge of the copies absorbs.
  std::vector<GlobalId> sent_for(mesh.num_nodes(), -1);
  std::vector<std::int32_t> node_place(mesh.num_nodes(), -1);
  const auto marked_in = [&](LocalId n, GlobalId id) { return region[n] >= 0 && planned[n] == id; };
  for (int host = 0; host < comm.size(); ++host)
    for (const auto t : sent[host]) {
      TetRecord r{planned[t], mesh.tet_gid[t]};
      const auto v = mesh.tet(t);
      for (int k = 0; k < 4; ++k) {
        const LocalId n = neighbour[4 * t + k];
        r.across[k] = n < 0 ? kNone : marked_in(n, planned[t]) && place[n] >= 0 ? place[n] : kOutside;
        r.across_rank[k] = n >= 0 ? halo.owner[n] : -1;
        if (sent_for[v[k]] != planned[t]) {
          sent_for[v[k]] = planned[t];
          node_place[v[k]] = static_cast<std::int32_t>(send_nodes[host].size());
          send_nodes[host].push_back({planned[t], mesh.node_gid[v[k]], mesh.point(v[k]),
                                      old_point(mesh, displacement, v[k]),
                                      mesh_size ? mesh_size->value(static_cast<std::size_t>(v[k])) : 0.0,
                                      movable_in[v[k]] == planned[t] ? 1 : 0});
        }
        r.node[k] = node_place[v[k]];
      }
      r.carried_ratio = carried ? carried->value(static_cast<std::size_t>(t)) : 0.0;
      send[host].push_back(r);
    }
  const auto gathered = comm.exchange(send);
  const auto gathered_nodes = comm.exchange(send_nodes);

  // Cut on the hosts (the other ranks wait without holding a core); answer every sender in
  // its own order, and tell every rank the cut nodes and where they go.
  std::vector<std::vector<TetAnswer>> answer(comm.size());
  std::vector<std::vector<CutNode>> cut_nodes(comm.size());
  std::vector<std::vector<SplitOutcome>> outcome(comm.size());
  comm.agree(
      [&] {
        const auto tet_keys = keys_by_region(std::span<const TetRecord>(gathered.data));
        const auto node_keys = keys_by_region(std::span<const NodeRecord>(gathered_nodes.data));
        auto records = gathered_records(gathered, gathered_nodes);
        std::vector<TetAnswer> answers(gathered.data.size());
        for (std::size_t first = 0, first_node = 0; first < tet_keys.size();) {
          const auto tets = run_of(tet_keys, first);
          const auto nodes = run_of(node_keys, first_node);
          first += tets.size(), first_node += nodes.size();
          const GlobalId id = tets.front().region;
          RegionGraph g = region_graph(records, tets, nodes);
          const auto cut = cut_region(g, to_cut.at(id).second, walls_changed.count(id) > 0);
          if (cut.outcome != kCut) {
            for (int r = 0; r < comm.size(); ++r) outcome[r].push_back({id, 1, 0, cut.outcome, cut.core, cut.tries});
            for (std::size_t t = 0; t < g.size(); ++t) answers[g.record[t]] = {id, id, 0.0};
            continue;
          }
          const auto ids = ids_of_parts(g, cut.part);
          const double ratio = cut.removed_per_implied;
          for (int r = 0; r < comm.size(); ++r) {
            outcome[r].push_back({id, ids.parts, ids.cut_faces, kCut, cut.core, cut.tries, ids.unreached_part});
            for (auto n : ids.cut_nodes) cut_nodes[r].push_back({n, cut.points[g.node_index(n)]});
          }
          for (std::size_t t = 0; t < g.size(); ++t) answers[g.record[t]] = {ids.region[t], ids.planned[t], ratio};
        }
        for (int r = 0; r < comm.size(); ++r)
          answer[r].assign(answers.begin() + static_cast<std::ptrdiff_t>(gathered.offset[r]),
                           answers.begin() + static_cast<std::ptrdiff_t>(gathered.offset[r + 1]));
      },
      "splitting a region: ");
  const auto answered = comm.exchange(answer);
  for (int host = 0; host < comm.size(); ++host) {
    const auto from = answered.from(host);
    for (std::size_t k = 0; k < sent[host].size(); ++k) {
      result.region[sent[host][k]] = from[k].region;
      result.planned[sent[host][k]] = from[k].planned;
      result.removed_per_implied[sent[host][k]] = from[k].removed_per_implied;
    }
  }
  halo.sync(comm, result.region);
  halo.sync(comm, result.planned);
  halo.sync(comm, result.removed_per_implied);

  std::unordered_map<GlobalId, Point> cut;
  for (const auto& c : comm.exchange(cut_nodes).data) cut.emplace(c.gid, c.at);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const auto it = cut.find(mesh.node_gid[n]);
    if (it == cut.end()) continue;
    result.cut_node[n] = 1.0;
    if (it->second != mesh.point(static_cast<LocalId>(n))) result.moved.emplace_back(static_cast<LocalId>(n), it->second);
  }

  std::unordered_map<GlobalId, GlobalId> unreached_part;  // per region cut
  for (const auto& o : comm.exchange(outcome).data) {
    auto it = std::find_if(result.splits.begin(), result.splits.end(),
                           [&](const RegionSplit& s) { return s.region == o.region; });
    it->parts = static_cast<int>(o.parts);
    it->why = outcome_text(o.outcome);
    it->largest_cluster = o.core;
    it->tries = static_cast<int>(o.tries);
    result.cut_faces += o.cut_faces;
    if (o.outcome == kCut) unreached_part.emplace(o.region, o.unreached_part);
  }
  if (!unreached_part.empty()) spread_parts_to_margins(mesh, planned, unreached_part, result, comm, topology);
  return result;
}

void move_cut_nodes(Mesh& mesh, const std::vector<std::pair<LocalId, Point>>& moved) {
  Field* displacement = mesh.node_fields.find(kDisplacement);
  for (const auto& [n, p] : moved)
    for (int c = 0; c < 3; ++c) {
      const auto i = 3 * static_cast<std::size_t>(n) + static_cast<std::size_t>(c);
      if (displacement) displacement->set(static_cast<std::size_t>(n), c, displacement->value(static_cast<std::size_t>(n), c) + p[c] - mesh.coords[i]);
      mesh.coords[i] = p[c];
    }
}

std::int64_t mark_near_cuts(Mesh& mesh, int layers, const Comm& comm, Topology& topology) {
  const Field* cut = mesh.node_fields.find(kRegionCut);
  std::vector<std::uint8_t> marks(mesh.num_tets(), 0), room(mesh.num_tets(), 0);
  for (std::size_t t = 0; cut && t < mesh.num_tets(); ++t)
    for (auto n : mesh.tet(t))
      if (cut->value(static_cast<std::size_t>(n)) >= 1) {
        marks[t] = kMarkNearCut;
        room[t] = static_cast<std::uint8_t>(layers);
      }
  grow_marks(mesh, topology.tet_halo(), marks, kMarkGrown, room, comm);
  std::int64_t marked = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) marked += mesh.tet_ghost[t] == kOwned && marks[t] != 0;
  mesh.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, marks);
  mesh.tri_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, std::vector<std::uint8_t>(mesh.num_tris(), 0));
  return comm.sum(marked);
}

}  // namespace remesh
