#include "halo.hpp"

#include <algorithm>
#include <cstdint>
#include <sstream>

namespace remesh {

namespace {

struct NodeNote {
  GlobalId gid;
  double xyz[3];
  std::int32_t in_owned_tet;
};

struct Answer {
  GlobalId gid;
  std::int32_t rank;
  std::int32_t kind;  // 0: the owner is `rank`; 1: `rank` holds a copy of a node you own
};

std::vector<bool> nodes_of_owned_tets(const Mesh& mesh) {
  std::vector<bool> used(mesh.num_nodes(), false);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      for (auto n : mesh.tet(t)) used[n] = true;
  return used;
}

std::string format_point(const double* p) {
  std::ostringstream s;
  s.precision(17);
  s << "(" << p[0] << ", " << p[1] << ", " << p[2] << ")";
  return s.str();
}

// Fills halo.send/recv from the answers: both sides order each list by global id.
void build_lists(Halo& halo, const std::vector<GlobalId>& gid, const Comm& comm,
                 const std::vector<std::vector<std::pair<GlobalId, LocalId>>>& send_pairs) {
  halo.send.assign(comm.size(), {});
  halo.recv.assign(comm.size(), {});
  std::vector<std::vector<std::pair<GlobalId, LocalId>>> recv_pairs(comm.size());
  for (std::size_t i = 0; i < gid.size(); ++i)
    if (halo.owner[i] != comm.rank())
      recv_pairs[halo.owner[i]].emplace_back(gid[i], static_cast<LocalId>(i));
  for (int r = 0; r < comm.size(); ++r) {
    auto s = send_pairs[r];
    std::sort(s.begin(), s.end());
    for (auto& p : s) halo.send[r].push_back(p.second);
    std::sort(recv_pairs[r].begin(), recv_pairs[r].end());
    for (auto& p : recv_pairs[r]) halo.recv[r].push_back(p.second);
  }
}

// Sorts `items` by key(item) (a signed integer), keeping the order of equal keys (the notes come
// rank by rank, so ties stay in rank order): least significant digit first, 11 bits a pass, as
// many passes as the keys' range has digits. The rendezvous sorts every cell's note by global id,
// where std::sort was a large part of building the tet halo.
template <class T, class Key>
void sort_by_key(std::vector<T>& items, Key key) {
  if (items.empty()) return;
  constexpr int kBits = 11;
  constexpr std::uint64_t kDigit = (std::uint64_t{1} << kBits) - 1;
  std::int64_t lowest = key(items.front()), highest = lowest;
  for (const auto& item : items) {
    lowest = std::min<std::int64_t>(lowest, key(item));
    highest = std::max<std::int64_t>(highest, key(item));
  }
  const auto from_zero = [&](const T& item) {
    return static_cast<std::uint64_t>(key(item)) - static_cast<std::uint64_t>(lowest);
  };
  const std::uint64_t range = static_cast<std::uint64_t>(highest) - static_cast<std::uint64_t>(lowest);
  std::vector<T> sorted(items.size());
  std::vector<std::size_t> start(kDigit + 2);
  for (int shift = 0; shift < 64 && (range >> shift) != 0; shift += kBits) {
    std::fill(start.begin(), start.end(), 0);
    for (const auto& item : items) ++start[((from_zero(item) >> shift) & kDigit) + 1];
    for (std::size_t d = 1; d < start.size(); ++d) start[d] += start[d - 1];
    for (const auto& item : items) sorted[start[(from_zero(item) >> shift) & kDigit]++] = item;
    items.swap(sorted);
  }
}

// The local index of each id the answers name (the first entity with it), from one pass over
// the entities' ids: a map of those ids (for the tet halo and the shared nodes, the few at the
// interfaces), not of every entity here (an allocation per tet every time a halo is built).
std::unordered_map<GlobalId, LocalId> index_of(const std::vector<GlobalId>& gid, std::span<const Answer> answers) {
  std::unordered_map<GlobalId, LocalId> map;
  map.reserve(answers.size());
  for (const auto& a : answers) map.emplace(a.gid, -1);
  for (std::size_t i = 0; i < gid.size(); ++i)
    if (const auto it = map.find(gid[i]); it != map.end() && it->second < 0) it->second = static_cast<LocalId>(i);
  std::erase_if(map, [](const auto& entry) { return entry.second < 0; });  // not here: at() throws
  return map;
}

}  // namespace

Halo build_node_halo(const Mesh& mesh, const Comm& comm) {
  const auto used = nodes_of_owned_tets(mesh);
  std::vector<std::vector<NodeNote>> notes(comm.size());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    NodeNote note{mesh.node_gid[n], {mesh.coords[3 * n], mesh.coords[3 * n + 1], mesh.coords[3 * n + 2]},
                  used[n] ? 1 : 0};
    notes[home_rank(note.gid, comm.size())].push_back(note);
  }
  const auto at_home = comm.exchange(notes);

  struct Held {
    GlobalId gid;
    int rank;
    std::size_t index;
  };
  std::vector<Held> held;
  held.reserve(at_home.data.size());
  for (int r = 0; r < comm.size(); ++r)
    for (std::size_t k = at_home.offset[r]; k < at_home.offset[r + 1]; ++k)
      held.push_back({at_home.data[k].gid, r, k});
  sort_by_key(held, [](const Held& h) { return h.gid; });

  std::string error;
  std::vector<std::vector<Answer>> answers(comm.size());
  for (std::size_t begin = 0; begin < held.size();) {
    std::size_t end = begin;
    while (end < held.size() && held[end].gid == held[begin].gid) ++end;
    int owner = -1;
    for (std::size_t k = begin; k < end; ++k)
      if (at_home.data[held[k].index].in_owned_tet) {
        owner = held[k].rank;
        break;
      }
    if (owner < 0) owner = held[begin].rank;
    const double* first = at_home.data[held[begin].index].xyz;
    for (std::size_t k = begin; k < end; ++k) {
      const double* other = at_home.data[held[k].index].xyz;
      if (error.empty() && std::memcmp(first, other, sizeof(double) * 3) != 0)
        error = "shared node " + std::to_string(held[begin].gid) + " has coordinates " +
                format_point(first) + " in piece " + std::to_string(held[begin].rank) + " but " +
                format_point(other) + " in piece " + std::to_string(held[k].rank);
      answers[held[k].rank].push_back({held[k].gid, owner, 0});
      if (held[k].rank != owner) answers[owner].push_back({held[k].gid, held[k].rank, 1});
    }
    begin = end;
  }
  comm.raise_if_any(error);
  const auto back = comm.exchange(answers);

  Halo halo;
  halo.owner.assign(mesh.num_nodes(), comm.rank());
  const auto local = index_of(mesh.node_gid, back.data);
  std::vector<std::vector<std::pair<GlobalId, LocalId>>> send_pairs(comm.size());
  for (const auto& a : back.data) {
    const LocalId n = local.at(a.gid);
    if (a.kind == 0)
      halo.owner[n] = a.rank;
    else
      send_pairs[a.rank].emplace_back(a.gid, n);
  }
  build_lists(halo, mesh.node_gid, comm, send_pairs);
  return halo;
}

namespace {
struct CellNote {
  GlobalId gid;
  GlobalId nodes[4];  // global node ids; nodes[3] = -1 for a triangle
  std::int32_t owned;
  std::int32_t is_tri;
};
}  // namespace

Halo build_tet_halo(const Mesh& mesh, const Comm& comm, const Halo& node_halo) {
  // An owned tet without a corner on another rank can have no copy elsewhere that agrees with
  // it, so its id goes to the rendezvous alone, for the check that no other piece owns it too,
  // and a copy of it elsewhere is an error by that alone (its nodes cannot be the owner's).
  // Nearly all tets of a large mesh are such, and their full notes were most of the read's
  // checks.
  std::vector<std::uint8_t> shared(mesh.num_nodes(), 0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) shared[n] = node_halo.owner[n] != comm.rank();
  for (const auto& list : node_halo.send)
    for (auto n : list) shared[static_cast<std::size_t>(n)] = 1;
  std::vector<std::vector<CellNote>> notes(comm.size());
  std::vector<std::vector<GlobalId>> alone(comm.size());  // owned tets' ids without their nodes
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    const bool owned = mesh.tet_ghost[t] == kOwned;
    if (owned && !shared[v[0]] && !shared[v[1]] && !shared[v[2]] && !shared[v[3]]) {
      alone[home_rank(mesh.tet_gid[t], comm.size())].push_back(mesh.tet_gid[t]);
      continue;
    }
    CellNote note{mesh.tet_gid[t], {}, owned ? 1 : 0, 0};
    for (int k = 0; k < 4; ++k) note.nodes[k] = mesh.node_gid[v[k]];
    notes[home_rank(note.gid, comm.size())].push_back(note);
  }
  for (std::size_t t = 0; t < mesh.num_tris(); ++t) {
    if (mesh.tri_ghost[t] != kOwned) continue;
    CellNote note{mesh.tri_gid[t], {}, 1, 1};
    for (int k = 0; k < 3; ++k) note.nodes[k] = mesh.node_gid[mesh.tri(t)[k]];
    note.nodes[3] = -1;
    notes[home_rank(note.gid, comm.size())].push_back(note);
  }
  const auto at_home = comm.exchange(notes);
  const auto alone_at_home = comm.exchange(alone);
  alone = {};

  constexpr std::size_t kAlone = std::size_t{1} << 63;  // Held::index of an id that came alone
  struct Held {
    GlobalId gid;
    int owned_first;  // 0 for owned, so owners sort first
    int rank;
    std::size_t index;  // into at_home, or kAlone | index into alone_at_home
  };
  std::vector<Held> held;
  held.reserve(at_home.data.size() + alone_at_home.data.size());
  for (int r = 0; r < comm.size(); ++r) {
    for (std::size_t k = at_home.offset[r]; k < at_home.offset[r + 1]; ++k)
      held.push_back({at_home.data[k].gid, at_home.data[k].owned ? 0 : 1, r, k});
    for (std::size_t k = alone_at_home.offset[r]; k < alone_at_home.offset[r + 1]; ++k)
      held.push_back({alone_at_home.data[k], 0, r, kAlone | k});
  }
  sort_by_key(held, [](const Held& h) { return 2 * h.gid + h.owned_first; });  // owners first

  std::string error;
  std::vector<std::vector<Answer>> answers(comm.size());
  for (std::size_t begin = 0; begin < held.size();) {
    std::size_t end = begin;
    while (end < held.size() && held[end].gid == held[begin].gid) ++end;
    const GlobalId gid = held[begin].gid;
    if (held[begin].owned_first != 0) {
      if (error.empty())
        error = "ghost cell " + std::to_string(gid) + " in piece " +
                std::to_string(held[begin].rank) + " is owned by no piece";
    } else if (end - begin > 1 && held[begin + 1].owned_first == 0) {
      if (error.empty())
        error = "duplicate owned GlobalCellIds " + std::to_string(gid) + " in pieces " +
                std::to_string(held[begin].rank) + " and " + std::to_string(held[begin + 1].rank);
    } else {
      const int owner = held[begin].rank;
      const CellNote* owner_note = (held[begin].index & kAlone) ? nullptr : &at_home.data[held[begin].index];
      for (std::size_t k = begin + 1; k < end; ++k) {
        const auto& copy = at_home.data[held[k].index];
        if (error.empty() && (!owner_note || std::memcmp(copy.nodes, owner_note->nodes, sizeof copy.nodes) != 0))
          error = "ghost cell " + std::to_string(gid) + " in piece " + std::to_string(held[k].rank) +
                  " has other nodes than in its owner piece " + std::to_string(owner);
        answers[held[k].rank].push_back({gid, owner, 0});
        answers[owner].push_back({gid, held[k].rank, 1});
      }
    }
    begin = end;
  }
  comm.raise_if_any(error);
  const auto back = comm.exchange(answers);

  Halo halo;
  halo.owner.assign(mesh.num_tets(), comm.rank());
  const auto local = index_of(mesh.tet_gid, back.data);
  std::vector<std::vector<std::pair<GlobalId, LocalId>>> send_pairs(comm.size());
  for (const auto& a : back.data) {
    const LocalId t = local.at(a.gid);
    if (a.kind == 0)
      halo.owner[t] = a.rank;
    else
      send_pairs[a.rank].emplace_back(a.gid, t);
  }
  build_lists(halo, mesh.tet_gid, comm, send_pairs);
  return halo;
}

std::vector<std::vector<int>> ranks_sharing_nodes(const Mesh& mesh, const Comm& comm) {
  const auto used = nodes_of_owned_tets(mesh);
  std::vector<std::vector<GlobalId>> notes(comm.size());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (used[n]) notes[home_rank(mesh.node_gid[n], comm.size())].push_back(mesh.node_gid[n]);
  const auto at_home = comm.exchange(notes);

  std::vector<std::pair<GlobalId, int>> held;
  held.reserve(at_home.data.size());
  for (int r = 0; r < comm.size(); ++r)
    for (auto gid : at_home.from(r)) held.emplace_back(gid, r);
  sort_by_key(held, [](const std::pair<GlobalId, int>& h) { return h.first; });
  std::vector<std::vector<Answer>> answers(comm.size());
  for (std::size_t begin = 0; begin < held.size();) {
    std::size_t end = begin;
    while (end < held.size() && held[end].first == held[begin].first) ++end;
    for (std::size_t a = begin; a < end && end - begin > 1; ++a)
      for (std::size_t b = begin; b < end; ++b)
        if (a != b) answers[held[a].second].push_back({held[a].first, held[b].second, 1});
    begin = end;
  }
  const auto back = comm.exchange(answers);

  std::vector<std::vector<int>> sharing(mesh.num_nodes());
  const auto local = index_of(mesh.node_gid, back.data);
  for (const auto& a : back.data) sharing[local.at(a.gid)].push_back(a.rank);
  for (auto& s : sharing) std::sort(s.begin(), s.end());
  return sharing;
}

}  // namespace remesh
