// Each region to be split is gathered on its host (the lowest rank holding part of it) as its
// tet graph with node ids: the rank that would have filled the whole region would have held
// all of its mesh, so this is less than that rank held before. The host cuts it serially:
//
// 1. Contract: every tet not safe to cut next to (marked for quality, invalidity, overlap or a
//    folded wall, or not positively oriented) joins the tets within kCoreRoom node layers of
//    it; Scotch sees each such cluster as one vertex, so every face between two vertices has
//    safe tets on both sides, and the part holding a cluster can enlarge its fill there.
// 2. Cut the contracted graph into parts of about the mean work (Scotch, vertex weight: tets).
// 3. Unpinch: at every node and edge of a cut face, a part's tets around it must be face-
//    connected around it, and, inside the region, so must the other tets; the fill would
//    otherwise need tets of another rank to mend its boundary. A pinched spot goes whole to one
//    part (settle), round after round, up to kMaxUnpinchRounds; a region still pinched then
//    stays whole.
// 4. The margin tets go to the part of the nearest marked tet (breadth first, in id order).
// A region whose walls are remeshed (a node on a marked wall triangle) is not cut: a wall patch
// is remeshed by the one fill holding it.
#include "split.hpp"

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <set>
#include <unordered_map>
#include <unordered_set>

#include "halo.hpp"
#include "mark.hpp"
#include "partition.hpp"
#include "predicates.hpp"
#include "repartition.hpp"
#include "union_find.hpp"

namespace remesh {

namespace {

constexpr std::uint8_t kMarked = 1, kSafe = 2, kOnChangedWall = 4;
constexpr std::int64_t kNone = -1, kOutside = -2;  // across a face: no tet; a tet outside the region
constexpr int kMaxUnpinchRounds = 10;
constexpr int kCoreRoom = 1;
constexpr std::size_t kRecord = 11;  // planned id, gid, 4 node gids, 4 neighbours, flags
// Why a region over the threshold was left whole, as the hosts tell the other ranks.
enum Outcome : std::int64_t { kCut = 0, kPinched = 1, kWallsChanged = 2 };
std::string outcome_text(std::int64_t outcome) {
  if (outcome == kPinched) return "its cut still pinched a part after " + std::to_string(kMaxUnpinchRounds) + " rounds";
  if (outcome == kWallsChanged) return "its walls are remeshed, and a cut would reach them";
  return "";
}

// One planned region on its host, tets in global id order.
struct RegionGraph {
  std::vector<GlobalId> gid;
  std::vector<GlobalId> node;         // 4 per tet
  std::vector<std::int64_t> across;   // 4 per tet: index of the tet across face f, kNone or kOutside
  std::vector<std::uint8_t> flags;
  std::size_t size() const { return gid.size(); }
  bool marked(std::size_t t) const { return flags[t] & kMarked; }
  bool marked_across(std::size_t t, int f) const {
    const auto a = across[4 * t + f];
    return a >= 0 && marked(static_cast<std::size_t>(a));
  }
};

RegionGraph region_graph(std::vector<std::array<std::int64_t, kRecord>> records) {
  std::sort(records.begin(), records.end(), [](const auto& a, const auto& b) { return a[1] < b[1]; });
  RegionGraph g;
  std::unordered_map<GlobalId, std::int64_t> index;
  index.reserve(records.size());
  for (const auto& r : records) {
    index.emplace(r[1], static_cast<std::int64_t>(g.gid.size()));
    g.gid.push_back(r[1]);
    g.node.insert(g.node.end(), r.begin() + 2, r.begin() + 6);
    g.flags.push_back(static_cast<std::uint8_t>(r[10]));
  }
  for (const auto& r : records)
    for (int f = 0; f < 4; ++f) {
      const auto other = r[6 + f];
      if (other < 0) {
        g.across.push_back(other);
        continue;
      }
      const auto it = index.find(other);
      g.across.push_back(it == index.end() ? kOutside : it->second);
    }
  return g;
}

// Corner position of node `n` in tet t, or -1.
int corner(const RegionGraph& g, std::size_t t, GlobalId n) {
  for (int k = 0; k < 4; ++k)
    if (g.node[4 * t + k] == n) return k;
  return -1;
}

class RegionCutter {
 public:
  RegionCutter(const RegionGraph& g, int parts) : g_(g), parts_(parts), vertex_of_(g.size(), -1), part_(g.size(), -1) {
    for (std::size_t t = 0; t < g_.size(); ++t) {
      if (!g_.marked(t)) continue;
      for (int k = 0; k < 4; ++k) star_[g_.node[4 * t + k]].push_back(t);
    }
    contract();
  }

  // The marked tets of the largest cluster: what one part must take whole.
  std::int64_t largest_cluster() const {
    std::size_t most = 0;
    for (const auto& m : members_) most = std::max(most, m.size());
    return static_cast<std::int64_t>(most);
  }

  // Part per tet (margin tets included), or empty if a part is still pinched.
  std::vector<int> cut() {
    const auto vertex_part = partition_local_graph(graph_, parts_);
    for (std::size_t t = 0; t < g_.size(); ++t)
      if (vertex_of_[t] >= 0) part_[t] = vertex_part[static_cast<std::size_t>(vertex_of_[t])];
    bool pinched = true;
    for (int round = 0; round < kMaxUnpinchRounds && pinched; ++round) pinched = unpinch();
    if (pinched) return {};
    spread_to_margin();
    return part_;
  }

 private:
  // Step 1 and the contracted graph for step 2. An unsafe tet takes the marked tets within
  // kCoreRoom node layers of it into its cluster: the part holding it can then enlarge its
  // fill that far without reaching the cut (a tangled part cut next to its core failed there).
  void contract() {
    UnionFind sets(g_.size());
    std::vector<std::size_t> front;
    std::vector<bool> reached(g_.size(), false);
    for (std::size_t t = 0; t < g_.size(); ++t)
      if (g_.marked(t) && !(g_.flags[t] & kSafe)) front.push_back(t), reached[t] = true;
    for (int layer = 0; layer < kCoreRoom && !front.empty(); ++layer) {
      std::vector<std::size_t> next;
      for (auto t : front)
        for (int k = 0; k < 4; ++k)
          for (auto u : star_.at(g_.node[4 * t + k])) {
            sets.join(t, u);
            if (!reached[u]) reached[u] = true, next.push_back(u);
          }
      front = std::move(next);
    }
    std::vector<std::int64_t> root_vertex(g_.size(), -1);
    for (std::size_t t = 0; t < g_.size(); ++t) {
      if (!g_.marked(t)) continue;
      auto& v = root_vertex[sets.find(t)];
      if (v < 0) {
        v = static_cast<std::int64_t>(members_.size());
        members_.emplace_back();
      }
      vertex_of_[t] = v;
      members_[static_cast<std::size_t>(v)].push_back(t);
    }
    std::vector<std::pair<std::int64_t, std::int64_t>> pairs;
    for (std::size_t t = 0; t < g_.size(); ++t) {
      if (!g_.marked(t)) continue;
      for (int f = 0; f < 4; ++f) {
        if (!g_.marked_across(t, f)) continue;
        const auto other = vertex_of_[static_cast<std::size_t>(g_.across[4 * t + f])];
        if (other != vertex_of_[t]) pairs.emplace_back(vertex_of_[t], other);
      }
    }
    std::sort(pairs.begin(), pairs.end());
    graph_.offsets.assign(members_.size() + 1, 0);
    for (std::size_t k = 0; k < pairs.size();) {
      std::size_t end = k;
      while (end < pairs.size() && pairs[end] == pairs[k]) ++end;
      graph_.edges.push_back(pairs[k].second);
      graph_.edge_weights.push_back(static_cast<std::int64_t>(end - k));
      ++graph_.offsets[static_cast<std::size_t>(pairs[k].first) + 1];
      k = end;
    }
    std::partial_sum(graph_.offsets.begin(), graph_.offsets.end(), graph_.offsets.begin());
    for (const auto& m : members_) graph_.vertex_weights.push_back(static_cast<std::int64_t>(m.size()));
  }

  bool cut_face(std::size_t t, int f) const {
    return g_.marked_across(t, f) && part_[static_cast<std::size_t>(g_.across[4 * t + f])] != part_[t];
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
        if (on_face && !g_.marked_across(t, f)) return false;
      }
    return true;
  }

  // The marked tets around `around` (a node, or an edge's two nodes).
  std::vector<std::size_t> star(std::span<const GlobalId> around) const {
    std::vector<std::size_t> out;
    const auto it = star_.find(around[0]);
    if (it == star_.end()) return out;
    for (auto t : it->second) {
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
    std::set<GlobalId> nodes;
    std::set<std::pair<GlobalId, GlobalId>> edges;
    for (std::size_t t = 0; t < g_.size(); ++t) {
      if (!g_.marked(t)) continue;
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

  // Step 4.
  void spread_to_margin() {
    std::vector<std::size_t> front;
    for (std::size_t t = 0; t < g_.size(); ++t)
      if (g_.marked(t)) front.push_back(t);
    while (!front.empty()) {
      std::vector<std::size_t> next;
      for (auto t : front)
        for (int f = 0; f < 4; ++f) {
          const auto a = g_.across[4 * t + f];
          if (a < 0 || part_[static_cast<std::size_t>(a)] >= 0) continue;
          part_[static_cast<std::size_t>(a)] = part_[t];
          next.push_back(static_cast<std::size_t>(a));
        }
      std::sort(next.begin(), next.end());
      front = std::move(next);
    }
    // Margin tets reached only through a node (no face path inside the region) go with part 0.
    for (auto& p : part_) p = std::max(p, 0);
  }

  const RegionGraph& g_;
  int parts_;
  std::vector<std::int64_t> vertex_of_;  // contracted vertex per marked tet, -1 for margin tets
  std::vector<std::vector<std::size_t>> members_;
  LocalGraph graph_;
  std::unordered_map<GlobalId, std::vector<std::size_t>> star_;  // node -> marked tets
  std::vector<int> part_;
};

// Region and planned ids of a cut region's tets, and the nodes of its cut faces.
struct CutIds {
  std::vector<GlobalId> region, planned;  // per tet of the graph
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
    if (!g.marked(t)) continue;
    part_id.emplace(part[t], g.gid[t]);  // tets are in id order: the first is the smallest
    for (int f = 0; f < 4; ++f) {
      if (!g.marked_across(t, f)) continue;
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
    if (g.marked(t)) ids.region[t] = g.gid[pieces.find(t)];
    const auto it = part_id.find(part[t]);
    ids.planned[t] = it != part_id.end() ? it->second : part_id.begin()->second;
  }
  std::sort(ids.cut_nodes.begin(), ids.cut_nodes.end());
  ids.cut_nodes.erase(std::unique(ids.cut_nodes.begin(), ids.cut_nodes.end()), ids.cut_nodes.end());
  ids.parts = static_cast<int>(part_id.size());
  return ids;
}

}  // namespace

int SplitResult::regions_cut() const {
  return static_cast<int>(std::count_if(splits.begin(), splits.end(), [](const RegionSplit& s) { return s.parts > 1; }));
}

SplitResult split_oversized_regions(const Mesh& mesh, const std::vector<GlobalId>& region,
                                    const std::vector<GlobalId>& planned, int parts, const SplitOptions& options,
                                    const Comm& comm, Topology& topology) {
  SplitResult result{region, planned, std::vector<double>(mesh.num_nodes(), 0.0), {}, 0};
  if (parts <= 1 || options.split_above <= 0) return result;
  const auto infos = region_infos(mesh, planned, comm);
  std::int64_t total = 0;
  for (const auto& r : infos) total += r.tets;
  const double mean = static_cast<double>(total) / parts;
  std::unordered_map<GlobalId, std::pair<int, int>> to_cut;  // id -> host, parts
  for (const auto& r : infos)
    if (static_cast<double>(r.tets) > options.split_above * mean && r.tets >= options.min_tets) {
      const int k = std::max(2, static_cast<int>(std::lround(static_cast<double>(r.tets) / mean)));
      to_cut.emplace(r.id, std::make_pair(r.host, k));
      result.splits.push_back({r.id, r.tets, 1, {}});
    }
  if (to_cut.empty()) return result;

  // Gather each region's graph on its host.
  const auto& neighbour = topology.face_neighbours();
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  constexpr int kUnsafeBits = kMarkQuality | kMarkInvalid | kMarkMotion | kMarkFoldedWall;
  // A marked wall triangle is remeshed with the wall patch around it, by the one fill whose
  // region holds it: such a region is not cut.
  std::vector<std::uint8_t> on_changed_wall(mesh.num_nodes(), 0);
  if (const Field* wall_marks = mesh.tri_fields.find(kRemeshMark))
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (wall_marks->value(s) != 0)
        for (auto n : mesh.tri(s)) on_changed_wall[n] = 1;
  std::vector<std::vector<std::int64_t>> send(comm.size());
  std::vector<std::vector<LocalId>> sent(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned || planned[t] < 0) continue;
    const auto it = to_cut.find(planned[t]);
    if (it == to_cut.end()) continue;
    const int host = it->second.first;
    auto& out = send[host];
    out.push_back(planned[t]);
    out.push_back(mesh.tet_gid[t]);
    const auto v = mesh.tet(t);
    for (auto n : v) out.push_back(mesh.node_gid[n]);
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour[4 * t + f];
      out.push_back(n < 0 ? kNone : planned[n] == planned[t] ? mesh.tet_gid[n] : kOutside);
    }
    std::uint8_t flags = 0;
    for (auto n : v)
      if (on_changed_wall[n]) flags |= kOnChangedWall;
    if (region[t] >= 0) {
      flags |= kMarked;
      const int bits = marks ? static_cast<int>(marks->value(t)) : 0;
      if (!(bits & kUnsafeBits) &&
          orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])) > 0)
        flags |= kSafe;
    }
    out.push_back(flags);
    sent[host].push_back(static_cast<LocalId>(t));
  }
  const auto gathered = comm.exchange(send);

  // Cut on the hosts; answer every sender in its own order, and tell every rank the cut nodes.
  std::vector<std::vector<std::int64_t>> answer(comm.size()), cut_nodes(comm.size());
  std::vector<std::vector<std::int64_t>> outcome(comm.size());  // id, parts, cut faces, Outcome, core
  std::string error;
  try {
    std::map<GlobalId, std::vector<std::array<std::int64_t, kRecord>>> by_region;
    std::map<GlobalId, std::vector<std::pair<int, std::size_t>>> origin;  // per record: sender, position
    for (int r = 0; r < comm.size(); ++r) {
      const auto from = gathered.from(r);
      for (std::size_t k = 0; k + kRecord <= from.size(); k += kRecord) {
        std::array<std::int64_t, kRecord> record{};
        std::copy(from.begin() + static_cast<std::ptrdiff_t>(k), from.begin() + static_cast<std::ptrdiff_t>(k + kRecord),
                  record.begin());
        by_region[record[0]].push_back(record);
      }
    }
    std::map<GlobalId, std::unordered_map<GlobalId, std::pair<GlobalId, GlobalId>>> ids_by_gid;
    for (auto& [id, records] : by_region) {
      const RegionGraph g = region_graph(records);
      const bool walls = std::any_of(g.flags.begin(), g.flags.end(), [](std::uint8_t f) { return f & kOnChangedWall; });
      std::int64_t core = 0;
      std::vector<int> part;
      if (!walls) {
        RegionCutter cutter(g, to_cut.at(id).second);
        core = cutter.largest_cluster();
        part = cutter.cut();
      }
      auto& ids_here = ids_by_gid[id];
      if (part.empty()) {
        for (int r = 0; r < comm.size(); ++r)
          outcome[r].insert(outcome[r].end(), {id, 1, 0, walls ? kWallsChanged : kPinched, core});
        for (std::size_t t = 0; t < g.size(); ++t) ids_here[g.gid[t]] = {g.marked(t) ? id : -1, id};
        continue;
      }
      const auto ids = ids_of_parts(g, part);
      for (int r = 0; r < comm.size(); ++r) {
        outcome[r].insert(outcome[r].end(), {id, ids.parts, ids.cut_faces, kCut, core});
        cut_nodes[r].insert(cut_nodes[r].end(), ids.cut_nodes.begin(), ids.cut_nodes.end());
      }
      for (std::size_t t = 0; t < g.size(); ++t) ids_here[g.gid[t]] = {ids.region[t], ids.planned[t]};
    }
    for (int r = 0; r < comm.size(); ++r) {
      const auto from = gathered.from(r);
      for (std::size_t k = 0; k + kRecord <= from.size(); k += kRecord) {
        const auto& [region_id, planned_id] = ids_by_gid.at(from[k]).at(from[k + 1]);
        answer[r].insert(answer[r].end(), {region_id, planned_id});
      }
    }
  } catch (const std::exception& e) {
    error = std::string("splitting a region: ") + e.what();
  }
  comm.raise_if_any(error);
  const auto answered = comm.exchange(answer);
  for (int host = 0; host < comm.size(); ++host) {
    const auto from = answered.from(host);
    for (std::size_t k = 0; k < sent[host].size(); ++k) {
      result.region[sent[host][k]] = from[2 * k];
      result.planned[sent[host][k]] = from[2 * k + 1];
    }
  }
  const Halo& halo = topology.tet_halo();
  halo.sync(comm, result.region);
  halo.sync(comm, result.planned);

  const auto nodes = comm.exchange(cut_nodes).data;
  const std::unordered_set<GlobalId> cut(nodes.begin(), nodes.end());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) result.cut_node[n] = cut.count(mesh.node_gid[n]) != 0 ? 1.0 : 0.0;

  const auto outcomes = comm.exchange(outcome).data;
  for (std::size_t k = 0; k + 4 < outcomes.size(); k += 5) {
    auto it = std::find_if(result.splits.begin(), result.splits.end(),
                           [&](const RegionSplit& s) { return s.region == outcomes[k]; });
    it->parts = static_cast<int>(outcomes[k + 1]);
    it->why = outcome_text(outcomes[k + 3]);
    it->largest_cluster = outcomes[k + 4];
    result.cut_faces += outcomes[k + 2];
  }
  return result;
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
