#include "msh.hpp"

#include <algorithm>
#include <charconv>
#include <cstring>
#include <fstream>
#include <unordered_map>
#include <vector>

#include "error.hpp"

namespace remesh {

namespace {

constexpr int kPoint = 15;
constexpr int kLine = 1;
constexpr int kTriangle = 2;
constexpr int kTetrahedron = 4;

int nodes_of_type(int type) {
  switch (type) {
    case kPoint: return 1;
    case kLine: return 2;
    case kTriangle: return 3;
    case kTetrahedron: return 4;
    default: return 0;
  }
}

std::string type_name(int type) {
  switch (type) {
    case 3: return "quadrangle";
    case 5: return "hexahedron";
    case 6: return "prism";
    case 7: return "pyramid";
    case 8: case 9: case 10: case 11: return "second-order element";
    default: return "element type " + std::to_string(type);
  }
}

// Buffered reading of a file that mixes text lines and binary blocks, with the file's name in
// every error.
class Input {
 public:
  explicit Input(const std::filesystem::path& file) : name_(file.string()), in_(file, std::ios::binary) {
    if (!in_) throw Error(name_ + ": cannot open");
    std::error_code ec;
    size_ = std::filesystem::file_size(file, ec);
    buffer_.resize(kBufferBytes);
  }

  // Refuses a count of records the rest of the file is too short to hold (`bytes_each` is the
  // least a record takes): a lying header must not make the reader allocate for it.
  void require_room(std::uint64_t count, std::uint64_t bytes_each, const std::string& what) const {
    const std::uint64_t left = size_ - std::min<std::uint64_t>(size_, read_before_ + pos_);
    if (count > left / std::max<std::uint64_t>(bytes_each, 1))
      fail("claims " + std::to_string(count) + " " + what + ", more than the rest of the file can hold");
  }

  const std::string& name() const { return name_; }
  [[noreturn]] void fail(const std::string& what) const { throw Error(name_ + ": " + what); }

  // The next whitespace-separated word; empty at the end of the file.
  std::string_view word() {
    skip_space();
    refill(kLongestWord);
    std::size_t end = pos_;
    while (end < end_ && !is_space(buffer_[end])) ++end;
    std::string_view out(buffer_.data() + pos_, end - pos_);
    pos_ = end;
    return out;
  }

  template <class T>
  T number(const char* what) {
    const auto w = word();
    T value{};
    const auto [ptr, ec] = std::from_chars(w.data(), w.data() + w.size(), value);
    if (w.empty()) fail("ends inside the " + std::string(what));
    if (ec != std::errc() || ptr != w.data() + w.size())
      fail("'" + std::string(w) + "' is not a valid " + what);
    return value;
  }

  // The rest of the current line, without its end.
  std::string line() {
    std::string out;
    for (;;) {
      refill(1);
      if (pos_ == end_) return out;
      const char* start = buffer_.data() + pos_;
      const char* stop = static_cast<const char*>(std::memchr(start, '\n', end_ - pos_));
      if (stop) {
        out.append(start, stop);
        pos_ += static_cast<std::size_t>(stop - start) + 1;
        if (!out.empty() && out.back() == '\r') out.pop_back();
        return out;
      }
      out.append(start, end_ - pos_);
      pos_ = end_;
    }
  }

  void bytes(void* out, std::size_t n, const char* what) {
    auto* to = static_cast<char*>(out);
    while (n > 0) {
      refill(1);
      if (pos_ == end_) fail("ends inside the " + std::string(what));
      const std::size_t take = std::min(n, end_ - pos_);
      std::memcpy(to, buffer_.data() + pos_, take);
      pos_ += take;
      to += take;
      n -= take;
    }
  }

  template <class T>
  T binary(const char* what) {
    T value;
    bytes(&value, sizeof value, what);
    return value;
  }

  // One value of a section that is binary or text as the file is: `Stored` is its binary
  // type, `T` what the caller gets.
  template <class Stored, class T = Stored>
  T value(bool binary_data, const char* what) {
    return binary_data ? static_cast<T>(binary<Stored>(what)) : number<T>(what);
  }

  // Skips to the line after the next one that starts with `marker`.
  void skip_past(const std::string& marker) {
    for (;;) {
      refill(1);
      if (pos_ == end_) fail("ends before " + marker);
      if (line().rfind(marker, 0) == 0) return;
    }
  }

  void expect(const std::string& marker) {
    const auto w = word();
    if (w != marker) fail("expected " + marker + " but found '" + std::string(w.substr(0, 40)) + "'");
  }

 private:
  static constexpr std::size_t kBufferBytes = 1 << 22;
  static constexpr std::size_t kLongestWord = 4096;
  static bool is_space(char c) { return c == ' ' || c == '\n' || c == '\r' || c == '\t'; }

  void skip_space() {
    for (;;) {
      refill(1);
      if (pos_ == end_) return;
      while (pos_ < end_ && is_space(buffer_[pos_])) ++pos_;
      if (pos_ < end_) return;
    }
  }

  // Makes at least `want` bytes available from pos_ unless the file ends first.
  void refill(std::size_t want) {
    if (end_ - pos_ >= want || done_) return;
    std::memmove(buffer_.data(), buffer_.data() + pos_, end_ - pos_);
    read_before_ += pos_;
    end_ -= pos_;
    pos_ = 0;
    while (end_ < want && !done_) {
      in_.read(buffer_.data() + end_, static_cast<std::streamsize>(buffer_.size() - end_));
      end_ += static_cast<std::size_t>(in_.gcount());
      if (!in_) {
        if (in_.bad()) fail("read error");
        done_ = true;
      }
    }
  }

  std::string name_;
  std::ifstream in_;
  std::vector<char> buffer_;
  std::size_t pos_ = 0, end_ = 0;
  std::uint64_t size_ = 0, read_before_ = 0;  // file bytes, bytes before buffer_[0]
  bool done_ = false;
};

struct Format {
  int major = 0;
  bool binary = false;
};

Format read_format(Input& in) {
  if (in.word() != "$MeshFormat") in.fail("not a Gmsh mesh file (no $MeshFormat at its start)");
  const std::string version(in.word());
  const int file_type = in.number<int>("file type");
  const int data_size = in.number<int>("data size");
  Format format;
  if (version == "4.1") {
    format.major = 4;
  } else if (version.rfind("2.", 0) == 0) {
    format.major = 2;
  } else {
    in.fail("msh format " + version + " is not supported (2.2 and 4.1 are: gmsh -format msh41)");
  }
  format.binary = file_type == 1;
  if (format.binary) {
    if (data_size != static_cast<int>(sizeof(std::size_t)))
      in.fail("binary data size " + std::to_string(data_size) + " is not supported (8 is)");
    in.line();
    if (in.binary<std::int32_t>("endianness check") != 1)
      in.fail("binary data of the other byte order is not supported");
  }
  in.expect("$EndMeshFormat");
  return format;
}

void read_physical_names(Input& in, MeshSink& sink) {
  const int count = in.number<int>("number of physical names");
  if (count < 0) in.fail("claims a negative number of physical names");
  in.line();
  for (int k = 0; k < count; ++k) {
    const std::string text = in.line();
    int dim = 0, tag = 0;
    const char* end = text.data() + text.size();
    auto r = std::from_chars(text.data(), end, dim);
    while (r.ptr < end && *r.ptr == ' ') ++r.ptr;
    r = std::from_chars(r.ptr, end, tag);
    const auto open = text.find('"'), close = text.rfind('"');
    if (r.ec != std::errc() || open == std::string::npos || close <= open)
      in.fail("physical name line '" + text.substr(0, 60) + "' is not 'dim tag \"name\"'");
    if (dim == 2) sink.patch_name(tag, text.substr(open + 1, close - open - 1));
  }
  in.expect("$EndPhysicalNames");
}

// The first physical tag of every surface entity that has one (format 4.1).
std::unordered_map<int, int> read_entities(Input& in, const Format& format) {
  std::unordered_map<int, int> surface_physical;
  auto count = [&](const char* what) { return in.value<std::uint64_t, std::int64_t>(format.binary, what); };
  auto integer = [&](const char* what) { return in.value<std::int32_t>(format.binary, what); };
  auto real = [&](const char* what) { in.value<double>(format.binary, what); };
  std::int64_t per_dim[4];
  for (auto& n : per_dim) n = count("entity count");
  for (int dim = 0; dim < 4; ++dim)
    for (std::int64_t e = 0; e < per_dim[dim]; ++e) {
      const int tag = integer("entity tag");
      for (int k = 0; k < (dim == 0 ? 3 : 6); ++k) real("entity bounding box");
      const std::int64_t physicals = count("physical tag count");
      for (std::int64_t p = 0; p < physicals; ++p) {
        const int physical = integer("physical tag");
        if (dim == 2 && p == 0) surface_physical.emplace(tag, physical);
      }
      if (dim > 0) {
        const std::int64_t bounding = count("bounding entity count");
        for (std::int64_t b = 0; b < bounding; ++b) integer("bounding entity");
      }
    }
  in.expect("$EndEntities");
  return surface_physical;
}

void read_nodes_v4(Input& in, const Format& format, MeshSink& sink) {
  std::uint64_t header[4];
  for (auto& h : header) h = in.value<std::uint64_t>(format.binary, "$Nodes header");
  std::vector<std::uint64_t> tags;
  std::vector<double> coords;
  for (std::uint64_t block = 0; block < header[0]; ++block) {
    const int dim = in.value<std::int32_t>(format.binary, "node block");
    in.value<std::int32_t>(format.binary, "node block");  // the entity's tag
    const int parametric = in.value<std::int32_t>(format.binary, "node block");
    const auto count = in.value<std::uint64_t>(format.binary, "node block");
    const std::size_t per_node = 3 + (parametric ? static_cast<std::size_t>(dim) : 0);
    if (count > header[1]) in.fail("a node block holds more nodes than the file's " + std::to_string(header[1]));
    in.require_room(count, format.binary ? 8 * (1 + per_node) : 2 * (1 + per_node), "nodes");
    tags.resize(count);
    coords.resize(count * per_node);
    if (format.binary) {
      in.bytes(tags.data(), count * sizeof(std::uint64_t), "node tags");
      in.bytes(coords.data(), coords.size() * sizeof(double), "node coordinates");
    } else {
      for (auto& t : tags) t = in.number<std::uint64_t>("node tag");
      for (auto& c : coords) c = in.number<double>("node coordinate");
    }
    for (std::uint64_t k = 0; k < count; ++k) {
      const double xyz[3] = {coords[k * per_node], coords[k * per_node + 1], coords[k * per_node + 2]};
      sink.node(static_cast<GlobalId>(tags[k]), xyz, {});
    }
  }
  in.expect("$EndNodes");
}

void read_elements_v4(Input& in, const Format& format, const std::unordered_map<int, int>& surface_physical,
                      MeshSink& sink) {
  std::uint64_t header[4];
  for (auto& h : header) h = in.value<std::uint64_t>(format.binary, "$Elements header");
  std::int64_t tets_at_most = static_cast<std::int64_t>(header[1]);
  sink.expect_tets(tets_at_most);
  std::vector<std::uint64_t> records;
  for (std::uint64_t block = 0; block < header[0]; ++block) {
    const int dim = in.value<std::int32_t>(format.binary, "element block");
    const int entity = in.value<std::int32_t>(format.binary, "element block");
    const int type = in.value<std::int32_t>(format.binary, "element block");
    const auto count = in.value<std::uint64_t>(format.binary, "element block");
    const int nodes = nodes_of_type(type);
    if (nodes == 0 || (type == kTetrahedron && dim != 3) || (type == kTriangle && dim != 2))
      in.fail(type_name(type) + "s on entity (" + std::to_string(dim) + ", " + std::to_string(entity) +
              "): only linear tetrahedra and triangles are accepted");
    if (count > header[1]) in.fail("an element block holds more elements than the file's " + std::to_string(header[1]));
    in.require_room(count, 2 * (1 + static_cast<std::uint64_t>(nodes)), "elements");
    if (type != kTetrahedron) {
      tets_at_most -= static_cast<std::int64_t>(count);
      sink.expect_tets(tets_at_most);
    }
    std::int32_t patch = entity;
    if (type == kTriangle)
      if (auto it = surface_physical.find(entity); it != surface_physical.end()) patch = it->second;
    if (type == kTriangle && patch <= 0)
      in.fail("surface " + std::to_string(entity) + " has a non-positive patch id");
    // Blocks are read in slices so that a block of millions of tets needs no buffer of its size.
    constexpr std::uint64_t kSlice = 1 << 16;
    const std::size_t per_element = 1 + static_cast<std::size_t>(nodes);
    for (std::uint64_t first = 0; first < count; first += kSlice) {
      const std::uint64_t n = std::min(kSlice, count - first);
      records.resize(n * per_element);
      if (format.binary) in.bytes(records.data(), records.size() * sizeof(std::uint64_t), "elements");
      else for (auto& r : records) r = in.number<std::uint64_t>("element record");
      for (std::uint64_t e = 0; e < n; ++e) {
        const std::uint64_t* r = &records[e * per_element];
        if (type == kTetrahedron) {
          const GlobalId v[4] = {static_cast<GlobalId>(r[1]), static_cast<GlobalId>(r[2]), static_cast<GlobalId>(r[3]),
                                 static_cast<GlobalId>(r[4])};
          sink.tet(static_cast<GlobalId>(r[0]), v, {});
        } else if (type == kTriangle) {
          const GlobalId v[3] = {static_cast<GlobalId>(r[1]), static_cast<GlobalId>(r[2]), static_cast<GlobalId>(r[3])};
          sink.triangle(static_cast<GlobalId>(r[0]), patch, v, {});
        }
      }
    }
  }
  in.expect("$EndElements");
}

void read_nodes_v2(Input& in, const Format& format, MeshSink& sink) {
  const auto count = in.number<std::int64_t>("number of nodes");
  if (count < 0) in.fail("claims a negative number of nodes");
  in.require_room(static_cast<std::uint64_t>(count), format.binary ? 28 : 8, "nodes");
  if (format.binary) in.line();
  for (std::int64_t k = 0; k < count; ++k) {
    GlobalId id;
    double xyz[3];
    if (format.binary) {
      id = in.binary<std::int32_t>("node");
      in.bytes(xyz, sizeof xyz, "node");
    } else {
      id = in.number<GlobalId>("node tag");
      for (auto& c : xyz) c = in.number<double>("node coordinate");
    }
    sink.node(id, xyz, {});
  }
  in.expect("$EndNodes");
}

void read_elements_v2(Input& in, const Format& format, MeshSink& sink) {
  const auto count = in.number<std::int64_t>("number of elements");
  if (count < 0) in.fail("claims a negative number of elements");
  in.require_room(static_cast<std::uint64_t>(count), format.binary ? 12 : 8, "elements");
  if (format.binary) in.line();
  std::int64_t tets_at_most = count;
  sink.expect_tets(tets_at_most);
  std::vector<std::int32_t> record;
  auto emit = [&](int type, GlobalId id, int physical, int entity, const GlobalId* v) {
    if (type == kTetrahedron) {
      sink.tet(id, {v[0], v[1], v[2], v[3]}, {});
      return;
    }
    sink.expect_tets(--tets_at_most);
    if (type != kTriangle) return;
    const std::int32_t patch = physical > 0 ? physical : entity;
    if (patch <= 0) in.fail("triangle " + std::to_string(id) + " has a non-positive patch id");
    sink.triangle(id, patch, {v[0], v[1], v[2]}, {});
  };
  auto refuse = [&](int type, GlobalId id) {
    in.fail(type_name(type) + " " + std::to_string(id) + ": only linear tetrahedra and triangles are accepted");
  };
  GlobalId v[4];
  for (std::int64_t read = 0; read < count;) {
    if (format.binary) {
      const int type = in.binary<std::int32_t>("element block");
      const int n = in.binary<std::int32_t>("element block");
      const int tags = in.binary<std::int32_t>("element block");
      const int nodes = nodes_of_type(type);
      if (nodes == 0) refuse(type, read + 1);
      if (n <= 0 || tags < 0 || n > count - read) in.fail("element block header is corrupt");
      record.resize(1 + static_cast<std::size_t>(tags) + static_cast<std::size_t>(nodes));
      for (int e = 0; e < n; ++e) {
        in.bytes(record.data(), record.size() * sizeof(std::int32_t), "elements");
        for (int k = 0; k < nodes; ++k) v[k] = record[1 + tags + k];
        emit(type, record[0], tags > 0 ? record[1] : 0, tags > 1 ? record[2] : 0, v);
      }
      read += n;
    } else {
      const auto id = in.number<GlobalId>("element tag");
      const int type = in.number<int>("element type");
      const int tags = in.number<int>("element tag count");
      const int nodes = nodes_of_type(type);
      if (nodes == 0) refuse(type, id);
      int physical = 0, entity = 0;
      for (int k = 0; k < tags; ++k) {
        const int tag = in.number<int>("element tag");
        if (k == 0) physical = tag;
        if (k == 1) entity = tag;
      }
      for (int k = 0; k < nodes; ++k) v[k] = in.number<GlobalId>("element node");
      emit(type, id, physical, entity, v);
      ++read;
    }
  }
  in.expect("$EndElements");
}

// Collects everything into one mesh, for the serial reader.
class MeshCollector : public MeshSink {
 public:
  explicit MeshCollector(std::string name) : name_(std::move(name)) {}

  void expect_tets(std::int64_t) override {}
  void layout(const FieldSet&, const FieldSet&) override {}  // msh carries no arrays
  void field_data(const std::vector<std::string>&, std::int64_t) override {}
  void node(GlobalId id, const double (&xyz)[3], std::span<const std::byte>) override {
    if (!index_.emplace(id, static_cast<LocalId>(mesh_.num_nodes())).second)
      throw Error(name_ + ": node " + std::to_string(id) + " appears twice");
    mesh_.node_gid.push_back(id);
    mesh_.coords.insert(mesh_.coords.end(), xyz, xyz + 3);
  }
  void tet(GlobalId id, const GlobalId (&nodes)[4], std::span<const std::byte>) override {
    mesh_.tet_gid.push_back(id);
    tet_tags_.insert(tet_tags_.end(), nodes, nodes + 4);
  }
  void triangle(GlobalId id, std::int32_t patch, const GlobalId (&nodes)[3], std::span<const std::byte>) override {
    mesh_.tri_gid.push_back(id);
    mesh_.tri_patch.push_back(patch);
    tri_tags_.insert(tri_tags_.end(), nodes, nodes + 3);
  }
  void patch_name(std::int32_t patch, const std::string& name) override {
    mesh_.patch_names.push_back(std::to_string(patch) + "=" + name);
  }

  Mesh finish() {
    auto local = [&](GlobalId tag) {
      auto it = index_.find(tag);
      if (it == index_.end()) throw Error(name_ + ": an element refers to unknown node " + std::to_string(tag));
      return it->second;
    };
    for (auto t : tet_tags_) mesh_.tet_nodes.push_back(local(t));
    for (auto t : tri_tags_) mesh_.tri_nodes.push_back(local(t));
    mesh_.tet_ghost.assign(mesh_.num_tets(), kOwned);
    mesh_.tri_ghost.assign(mesh_.num_tris(), kOwned);
    std::sort(mesh_.patch_names.begin(), mesh_.patch_names.end());
    // Gmsh keeps the nodes of geometric points and curves, which no tet or triangle uses.
    mesh_.keep(std::vector<bool>(mesh_.num_tets(), true), std::vector<bool>(mesh_.num_tris(), true));
    return std::move(mesh_);
  }

 private:
  std::string name_;
  Mesh mesh_;
  std::unordered_map<GlobalId, LocalId> index_;
  std::vector<GlobalId> tet_tags_, tri_tags_;
};

}  // namespace

void read_msh(const std::filesystem::path& file, MeshSink& sink) {
  Input in(file);
  const Format format = read_format(in);
  std::unordered_map<int, int> surface_physical;
  bool nodes = false, elements = false;
  for (;;) {
    const std::string section(in.word());
    if (section.empty()) break;
    in.line();  // binary data starts on the next line
    if (section == "$PhysicalNames") {
      read_physical_names(in, sink);
    } else if (section == "$Entities" && format.major == 4) {
      surface_physical = read_entities(in, format);
    } else if (section == "$PartitionedEntities") {
      in.fail("is a partitioned mesh; write it unpartitioned (Mesh.PartitionSplitMeshFiles 0, no partitions)");
    } else if (section == "$Nodes") {
      if (format.major == 4) read_nodes_v4(in, format, sink);
      else read_nodes_v2(in, format, sink);
      nodes = true;
    } else if (section == "$Elements") {
      if (format.major == 4) read_elements_v4(in, format, surface_physical, sink);
      else read_elements_v2(in, format, sink);
      elements = true;
    } else if (section.size() > 1 && section[0] == '$') {
      in.skip_past("$End" + section.substr(1));
    } else {
      in.fail("unexpected '" + section.substr(0, 40) + "' between sections");
    }
  }
  if (!nodes) in.fail("has no $Nodes section");
  if (!elements) in.fail("has no $Elements section");
}

Mesh read_msh(const std::filesystem::path& file) {
  MeshCollector collector(file.string());
  read_msh(file, collector);
  Mesh mesh = collector.finish();
  if (mesh.tet_gid.empty()) throw Error(file.string() + ": contains no tetrahedra");
  return mesh;
}

}  // namespace remesh
