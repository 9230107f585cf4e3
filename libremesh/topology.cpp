#include "topology.hpp"

#include "error.hpp"

namespace remesh {

Topology::Topology(const Mesh& mesh, const Comm& comm) : mesh_(mesh), comm_(comm), built_for_(current()) {}

Topology::Topology(const Mesh& mesh, const Comm& comm, Halos halos) : Topology(mesh, comm) {
  if (halos.nodes.owner.size() != mesh.num_nodes() || halos.tets.owner.size() != mesh.num_tets())
    throw Error("internal: halos of another mesh state");
  node_halo_ = std::move(halos.nodes);
  tet_halo_ = std::move(halos.tets);
}

Halos Topology::take_halos() {
  node_halo();
  tet_halo();
  Halos halos{std::move(*node_halo_), std::move(*tet_halo_)};
  node_halo_.reset();
  tet_halo_.reset();
  return halos;
}

Topology::State Topology::current() const {
  return {mesh_.num_tets(), mesh_.num_nodes(), mesh_.num_tris(), mesh_.tet_nodes.data(), mesh_.node_gid.data(),
          mesh_.kept};
}

void Topology::require_same_state() const {
  if (!(current() == built_for_)) throw Error("internal: the mesh's cells changed without Topology::invalidate()");
}

void Topology::invalidate() {
  built_for_ = current();
  face_neighbours_.reset();
  node_tets_.reset();
  tet_halo_.reset();
  node_halo_.reset();
}

void Topology::invalidate(Halo tet_halo) {
  invalidate();
  if (tet_halo.owner.size() != mesh_.num_tets()) throw Error("internal: a tet halo of another mesh state");
  tet_halo_ = std::move(tet_halo);
}

const std::vector<LocalId>& Topology::face_neighbours() {
  require_same_state();
  if (!face_neighbours_) face_neighbours_ = remesh::face_neighbours(mesh_);
  return *face_neighbours_;
}

const Csr& Topology::node_tets() {
  require_same_state();
  if (!node_tets_) node_tets_ = node_to_tets(mesh_);
  return *node_tets_;
}

const Halo& Topology::tet_halo() {
  require_same_state();
  if (!tet_halo_) tet_halo_ = build_tet_halo(mesh_, comm_, node_halo());
  return *tet_halo_;
}

const Halo& Topology::node_halo() {
  require_same_state();
  if (!node_halo_) node_halo_ = build_node_halo(mesh_, comm_);
  return *node_halo_;
}

}  // namespace remesh
