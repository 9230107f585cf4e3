#include "migrate.hpp"

#include <algorithm>
#include <unordered_map>

#include "adjacency.hpp"
#include "bytes.hpp"
#include "halo.hpp"

namespace remesh {

std::vector<LocalId> triangle_tets(const Mesh& mesh) {
  // Only the rows find_tet_with_face reads, those of each triangle's smallest node: a map of
  // every node's tets was built for this twice per migration and once per merge.
  std::vector<std::uint8_t> first_corner(mesh.num_nodes(), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    const auto v = mesh.tri(s);
    first_corner[static_cast<std::size_t>(std::min({v[0], v[1], v[2]}))] = 1;
  }
  return triangle_tets(mesh, node_to_tets(mesh.tet_nodes, mesh.num_nodes(), first_corner));
}

std::vector<LocalId> triangle_tets(const Mesh& mesh, const Csr& around) {
  std::vector<LocalId> out(mesh.num_tris(), -1);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_ghost[s] != kOwned) continue;
    const auto v = mesh.tri(s);
    out[s] = find_tet_with_face(mesh, around, {v[0], v[1], v[2]}, nullptr,
                                [&](LocalId t) { return mesh.tet_ghost[t] == kOwned; });
    if (out[s] < 0)
      throw Error("boundary triangle " + std::to_string(mesh.tri_gid[s]) +
                  " is not a face of any owned tet");
  }
  return out;
}

namespace {

// Builds, per destination rank, one message holding the listed tets, the triangles on them
// and the nodes they use (each node once per message).
class Outbox {
 public:
  Outbox(const Mesh& mesh, int ranks) : mesh_(mesh), messages_(ranks), tets_(ranks), tris_(ranks) {}

  void add_tet(int rank, LocalId t) { tets_[rank].push_back(t); }
  void add_tri(int rank, LocalId s) { tris_[rank].push_back(s); }

  std::vector<std::vector<std::byte>> pack() {
    std::vector<LocalId> stamp(mesh_.num_nodes(), -1);
    const std::size_t node_bytes = mesh_.node_fields.record_bytes();
    const std::size_t tet_bytes = mesh_.tet_fields.record_bytes();
    const std::size_t tri_bytes = mesh_.tri_fields.record_bytes();
    for (std::size_t r = 0; r < messages_.size(); ++r) {
      std::vector<LocalId> nodes;
      for (auto t : tets_[r])
        for (auto n : mesh_.tet(t))
          if (stamp[n] != static_cast<LocalId>(r)) {
            stamp[n] = static_cast<LocalId>(r);
            nodes.push_back(n);
          }
      auto& out = messages_[r];
      out.reserve(nodes.size() * (32 + node_bytes) + tets_[r].size() * (40 + tet_bytes) +
                  tris_[r].size() * (36 + tri_bytes) + 24);
      ByteWriter w(out);
      w.put<std::uint64_t>(nodes.size());
      w.put<std::uint64_t>(tets_[r].size());
      w.put<std::uint64_t>(tris_[r].size());
      for (auto n : nodes) {
        w.put(mesh_.node_gid[n]);
        for (int k = 0; k < 3; ++k) w.put(mesh_.coords[3 * n + k]);
        mesh_.node_fields.write_record(n, w.grow(node_bytes));
      }
      for (auto t : tets_[r]) {
        w.put(mesh_.tet_gid[t]);
        for (auto n : mesh_.tet(t)) w.put(mesh_.node_gid[n]);
        mesh_.tet_fields.write_record(t, w.grow(tet_bytes));
      }
      for (auto s : tris_[r]) {
        w.put(mesh_.tri_gid[s]);
        for (auto n : mesh_.tri(s)) w.put(mesh_.node_gid[n]);
        w.put(mesh_.tri_patch[s]);
        mesh_.tri_fields.write_record(s, w.grow(tri_bytes));
      }
    }
    return std::move(messages_);
  }

 private:
  const Mesh& mesh_;
  std::vector<std::vector<std::byte>> messages_;
  std::vector<std::vector<LocalId>> tets_, tris_;
};

// Appends received tets, triangles and nodes to `mesh` with the given ghost state, skipping
// nodes already present. Cells come once: every message holds cells its sender owns and the
// receiver does not (migrate: the receiver holds only those staying with it; rebuild_ghosts:
// its own only), so they need no map of the cells there (a hash map of every id per rank); a
// cell owned twice is what the halo's check reports.
class Inbox {
 public:
  explicit Inbox(Mesh& mesh) : mesh_(mesh) {
    node_index_.reserve(mesh.num_nodes());
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      node_index_.emplace(mesh.node_gid[n], static_cast<LocalId>(n));
  }

  // Room for all that the messages bring, at once: growing by doubling as they are unpacked
  // left up to twice the mesh allocated (heaptrack, the import's migration at 1.19M tets).
  void reserve(const Received<std::byte>& received, int ranks) {
    std::uint64_t nodes = 0, tets = 0, tris = 0;
    for (int r = 0; r < ranks; ++r) {
      ByteReader in(received.from(r));
      nodes += in.get<std::uint64_t>();  // an upper bound: nodes already here are skipped
      tets += in.get<std::uint64_t>();
      tris += in.get<std::uint64_t>();
    }
    auto grow = [](auto& v, std::uint64_t more) { v.reserve(v.size() + more); };
    grow(mesh_.node_gid, nodes);
    grow(mesh_.coords, 3 * nodes);
    grow(mesh_.tet_gid, tets);
    grow(mesh_.tet_nodes, 4 * tets);
    grow(mesh_.tet_ghost, tets);
    grow(mesh_.tri_gid, tris);
    grow(mesh_.tri_nodes, 3 * tris);
    grow(mesh_.tri_ghost, tris);
    grow(mesh_.tri_patch, tris);
    for (auto& f : mesh_.node_fields.fields) grow(f.bytes, nodes * f.tuple_bytes());
    for (auto& f : mesh_.tet_fields.fields) grow(f.bytes, tets * f.tuple_bytes());
    for (auto& f : mesh_.tri_fields.fields) grow(f.bytes, tris * f.tuple_bytes());
  }

  void unpack(std::span<const std::byte> message, std::uint8_t ghost_state) {
    ByteReader in(message);
    const auto nodes = in.get<std::uint64_t>();
    const auto tets = in.get<std::uint64_t>();
    const auto tris = in.get<std::uint64_t>();
    const std::size_t node_bytes = mesh_.node_fields.record_bytes();
    const std::size_t tet_bytes = mesh_.tet_fields.record_bytes();
    const std::size_t tri_bytes = mesh_.tri_fields.record_bytes();
    for (std::uint64_t k = 0; k < nodes; ++k) {
      const auto gid = in.get<GlobalId>();
      double xyz[3];
      for (double& x : xyz) x = in.get<double>();
      const auto record = in.take(node_bytes);
      if (node_index_.emplace(gid, static_cast<LocalId>(mesh_.num_nodes())).second) {
        mesh_.node_gid.push_back(gid);
        mesh_.coords.insert(mesh_.coords.end(), xyz, xyz + 3);
        mesh_.node_fields.append_record(record);
      }
    }
    for (std::uint64_t k = 0; k < tets; ++k) {
      const auto gid = in.get<GlobalId>();
      LocalId v[4];
      for (auto& n : v) n = node_index_.at(in.get<GlobalId>());
      const auto record = in.take(tet_bytes);
      mesh_.tet_gid.push_back(gid);
      mesh_.tet_nodes.insert(mesh_.tet_nodes.end(), v, v + 4);
      mesh_.tet_ghost.push_back(ghost_state);
      mesh_.tet_fields.append_record(record);
    }
    for (std::uint64_t k = 0; k < tris; ++k) {
      const auto gid = in.get<GlobalId>();
      LocalId v[3];
      for (auto& n : v) n = node_index_.at(in.get<GlobalId>());
      const auto patch = in.get<std::int32_t>();
      const auto record = in.take(tri_bytes);
      mesh_.tri_gid.push_back(gid);
      mesh_.tri_nodes.insert(mesh_.tri_nodes.end(), v, v + 3);
      mesh_.tri_ghost.push_back(ghost_state);
      mesh_.tri_patch.push_back(patch);
      mesh_.tri_fields.append_record(record);
    }
  }

 private:
  Mesh& mesh_;
  std::unordered_map<GlobalId, LocalId> node_index_;
};

}  // namespace

Halo migrate(Mesh& mesh, const std::vector<int>& dest, const Comm& comm) {
  const auto tri_tet = triangle_tets(mesh);
  // Only what changes rank goes through the messages; the rest stays where it is (a cycle's
  // repartition moves a few percent, and packing every tet was most of the migration).
  Outbox outbox(mesh, comm.size());
  std::vector<bool> tet_stays(mesh.num_tets(), false), tri_stays(mesh.num_tris(), false);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    if (dest[t] < 0 || dest[t] >= comm.size())
      throw Error("migrate: destination rank " + std::to_string(dest[t]) + " out of range");
    if (dest[t] == comm.rank())
      tet_stays[t] = true;
    else
      outbox.add_tet(dest[t], static_cast<LocalId>(t));
  }
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_ghost[s] != kOwned) continue;
    if (tet_stays[static_cast<std::size_t>(tri_tet[s])])
      tri_stays[s] = true;
    else
      outbox.add_tri(dest[tri_tet[s]], static_cast<LocalId>(s));
  }
  const auto received = comm.exchange(outbox.pack());
  mesh.keep(tet_stays, tri_stays);
  {
    Inbox inbox(mesh);
    inbox.reserve(received, comm.size());
    for (int r = 0; r < comm.size(); ++r) inbox.unpack(received.from(r), kOwned);
  }
  return rebuild_ghosts(mesh, comm);
}

Halo rebuild_ghosts(Mesh& mesh, const Comm& comm) {
  mesh.remove_ghosts();
  const auto sharing = ranks_sharing_nodes(mesh, comm);
  const auto tri_tet = triangle_tets(mesh);
  Outbox outbox(mesh, comm.size());
  // A cell goes to every rank that shares a node of its tet (a triangle's: the tet it bounds).
  // Found again for each triangle rather than kept per tet: a list per tet, almost all empty.
  std::vector<int> to;
  auto destinations = [&](std::size_t t) -> const std::vector<int>& {
    to.clear();
    for (auto n : mesh.tet(t)) to.insert(to.end(), sharing[n].begin(), sharing[n].end());
    std::sort(to.begin(), to.end());
    to.erase(std::unique(to.begin(), to.end()), to.end());
    return to;
  };
  // The tet halo follows from what goes where, both sides listing by id: the rendezvous over
  // every cell id that build_tet_halo does (to catch pieces that disagree) was half of the
  // merge, for ghosts this function has just made.
  Halo halo;
  halo.owner.assign(mesh.num_tets(), comm.rank());
  halo.send.assign(comm.size(), {});
  halo.recv.assign(comm.size(), {});
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int r : destinations(t)) {
      outbox.add_tet(r, static_cast<LocalId>(t));
      halo.send[r].push_back(static_cast<LocalId>(t));
    }
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    for (int r : destinations(static_cast<std::size_t>(tri_tet[s]))) outbox.add_tri(r, static_cast<LocalId>(s));
  const auto received = comm.exchange(outbox.pack());
  Inbox inbox(mesh);
  inbox.reserve(received, comm.size());
  for (int r = 0; r < comm.size(); ++r) {
    const std::size_t first = mesh.num_tets();
    inbox.unpack(received.from(r), kGhost);
    halo.owner.resize(mesh.num_tets(), r);
    for (std::size_t t = first; t < mesh.num_tets(); ++t) halo.recv[r].push_back(static_cast<LocalId>(t));
  }
  for (auto* lists : {&halo.send, &halo.recv})
    for (auto& list : *lists)
      std::sort(list.begin(), list.end(), [&](LocalId a, LocalId b) { return mesh.tet_gid[a] < mesh.tet_gid[b]; });
  return halo;
}

}  // namespace remesh
