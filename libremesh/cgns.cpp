#include "cgns.hpp"

#include <cgnslib.h>
#include <hdf5.h>
#include <unistd.h>

#include <algorithm>
#include <functional>
#include <limits>
#include <optional>
#include <map>
#include <span>
#include <unordered_map>
#include <vector>

#include "error.hpp"
#include "json.hpp"
#include "topology.hpp"

namespace remesh {

namespace fs = std::filesystem;

namespace {

// Records read or written per library call: bounds the buffers whatever the zone's size.
constexpr cgsize_t kChunk = cgsize_t{1} << 20;

class CgnsFile {
 public:
  CgnsFile(const fs::path& file, int mode, const std::string& name) : name_(name) {
    // A file HDF5 could only half open leaves it objects it cannot close, and its exit handler
    // then prints "infinite loop closing library" after the tool's one line. Every file is
    // closed here, so the handler has nothing to do: it is never installed.
    static const bool no_exit_handler = H5dont_atexit() >= 0;
    (void)no_exit_handler;
    if (cg_open(file.c_str(), mode, &fn_) != CG_OK) {
      fn_ = -1;
      throw Error(name_ + (mode == CG_MODE_READ ? ": not a CGNS file it can read: " : ": cannot write: ") +
                  cg_get_error());
    }
  }
  ~CgnsFile() {
    if (fn_ >= 0) cg_close(fn_);
  }
  CgnsFile(const CgnsFile&) = delete;
  CgnsFile& operator=(const CgnsFile&) = delete;

  int id() const { return fn_; }
  void check(int status, const std::string& what) const {
    if (status != CG_OK) throw Error(name_ + ": " + what + ": " + cg_get_error());
  }
  [[noreturn]] void fail(const std::string& what) const { throw Error(name_ + ": " + what); }
  void close() {
    const int fn = fn_;
    fn_ = -1;
    if (cg_close(fn) != CG_OK) throw Error(name_ + ": cannot close: " + cg_get_error());
  }

 private:
  std::string name_;
  int fn_ = -1;
};

std::string quoted(const char* name) { return "'" + std::string(name) + "'"; }

// ---- Reading ----

struct BcRange {
  cgsize_t low, high;  // element numbers, inclusive
  std::int32_t bc;
};

struct VertexSet {
  std::vector<cgsize_t> vertices;  // sorted
  std::int32_t bc;
};

struct Section {
  int index;  // as CGNS counts, from 1
  std::string name;
  ElementType_t type;
  cgsize_t start, end;
};

struct ZoneInfo {
  std::string name;
  std::vector<Section> sections;
  cgsize_t vertices = 0;
  GlobalId first_node = 0;     // ids of this zone's vertices start after it
  GlobalId first_element = 0;  // and of its elements
  cgsize_t last_element = 0;
  // Vertices that are a lower zone's (Abutting1to1 connectivity): their id there.
  std::unordered_map<cgsize_t, GlobalId> shared;
};

class CgnsReader {
 public:
  CgnsReader(const fs::path& file, MeshSink& sink) : file_(file, CG_MODE_READ, file.string()), sink_(sink) {}

  void read() {
    int bases = 0;
    file_.check(cg_nbases(file_.id(), &bases), "cannot count its bases");
    if (bases < 1) file_.fail("has no CGNSBase_t");
    char base_name[33];
    int cell_dim = 0, phys_dim = 0;
    file_.check(cg_base_read(file_.id(), kBase, base_name, &cell_dim, &phys_dim), "cannot read base 1");
    if (cell_dim != 3 || phys_dim != 3)
      file_.fail("base " + quoted(base_name) + " has cell dimension " + std::to_string(cell_dim) + " in " +
                 std::to_string(phys_dim) + " dimensions; a volume mesh (3 in 3) is needed");
    int zones = 0;
    file_.check(cg_nzones(file_.id(), kBase, &zones), "cannot count its zones");
    if (zones < 1) file_.fail("base " + quoted(base_name) + " has no zones");
    read_zone_sizes(zones);
    read_connectivities();
    std::int64_t tets_at_most = 0;
    for (int z = 1; z <= zones; ++z) tets_at_most += survey(z);
    sink_.expect_tets(tets_at_most);
    for (int z = 1; z <= zones; ++z) read_zone(z);
    for (const auto& [name, id] : patch_ids_) sink_.patch_name(id, name);
  }

 private:
  static constexpr int kBase = 1;

  std::string zone_label(int z) const { return "zone " + quoted(zones_[z].name.c_str()); }

  void read_zone_sizes(int zones) {
    zones_.resize(static_cast<std::size_t>(zones) + 1);
    GlobalId nodes = 0, elements = 0;
    for (int z = 1; z <= zones; ++z) {
      ZoneType_t type;
      char name[33];
      cgsize_t size[9] = {};
      file_.check(cg_zone_type(file_.id(), kBase, z, &type), "cannot read zone " + std::to_string(z));
      file_.check(cg_zone_read(file_.id(), kBase, z, name, size), "cannot read zone " + std::to_string(z));
      auto& zone = zones_[z];
      zone.name = name;
      if (type != Unstructured) file_.fail(zone_label(z) + " is structured; only unstructured zones are read");
      int coords = 0;
      file_.check(cg_ncoords(file_.id(), kBase, z, &coords), zone_label(z) + ": cannot count its coordinates");
      if (coords != 3) file_.fail(zone_label(z) + " has " + std::to_string(coords) + " coordinate arrays, not 3");
      zone.vertices = size[0];
      zone.first_node = nodes;
      zone.first_element = elements;
      nodes += size[0];
      int sections = 0;
      file_.check(cg_nsections(file_.id(), kBase, z, &sections), zone_label(z) + ": cannot count its sections");
      for (int s = 1; s <= sections; ++s) {
        zone.sections.push_back(section_info(z, s));
        zone.last_element = std::max(zone.last_element, zone.sections.back().end);
      }
      elements += zone.last_element;
    }
  }

  Section section_info(int z, int s) const {
    char name[33];
    ElementType_t type;
    cgsize_t start = 0, end = 0;
    int boundary = 0, parent = 0;
    file_.check(cg_section_read(file_.id(), kBase, z, s, name, &type, &start, &end, &boundary, &parent),
                zone_label(z) + ": cannot read section " + std::to_string(s));
    if (start < 1 || end < start)
      file_.fail(zone_label(z) + " section " + quoted(name) + " has the element range " + std::to_string(start) + "-" +
                 std::to_string(end));
    return {s, name, type, start, end};
  }

  // The zone's tets, counted from its section headers; a zone with other cells or faces is
  // refused before anything is read, with all it holds.
  std::int64_t survey(int z) const {
    std::map<ElementType_t, cgsize_t> held;
    bool refused = false;
    for (const auto& section : zones_[z].sections) {
      held[section.type] += section.end - section.start + 1;
      refused |= section.type != TETRA_4 && section.type != TRI_3 && section.type != MIXED && section.type != NODE &&
                 section.type != BAR_2;
    }
    if (refused) refuse(zone_label(z), held);
    return held[TETRA_4] + held[MIXED];
  }

  int zone_index(const char* name) const {
    for (std::size_t z = 1; z < zones_.size(); ++z)
      if (zones_[z].name == name) return static_cast<int>(z);
    return 0;
  }

  // The id of vertex v of zone z, once the zones it is shared with are known.
  GlobalId node_id(int z, cgsize_t v) const {
    const auto& zone = zones_[z];
    if (auto it = zone.shared.find(v); it != zone.shared.end()) return it->second;
    return zone.first_node + v;
  }

  void check_vertex(int z, cgsize_t v, const std::string& what) const {
    if (v < 1 || v > zones_[z].vertices)
      file_.fail(what + " names vertex " + std::to_string(v) + " of " + zone_label(z) + ", which has " +
                 std::to_string(zones_[z].vertices));
  }

  // Each pair of zones meeting at matched vertices: the higher zone's vertices become the lower's.
  void read_connectivities() {
    struct Match {
      int zone, donor;
      std::vector<cgsize_t> points, donor_points;
    };
    std::vector<Match> matches;
    for (int z = 1; z < static_cast<int>(zones_.size()); ++z) {
      int connections = 0;
      file_.check(cg_nconns(file_.id(), kBase, z, &connections), zone_label(z) + ": cannot count its connectivities");
      for (int c = 1; c <= connections; ++c) {
        char name[33], donor_name[33];
        GridLocation_t location;
        GridConnectivityType_t type;
        PointSetType_t set, donor_set;
        ZoneType_t donor_type;
        DataType_t donor_data;
        cgsize_t points = 0, donor_points = 0;
        file_.check(cg_conn_info(file_.id(), kBase, z, c, name, &location, &type, &set, &points, donor_name, &donor_type,
                                 &donor_set, &donor_data, &donor_points),
                    zone_label(z) + ": cannot read connectivity " + std::to_string(c));
        const std::string what = zone_label(z) + " connectivity " + quoted(name);
        if (type != Abutting1to1 || location != Vertex || set != PointList || donor_set != PointListDonor ||
            points != donor_points || points < 0 || points > zones_[z].vertices)
          file_.fail(what + " is not a vertex-to-vertex Abutting1to1 list; only such zone interfaces are read");
        Match m{z, zone_index(donor_name), std::vector<cgsize_t>(static_cast<std::size_t>(points)),
                std::vector<cgsize_t>(static_cast<std::size_t>(points))};
        if (m.donor == 0) file_.fail(what + " names the unknown zone " + quoted(donor_name));
        file_.check(cg_conn_read(file_.id(), kBase, z, c, m.points.data(), sizeof(cgsize_t) == 8 ? LongInteger : Integer,
                                 m.donor_points.data()),
                    what + ": cannot read");
        for (auto v : m.points) check_vertex(m.zone, v, what);
        for (auto v : m.donor_points) check_vertex(m.donor, v, what);
        if (m.donor != m.zone) matches.push_back(std::move(m));
      }
    }
    // Zone by zone upwards, so that a lower zone's own sharing is settled before it is used.
    for (int z = 1; z < static_cast<int>(zones_.size()); ++z)
      for (const auto& m : matches) {
        const bool upper = m.zone == z && m.donor < z, lower = m.donor == z && m.zone < z;
        if (!upper && !lower) continue;
        const auto& mine = upper ? m.points : m.donor_points;
        const auto& theirs = upper ? m.donor_points : m.points;
        const int other = upper ? m.donor : m.zone;
        for (std::size_t k = 0; k < mine.size(); ++k) zones_[z].shared.emplace(mine[k], node_id(other, theirs[k]));
      }
  }

  std::int32_t patch_named(const std::string& name) {
    const auto next = static_cast<std::int32_t>(patch_ids_.size() + 1);
    return patch_ids_.emplace(name, next).first->second;
  }

  // The zone's BCs: which triangles they cover. Patch ids are given when first used.
  void read_boundary_conditions(int z) {
    element_ranges_.clear();
    element_lists_.clear();
    vertex_bcs_.clear();
    bc_names_.clear();
    int bcs = 0;
    file_.check(cg_nbocos(file_.id(), kBase, z, &bcs), zone_label(z) + ": cannot count its BCs");
    for (int b = 1; b <= bcs; ++b) {
      char name[33];
      BCType_t type;
      PointSetType_t set;
      cgsize_t points = 0, normals = 0;
      int normal_index[3], datasets = 0;
      DataType_t normal_type;
      file_.check(cg_boco_info(file_.id(), kBase, z, b, name, &type, &set, &points, normal_index, &normals, &normal_type,
                               &datasets),
                  zone_label(z) + ": cannot read BC " + std::to_string(b));
      const std::string what = zone_label(z) + " BC " + quoted(name);
      GridLocation_t location = Vertex;
      file_.check(cg_boco_gridlocation_read(file_.id(), kBase, z, b, &location), what + ": cannot read its location");
      std::string label = name;
      char family[33] = "";
      if (cg_goto(file_.id(), kBase, "Zone_t", z, "ZoneBC_t", 1, "BC_t", b, "end") == CG_OK &&
          cg_famname_read(family) == CG_OK && family[0] != '\0')
        label = family;
      if (points < 0 || points > zones_[z].last_element + zones_[z].vertices)
        file_.fail(what + " claims " + std::to_string(points) + " points");
      std::vector<cgsize_t> list(static_cast<std::size_t>(points));
      file_.check(cg_boco_read(file_.id(), kBase, z, b, list.data(), nullptr), what + ": cannot read its points");
      const bool range = set == PointRange || set == ElementRange;
      if (range && points != 2) file_.fail(what + " is a range of " + std::to_string(points) + " values, not 2");
      const bool by_element = set == ElementRange || set == ElementList || location == FaceCenter ||
                              location == CellCenter;
      const auto index = static_cast<std::int32_t>(bc_names_.size());
      bc_names_.push_back(label);
      if (by_element) {
        for (auto e : list)
          if (e < 1 || e > zones_[z].last_element)
            file_.fail(what + " names element " + std::to_string(e) + " of " + zone_label(z) + ", which has " +
                       std::to_string(zones_[z].last_element));
        if (range) {
          element_ranges_.push_back({std::min(list[0], list[1]), std::max(list[0], list[1]), index});
        } else {
          for (auto e : list) element_lists_.emplace_back(e, index);
        }
      } else {
        if (range) {
          std::vector<cgsize_t> all;
          for (cgsize_t v = std::min(list[0], list[1]); v <= std::max(list[0], list[1]); ++v) all.push_back(v);
          list = std::move(all);
        }
        for (auto v : list) check_vertex(z, v, what);
        std::sort(list.begin(), list.end());
        vertex_bcs_.push_back({std::move(list), index});
      }
    }
    std::sort(element_lists_.begin(), element_lists_.end());
  }

  // The first BC (in file order) covering triangle `e` with corners `v`, else -1. BCs come as
  // a few ranges, long element lists and vertex lists.
  std::int32_t covering_bc(cgsize_t e, const cgsize_t* v) const {
    std::int32_t first = -1;
    auto take = [&](std::int32_t bc) {
      if (first < 0 || bc < first) first = bc;
    };
    for (const auto& r : element_ranges_)
      if (r.low <= e && e <= r.high) take(r.bc);
    const auto listed = std::lower_bound(element_lists_.begin(), element_lists_.end(), std::pair{e, std::int32_t{-1}});
    if (listed != element_lists_.end() && listed->first == e) take(listed->second);
    if (first >= 0) return first;
    for (const auto& set : vertex_bcs_)
      if (std::binary_search(set.vertices.begin(), set.vertices.end(), v[0]) &&
          std::binary_search(set.vertices.begin(), set.vertices.end(), v[1]) &&
          std::binary_search(set.vertices.begin(), set.vertices.end(), v[2]))
        return set.bc;
    return -1;
  }

  void read_zone(int z) {
    read_coordinates(z);
    read_boundary_conditions(z);
    for (const auto& section : zones_[z].sections) read_section(z, section);
  }

  void read_coordinates(int z) {
    const auto& zone = zones_[z];
    std::vector<double> xyz[3];
    const char* names[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    for (cgsize_t first = 1; first <= zone.vertices; first += kChunk) {
      cgsize_t last = std::min(zone.vertices, first + kChunk - 1);
      for (int k = 0; k < 3; ++k) {
        xyz[k].resize(static_cast<std::size_t>(last - first + 1));
        cgsize_t low = first, high = last;
        file_.check(cg_coord_read(file_.id(), kBase, z, names[k], RealDouble, &low, &high, xyz[k].data()),
                    zone_label(z) + ": cannot read " + names[k]);
      }
      for (cgsize_t v = first; v <= last; ++v) {
        if (zone.shared.count(v)) continue;
        const auto i = static_cast<std::size_t>(v - first);
        sink_.node(zone.first_node + v, {xyz[0][i], xyz[1][i], xyz[2][i]}, {});
      }
    }
  }

  void emit(int z, ElementType_t type, cgsize_t e, const cgsize_t* v, const std::string& section_name) {
    const auto& zone = zones_[z];
    const int corners = type == TETRA_4 ? 4 : 3;
    GlobalId ids[4];
    for (int k = 0; k < corners; ++k) {
      check_vertex(z, v[k], zone_label(z) + " section " + quoted(section_name.c_str()) + " element " + std::to_string(e));
      ids[k] = node_id(z, v[k]);
    }
    if (type == TETRA_4) {
      sink_.tet(zone.first_element + e, {ids[0], ids[1], ids[2], ids[3]}, {});
      return;
    }
    const std::int32_t bc = covering_bc(e, v);
    const std::int32_t patch = patch_named(bc >= 0 ? bc_names_[static_cast<std::size_t>(bc)] : section_name);
    sink_.triangle(zone.first_element + e, patch, {ids[0], ids[1], ids[2]}, {});
  }

  [[noreturn]] void refuse(const std::string& where, const std::map<ElementType_t, cgsize_t>& held) const {
    std::string list;
    for (const auto& [type, count] : held)
      list += (list.empty() ? "" : ", ") + std::to_string(count) + " " + cg_ElementTypeName(type);
    file_.fail(where + " holds " + list + ": only TETRA_4 cells and TRI_3 boundary faces are read");
  }

  void read_section(int z, const Section& section) {
    if (section.type == NODE || section.type == BAR_2) return;
    std::vector<cgsize_t> data, offsets;
    std::map<ElementType_t, cgsize_t> others, held;
    for (cgsize_t first = section.start; first <= section.end; first += kChunk) {
      const cgsize_t last = std::min(section.end, first + kChunk - 1);
      const auto n = static_cast<std::size_t>(last - first + 1);
      if (section.type == MIXED) {
        cgsize_t size = 0;
        file_.check(cg_ElementPartialSize(file_.id(), kBase, z, section.index, first, last, &size),
                    zone_label(z) + " section " + quoted(section.name.c_str()) + ": cannot size");
        data.resize(static_cast<std::size_t>(size));
        offsets.resize(n + 1);
        file_.check(cg_poly_elements_partial_read(file_.id(), kBase, z, section.index, first, last,
                                                  data.data(), offsets.data(), nullptr),
                    zone_label(z) + " section " + quoted(section.name.c_str()) + ": cannot read");
        for (std::size_t k = 0; k < n; ++k) {
          const auto at = static_cast<std::size_t>(offsets[k]);
          if (at >= data.size()) file_.fail(zone_label(z) + " section " + quoted(section.name.c_str()) + " is corrupt");
          const auto type = static_cast<ElementType_t>(data[at]);
          if (type == TETRA_4 || type == TRI_3) {
            if (at + (type == TETRA_4 ? 4 : 3) >= data.size())
              file_.fail(zone_label(z) + " section " + quoted(section.name.c_str()) + " is corrupt");
            emit(z, type, first + static_cast<cgsize_t>(k), &data[at + 1], section.name);
          } else if (type != NODE && type != BAR_2) {
            ++others[type];
          }
          ++held[type];
        }
      } else {
        const int corners = section.type == TETRA_4 ? 4 : 3;
        data.resize(n * static_cast<std::size_t>(corners));
        file_.check(cg_elements_partial_read(file_.id(), kBase, z, section.index, first, last, data.data(),
                                             nullptr),
                    zone_label(z) + " section " + quoted(section.name.c_str()) + ": cannot read");
        for (std::size_t k = 0; k < n; ++k)
          emit(z, section.type, first + static_cast<cgsize_t>(k), &data[k * static_cast<std::size_t>(corners)],
               section.name);
      }
    }
    if (!others.empty()) refuse(zone_label(z) + " section " + quoted(section.name.c_str()) + " (MIXED)", held);
  }

  CgnsFile file_;
  MeshSink& sink_;
  std::vector<ZoneInfo> zones_;  // from 1, as CGNS counts
  std::vector<BcRange> element_ranges_;
  std::vector<std::pair<cgsize_t, std::int32_t>> element_lists_;  // sorted
  std::vector<VertexSet> vertex_bcs_;
  std::vector<std::string> bc_names_;
  std::map<std::string, std::int32_t> patch_ids_;
};

}  // namespace

void read_cgns(const fs::path& file, MeshSink& sink) { CgnsReader(file, sink).read(); }


namespace {

// ---- Writing ----

struct Point3 {
  double xyz[3];
};
struct Corners4 {
  cgsize_t v[4];
};
struct Corners3 {
  cgsize_t v[3];
};

// Every rank's `local` records reach rank 0 in rank order, at most kChunk at a time, and are
// handed to `write` with the 0-based position of the chunk's first record. Rank 0 keeps
// receiving after a failed write (the senders would wait for it otherwise) and reports the
// first error on every rank afterwards. Collective.
template <class T>
void gather_in_chunks(const std::vector<T>& local, const Comm& comm, const PrivateComm& p2p,
                      const std::function<void(std::int64_t, std::span<const T>)>& write) {
  const auto counts = comm.allgather(static_cast<std::int64_t>(local.size()));
  std::string error;
  auto guarded = [&](std::int64_t first, std::span<const T> records) {
    if (!error.empty()) return;
    try {
      write(first, records);
    } catch (const std::exception& e) {
      error = e.what();
    }
  };
  if (comm.rank() == 0) {
    std::vector<T> buffer;
    std::int64_t position = 0;
    for (int r = 0; r < comm.size(); ++r)
      for (std::int64_t done = 0; done < counts[r];) {
        const auto n = std::min<std::int64_t>(kChunk, counts[r] - done);
        if (r == 0) {
          guarded(position, std::span<const T>(local.data() + done, static_cast<std::size_t>(n)));
        } else {
          buffer.resize(static_cast<std::size_t>(n));
          MPI_Recv(buffer.data(), static_cast<int>(n * sizeof(T)), MPI_BYTE, r, 0, p2p.comm().raw(), MPI_STATUS_IGNORE);
          guarded(position, buffer);
        }
        done += n;
        position += n;
      }
  } else {
    for (std::int64_t done = 0; done < counts[comm.rank()];) {
      const auto n = std::min<std::int64_t>(kChunk, counts[comm.rank()] - done);
      MPI_Send(local.data() + done, static_cast<int>(n * sizeof(T)), MPI_BYTE, 0, 0, p2p.comm().raw());
      done += n;
    }
  }
  comm.raise_if_any(error);
}

// The patch names of PatchNames, made unique CGNS names of at most 32 characters.
std::map<std::int32_t, std::string> cgns_patch_names(const std::vector<std::int32_t>& patches, const Mesh& mesh) {
  std::map<std::int32_t, std::string> given;
  for (const auto& entry : mesh.patch_names) {
    const auto eq = entry.find('=');
    if (eq != std::string::npos) given[std::stoi(entry.substr(0, eq))] = entry.substr(eq + 1);
  }
  std::map<std::int32_t, std::string> out;
  std::vector<std::string> used;
  for (auto p : patches) {
    std::string name = given.count(p) ? given[p] : "patch_" + std::to_string(p);
    for (auto& c : name)
      if (c == '/') c = '_';  // a CGNS node name is a path component
    if (name.size() > 32 || std::find(used.begin(), used.end(), name) != used.end())
      name = name.substr(0, 32 - std::to_string(p).size() - 1) + "_" + std::to_string(p);
    used.push_back(name);
    out[p] = name;
  }
  return out;
}

}  // namespace

void write_cgns(const Mesh& mesh, const fs::path& file, const Comm& comm) {
  comm.raise_if_any(file.extension() == ".cgns" ? "" : file.string() + ": output name must end in .cgns");
  Topology topology(mesh, comm);
  const Halo& node_halo = topology.node_halo();

  // Numbers from 1, rank after rank: nodes by their owner, tets, then each patch's triangles.
  std::vector<std::int64_t> number(mesh.num_nodes(), 0);
  std::vector<Point3> points;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    if (node_halo.owned(n, comm)) points.push_back({{mesh.coords[3 * n], mesh.coords[3 * n + 1], mesh.coords[3 * n + 2]}});
  const std::int64_t first_node = comm.exclusive_scan(static_cast<std::int64_t>(points.size()));
  for (std::size_t n = 0, k = 0; n < mesh.num_nodes(); ++n)
    if (node_halo.owned(n, comm)) number[n] = first_node + static_cast<std::int64_t>(++k);
  node_halo.sync(comm, number);
  const std::int64_t nodes = comm.sum(static_cast<std::int64_t>(points.size()));
  const std::int64_t tets = comm.sum(static_cast<std::int64_t>(mesh.num_owned_tets()));
  constexpr std::int64_t kLargest = std::numeric_limits<cgsize_t>::max();
  comm.raise_if_any(nodes > kLargest || tets > kLargest
                        ? file.string() + ": " + std::to_string(tets) + " tets and " + std::to_string(nodes) +
                              " nodes are more than this CGNS library's 32-bit numbers hold"
                        : "");

  std::vector<std::int32_t> patches;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_ghost[s] == kOwned) patches.push_back(mesh.tri_patch[s]);
  std::sort(patches.begin(), patches.end());
  patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
  patches = comm.exchange(std::vector<std::vector<std::int32_t>>(comm.size(), patches)).data;
  std::sort(patches.begin(), patches.end());
  patches.erase(std::unique(patches.begin(), patches.end()), patches.end());
  const auto names = cgns_patch_names(patches, mesh);

  const fs::path temporary = temporary_beside(file, comm.broadcast(std::to_string(::getpid()), 0));
  std::optional<CgnsFile> out;
  int base = 0, zone = 0;
  comm.agree([&] {
    if (comm.rank() != 0) return;
    out.emplace(temporary, CG_MODE_WRITE, file.string());
    out->check(cg_base_write(out->id(), "Base", 3, 3, &base), "cannot write the base");
    // The mesh's units are the user's, unknown here: said once for all data below the base, and
    // the coordinates are lengths (their exponents, below).
    out->check(cg_goto(out->id(), base, "end"), "cannot reach the base");
    out->check(cg_dataclass_write(CGNS_ENUMV(NormalizedByUnknownDimensional)), "cannot write the data class");
    cgsize_t size[3] = {static_cast<cgsize_t>(nodes), static_cast<cgsize_t>(tets), 0};
    out->check(cg_zone_write(out->id(), base, "Zone", size, Unstructured, &zone), "cannot write the zone");
  });
  const PrivateComm p2p(comm);
  auto check = [&](int status, const char* what) { out->check(status, what); };

  gather_in_chunks<Point3>(points, comm, p2p, [&](std::int64_t first, std::span<const Point3> chunk) {
    static const char* axes[3] = {"CoordinateX", "CoordinateY", "CoordinateZ"};
    std::vector<double> values(chunk.size());
    cgsize_t low = static_cast<cgsize_t>(first + 1), high = static_cast<cgsize_t>(first) + static_cast<cgsize_t>(chunk.size());
    for (int k = 0; k < 3; ++k) {
      for (std::size_t i = 0; i < chunk.size(); ++i) values[i] = chunk[i].xyz[k];
      int index = 0;
      check(cg_coord_partial_write(out->id(), base, zone, RealDouble, axes[k], &low, &high, values.data(), &index),
            "cannot write the coordinates");
    }
  });
  std::vector<Point3>().swap(points);

  std::vector<Corners4> tet_corners;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      Corners4 c;
      for (int k = 0; k < 4; ++k) c.v[k] = static_cast<cgsize_t>(number[mesh.tet(t)[k]]);
      tet_corners.push_back(c);
    }
  int section = 0;
  comm.agree([&] {
    if (comm.rank() != 0) return;
    const double length[5] = {0, 1, 0, 0, 0};  // mass, length, time, temperature, angle
    for (int axis = 1; axis <= 3; ++axis) {
      check(cg_goto(out->id(), base, "Zone_t", zone, "GridCoordinates_t", 1, "DataArray_t", axis, "end"),
            "cannot reach the coordinates");
      check(cg_exponents_write(RealDouble, length), "cannot write the coordinates' dimensions");
    }
    check(cg_section_partial_write(out->id(), base, zone, "Tetrahedra", TETRA_4, 1, static_cast<cgsize_t>(tets), 0,
                                   &section),
          "cannot write the tetrahedra");
  });
  gather_in_chunks<Corners4>(tet_corners, comm, p2p, [&](std::int64_t first, std::span<const Corners4> chunk) {
    check(cg_elements_partial_write(out->id(), base, zone, section, static_cast<cgsize_t>(first + 1),
                                    static_cast<cgsize_t>(first) + static_cast<cgsize_t>(chunk.size()), &chunk[0].v[0]),
          "cannot write the tetrahedra");
  });
  std::vector<Corners4>().swap(tet_corners);

  cgsize_t next = static_cast<cgsize_t>(tets) + 1;
  for (auto patch : patches) {
    std::vector<Corners3> corners;
    for (std::size_t s = 0; s < mesh.num_tris(); ++s)
      if (mesh.tri_ghost[s] == kOwned && mesh.tri_patch[s] == patch) {
        Corners3 c;
        for (int k = 0; k < 3; ++k) c.v[k] = static_cast<cgsize_t>(number[mesh.tri(s)[k]]);
        corners.push_back(c);
      }
    const auto count = static_cast<cgsize_t>(comm.sum(static_cast<std::int64_t>(corners.size())));
    const std::string& name = names.at(patch);
    const cgsize_t start = next;
    comm.agree([&] {
      if (comm.rank() != 0) return;
      check(cg_section_partial_write(out->id(), base, zone, name.c_str(), TRI_3, start, start + count - 1, 0, &section),
            "cannot write a boundary section");
      int bc = 0, family = 0;
      const cgsize_t range[2] = {start, start + count - 1};
      check(cg_boco_write(out->id(), base, zone, name.c_str(), FamilySpecified, PointRange, 2, range, &bc),
            "cannot write a BC");
      check(cg_boco_gridlocation_write(out->id(), base, zone, bc, FaceCenter), "cannot write a BC");
      check(cg_family_write(out->id(), base, name.c_str(), &family), "cannot write a family");
      check(cg_goto(out->id(), base, "Zone_t", zone, "ZoneBC_t", 1, "BC_t", bc, "end"), "cannot reach a BC");
      check(cg_famname_write(name.c_str()), "cannot name a BC's family");
    });
    gather_in_chunks<Corners3>(corners, comm, p2p, [&](std::int64_t first, std::span<const Corners3> chunk) {
      check(cg_elements_partial_write(out->id(), base, zone, section, start + static_cast<cgsize_t>(first),
                                      start + static_cast<cgsize_t>(first) + static_cast<cgsize_t>(chunk.size()) - 1,
                                      &chunk[0].v[0]),
            "cannot write a boundary section");
    });
    next += count;
  }
  comm.agree([&] {
    if (comm.rank() != 0) return;
    out->close();
    move_into_place(temporary, file);
  });
}

}  // namespace remesh
