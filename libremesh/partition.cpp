#include "partition.hpp"

#include <mpi.h>
// ptscotch.h needs stdio and the MPI types first.
#include <cstdio>
#include <ptscotch.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <cstdlib>
#include <numeric>

#include "adjacency.hpp"
#include "halo.hpp"

namespace remesh {

namespace {

// RAII for the PT-Scotch graph and strategy handles.
class ScotchGraph {
 public:
  explicit ScotchGraph(MPI_Comm comm) {
    if (SCOTCH_dgraphInit(&graph_, comm) != 0) throw Error("PT-Scotch: cannot initialise a graph");
  }
  ~ScotchGraph() { SCOTCH_dgraphExit(&graph_); }
  ScotchGraph(const ScotchGraph&) = delete;
  ScotchGraph& operator=(const ScotchGraph&) = delete;
  SCOTCH_Dgraph* get() { return &graph_; }

 private:
  SCOTCH_Dgraph graph_;
};

class ScotchLocalGraph {
 public:
  ScotchLocalGraph() {
    if (SCOTCH_graphInit(&graph_) != 0) throw Error("Scotch: cannot initialise a graph");
  }
  ~ScotchLocalGraph() { SCOTCH_graphExit(&graph_); }
  ScotchLocalGraph(const ScotchLocalGraph&) = delete;
  ScotchLocalGraph& operator=(const ScotchLocalGraph&) = delete;
  SCOTCH_Graph* get() { return &graph_; }

 private:
  SCOTCH_Graph graph_;
};

class ScotchStrategy {
 public:
  ScotchStrategy() { SCOTCH_stratInit(&strategy_); }
  ~ScotchStrategy() { SCOTCH_stratExit(&strategy_); }
  ScotchStrategy(const ScotchStrategy&) = delete;
  ScotchStrategy& operator=(const ScotchStrategy&) = delete;
  SCOTCH_Strat* get() { return &strategy_; }

 private:
  SCOTCH_Strat strategy_;
};

class ScotchArch {
 public:
  ScotchArch() { SCOTCH_archInit(&arch_); }
  ~ScotchArch() { SCOTCH_archExit(&arch_); }
  ScotchArch(const ScotchArch&) = delete;
  ScotchArch& operator=(const ScotchArch&) = delete;
  SCOTCH_Arch* get() { return &arch_; }

 private:
  SCOTCH_Arch arch_;
};

// Deals tets out by global id: independent of the rank count, needs no graph, and is balanced
// for the tiny meshes it is used on.
std::vector<int> parts_by_id(const Mesh& mesh, int parts) {
  std::vector<int> part(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    part[t] = static_cast<int>(static_cast<std::uint64_t>(mesh.tet_gid[t]) % static_cast<std::uint64_t>(parts));
  return part;
}

}  // namespace

std::vector<int> parts_by_position(const Mesh& mesh, const Comm& comm) {
  const auto owned = static_cast<std::int64_t>(mesh.num_owned_tets());
  const std::int64_t total = comm.sum(owned);
  std::int64_t position = comm.exclusive_scan(owned);
  std::vector<int> part(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) part[t] = static_cast<int>(position++ * comm.size() / total);
  return part;
}

namespace {

// The 21 low bits of v spread to every third bit.
std::uint64_t spread_bits(std::uint64_t v) {
  v &= 0x1fffff;
  v = (v | v << 32) & 0x1f00000000ffff;
  v = (v | v << 16) & 0x1f0000ff0000ff;
  v = (v | v << 8) & 0x100f00f00f00f00f;
  v = (v | v << 4) & 0x10c30c30c30c30c3;
  v = (v | v << 2) & 0x1249249249249249;
  return v;
}

}  // namespace

std::vector<int> parts_along_curve(const Mesh& mesh, const Comm& comm) {
  std::array<double, 3> low{}, high{};
  for (int k = 0; k < 3; ++k) {
    double lo = std::numeric_limits<double>::max(), hi = std::numeric_limits<double>::lowest();
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
      lo = std::min(lo, mesh.coords[3 * n + k]);
      hi = std::max(hi, mesh.coords[3 * n + k]);
    }
    low[k] = comm.min(lo);
    high[k] = comm.max(hi);
  }
  const double cells = static_cast<double>(1 << 21) - 1;
  std::vector<std::uint64_t> key(mesh.num_tets(), 0);
  std::vector<std::uint64_t> owned_keys;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    std::uint64_t code = 0;
    for (int k = 0; k < 3; ++k) {
      double c = 0;
      for (auto n : mesh.tet(t)) c += 0.25 * mesh.coords[3 * static_cast<std::size_t>(n) + k];
      const double extent = high[k] - low[k];
      const double x = extent > 0 ? (c - low[k]) / extent : 0;
      code |= spread_bits(static_cast<std::uint64_t>(std::clamp(x, 0.0, 1.0) * cells)) << k;
    }
    key[t] = code;
    owned_keys.push_back(code);
  }
  // Splitters from a regular sample of every rank's keys, weighted by its count: each rank
  // sends every rank the same sample.
  std::sort(owned_keys.begin(), owned_keys.end());
  constexpr std::size_t kSamplesPerRank = 256;
  const std::int64_t total = comm.sum(static_cast<std::int64_t>(owned_keys.size()));
  const std::size_t samples =
      total == 0 ? 0
                 : static_cast<std::size_t>(std::ceil(static_cast<double>(kSamplesPerRank * comm.size()) *
                                                      static_cast<double>(owned_keys.size()) / static_cast<double>(total)));
  std::vector<std::uint64_t> sample;
  for (std::size_t k = 0; k < samples; ++k) sample.push_back(owned_keys[k * owned_keys.size() / samples]);
  auto everyone = comm.exchange(std::vector<std::vector<std::uint64_t>>(comm.size(), sample)).data;
  std::sort(everyone.begin(), everyone.end());
  std::vector<std::uint64_t> splitters;
  for (int r = 1; r < comm.size(); ++r)
    splitters.push_back(everyone.empty() ? 0 : everyone[everyone.size() * static_cast<std::size_t>(r) / comm.size()]);
  std::vector<int> part(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      part[t] = static_cast<int>(std::upper_bound(splitters.begin(), splitters.end(), key[t]) - splitters.begin());
  return part;
}

double imbalance(const std::vector<std::int64_t>& per_part) {
  if (per_part.empty()) return 1.0;
  const double total = static_cast<double>(std::accumulate(per_part.begin(), per_part.end(), std::int64_t{0}));
  if (total == 0) return 1.0;
  const double largest = static_cast<double>(*std::max_element(per_part.begin(), per_part.end()));
  return largest / (total / static_cast<double>(per_part.size()));
}

namespace {

std::vector<SCOTCH_Num> narrow(const std::vector<std::int64_t>& v) {
  std::vector<SCOTCH_Num> out(v.size());
  for (std::size_t k = 0; k < v.size(); ++k) {
    if (v[k] > std::numeric_limits<SCOTCH_Num>::max()) throw Error("PT-Scotch: graph too large for its 32-bit numbers");
    out[k] = static_cast<SCOTCH_Num>(v[k]);
  }
  return out;
}

// `v` at PT-Scotch's width, `v` itself freed: the graph is not held twice while Scotch works.
std::vector<SCOTCH_Num> narrow_and_free(std::vector<std::int64_t>& v) {
  auto out = narrow(v);
  std::vector<std::int64_t>().swap(v);
  return out;
}

}  // namespace

std::vector<int> partition_local_graph(const LocalGraph& graph, int parts) {
  if (parts <= 1 || graph.vertices() == 0) return std::vector<int>(graph.vertices(), 0);
  std::vector<SCOTCH_Num> offsets = narrow(graph.offsets), edges = narrow(graph.edges),
                          vertex_weights = narrow(graph.vertex_weights), edge_weights = narrow(graph.edge_weights);
  ::setenv("SCOTCH_PTHREAD_NUMBER", "1", 0);
  ScotchLocalGraph scotch;
  const auto n = static_cast<SCOTCH_Num>(graph.vertices());
  if (SCOTCH_graphBuild(scotch.get(), 0, n, offsets.data(), offsets.data() + 1,
                        vertex_weights.empty() ? nullptr : vertex_weights.data(), nullptr,
                        static_cast<SCOTCH_Num>(edges.size()), edges.data(),
                        edge_weights.empty() ? nullptr : edge_weights.data()) != 0)
    throw Error("Scotch: cannot build the graph");
  SCOTCH_randomReset();  // as in partition_graph: the same graph, the same parts
  ScotchStrategy strategy;
  std::vector<SCOTCH_Num> part(graph.vertices(), 0);
  if (SCOTCH_graphPart(scotch.get(), parts, strategy.get(), part.data()) != 0) throw Error("Scotch: partitioning failed");
  return {part.begin(), part.end()};
}

std::vector<int> partition_graph(DistributedGraph graph, const Comm& comm, int parts,
                                 const std::vector<std::int64_t>& capacities) {
  const std::size_t vertices = graph.vertices();
  std::vector<SCOTCH_Num> offsets = narrow_and_free(graph.offsets), edges = narrow_and_free(graph.edges),
                          weights = narrow_and_free(graph.weights);
  // PT-Scotch 7 starts worker threads in every rank by default; on a node already running one
  // rank per core they only compete, ten times slower. A user's own setting wins.
  ::setenv("SCOTCH_PTHREAD_NUMBER", "1", 0);
  ScotchGraph scotch(comm.raw());
  const auto n = static_cast<SCOTCH_Num>(vertices);
  const auto m = static_cast<SCOTCH_Num>(edges.size());
  if (SCOTCH_dgraphBuild(scotch.get(), 0, n, n, offsets.data(), offsets.data() + 1, weights.empty() ? nullptr : weights.data(),
                         nullptr, m, m, edges.data(), nullptr, nullptr) != 0)
    throw Error("PT-Scotch: cannot build the distributed graph");
  // PT-Scotch's pseudo-random state lives in the process and advances with every call: without
  // the reset a plan would depend on the partitionings the process made before it (a cycle's
  // balance changes the plan of the next cycle's repartition from the same mesh).
  SCOTCH_randomReset();
  ScotchStrategy strategy;
  std::vector<SCOTCH_Num> part(vertices + 1, 0);
  if (capacities.empty()) {
    if (SCOTCH_dgraphPart(scotch.get(), parts, strategy.get(), part.data()) != 0) throw Error("PT-Scotch: partitioning failed");
  } else {
    ScotchArch arch;
    const auto sizes = narrow(capacities);
    if (SCOTCH_archCmpltw(arch.get(), parts, sizes.data()) != 0) throw Error("PT-Scotch: cannot build the weighted target");
    if (SCOTCH_dgraphMap(scotch.get(), arch.get(), strategy.get(), part.data()) != 0) throw Error("PT-Scotch: mapping failed");
  }
  return {part.begin(), part.end() - 1};
}

std::vector<int> partition_tets(const Mesh& mesh, const Comm& comm, const PartitionOptions& options,
                                Topology* topology) {
  const int parts = options.parts > 0 ? options.parts : comm.size();
  const auto owned = static_cast<std::int64_t>(mesh.num_owned_tets());
  const std::int64_t total = comm.sum(owned);
  if (parts == 1) return std::vector<int>(mesh.num_tets(), 0);
  if (total < options.min_tets_per_part * parts || comm.min(owned) == 0)
    return parts_by_id(mesh, parts);

  // Owned tets are the graph's vertices, numbered contiguously rank after rank; ghosts learn
  // their owner's number through the halo.
  const std::int64_t first = comm.exclusive_scan(owned);
  std::vector<std::int64_t> vertex(mesh.num_tets(), -1);
  std::vector<LocalId> owned_tets;
  owned_tets.reserve(static_cast<std::size_t>(owned));
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      vertex[t] = first + static_cast<std::int64_t>(owned_tets.size());
      owned_tets.push_back(static_cast<LocalId>(t));
    }
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  topo.tet_halo().sync(comm, vertex);

  const auto& neighbour = topo.face_neighbours();
  DistributedGraph graph;
  graph.edges.reserve(4 * owned_tets.size());
  for (const LocalId t : owned_tets) {
    for (int f = 0; f < 4; ++f) {
      const LocalId other = neighbour[4 * static_cast<std::size_t>(t) + f];
      if (other >= 0) graph.edges.push_back(vertex[other]);
    }
    graph.offsets.push_back(static_cast<std::int64_t>(graph.edges.size()));
  }
  std::vector<std::int64_t>().swap(vertex);
  const auto owned_part = partition_graph(std::move(graph), comm, parts);
  std::vector<int> part(mesh.num_tets(), 0);
  for (std::size_t k = 0; k < owned_tets.size(); ++k) part[owned_tets[k]] = static_cast<int>(owned_part[k]);
  topo.tet_halo().sync(comm, part);
  return part;
}

}  // namespace remesh
