#pragma once
// The connectivity derived from one state of a piece (its tets, nodes and ghosts): face
// neighbours, node -> tets and the tet and node halos, each built on first use and then shared
// by every step that works on that state. Mark, colour and repartition's plan all see the same
// tets; before this, one cycle built the tet halo and the face neighbours five times each.
// Arrays added to the mesh do not change its state; what changes its cells or nodes (migrate,
// the fill, merge, rebalance) calls invalidate(), and a topology used after such a change
// without it throws rather than answer for the old mesh.
#include <optional>
#include <vector>

#include "adjacency.hpp"
#include "comm.hpp"
#include "halo.hpp"
#include "mesh.hpp"

namespace remesh {

// A mesh state's node and tet halos, handed from the reader's validation to the cycle's first
// stage, which would otherwise build them again.
struct Halos {
  Halo nodes, tets;
};

class Topology {
 public:
  Topology(const Mesh& mesh, const Comm& comm);
  // With the halos already built for this mesh state.
  Topology(const Mesh& mesh, const Comm& comm, Halos halos);

  const std::vector<LocalId>& face_neighbours();  // adjacency.hpp
  const Csr& node_tets();
  const Halo& tet_halo();   // collective when it is built
  const Halo& node_halo();  // collective when it is built

  // The mesh's cells or nodes changed: everything is built again when next asked for.
  void invalidate();
  // The same, with the new state's tet halo already known (migrate and rebuild_ghosts return it).
  void invalidate(Halo tet_halo);
  // The halos, built if need be, moved out: they are built again if asked for after.
  Halos take_halos();

 private:
  struct State {
    std::size_t tets = 0, nodes = 0, tris = 0;
    const LocalId* tet_nodes = nullptr;
    const GlobalId* node_gid = nullptr;
    std::uint64_t kept = 0;  // Mesh::kept
    bool operator==(const State&) const = default;
  };
  State current() const;
  void require_same_state() const;

  const Mesh& mesh_;
  const Comm& comm_;
  State built_for_;
  std::optional<std::vector<LocalId>> face_neighbours_;
  std::optional<Csr> node_tets_;
  std::optional<Halo> tet_halo_, node_halo_;
};

// The caller's topology of this mesh state if it has one, else `own`, made for this call.
inline Topology& shared_or_own(Topology* shared, std::optional<Topology>& own, const Mesh& mesh, const Comm& comm) {
  return shared ? *shared : own.emplace(mesh, comm);
}

}  // namespace remesh
