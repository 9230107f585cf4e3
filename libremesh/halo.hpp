#pragma once
// Ownership of shared nodes and ghost tets, and the exchange of values from owners to copies.
//
// Nothing here gathers anything on one rank: each global id has a "home" rank (gid mod size),
// every rank tells the homes what it holds, and the homes answer who owns what and who holds
// copies. The homes also see every copy of a node or a cell at once, which is where
// cross-piece inconsistencies (different coordinates, two owners) are caught.
#include <cstring>
#include <unordered_map>
#include <vector>

#include "comm.hpp"
#include "mesh.hpp"

namespace remesh {

struct Halo {
  std::vector<int> owner;                  // per local entity: the owning rank
  std::vector<std::vector<LocalId>> send;  // per rank: owned entities whose values go there
  std::vector<std::vector<LocalId>> recv;  // per rank: copies filled from there, same order

  bool owned(std::size_t i, const Comm& comm) const { return owner[i] == comm.rank(); }

  // Copies the owners' values (width values per entity) onto every copy.
  template <class T>
  void sync(const Comm& comm, std::vector<T>& values, std::size_t width = 1) const {
    std::vector<std::vector<T>> out(comm.size());
    for (int r = 0; r < comm.size(); ++r)
      for (auto i : send[r])
        out[r].insert(out[r].end(), values.begin() + i * width, values.begin() + (i + 1) * width);
    const auto in = comm.exchange(out);
    for (int r = 0; r < comm.size(); ++r) {
      const auto from = in.from(r);
      if (from.size() != recv[r].size() * width)
        throw Error("halo exchange: rank " + std::to_string(r) + " sent " +
                    std::to_string(from.size()) + " values, expected " +
                    std::to_string(recv[r].size() * width));
      for (std::size_t k = 0; k < recv[r].size(); ++k)
        std::copy(from.begin() + k * width, from.begin() + (k + 1) * width,
                  values.begin() + recv[r][k] * width);
    }
  }

  // Combines every copy's value into its owner's with `op`, then gives all copies the result.
  template <class T, class Op>
  void reduce(const Comm& comm, std::vector<T>& values, Op op) const {
    std::vector<std::vector<T>> out(comm.size());
    for (int r = 0; r < comm.size(); ++r)
      for (auto i : recv[r]) out[r].push_back(values[i]);
    const auto in = comm.exchange(out);
    for (int r = 0; r < comm.size(); ++r) {
      const auto from = in.from(r);
      if (from.size() != send[r].size())
        throw Error("halo reduction: rank " + std::to_string(r) + " sent " + std::to_string(from.size()) +
                    " values, expected " + std::to_string(send[r].size()));
      for (std::size_t k = 0; k < send[r].size(); ++k) values[send[r][k]] = op(values[send[r][k]], from[k]);
    }
    sync(comm, values);
  }
};

// Node ownership: the lowest rank owning a tet that uses the node. Collective. Throws
// CollectiveError if a node's copies have different coordinates.
Halo build_node_halo(const Mesh& mesh, const Comm& comm);

// Ghost tets' owners, given the nodes' (build_node_halo). Collective. Throws CollectiveError if
// a cell id (tet or triangle) is owned twice, a ghost tet is owned nowhere, or a ghost's nodes
// differ from its owner's.
Halo build_tet_halo(const Mesh& mesh, const Comm& comm, const Halo& node_halo);

// For every local node, the other ranks whose owned tets use it (sorted). Collective.
std::vector<std::vector<int>> ranks_sharing_nodes(const Mesh& mesh, const Comm& comm);

// The home rank of a global id in the rendezvous.
inline int home_rank(GlobalId gid, int size) { return static_cast<int>(gid % size); }

}  // namespace remesh
