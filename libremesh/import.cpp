#include "import.hpp"

#include <algorithm>
#include <array>

#include "cgns.hpp"
#include "contract.hpp"
#include "error.hpp"

namespace remesh {

namespace {

struct NodeRecord {
  GlobalId id;
  double xyz[3];
};
struct TetRecord {
  GlobalId id;
  GlobalId nodes[4];
};
struct TriangleRecord {
  GlobalId id;
  GlobalId nodes[3];
  std::int64_t patch;
};
using FaceKey = std::array<GlobalId, 3>;

// What one rank holds once rank 0 has dealt the whole file out.
struct Share {
  std::vector<NodeRecord> nodes;          // the directory: ids with id mod ranks == rank
  std::vector<TetRecord> tets;            // a run of the file's tets
  std::vector<TriangleRecord> triangles;  // those whose smallest node is in the directory
};

int directory_of(GlobalId id, int ranks) { return static_cast<int>(((id % ranks) + ranks) % ranks); }

FaceKey sorted_key(const GlobalId* v) {
  FaceKey k{v[0], v[1], v[2]};
  std::sort(k.begin(), k.end());
  return k;
}

template <class T>
void append(std::vector<T>& to, const Received<T>& got) {
  to.insert(to.end(), got.data.begin(), got.data.end());
}

// Rounds of the dealing: rank 0 announces each one with the largest status (the others pass 0).
enum Round : int { kNone = 0, kBatch = 1, kDone = 2, kFailed = 3 };

// One batch from rank 0 to every rank (collective; the other ranks send nothing).
void deal(std::vector<std::vector<NodeRecord>>& nodes, std::vector<std::vector<TetRecord>>& tets,
          std::vector<std::vector<TriangleRecord>>& triangles, Share& share, const Comm& comm) {
  append(share.nodes, comm.exchange(nodes));
  append(share.tets, comm.exchange(tets));
  append(share.triangles, comm.exchange(triangles));
  for (auto& v : nodes) std::vector<NodeRecord>().swap(v);
  for (auto& v : tets) std::vector<TetRecord>().swap(v);
  for (auto& v : triangles) std::vector<TriangleRecord>().swap(v);
}

// Rank 0's sink: buffers records per destination and deals a batch out whenever it is full.
class Dealer : public MeshSink {
 public:
  Dealer(Share& share, const Comm& comm, std::size_t batch_bytes)
      : share_(share), comm_(comm), batch_bytes_(batch_bytes), nodes_(comm.size()), tets_(comm.size()),
        triangles_(comm.size()) {}

  void expect_tets(std::int64_t at_most) override { tets_expected_ = at_most; }
  void node(GlobalId id, const double (&xyz)[3]) override {
    nodes_[directory_of(id, comm_.size())].push_back({id, {xyz[0], xyz[1], xyz[2]}});
    grow(sizeof(NodeRecord));
  }
  void tet(GlobalId id, const GlobalId (&v)[4]) override {
    // Tets in file order, an even share of the announced count each (the last rank takes any
    // surplus): neighbours in the file are mostly neighbours in space.
    const std::int64_t expected = std::max(tets_expected_, tets_dealt_ + 1);
    const auto rank = std::min<std::int64_t>(tets_dealt_ * comm_.size() / expected, comm_.size() - 1);
    tets_[static_cast<std::size_t>(rank)].push_back({id, {v[0], v[1], v[2], v[3]}});
    ++tets_dealt_;
    grow(sizeof(TetRecord));
  }
  void triangle(GlobalId id, std::int32_t patch, const GlobalId (&v)[3]) override {
    const GlobalId smallest = std::min({v[0], v[1], v[2]});
    triangles_[directory_of(smallest, comm_.size())].push_back({id, {v[0], v[1], v[2]}, patch});
    grow(sizeof(TriangleRecord));
  }
  void patch_name(std::int32_t patch, const std::string& name) override {
    patch_names_.push_back(std::to_string(patch) + "=" + name);
  }

  void flush() {
    comm_.max(static_cast<int>(kBatch));
    deal(nodes_, tets_, triangles_, share_, comm_);
    buffered_ = 0;
  }
  std::vector<std::string>& patch_names() { return patch_names_; }

 private:
  void grow(std::size_t bytes) {
    buffered_ += bytes;
    if (buffered_ >= batch_bytes_) flush();
  }

  Share& share_;
  const Comm& comm_;
  std::size_t batch_bytes_, buffered_ = 0;
  std::int64_t tets_expected_ = 0, tets_dealt_ = 0;
  std::vector<std::vector<NodeRecord>> nodes_;
  std::vector<std::vector<TetRecord>> tets_;
  std::vector<std::vector<TriangleRecord>> triangles_;
  std::vector<std::string> patch_names_;
};

// Rank 0 reads and deals; the others take batches until rank 0 says it is done or failed.
Share stream(const std::string& name, const std::function<void(MeshSink&)>& read, const Comm& comm,
             const ImportOptions& options, std::vector<std::string>& patch_names) {
  Share share;
  if (comm.rank() == 0) {
    Dealer dealer(share, comm, options.batch_bytes);
    std::string error;
    try {
      read(dealer);
      dealer.flush();
    } catch (const Error& e) {
      error = e.what();
    } catch (const std::exception& e) {
      error = name + ": cannot read: " + e.what();
    }
    comm.max(static_cast<int>(error.empty() ? kDone : kFailed));
    if (!error.empty()) comm.raise_if_any(error);
    std::sort(dealer.patch_names().begin(), dealer.patch_names().end());
    patch_names = dealer.patch_names();
  } else {
    std::vector<std::vector<NodeRecord>> no_nodes(comm.size());
    std::vector<std::vector<TetRecord>> no_tets(comm.size());
    std::vector<std::vector<TriangleRecord>> no_triangles(comm.size());
    for (int round = comm.max(static_cast<int>(kNone)); round != kDone; round = comm.max(static_cast<int>(kNone))) {
      if (round == kFailed) comm.raise_if_any("");
      deal(no_nodes, no_tets, no_triangles, share, comm);
    }
  }
  std::string joined;
  for (const auto& p : patch_names) joined += p + '\n';
  joined = comm.broadcast(joined, 0);
  patch_names.clear();
  for (std::size_t start = 0, end; (end = joined.find('\n', start)) != std::string::npos; start = end + 1)
    patch_names.push_back(joined.substr(start, end - start));
  return share;
}

// Every element id once over all ranks: ids meet at their directory.
void check_element_ids(const Share& share, const std::string& name, const Comm& comm) {
  std::vector<std::vector<GlobalId>> to(comm.size());
  for (const auto& t : share.tets) to[directory_of(t.id, comm.size())].push_back(t.id);
  for (const auto& s : share.triangles) to[directory_of(s.id, comm.size())].push_back(s.id);
  auto ids = comm.exchange(to).data;
  std::sort(ids.begin(), ids.end());
  const auto twice = std::adjacent_find(ids.begin(), ids.end());
  comm.raise_if_any(twice == ids.end() ? "" : name + ": element " + std::to_string(*twice) + " appears twice");
}

// Gmsh's format 2 writes an element once per physical group it is in: the first copy stays.
void drop_repeated_triangles(std::vector<TriangleRecord>& triangles) {
  std::stable_sort(triangles.begin(), triangles.end(), [](auto& a, auto& b) { return a.id < b.id; });
  auto same = [](const TriangleRecord& a, const TriangleRecord& b) {
    return a.id == b.id && std::equal(a.nodes, a.nodes + 3, b.nodes);
  };
  triangles.erase(std::unique(triangles.begin(), triangles.end(), same), triangles.end());
}

struct NodeAnswer {
  double xyz[3];
  std::int64_t state;  // kUnknown, kKnown, kTriangleCorner
};
constexpr std::int64_t kUnknown = 0, kKnown = 1, kTriangleCorner = 2;

// The nodes this rank's tets use (sorted ids) with their coordinates and whether some triangle
// has its smallest corner there, from the directory.
std::vector<NodeAnswer> fetch_nodes(const Share& share, const std::vector<GlobalId>& used, const Comm& comm) {
  std::vector<std::vector<GlobalId>> asks(comm.size());
  for (auto id : used) asks[directory_of(id, comm.size())].push_back(id);
  const auto asked = comm.exchange(asks);

  std::vector<GlobalId> corners;
  for (const auto& s : share.triangles) corners.push_back(std::min({s.nodes[0], s.nodes[1], s.nodes[2]}));
  std::sort(corners.begin(), corners.end());
  std::vector<std::vector<NodeAnswer>> answers(comm.size());
  for (int r = 0; r < comm.size(); ++r)
    for (auto id : asked.from(r)) {
      NodeAnswer a{{0, 0, 0}, kUnknown};
      const auto it = std::lower_bound(share.nodes.begin(), share.nodes.end(), id,
                                       [](const NodeRecord& n, GlobalId g) { return n.id < g; });
      if (it != share.nodes.end() && it->id == id) {
        std::copy(it->xyz, it->xyz + 3, a.xyz);
        a.state = std::binary_search(corners.begin(), corners.end(), id) ? kTriangleCorner : kKnown;
      }
      answers[r].push_back(a);
    }
  const auto got = comm.exchange(answers);
  // Answers come back per directory in the order asked: deal them back onto `used`.
  std::vector<NodeAnswer> out(used.size());
  std::vector<std::size_t> next(comm.size(), 0);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const int r = directory_of(used[k], comm.size());
    out[k] = got.from(r)[next[r]++];
  }
  return out;
}

LocalId local_of(const std::vector<GlobalId>& sorted_ids, GlobalId id) {
  return static_cast<LocalId>(std::lower_bound(sorted_ids.begin(), sorted_ids.end(), id) - sorted_ids.begin());
}

// This rank's nodes and tets as a mesh (nodes in id order).
Mesh build_volume(Share& share, const std::string& name, const Comm& comm, std::vector<NodeAnswer>& answers) {
  Mesh mesh;
  for (const auto& t : share.tets) mesh.node_gid.insert(mesh.node_gid.end(), t.nodes, t.nodes + 4);
  std::sort(mesh.node_gid.begin(), mesh.node_gid.end());
  mesh.node_gid.erase(std::unique(mesh.node_gid.begin(), mesh.node_gid.end()), mesh.node_gid.end());
  answers = fetch_nodes(share, mesh.node_gid, comm);
  std::string error;
  mesh.coords.reserve(3 * answers.size());
  for (std::size_t n = 0; n < answers.size(); ++n) {
    if (answers[n].state == kUnknown && error.empty())
      error = name + ": an element refers to unknown node " + std::to_string(mesh.node_gid[n]);
    mesh.coords.insert(mesh.coords.end(), answers[n].xyz, answers[n].xyz + 3);
  }
  comm.raise_if_any(error);
  mesh.tet_gid.reserve(share.tets.size());
  mesh.tet_nodes.reserve(4 * share.tets.size());
  for (const auto& t : share.tets) {
    mesh.tet_gid.push_back(t.id);
    for (auto n : t.nodes) mesh.tet_nodes.push_back(local_of(mesh.node_gid, n));
  }
  std::vector<TetRecord>().swap(share.tets);
  mesh.tet_ghost.assign(mesh.num_tets(), kOwned);
  return mesh;
}

// Each triangle goes to the lowest rank with a tet it bounds: ranks offer the faces whose
// smallest node is some triangle's smallest, the directory of that node matches them.
void attach_triangles(Mesh& mesh, Share& share, const std::vector<NodeAnswer>& answers, const std::string& name,
                      const Comm& comm) {
  std::vector<std::vector<FaceKey>> offers(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const auto face = sorted(tet_face(mesh, t, f));
      if (answers[face[0]].state != kTriangleCorner) continue;
      const GlobalId ids[3] = {mesh.node_gid[face[0]], mesh.node_gid[face[1]], mesh.node_gid[face[2]]};
      offers[directory_of(ids[0], comm.size())].push_back({ids[0], ids[1], ids[2]});
    }
  const auto offered = comm.exchange(offers);

  std::vector<std::pair<FaceKey, std::size_t>> keys;
  for (std::size_t s = 0; s < share.triangles.size(); ++s) keys.emplace_back(sorted_key(share.triangles[s].nodes), s);
  std::sort(keys.begin(), keys.end());
  std::vector<int> home(share.triangles.size(), -1);
  for (int r = 0; r < comm.size(); ++r)
    for (const auto& key : offered.from(r)) {
      auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(key, std::size_t{0}));
      for (; it != keys.end() && it->first == key; ++it)
        if (home[it->second] < 0) home[it->second] = r;
    }
  std::string error;
  std::vector<std::vector<TriangleRecord>> sends(comm.size());
  for (std::size_t s = 0; s < share.triangles.size(); ++s) {
    if (home[s] < 0) {
      if (error.empty())
        error = name + ": boundary triangle " + std::to_string(share.triangles[s].id) + " is not a face of any tet";
      continue;
    }
    sends[home[s]].push_back(share.triangles[s]);
  }
  comm.raise_if_any(error);
  std::vector<TriangleRecord>().swap(share.triangles);
  for (const auto& s : comm.exchange(sends).data) {
    mesh.tri_gid.push_back(s.id);
    mesh.tri_patch.push_back(static_cast<std::int32_t>(s.patch));
    for (auto n : s.nodes) mesh.tri_nodes.push_back(local_of(mesh.node_gid, n));
  }
  mesh.tri_ghost.assign(mesh.num_tris(), kOwned);
}

}  // namespace

Mesh import_mesh(const std::string& name, const std::function<void(MeshSink&)>& read, const Comm& comm,
                 const ImportOptions& options) {
  std::vector<std::string> patch_names;
  Share share = stream(name, read, comm, options, patch_names);

  std::sort(share.nodes.begin(), share.nodes.end(), [](auto& a, auto& b) { return a.id < b.id; });
  const auto twice =
      std::adjacent_find(share.nodes.begin(), share.nodes.end(), [](auto& a, auto& b) { return a.id == b.id; });
  comm.raise_if_any(twice == share.nodes.end() ? "" : name + ": node " + std::to_string(twice->id) + " appears twice");
  drop_repeated_triangles(share.triangles);
  check_element_ids(share, name, comm);
  if (comm.sum(static_cast<std::int64_t>(share.tets.size())) == 0)
    comm.raise_if_any(comm.rank() == 0 ? name + ": contains no tetrahedra" : "");

  std::vector<NodeAnswer> answers;
  Mesh mesh = build_volume(share, name, comm, answers);
  attach_triangles(mesh, share, answers, name, comm);
  mesh.patch_names = std::move(patch_names);
  const auto defect = contract_defect(mesh);
  comm.raise_if_any(defect.empty() ? "" : name + ": " + defect);
  return mesh;
}

Mesh import_file(const std::filesystem::path& file, const Comm& comm, const ImportOptions& options) {
  if (file.extension() == ".cgns")
    return import_mesh(file.string(), [&](MeshSink& sink) { read_cgns(file, sink); }, comm, options);
  return import_mesh(file.string(), [&](MeshSink& sink) { read_msh(file, sink); }, comm, options);
}

}  // namespace remesh
