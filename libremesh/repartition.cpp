// Constrained repartitioning with PT-Scotch's single vertex weight.
//
// The paper agglomerates each region into one vertex of the node graph and asks ParMETIS for
// a two-constraint partition (nodes, and region vertices weighted 1000 so they spread). PT-Scotch
// balances one weight and its distributed API has no fixed vertices, so the two balances are
// reached as "partition, then repair if needed":
//
// 1. graph: the tet dual graph with every region collapsed into one vertex (weight: its tet
//    count; every other tet weight 1), hosted on the lowest rank owning part of the region.
//    PT-Scotch balances the tets and keeps each region whole (it is one vertex) and next to
//    its surroundings. If work (the regions' tets per part) is balanced too, this is the plan.
// 2. repaired: otherwise the regions are dealt to parts first, largest first to the part with
//    the least work so far (LPT, ties by id, so the deal is the same on any rank count); then
//    the unmarked tets alone are partitioned with PT-Scotch onto a weighted complete-graph
//    target whose part capacities are what each part still needs to reach the mean tet count.
//    Work is then as even as the region sizes allow and tets even by construction; the price
//    is that a region may land away from its surroundings.
// The plan with the smaller worst imbalance (tets, nodes or work) wins, the smaller sum on a tie. A region larger than a
// fair share of the work goes to one part whatever is done (reported, not an error); with no
// region at all the plan is plain balancing of the tets.
//
// Before either, with one part per rank, a plan that costs what is marked, not the mesh:
// 0. kept: every region goes to the rank owning most of it unless that rank has a fair share
//    of the work already (then to the rank with the least: the parts of a split region), the
//    unmarked tets stay, then layers of unmarked tets along the interfaces pass from parts
//    with more tets or nodes to neighbours with fewer (diffusion). Taken when tets and nodes
//    are within the tolerance and the work is within it of what dealing the regions out would
//    reach; PT-Scotch on the whole dual graph (most of a large cycle's repartition) and the
//    migration of most of the mesh are then not needed. Otherwise it competes with the two
//    plans below.
#include "repartition.hpp"

#include <algorithm>
#include <limits>
#include <map>
#include <numeric>
#include <optional>
#include <unordered_map>
#include <utility>

#include "adjacency.hpp"
#include "halo.hpp"
#include "mark.hpp"
#include "partition.hpp"

namespace remesh {

namespace {

struct IdRank {
  GlobalId id;
  std::int64_t tets;
  std::int32_t rank;
  std::int32_t pad;
};

std::int64_t owned_unmarked(const Mesh& mesh, const std::vector<GlobalId>& region) {
  std::int64_t count = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) count += mesh.tet_ghost[t] == kOwned && region[t] < 0;
  return count;
}

double worst(const RepartitionPlan& p) { return std::max({p.tet_imbalance, p.node_imbalance, p.work_imbalance}); }

// Better: a smaller worst imbalance; on a tie (one big region bounds the work either way) the
// smaller total.
bool better(const RepartitionPlan& a, const RepartitionPlan& b) {
  if (worst(a) != worst(b)) return worst(a) < worst(b);
  return a.tet_imbalance + a.node_imbalance + a.work_imbalance < b.tet_imbalance + b.node_imbalance + b.work_imbalance;
}

// Plan 1: regions agglomerated into single vertices of the dual graph.
std::vector<int> graph_plan(const Mesh& mesh, const std::vector<GlobalId>& region, const std::vector<RegionInfo>& regions,
                            const Halo& halo, const std::vector<LocalId>& neighbour, const Comm& comm, int parts) {
  const std::int64_t unmarked = owned_unmarked(mesh, region);
  std::int64_t hosted = 0;
  for (const auto& r : regions) hosted += r.host == comm.rank();
  const auto counts = comm.allgather(unmarked + hosted);
  const auto unmarked_counts = comm.allgather(unmarked);
  std::vector<std::int64_t> first(comm.size() + 1, 0);
  for (int r = 0; r < comm.size(); ++r) first[r + 1] = first[r] + counts[r];

  std::unordered_map<GlobalId, std::int64_t> region_vertex;
  {
    std::vector<std::int64_t> next(comm.size());
    for (int r = 0; r < comm.size(); ++r) next[r] = first[r] + unmarked_counts[r];
    for (const auto& r : regions) region_vertex[r.id] = next[r.host]++;
  }
  std::vector<std::int64_t> vertex(mesh.num_tets(), -1);
  std::int64_t k = first[comm.rank()];
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0)
      vertex[t] = region_vertex.at(region[t]);
    else if (mesh.tet_ghost[t] == kOwned)
      vertex[t] = k++;
  halo.sync(comm, vertex);

  // Edges of region vertices gathered at their hosts, each neighbour once.
  std::vector<std::vector<std::int64_t>> to_host(comm.size());  // pairs (region vertex, neighbour)
  DistributedGraph graph;
  std::vector<std::int64_t> row;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    row.clear();
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour[4 * t + f];
      if (n >= 0) row.push_back(vertex[n]);
    }
    if (region[t] >= 0) {
      const int host = std::lower_bound(regions.begin(), regions.end(), region[t],
                                        [](const RegionInfo& r, GlobalId id) { return r.id < id; })->host;
      for (auto v : row)
        if (v != vertex[t]) to_host[host].insert(to_host[host].end(), {vertex[t], v});
      continue;
    }
    std::sort(row.begin(), row.end());
    row.erase(std::unique(row.begin(), row.end()), row.end());
    graph.edges.insert(graph.edges.end(), row.begin(), row.end());
    graph.offsets.push_back(static_cast<std::int64_t>(graph.edges.size()));
    graph.weights.push_back(1);
  }
  const auto at_host = comm.exchange(to_host).data;
  std::map<std::int64_t, std::vector<std::int64_t>> region_edges;
  for (std::size_t e = 0; e + 1 < at_host.size(); e += 2) region_edges[at_host[e]].push_back(at_host[e + 1]);
  std::vector<GlobalId> hosted_ids;
  for (const auto& r : regions)
    if (r.host == comm.rank()) {
      hosted_ids.push_back(r.id);
      auto& edges = region_edges[region_vertex.at(r.id)];
      std::sort(edges.begin(), edges.end());
      edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
      graph.edges.insert(graph.edges.end(), edges.begin(), edges.end());
      graph.offsets.push_back(static_cast<std::int64_t>(graph.edges.size()));
      graph.weights.push_back(r.tets);
    }
  const auto vertex_part = partition_graph(std::move(graph), comm, parts);

  // Hosts tell every rank where their regions go.
  std::vector<std::vector<std::int64_t>> announce(comm.size());
  for (std::size_t h = 0; h < hosted_ids.size(); ++h)
    for (int r = 0; r < comm.size(); ++r)
      announce[r].insert(announce[r].end(), {hosted_ids[h], vertex_part[static_cast<std::size_t>(unmarked) + h]});
  const auto announced = comm.exchange(announce).data;
  std::unordered_map<GlobalId, int> region_part;
  for (std::size_t e = 0; e + 1 < announced.size(); e += 2) region_part[announced[e]] = static_cast<int>(announced[e + 1]);

  std::vector<int> part(mesh.num_tets(), 0);
  std::size_t next = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0)
      part[t] = region_part.at(region[t]);
    else if (mesh.tet_ghost[t] == kOwned)
      part[t] = vertex_part[next++];
  halo.sync(comm, part);
  return part;
}

struct Deal {
  std::unordered_map<GlobalId, int> region_part;
  std::vector<std::int64_t> work;  // per part
};

// Regions dealt to parts by work: largest first to the part with the least so far (LPT, ties
// by id, so the deal is the same on any rank count). With `keep_up_to`, a region goes to its
// keeper instead while the keeper's work stays within it.
Deal deal_regions(const std::vector<RegionInfo>& regions, int parts, double keep_up_to = 0) {
  std::vector<RegionInfo> by_size = regions;
  std::sort(by_size.begin(), by_size.end(),
            [](const RegionInfo& a, const RegionInfo& b) { return a.tets != b.tets ? a.tets > b.tets : a.id < b.id; });
  Deal deal;
  deal.work.assign(parts, 0);
  for (const auto& r : by_size) {
    const bool kept = r.keeper < parts && static_cast<double>(deal.work[r.keeper] + r.tets) <= keep_up_to;
    const int p = kept ? r.keeper
                       : static_cast<int>(std::min_element(deal.work.begin(), deal.work.end()) - deal.work.begin());
    deal.work[p] += r.tets;
    deal.region_part[r.id] = p;
  }
  return deal;
}

// This rank's share of the nodes each part will hold under a tet assignment (a node once in
// every part with one of its tets), counted at the nodes this rank owns, whose owner sees all
// their tets; kept up to date as tets change part.
class NodeTally {
 public:
  NodeTally(const Mesh& mesh, Topology& topology, const Comm& comm, const std::vector<int>& part, int parts)
      : mesh_(mesh), around_(topology.node_tets()), halo_(topology.node_halo()), comm_(comm), counted_(part),
        held_(parts, 0), seen_(parts, -1), touched_(mesh.num_nodes(), -1) {
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      if (halo_.owned(n, comm_)) count(static_cast<LocalId>(n), 1);
  }
  // `changed`: the tets whose part may differ from the last count.
  void update(const std::vector<int>& part, const std::vector<LocalId>& changed) {
    ++stamp_;
    nodes_.clear();
    for (auto t : changed)
      if (part[t] != counted_[t])
        for (auto n : mesh_.tet(t))
          if (touched_[n] != stamp_ && halo_.owned(static_cast<std::size_t>(n), comm_)) {
            touched_[n] = stamp_;
            nodes_.push_back(n);
          }
    for (auto n : nodes_) count(n, -1);
    for (auto t : changed) counted_[t] = part[t];
    for (auto n : nodes_) count(n, 1);
  }
  const std::vector<std::int64_t>& held() const { return held_; }

 private:
  void count(LocalId n, int sign) {
    ++visit_;
    for (auto t : around_.row(static_cast<std::size_t>(n))) {
      const int p = counted_[t];
      if (seen_[p] == visit_) continue;
      seen_[p] = visit_;
      held_[p] += sign;
    }
  }

  const Mesh& mesh_;
  const Csr& around_;
  const Halo& halo_;
  const Comm& comm_;
  std::vector<int> counted_;
  std::vector<std::int64_t> held_, seen_, touched_;
  std::vector<LocalId> nodes_;
  std::int64_t visit_ = 0, stamp_ = 0;
};

// Plan 0 (one part per rank): regions to their keepers, largest first, unless the keeper's
// work would pass a fair share (the mean work per part or the largest region, whichever is
// more, times the tolerance), then to the part with the least work so far: the parts of a
// split region, each about the mean work, mostly share a keeper, and are spread so, while a
// dominating region stays where it is. The unmarked tets stay where they are, then
// first-order diffusion between neighbouring parts: each part passes to each neighbouring part
// with a lower load the difference times 1 / (1 + the largest number of neighbours), taken
// from the unmarked tets on their common interface, one layer per round. A part's load is the
// larger of its tets and the nodes it holds, each over its mean (on tets alone, the parts a
// split placed on ranks that held none of the region ended with more nodes per tet than the
// others, past the tolerance). A rank moves the unmarked tets it owns wherever they are by now,
// so that tets given to a part that then has too many go on to the next part (it could not
// pass them on itself), and shares a part's quota with the other ranks owning tets there.
std::vector<int> kept_plan(const Mesh& mesh, const std::vector<GlobalId>& region, const std::vector<RegionInfo>& regions,
                           Topology& topology, const Comm& comm, double tolerance) {
  constexpr int kMaxDiffusionRounds = 256, kStuckRounds = 8;
  constexpr double kProgress = 1e-3;  // of the worst load, over kStuckRounds rounds
  const int parts = comm.size(), me = comm.rank();
  const Halo& halo = topology.tet_halo();
  const auto& neighbour = topology.face_neighbours();
  std::int64_t total_work = 0, largest = 0;
  for (const auto& r : regions) {
    total_work += r.tets;
    largest = std::max(largest, r.tets);
  }
  const double fair = tolerance * std::max(static_cast<double>(total_work) / parts, static_cast<double>(largest));
  const auto placed = deal_regions(regions, parts, fair).region_part;
  std::vector<int> part(mesh.num_tets(), me);
  std::vector<std::int64_t> mine(parts, 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    if (region[t] >= 0) part[t] = placed.at(region[t]);
    ++mine[part[t]];
  }
  halo.sync(comm, part);

  const auto movable = [&](LocalId t) { return mesh.tet_ghost[t] == kOwned && region[t] < 0; };
  // Round in which a tet was last queued for the next round's frontier, or was given away.
  std::vector<int> queued(mesh.num_tets(), -1), given_in(mesh.num_tets(), -1);
  std::vector<LocalId> frontier;  // movable tets with a face on another part
  std::vector<std::uint8_t> neighbour_part(parts, 0);
  std::vector<std::int64_t> movable_in(parts, 0);  // this rank's movable tets per part
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (!movable(static_cast<LocalId>(t))) continue;
    ++movable_in[me];
    bool on_interface = false;
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour[4 * t + f];
      if (n >= 0 && part[n] != me) {
        neighbour_part[part[n]] = 1;
        on_interface = true;
      }
    }
    if (on_interface) frontier.push_back(static_cast<LocalId>(t));
  }
  int degree = 0;
  for (auto b : neighbour_part) degree += b;
  const double alpha = 1.0 / (1 + comm.max(degree));
  std::vector<LocalId> ghosts;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] != kOwned) ghosts.push_back(static_cast<LocalId>(t));
  std::vector<int> ghost_part(ghosts.size());
  NodeTally tally(mesh, topology, comm, part, parts);

  // Halfway to the tolerance, so that what the fills then add or remove on a rank leaves room.
  const double aim = 1 + (tolerance - 1) / 2;
  std::vector<LocalId> next, given;
  // Per part: tets, held nodes, ranks with movable tets there; and the tets given.
  std::vector<std::int64_t> counts(3 * static_cast<std::size_t>(parts) + 1);
  std::int64_t gave = 0;  // in the last round
  std::vector<double> load(parts);
  double best = std::numeric_limits<double>::infinity();
  int since_best = 0;
  for (int round = 0; round < kMaxDiffusionRounds; ++round) {
    for (int q = 0; q < parts; ++q) {
      counts[q] = mine[q];
      counts[parts + q] = tally.held()[q];
      counts[2 * parts + q] = movable_in[q] > 0;
    }
    counts.back() = gave;
    const auto total = comm.sum(counts);
    if (round > 0 && total.back() == 0) break;
    const auto mean = [&](int k) {
      return std::max(1.0, static_cast<double>(std::accumulate(total.begin() + k * parts, total.begin() + (k + 1) * parts,
                                                               std::int64_t{0})) / parts);
    };
    const double mean_tets = mean(0), mean_nodes = mean(1);
    for (int q = 0; q < parts; ++q)
      load[q] = std::max(static_cast<double>(total[q]) / mean_tets, static_cast<double>(total[parts + q]) / mean_nodes) / aim;
    const double worst_load = *std::max_element(load.begin(), load.end());
    if (worst_load <= 1) break;
    // Stuck: the loaded parts have no unmarked tets left on their interfaces, or their tets and
    // nodes pull apart.
    if (worst_load < best * (1 - kProgress)) {
      best = worst_load;
      since_best = 0;
    } else if (++since_best == kStuckRounds) {
      break;
    }
    // What part p passes to part q this round, shared by the ranks with movable tets in p.
    std::unordered_map<std::int64_t, std::int64_t> quota;
    const auto quota_of = [&](int p, int q) -> std::int64_t& {
      const auto [it, added] = quota.try_emplace(static_cast<std::int64_t>(p) * parts + q, 0);
      if (added && load[q] < load[p])
        it->second = static_cast<std::int64_t>(alpha * (load[p] - load[q]) * mean_tets * aim /
                                               static_cast<double>(std::max<std::int64_t>(1, total[2 * parts + p])));
      return it->second;
    };
    next.clear();
    given.clear();
    const auto queue = [&](LocalId t) {
      if (queued[t] == round) return;
      queued[t] = round;
      next.push_back(t);
    };
    for (auto t : frontier) {
      if (!movable(t)) continue;
      const int p = part[t];
      bool on_interface = false;
      for (int f = 0; f < 4 && part[t] == p; ++f) {
        const LocalId n = neighbour[4 * t + f];
        if (n < 0 || part[n] == p || given_in[n] == round) continue;  // given this round: where it was until the next
        on_interface = true;
        const int q = part[n];
        auto& left = quota_of(p, q);
        if (left > 0) {
          part[t] = q;
          given_in[t] = round;
          --left;
          --mine[p];
          ++mine[q];
          --movable_in[p];
          ++movable_in[q];
          given.push_back(t);
        }
      }
      if (part[t] == p && on_interface) queue(t);
    }
    for (auto t : given) {
      queue(t);
      for (int f = 0; f < 4; ++f) {
        const LocalId n = neighbour[4 * t + f];
        if (n >= 0 && movable(n)) queue(n);
      }
    }
    for (std::size_t g = 0; g < ghosts.size(); ++g) ghost_part[g] = part[ghosts[g]];
    halo.sync(comm, part);
    // A ghost another rank gave away puts its part on our interface too.
    for (std::size_t g = 0; g < ghosts.size(); ++g)
      if (part[ghosts[g]] != ghost_part[g])
        for (int f = 0; f < 4; ++f) {
          const LocalId n = neighbour[4 * static_cast<std::size_t>(ghosts[g]) + f];
          if (n >= 0 && movable(n)) queue(n);
        }
    std::swap(frontier, next);
    gave = static_cast<std::int64_t>(given.size());
    given.insert(given.end(), ghosts.begin(), ghosts.end());
    tally.update(part, given);
  }
  return part;
}

// Plan 2: regions dealt by work, then the unmarked tets fitted around them.
std::vector<int> repaired_plan(const Mesh& mesh, const std::vector<GlobalId>& region, const std::vector<RegionInfo>& regions,
                               const Halo& halo, const std::vector<LocalId>& neighbour, const Comm& comm, int parts) {
  const auto [region_part, work] = deal_regions(regions, parts);
  const std::int64_t total = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  std::vector<std::int64_t> capacity(parts);
  for (int p = 0; p < parts; ++p) capacity[p] = std::max<std::int64_t>(1, total / parts - work[p]);

  std::vector<std::int64_t> vertex(mesh.num_tets(), -1);
  const std::int64_t unmarked = owned_unmarked(mesh, region);
  std::int64_t k = comm.exclusive_scan(unmarked);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned && region[t] < 0) vertex[t] = k++;
  halo.sync(comm, vertex);

  std::vector<int> part(mesh.num_tets(), 0);
  std::vector<int> unmarked_part;
  if (comm.min(unmarked) > 0) {
    DistributedGraph graph;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      if (vertex[t] < 0 || mesh.tet_ghost[t] != kOwned) continue;
      for (int f = 0; f < 4; ++f) {
        const LocalId n = neighbour[4 * t + f];
        if (n >= 0 && vertex[n] >= 0) graph.edges.push_back(vertex[n]);
      }
      graph.offsets.push_back(static_cast<std::int64_t>(graph.edges.size()));
    }
    unmarked_part = partition_graph(std::move(graph), comm, parts, capacity);
  } else {
    // A rank without unmarked tets: PT-Scotch would get an empty piece. Fill the capacities in
    // global order instead.
    std::int64_t position = comm.exclusive_scan(unmarked);
    std::vector<std::int64_t> end(parts);
    std::int64_t sum = 0, all = 0;
    for (auto c : capacity) all += c;
    const std::int64_t total_unmarked = comm.sum(unmarked);
    for (int p = 0; p < parts; ++p) end[p] = (sum += capacity[p]) * total_unmarked / all;
    for (std::int64_t u = 0; u < unmarked; ++u, ++position)
      unmarked_part.push_back(static_cast<int>(std::upper_bound(end.begin(), end.end(), position) - end.begin()));
  }
  std::size_t next = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (region[t] >= 0)
      part[t] = region_part.at(region[t]);
    else if (mesh.tet_ghost[t] == kOwned)
      part[t] = std::min(unmarked_part[next++], parts - 1);
  halo.sync(comm, part);
  return part;
}

}  // namespace

std::vector<RegionInfo> region_infos(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm) {
  std::map<GlobalId, std::int64_t> mine;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned && region[t] >= 0) ++mine[region[t]];
  std::vector<std::vector<IdRank>> send(comm.size());
  for (const auto& [id, tets] : mine)
    for (int r = 0; r < comm.size(); ++r) send[r].push_back({id, tets, comm.rank(), 0});
  std::map<GlobalId, RegionInfo> all;
  for (const auto& e : comm.exchange(send).data) {
    auto [it, added] = all.emplace(e.id, RegionInfo{e.id, e.tets, e.rank, e.rank, e.tets});
    if (!added) {
      auto& info = it->second;
      info.tets += e.tets;
      info.host = std::min(info.host, static_cast<int>(e.rank));
      if (e.tets > info.kept_tets || (e.tets == info.kept_tets && e.rank < info.keeper)) {
        info.keeper = e.rank;
        info.kept_tets = e.tets;
      }
    }
  }
  std::vector<RegionInfo> out;
  for (const auto& [id, info] : all) out.push_back(info);
  return out;
}

std::vector<GlobalId> regions_with_margin(const Mesh& mesh, const std::vector<GlobalId>& region, int layers,
                                          const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  std::vector<std::uint8_t> marks(mesh.num_tets()), room(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    marks[t] = region[t] >= 0;
    room[t] = static_cast<std::uint8_t>(marks[t] ? layers : 0);
  }
  grow_marks(mesh, topo.tet_halo(), marks, 1, room, comm);
  return colour_regions(mesh, std::vector<bool>(marks.begin(), marks.end()), comm, &topo).region;
}

std::vector<GlobalId> regions_with_own_margins(const Mesh& mesh, const std::vector<GlobalId>& region, int layers,
                                               const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  std::vector<GlobalId> planned = region;
  for (int layer = 0; layer < layers; ++layer) {
    // Every tet around an owned tet's node is here, owned or ghost.
    std::vector<GlobalId> nearest(mesh.num_nodes(), -1);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (planned[t] >= 0)
        for (auto n : mesh.tet(t)) nearest[n] = nearest[n] < 0 ? planned[t] : std::min(nearest[n], planned[t]);
    std::vector<GlobalId> grown = planned;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      if (mesh.tet_ghost[t] != kOwned || planned[t] >= 0) continue;
      for (auto n : mesh.tet(t))
        if (nearest[n] >= 0) grown[t] = grown[t] < 0 ? nearest[n] : std::min(grown[t], nearest[n]);
    }
    planned = std::move(grown);
    topo.tet_halo().sync(comm, planned);
  }
  return planned;
}

std::vector<GlobalId> region_ids(const Mesh& mesh) {
  const Field* f = mesh.tet_fields.find(kRegion);
  if (!f) throw Error(std::string("no cell array ") + kRegion + " (run remesh-colour first)");
  std::vector<GlobalId> out(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) out[t] = static_cast<GlobalId>(f->value(t));
  return out;
}

void measure_plan(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm, RepartitionPlan& plan,
                  int parts, Topology& topology) {
  std::vector<std::int64_t> tets(parts, 0), work(parts, 0);
  std::int64_t moving = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    ++tets[plan.part[t]];
    if (region[t] >= 0) ++work[plan.part[t]];
    moving += plan.part[t] != comm.rank();
  }
  plan.tets = comm.sum(tets);
  plan.nodes = comm.sum(NodeTally(mesh, topology, comm, plan.part, parts).held());
  plan.work = comm.sum(work);
  plan.moving = comm.sum(moving);
  plan.tet_imbalance = imbalance(plan.tets);
  plan.node_imbalance = imbalance(plan.nodes);
  plan.work_imbalance = imbalance(plan.work);
}

RepartitionPlan plan_repartition(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm,
                                 const RepartitionOptions& options, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const int parts = options.parts > 0 ? options.parts : comm.size();
  const auto regions = region_infos(mesh, region, comm);
  const Halo& halo = topo.tet_halo();
  const auto& neighbour = topo.face_neighbours();

  std::int64_t total_work = 0;
  for (const auto& r : regions) total_work += r.tets;
  RepartitionPlan best;
  for (const auto& r : regions)
    if (parts > 1 && r.tets * parts > total_work * options.tolerance) best.oversized.push_back(r.id);

  std::optional<RepartitionPlan> kept;
  if (parts == comm.size()) {
    kept.emplace();
    kept->oversized = best.oversized;
    kept->part = kept_plan(mesh, region, regions, topo, comm, options.tolerance);
    kept->method = "kept";
    measure_plan(mesh, region, comm, *kept, parts, topo);
    const double dealt_work = regions.empty() ? 1 : imbalance(deal_regions(regions, parts).work);
    if (kept->tet_imbalance <= options.tolerance && kept->node_imbalance <= options.tolerance &&
        kept->work_imbalance <= options.tolerance * std::max(1.0, dealt_work))
      return *kept;
  }
  // The plans that were tried and not taken: the best of them competes with the one chosen.
  const auto choose = [&](RepartitionPlan chosen, double other_worst) {
    chosen.other_worst = other_worst;
    if (kept && better(*kept, chosen)) {
      kept->other_worst = worst(chosen);
      return *kept;
    }
    return chosen;
  };
  const std::int64_t total = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  std::int64_t vertices = owned_unmarked(mesh, region);
  for (const auto& r : regions) vertices += r.host == comm.rank();
  const bool graph_possible = parts > 1 && comm.min(vertices) > 0 && total >= 16 * parts;
  if (graph_possible) {
    best.part = graph_plan(mesh, region, regions, halo, neighbour, comm, parts);
    best.method = "graph";
    measure_plan(mesh, region, comm, best, parts, topo);
    if (worst(best) <= options.tolerance || regions.empty()) return choose(best, 0);
  }
  if (parts == 1) {
    best.part.assign(mesh.num_tets(), 0);
    best.method = "graph";
    measure_plan(mesh, region, comm, best, parts, topo);
    return best;
  }
  RepartitionPlan repaired;
  repaired.oversized = best.oversized;
  repaired.part = repaired_plan(mesh, region, regions, halo, neighbour, comm, parts);
  repaired.method = "repaired";
  measure_plan(mesh, region, comm, repaired, parts, topo);
  if (!graph_possible) return choose(repaired, 0);
  if (better(repaired, best)) return choose(repaired, worst(best));
  return choose(best, worst(repaired));
}

void verify_regions_local(const Mesh& mesh, const std::vector<GlobalId>& region, const Comm& comm) {
  std::vector<std::vector<std::int64_t>> to_home(comm.size());
  std::vector<GlobalId> mine;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned && region[t] >= 0) mine.push_back(region[t]);
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  for (auto id : mine) to_home[static_cast<std::size_t>(id % comm.size())].insert(to_home[static_cast<std::size_t>(id % comm.size())].end(), {id, comm.rank()});
  const auto at_home = comm.exchange(to_home).data;
  std::unordered_map<GlobalId, std::int64_t> first_rank;
  std::string error;
  for (std::size_t e = 0; e + 1 < at_home.size() && error.empty(); e += 2) {
    auto [it, added] = first_rank.emplace(at_home[e], at_home[e + 1]);
    if (!added)
      error = "region " + std::to_string(at_home[e]) + " is split between ranks " + std::to_string(it->second) +
              " and " + std::to_string(at_home[e + 1]);
  }
  comm.raise_if_any(error);
  // Whole on one rank, each region can show that its id is remesh-colour's: the smallest cell
  // id among its tets.
  std::unordered_map<GlobalId, GlobalId> smallest;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned && region[t] >= 0) {
      auto [it, added] = smallest.emplace(region[t], mesh.tet_gid[t]);
      if (!added) it->second = std::min(it->second, mesh.tet_gid[t]);
    }
  for (const auto& [id, least] : smallest)
    if (id != least) {
      error = "region " + std::to_string(id) + " is not a region remesh-colour made (its smallest cell id is " +
              std::to_string(least) + ")";
      break;
    }
  comm.raise_if_any(error);
}

}  // namespace remesh
