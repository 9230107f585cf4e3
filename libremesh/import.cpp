#include "import.hpp"

#include <algorithm>
#include <array>
#include <cstring>
#include <span>
#include <stdexcept>

#include "cgns.hpp"
#include "contract.hpp"
#include "error.hpp"
#include "vtu_read.hpp"
#include "vtu_stream.hpp"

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

// Records of one kind with their array values beside them, `width` bytes per record.
template <class Record>
struct Records {
  std::vector<Record> records;
  std::vector<std::byte> values;

  std::span<const std::byte> values_of(std::size_t k, std::size_t width) const {
    return {values.data() + k * width, width};
  }
  void clear() {
    std::vector<Record>().swap(records);
    std::vector<std::byte>().swap(values);
  }
  // Records (and their values) in the order of `order`, indices into the current ones.
  void reorder(const std::vector<std::size_t>& order, std::size_t width) {
    Records out;
    out.records.reserve(order.size());
    out.values.reserve(order.size() * width);
    for (auto k : order) {
      out.records.push_back(records[k]);
      const auto v = values_of(k, width);
      out.values.insert(out.values.end(), v.begin(), v.end());
    }
    *this = std::move(out);
  }
};

// What one rank holds once rank 0 has dealt the whole file out.
struct Share {
  Records<NodeRecord> nodes;          // the directory: ids with id mod ranks == rank
  Records<TetRecord> tets;            // a run of the file's tets
  Records<TriangleRecord> triangles;  // those whose smallest node is in the directory
};


int directory_of(GlobalId id, int ranks) { return static_cast<int>(((id % ranks) + ranks) % ranks); }

FaceKey sorted_key(const GlobalId* v) {
  FaceKey k{v[0], v[1], v[2]};
  std::sort(k.begin(), k.end());
  return k;
}

// Rank 0's records of one kind for each rank, with their values.
template <class Record>
using Outgoing = std::vector<Records<Record>>;

// Appends `from` to a message (its two sizes, its records, their values) and empties it.
template <class Record>
void pack(Records<Record>& from, std::vector<std::byte>& message) {
  const std::uint64_t sizes[2] = {from.records.size(), from.values.size()};
  const auto* records = reinterpret_cast<const std::byte*>(from.records.data());
  message.insert(message.end(), reinterpret_cast<const std::byte*>(sizes), reinterpret_cast<const std::byte*>(sizes + 2));
  message.insert(message.end(), records, records + from.records.size() * sizeof(Record));
  message.insert(message.end(), from.values.begin(), from.values.end());
  from.clear();
}

// Appends what pack() put at the front of `message` to `into`; returns the rest.
template <class Record>
std::span<const std::byte> unpack(std::span<const std::byte> message, Records<Record>& into) {
  std::uint64_t sizes[2];
  std::memcpy(sizes, message.data(), sizeof sizes);
  message = message.subspan(sizeof sizes);
  const std::size_t had = into.records.size(), record_bytes = sizes[0] * sizeof(Record);
  into.records.resize(had + sizes[0]);
  std::memcpy(reinterpret_cast<std::byte*>(into.records.data() + had), message.data(), record_bytes);
  into.values.insert(into.values.end(), message.begin() + record_bytes, message.begin() + record_bytes + sizes[1]);
  return message.subspan(record_bytes + sizes[1]);
}

// Sends out[r] to rank r, appending what arrives to `into`. Collective.
template <class Record>
void send(Outgoing<Record>& out, Records<Record>& into, const Comm& comm) {
  std::vector<std::vector<std::byte>> messages(comm.size());
  for (int r = 0; r < comm.size(); ++r) pack(out[r], messages[r]);
  const auto got = comm.exchange(messages);
  for (int r = 0; r < comm.size(); ++r)
    if (!got.from(r).empty()) unpack(got.from(r), into);
}

// Rounds of the dealing: rank 0 announces each one with the largest status (the others pass 0).
enum Round : int { kNone = 0, kBatch = 1, kDone = 2, kFailed = 3 };

// The round rank 0 starts. The others wait in a barrier that sleeps: MPICH's reduction would
// spin for as long as rank 0 reads, taking the core from it where ranks share cores.
int next_round(Round announced, const Comm& comm) {
  comm.wait_for_all();
  return comm.max(static_cast<int>(announced));
}

// Rank 0's buffered records of every kind.
struct Batch {
  explicit Batch(int ranks) : nodes(ranks), tets(ranks), triangles(ranks) {}
  Outgoing<NodeRecord> nodes;
  Outgoing<TetRecord> tets;
  Outgoing<TriangleRecord> triangles;
};

// One batch from rank 0 to every rank, in one message each (collective; the other ranks
// send nothing).
void deal(Batch& batch, Share& share, const Comm& comm) {
  std::vector<std::vector<std::byte>> messages(comm.size());
  for (int r = 0; r < comm.size(); ++r) {
    pack(batch.nodes[r], messages[r]);
    pack(batch.tets[r], messages[r]);
    pack(batch.triangles[r], messages[r]);
  }
  const auto got = comm.exchange(messages);
  for (int r = 0; r < comm.size(); ++r) {
    if (got.from(r).empty()) continue;
    unpack(unpack(unpack(got.from(r), share.nodes), share.tets), share.triangles);
  }
}

// Rank 0's sink: buffers records per destination and deals a batch out whenever it is full.
class Dealer : public MeshSink {
 public:
  Dealer(Share& share, Mesh& data, const Comm& comm, std::size_t batch_bytes)
      : share_(share), data_(data), comm_(comm), batch_bytes_(batch_bytes), batch_(comm.size()) {}

  void expect_tets(std::int64_t at_most) override { tets_expected_ = at_most; }
  void layout(const FieldSet& node_fields, const FieldSet& cell_fields) override {
    data_.node_fields = node_fields.empty_like();
    data_.tet_fields = cell_fields.empty_like();
  }
  void node(GlobalId id, const double (&xyz)[3], std::span<const std::byte> values) override {
    put(batch_.nodes[directory_of(id, comm_.size())], {id, {xyz[0], xyz[1], xyz[2]}}, values,
        data_.node_fields.record_bytes());
  }
  void tet(GlobalId id, const GlobalId (&v)[4], std::span<const std::byte> values) override {
    // Tets in file order, an even share of the announced count each (the last rank takes any
    // surplus): neighbours in the file are mostly neighbours in space.
    const std::int64_t expected = std::max(tets_expected_, tets_dealt_ + 1);
    const auto rank = std::min<std::int64_t>(tets_dealt_ * comm_.size() / expected, comm_.size() - 1);
    put(batch_.tets[static_cast<std::size_t>(rank)], {id, {v[0], v[1], v[2], v[3]}}, values,
        data_.tet_fields.record_bytes());
    ++tets_dealt_;
  }
  void triangle(GlobalId id, std::int32_t patch, const GlobalId (&v)[3], std::span<const std::byte> values) override {
    const GlobalId smallest = std::min({v[0], v[1], v[2]});
    put(batch_.triangles[directory_of(smallest, comm_.size())], {id, {v[0], v[1], v[2]}, patch}, values,
        data_.tet_fields.record_bytes());
  }
  void patch_name(std::int32_t patch, const std::string& name) override {
    data_.patch_names.push_back(std::to_string(patch) + "=" + name);
  }
  void field_data(const std::vector<std::string>& history, std::int64_t reference_tets) override {
    data_.history = history;
    data_.reference_tets = reference_tets;
  }

  void flush() {
    next_round(kBatch, comm_);
    deal(batch_, share_, comm_);
    buffered_ = 0;
  }

 private:
  template <class Record>
  void put(Records<Record>& to, const Record& record, std::span<const std::byte> values, std::size_t width) {
    if (values.size() != width)  // a reader's bug, not the file's
      throw std::logic_error("a record with " + std::to_string(values.size()) + " bytes of values, not " +
                             std::to_string(width));
    to.records.push_back(record);
    to.values.insert(to.values.end(), values.begin(), values.end());
    buffered_ += sizeof(Record) + width;
    if (buffered_ >= batch_bytes_) flush();
  }

  Share& share_;
  Mesh& data_;
  const Comm& comm_;
  std::size_t batch_bytes_, buffered_ = 0;
  std::int64_t tets_expected_ = 0, tets_dealt_ = 0;
  Batch batch_;
};

// Rank 0 reads and deals; the others take batches until rank 0 says it is done or failed.
Share stream(const std::string& name, const std::function<void(MeshSink&)>& read, const Comm& comm,
             const ImportOptions& options, Mesh& data) {
  Share share;
  if (comm.rank() == 0) {
    Dealer dealer(share, data, comm, options.batch_bytes);
    std::string error;
    try {
      read(dealer);
      dealer.flush();
    } catch (const Error& e) {
      error = e.what();
    } catch (const std::exception& e) {
      error = name + ": cannot read: " + e.what();
    }
    next_round(error.empty() ? kDone : kFailed, comm);
    if (!error.empty()) comm.raise_if_any(error);
  } else {
    Batch nothing(comm.size());
    for (int round = next_round(kNone, comm); round != kDone; round = next_round(kNone, comm)) {
      if (round == kFailed) comm.raise_if_any("");
      deal(nothing, share, comm);
    }
  }
  if (comm.rank() == 0) std::sort(data.patch_names.begin(), data.patch_names.end());
  broadcast_layout(data, comm);
  return share;
}

// Indices of `records` in the order of their ids (stable).
template <class Record>
std::vector<std::size_t> by_id(const std::vector<Record>& records) {
  std::vector<std::size_t> order(records.size());
  for (std::size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(), [&](auto a, auto b) { return records[a].id < records[b].id; });
  return order;
}

// Every element id once over all ranks: ids meet at their directory.
void check_element_ids(const Share& share, const std::string& name, const Comm& comm) {
  std::vector<std::vector<GlobalId>> to(comm.size());
  for (const auto& t : share.tets.records) to[directory_of(t.id, comm.size())].push_back(t.id);
  for (const auto& s : share.triangles.records) to[directory_of(s.id, comm.size())].push_back(s.id);
  auto ids = comm.exchange(to).data;
  std::sort(ids.begin(), ids.end());
  const auto twice = std::adjacent_find(ids.begin(), ids.end());
  comm.raise_if_any(twice == ids.end() ? "" : name + ": element " + std::to_string(*twice) + " appears twice");
}

// Gmsh's format 2 writes an element once per physical group it is in: the first copy stays.
void drop_repeated_triangles(Records<TriangleRecord>& triangles, std::size_t width) {
  auto order = by_id(triangles.records);
  auto same = [&](std::size_t a, std::size_t b) {
    const auto &x = triangles.records[a], &y = triangles.records[b];
    return x.id == y.id && std::equal(x.nodes, x.nodes + 3, y.nodes);
  };
  order.erase(std::unique(order.begin(), order.end(), same), order.end());
  triangles.reorder(order, width);
}

struct NodeAnswer {
  double xyz[3];
  std::int64_t state;  // kUnknown, kKnown, kTriangleCorner
};
constexpr std::int64_t kUnknown = 0, kKnown = 1, kTriangleCorner = 2;

// The nodes this rank's tets use (sorted ids) with their coordinates, whether some triangle
// has its smallest corner there, and their values, from the directory.
Records<NodeAnswer> fetch_nodes(const Share& share, const std::vector<GlobalId>& used, std::size_t width,
                                const Comm& comm) {
  std::vector<std::vector<GlobalId>> asks(comm.size());
  for (auto id : used) asks[directory_of(id, comm.size())].push_back(id);
  const auto asked = comm.exchange(asks);

  std::vector<GlobalId> corners;
  for (const auto& s : share.triangles.records) corners.push_back(std::min({s.nodes[0], s.nodes[1], s.nodes[2]}));
  std::sort(corners.begin(), corners.end());
  const auto& nodes = share.nodes.records;
  std::vector<std::vector<NodeAnswer>> answers(comm.size());
  std::vector<std::vector<std::byte>> values(comm.size());
  for (int r = 0; r < comm.size(); ++r)
    for (auto id : asked.from(r)) {
      NodeAnswer a{{0, 0, 0}, kUnknown};
      const auto it = std::lower_bound(nodes.begin(), nodes.end(), id,
                                       [](const NodeRecord& n, GlobalId g) { return n.id < g; });
      if (it != nodes.end() && it->id == id) {
        std::copy(it->xyz, it->xyz + 3, a.xyz);
        a.state = std::binary_search(corners.begin(), corners.end(), id) ? kTriangleCorner : kKnown;
        const auto v = share.nodes.values_of(static_cast<std::size_t>(it - nodes.begin()), width);
        values[r].insert(values[r].end(), v.begin(), v.end());
      } else {
        values[r].resize(values[r].size() + width);
      }
      answers[r].push_back(a);
    }
  const auto got = comm.exchange(answers);
  const auto got_values = comm.exchange(values);
  // Answers come back per directory in the order asked: deal them back onto `used`.
  Records<NodeAnswer> out;
  out.records.resize(used.size());
  out.values.resize(used.size() * width);
  std::vector<std::size_t> next(comm.size(), 0);
  for (std::size_t k = 0; k < used.size(); ++k) {
    const int r = directory_of(used[k], comm.size());
    const std::size_t at = got.offset[r] + next[r]++;
    out.records[k] = got.data[at];
    std::copy_n(got_values.data.begin() + at * width, width, out.values.begin() + k * width);
  }
  return out;
}

// The local index of each of this rank's node ids (all of them known to be there): a table
// over the ids' range where they are dense enough, as a file's ids usually are (a binary
// search per tet corner was rank 0's largest cost in the import), else a binary search.
class LocalIndex {
 public:
  explicit LocalIndex(const std::vector<GlobalId>& sorted_ids) : ids_(sorted_ids) {
    if (ids_.empty()) return;
    first_ = ids_.front();
    const auto range = static_cast<std::uint64_t>(ids_.back() - first_) + 1;
    if (range > 8 * static_cast<std::uint64_t>(ids_.size())) return;  // at most 32 bytes a node
    table_.assign(range, -1);
    for (std::size_t n = 0; n < ids_.size(); ++n) table_[static_cast<std::size_t>(ids_[n] - first_)] = static_cast<LocalId>(n);
  }
  LocalId operator()(GlobalId id) const {
    if (!table_.empty()) return table_[static_cast<std::size_t>(id - first_)];
    return static_cast<LocalId>(std::lower_bound(ids_.begin(), ids_.end(), id) - ids_.begin());
  }

 private:
  const std::vector<GlobalId>& ids_;
  GlobalId first_ = 0;
  std::vector<LocalId> table_;
};

// The values of `records`, one after another, as the arrays of `layout`.
template <class Record>
FieldSet fields_of(const Records<Record>& records, const FieldSet& layout) {
  FieldSet set = layout.empty_like();
  const std::size_t width = layout.record_bytes();
  for (std::size_t k = 0; k < records.records.size(); ++k) set.append_record(records.values_of(k, width));
  return set;
}

// This rank's nodes and tets as a mesh (nodes in id order).
Mesh build_volume(Share& share, const Mesh& data, const std::string& name, const Comm& comm,
                  Records<NodeAnswer>& answers) {
  Mesh mesh;
  {
    std::vector<GlobalId> corners;  // four per tet: kept no longer than it takes to sort them
    corners.reserve(4 * share.tets.records.size());
    for (const auto& t : share.tets.records) corners.insert(corners.end(), t.nodes, t.nodes + 4);
    std::sort(corners.begin(), corners.end());
    mesh.node_gid.assign(corners.begin(), std::unique(corners.begin(), corners.end()));
  }
  answers = fetch_nodes(share, mesh.node_gid, data.node_fields.record_bytes(), comm);
  std::string error;
  mesh.coords.reserve(3 * answers.records.size());
  for (std::size_t n = 0; n < answers.records.size(); ++n) {
    if (answers.records[n].state == kUnknown && error.empty())
      error = name + ": an element refers to unknown node " + std::to_string(mesh.node_gid[n]);
    mesh.coords.insert(mesh.coords.end(), answers.records[n].xyz, answers.records[n].xyz + 3);
  }
  comm.raise_if_any(error);
  mesh.node_fields = fields_of(answers, data.node_fields);
  std::vector<std::byte>().swap(answers.values);
  mesh.tet_gid.reserve(share.tets.records.size());
  mesh.tet_nodes.reserve(4 * share.tets.records.size());
  const LocalIndex local(mesh.node_gid);
  for (const auto& t : share.tets.records) {
    mesh.tet_gid.push_back(t.id);
    for (auto n : t.nodes) mesh.tet_nodes.push_back(local(n));
  }
  mesh.tet_fields = fields_of(share.tets, data.tet_fields);
  share.tets.clear();
  mesh.tet_ghost.assign(mesh.num_tets(), kOwned);
  return mesh;
}

// Each triangle goes to the lowest rank with a tet it bounds: ranks offer the faces whose
// smallest node is some triangle's smallest, the directory of that node matches them.
void attach_triangles(Mesh& mesh, Share& share, const Mesh& data, const std::vector<NodeAnswer>& answers,
                      const std::string& name, const Comm& comm) {
  std::vector<std::vector<FaceKey>> offers(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const auto face = sorted(tet_face(mesh, t, f));
      if (answers[face[0]].state != kTriangleCorner) continue;
      const GlobalId ids[3] = {mesh.node_gid[face[0]], mesh.node_gid[face[1]], mesh.node_gid[face[2]]};
      offers[directory_of(ids[0], comm.size())].push_back({ids[0], ids[1], ids[2]});
    }
  const auto offered = comm.exchange(offers);

  const auto& triangles = share.triangles.records;
  std::vector<std::pair<FaceKey, std::size_t>> keys;
  for (std::size_t s = 0; s < triangles.size(); ++s) keys.emplace_back(sorted_key(triangles[s].nodes), s);
  std::sort(keys.begin(), keys.end());
  std::vector<int> home(triangles.size(), -1);
  for (int r = 0; r < comm.size(); ++r)
    for (const auto& key : offered.from(r)) {
      auto it = std::lower_bound(keys.begin(), keys.end(), std::make_pair(key, std::size_t{0}));
      for (; it != keys.end() && it->first == key; ++it)
        if (home[it->second] < 0) home[it->second] = r;
    }
  std::string error;
  const std::size_t width = data.tri_fields.record_bytes();
  Outgoing<TriangleRecord> sends(comm.size());
  for (std::size_t s = 0; s < triangles.size(); ++s) {
    if (home[s] < 0) {
      if (error.empty())
        error = name + ": boundary triangle " + std::to_string(triangles[s].id) + " is not a face of any tet";
      continue;
    }
    sends[home[s]].records.push_back(triangles[s]);
    const auto v = share.triangles.values_of(s, width);
    sends[home[s]].values.insert(sends[home[s]].values.end(), v.begin(), v.end());
  }
  comm.raise_if_any(error);
  Records<TriangleRecord> mine;
  send(sends, mine, comm);
  share.triangles.clear();
  const LocalIndex local(mesh.node_gid);
  for (const auto& s : mine.records) {
    mesh.tri_gid.push_back(s.id);
    mesh.tri_patch.push_back(static_cast<std::int32_t>(s.patch));
    for (auto n : s.nodes) mesh.tri_nodes.push_back(local(n));
  }
  mesh.tri_fields = fields_of(mine, data.tri_fields);
  mesh.tri_ghost.assign(mesh.num_tris(), kOwned);
}

}  // namespace

Mesh import_mesh(const std::string& name, const std::function<void(MeshSink&)>& read, const Comm& comm,
                 const ImportOptions& options) {
  Mesh data;  // the file's arrays (no values) and field data, the same on every rank once read
  Share share = stream(name, read, comm, options, data);

  share.nodes.reorder(by_id(share.nodes.records), data.node_fields.record_bytes());
  const auto& nodes = share.nodes.records;
  const auto twice = std::adjacent_find(nodes.begin(), nodes.end(), [](auto& a, auto& b) { return a.id == b.id; });
  comm.raise_if_any(twice == nodes.end() ? "" : name + ": node " + std::to_string(twice->id) + " appears twice");
  drop_repeated_triangles(share.triangles, data.tri_fields.record_bytes());
  check_element_ids(share, name, comm);
  if (comm.sum(static_cast<std::int64_t>(share.tets.records.size())) == 0)
    comm.raise_if_any(comm.rank() == 0 ? name + ": contains no tetrahedra" : "");

  Records<NodeAnswer> answers;
  Mesh mesh = build_volume(share, data, name, comm, answers);
  attach_triangles(mesh, share, data, answers.records, name, comm);
  mesh.patch_names = std::move(data.patch_names);
  mesh.history = std::move(data.history);
  mesh.reference_tets = data.reference_tets;
  const auto defect = contract_defect(mesh);
  comm.raise_if_any(defect.empty() ? "" : name + ": " + defect);
  return mesh;
}

Mesh import_file(const std::filesystem::path& file, const Comm& comm, const ImportOptions& options) {
  if (file.extension() == ".cgns")
    return import_mesh(file.string(), [&](MeshSink& sink) { read_cgns(file, sink); }, comm, options);
  if (file.extension() == ".vtu")
    return import_mesh(file.string(), [&](MeshSink& sink) { read_vtu(file, sink); }, comm, options);
  return import_mesh(file.string(), [&](MeshSink& sink) { read_msh(file, sink); }, comm, options);
}

}  // namespace remesh
