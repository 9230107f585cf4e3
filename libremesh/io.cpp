#include "io.hpp"

#include <vtkAbstractArray.h>
#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkCellType.h>
#include <vtkCommand.h>
#include <vtkDataArray.h>
#include <vtkDataSetAttributes.h>
#include <vtkDoubleArray.h>
#include <vtkFieldData.h>
#include <vtkIdTypeArray.h>
#include <vtkIntArray.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkSmartPointer.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLDataElement.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLUtilities.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstdio>
#include <fstream>
#include <map>
#include <sstream>
#include <unistd.h>
#include <unordered_map>

#include "adjacency.hpp"
#include "contract.hpp"
#include "halo.hpp"
#include "migrate.hpp"
#include "msh.hpp"

namespace fs = std::filesystem;

namespace remesh {

namespace {

const char* const kPointIds = "GlobalPointIds";
const char* const kCellIds = "GlobalCellIds";
const char* const kPatch = "Patch";
const char* const kPatchAliases[] = {"Patch", "gmsh:physical", "medit:ref", "CellEntityIds"};
const char* const kHistory = "RemeshHistory";
const char* const kPatchNames = "PatchNames";

// Collects what a VTK object reports, instead of letting it print and carry on.
class ErrorObserver : public vtkCommand {
 public:
  static ErrorObserver* New() { return new ErrorObserver; }  // VTK's factory idiom
  void Execute(vtkObject*, unsigned long, void* data) override {
    if (!message.empty() || !data) return;
    // VTK prefixes "ERROR: In <source file>, line N\n<class> (<address>): ": keep what follows.
    message = static_cast<const char*>(data);
    const auto after = message.find("): ");
    if (after != std::string::npos) message = message.substr(after + 3);
    while (!message.empty() && (message.back() == '\n' || message.back() == ' ')) message.pop_back();
  }
  std::string message;
};

// The reader, with its own verdict on the data it read: a truncated appended block sets
// ReadError or DataError even where no error event gets through.
class CheckedReader : public vtkXMLUnstructuredGridReader {
 public:
  static CheckedReader* New() { return new CheckedReader; }  // VTK's factory idiom
  bool failed() const { return ReadError != 0 || DataError != 0; }
};

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r') c = ' ';
  return text;
}

void require_readable(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open (missing or unreadable)");
}

// `lowest`: the smallest value allowed (-1 where an id may be still unassigned).
std::vector<GlobalId> to_int64(vtkDataArray* a, const std::string& what, GlobalId lowest = 0) {
  if (a->GetNumberOfComponents() != 1) throw Error(what + " must have one component");
  const vtkIdType n = a->GetNumberOfTuples();
  std::vector<GlobalId> out(static_cast<std::size_t>(n));
  switch (a->GetDataType()) {
    vtkTemplateMacro(
        if constexpr (std::is_integral_v<VTK_TT>) {
          const auto* p = static_cast<const VTK_TT*>(a->GetVoidPointer(0));
          for (vtkIdType i = 0; i < n; ++i) out[i] = static_cast<GlobalId>(p[i]);
        } else { throw Error(what + " must be an integer array"); });
    default:
      throw Error(what + " must be an integer array");
  }
  for (auto g : out)
    if (g < lowest) throw Error(what + " has a negative id " + std::to_string(g));
  return out;
}

Field to_field(vtkDataArray* a, const std::vector<vtkIdType>& rows) {
  Field f{a->GetName() ? a->GetName() : "", a->GetDataType(), a->GetNumberOfComponents(), {}};
  const std::size_t n = f.tuple_bytes();
  f.bytes.resize(rows.size() * n);
  const auto* base = static_cast<const std::byte*>(a->GetVoidPointer(0));
  for (std::size_t k = 0; k < rows.size(); ++k)
    std::memcpy(f.bytes.data() + k * n, base + static_cast<std::size_t>(rows[k]) * n, n);
  return f;
}

std::vector<std::string> strings(vtkFieldData* fd, const char* name) {
  std::vector<std::string> out;
  if (!fd) return out;
  auto* a = vtkStringArray::SafeDownCast(fd->GetAbstractArray(name));
  if (!a) return out;
  for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i) out.push_back(a->GetValue(i));
  return out;
}

// Converts one piece. Without ids, nodes and cells are numbered by position from the offsets.
Mesh to_mesh(vtkUnstructuredGrid* grid, const std::string& file, bool ids_required,
             Validation validation = Validation::Full) {
  const GlobalId lowest_id = validation == Validation::Unnumbered ? -1 : 0;
  Mesh mesh;
  const vtkIdType num_points = grid->GetNumberOfPoints();
  mesh.coords.resize(3 * static_cast<std::size_t>(num_points));
  for (vtkIdType i = 0; i < num_points; ++i) grid->GetPoint(i, mesh.coords.data() + 3 * i);
  vtkPointData* pd = grid->GetPointData();
  if (auto* ids = pd->GetArray(kPointIds)) {
    mesh.node_gid = to_int64(ids, file + ": " + kPointIds, lowest_id);
  } else if (ids_required) {
    throw Error(file + ": missing point array " + std::string(kPointIds));
  } else {
    mesh.node_gid.resize(static_cast<std::size_t>(num_points));
    for (vtkIdType i = 0; i < num_points; ++i) mesh.node_gid[i] = i;
  }

  std::vector<vtkIdType> all_points(static_cast<std::size_t>(num_points));
  for (vtkIdType i = 0; i < num_points; ++i) all_points[i] = i;
  for (int k = 0; k < pd->GetNumberOfArrays(); ++k) {
    vtkAbstractArray* abstract = pd->GetAbstractArray(k);
    const std::string name = abstract->GetName() ? abstract->GetName() : "";
    if (name == kPointIds) continue;
    auto* a = vtkDataArray::SafeDownCast(abstract);
    if (!a) throw Error(file + ": point array '" + name + "' is not numeric");
    vtk_type_width(a->GetDataType());
    mesh.node_fields.fields.push_back(to_field(a, all_points));
  }

  const vtkIdType num_cells = grid->GetNumberOfCells();
  std::vector<vtkIdType> tet_rows, tri_rows;
  for (vtkIdType c = 0; c < num_cells; ++c) {
    const int type = grid->GetCellType(c);
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    grid->GetCells()->GetCellAtId(c, npts, pts);
    const int want = type == VTK_TETRA ? 4 : type == VTK_TRIANGLE ? 3 : -1;
    if (want < 0)
      throw Error(file + ": unsupported cell type " + std::to_string(type) + " (cell " +
                  std::to_string(c) + "); only tetrahedra (10) and triangles (5) are accepted");
    if (npts != want)
      throw Error(file + ": cell " + std::to_string(c) + " has " + std::to_string(npts) + " points");
    for (vtkIdType k = 0; k < npts; ++k)
      if (pts[k] < 0 || pts[k] >= num_points)
        throw Error(file + ": cell " + std::to_string(c) + " refers to point " +
                    std::to_string(pts[k]) + ", out of range [0, " + std::to_string(num_points) + ")");
    auto& nodes = type == VTK_TETRA ? mesh.tet_nodes : mesh.tri_nodes;
    for (vtkIdType k = 0; k < npts; ++k) nodes.push_back(static_cast<LocalId>(pts[k]));
    (type == VTK_TETRA ? tet_rows : tri_rows).push_back(c);
  }

  vtkCellData* cd = grid->GetCellData();
  auto split_ids = [&](const std::vector<GlobalId>& all) {
    for (auto c : tet_rows) mesh.tet_gid.push_back(all[c]);
    for (auto c : tri_rows) mesh.tri_gid.push_back(all[c]);
  };
  if (auto* ids = cd->GetArray(kCellIds)) {
    split_ids(to_int64(ids, file + ": " + kCellIds, lowest_id));
  } else if (ids_required) {
    throw Error(file + ": missing cell array " + std::string(kCellIds));
  } else {
    std::vector<GlobalId> all(static_cast<std::size_t>(num_cells));
    for (vtkIdType c = 0; c < num_cells; ++c) all[c] = c;
    split_ids(all);
  }
  mesh.tet_ghost.assign(tet_rows.size(), kOwned);
  mesh.tri_ghost.assign(tri_rows.size(), kOwned);
  if (auto* ghosts = cd->GetArray(vtkDataSetAttributes::GhostArrayName())) {
    auto* g = vtkUnsignedCharArray::SafeDownCast(ghosts);
    if (!g) throw Error(file + ": vtkGhostType must be UInt8");
    for (std::size_t k = 0; k < tet_rows.size(); ++k)
      mesh.tet_ghost[k] = g->GetValue(tet_rows[k]) ? kGhost : kOwned;
    for (std::size_t k = 0; k < tri_rows.size(); ++k)
      mesh.tri_ghost[k] = g->GetValue(tri_rows[k]) ? kGhost : kOwned;
  }
  std::string patch_name;
  for (const char* alias : kPatchAliases)
    if (cd->GetArray(alias)) {
      patch_name = alias;
      break;
    }
  mesh.tri_patch.assign(tri_rows.size(), 1);
  if (!patch_name.empty()) {
    const auto patch = to_int64(cd->GetArray(patch_name.c_str()), file + ": " + patch_name);
    for (std::size_t k = 0; k < tri_rows.size(); ++k) mesh.tri_patch[k] = static_cast<std::int32_t>(patch[tri_rows[k]]);
  }
  for (int k = 0; k < cd->GetNumberOfArrays(); ++k) {
    vtkAbstractArray* abstract = cd->GetAbstractArray(k);
    const std::string name = abstract->GetName() ? abstract->GetName() : "";
    if (name == kCellIds || name == vtkDataSetAttributes::GhostArrayName() || name == patch_name) continue;
    auto* a = vtkDataArray::SafeDownCast(abstract);
    if (!a) throw Error(file + ": cell array '" + name + "' is not numeric");
    vtk_type_width(a->GetDataType());
    mesh.tet_fields.fields.push_back(to_field(a, tet_rows));
    mesh.tri_fields.fields.push_back(to_field(a, tri_rows));
  }
  mesh.history = strings(grid->GetFieldData(), kHistory);
  mesh.patch_names = strings(grid->GetFieldData(), kPatchNames);
  return mesh;
}

// The value of attribute `name` in the XML element text `element`, or "".
std::string attribute(const std::string& element, const std::string& name) {
  const auto at = element.find(" " + name + "=\"");
  if (at == std::string::npos) return "";
  const auto start = at + name.size() + 3;
  const auto end = element.find('"', start);
  return end == std::string::npos ? "" : element.substr(start, end - start);
}

// VTK's reader trusts a piece's header: a byte order or header type that does not match the
// appended data (a damaged or hand-edited file) makes it read sizes from the wrong bytes and
// crash. So the appended blocks are checked first: a little-endian file, each block's header
// of the type named, every block inside the file, and the blocks following each other as
// VTK's writer lays them out (the offsets say where each begins).
void check_appended_layout(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::string head;
  const std::string marker = "<AppendedData";
  std::size_t found = std::string::npos;
  for (std::vector<char> chunk(1 << 16); in && found == std::string::npos;) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    head.append(chunk.data(), static_cast<std::size_t>(in.gcount()));
    found = head.find(marker, head.size() > chunk.size() + marker.size() ? head.size() - chunk.size() - marker.size() : 0);
  }
  const auto root = head.find("<VTKFile");
  if (root == std::string::npos) throw Error(file.string() + ": not a VTK XML file (no VTKFile element)");
  const std::string vtkfile = head.substr(root, head.find('>', root) - root);
  if (const auto order = attribute(vtkfile, "byte_order"); !order.empty() && order != "LittleEndian")
    throw Error(file.string() + ": byte_order \"" + order + "\" is not supported (little-endian files only)");
  const std::string header_type = attribute(vtkfile, "header_type");
  if (!header_type.empty() && header_type != "UInt32" && header_type != "UInt64")
    throw Error(file.string() + ": unknown header_type \"" + header_type + "\"");
  if (found == std::string::npos) return;  // no appended data: inline arrays, VTK checks those
  const std::size_t header_bytes = header_type == "UInt64" ? 8 : 4;
  const bool compressed = !attribute(vtkfile, "compressor").empty();
  const std::string appended = head.substr(found, head.find('>', found) - found);
  if (attribute(appended, "encoding") != "raw") return;  // base64: VTK decodes and checks it
  const auto underscore = head.find('_', found);
  if (underscore == std::string::npos) throw Error(file.string() + ": appended data without its '_' start");
  const std::uint64_t data_start = underscore + 1;
  // Every appended array's offset, and the bytes it must hold where the header says how many
  // values it has (points and point arrays: NumberOfPoints tuples; cell arrays, cell offsets
  // and types: NumberOfCells; field data: NumberOfTuples): an offset pointing at another
  // array's block (a damaged header) is caught here, not by VTK reading past a buffer.
  auto number = [&](const std::string& text, const char* what) {
    char* end = nullptr;
    const auto value = std::strtoull(text.c_str(), &end, 10);
    if (text.empty() || *end != '\0' || text[0] == '-')
      throw Error(file.string() + ": " + what + " \"" + text + "\" is not a count");
    return static_cast<std::uint64_t>(value);
  };
  const std::map<std::string, std::uint64_t> widths{{"Int8", 1},   {"UInt8", 1},   {"Int16", 2},   {"UInt16", 2},
                                                    {"Int32", 4},  {"UInt32", 4},  {"Int64", 8},   {"UInt64", 8},
                                                    {"Float32", 4}, {"Float64", 8}};
  std::vector<std::uint64_t> offsets;
  std::map<std::uint64_t, std::uint64_t> expected_bytes;
  std::uint64_t points = 0, cells = 0;
  std::string section;
  for (auto at = head.find('<'); at < found; at = head.find('<', at + 1)) {
    const std::string element = head.substr(at, head.find('>', at) - at);
    const std::string tag = element.substr(1, element.find_first_of(" />\n\t", 1) - 1);
    if (tag == "Piece") {
      points = number(attribute(element, "NumberOfPoints"), "NumberOfPoints");
      cells = number(attribute(element, "NumberOfCells"), "NumberOfCells");
    } else if (tag == "Points" || tag == "PointData" || tag == "CellData" || tag == "Cells" || tag == "FieldData") {
      section = tag;
    } else if ((tag == "DataArray" || tag == "Array") && !attribute(element, "offset").empty()) {
      const auto offset = number(attribute(element, "offset"), "offset");
      offsets.push_back(offset);
      const auto width = widths.find(attribute(element, "type"));
      const std::string components = attribute(element, "NumberOfComponents");
      const std::uint64_t per_tuple = components.empty() ? 1 : number(components, "NumberOfComponents");
      const std::string name = attribute(element, "Name");
      std::uint64_t tuples = 0;
      bool known = width != widths.end();
      if (section == "Points" || section == "PointData")
        tuples = points;
      else if (section == "CellData" || (section == "Cells" && name != "connectivity"))
        tuples = cells;
      else if (section == "FieldData" && !attribute(element, "NumberOfTuples").empty())
        tuples = number(attribute(element, "NumberOfTuples"), "NumberOfTuples");
      else
        known = false;
      if (known) expected_bytes[offset] = tuples * per_tuple * width->second;
    }
  }
  std::sort(offsets.begin(), offsets.end());
  offsets.erase(std::unique(offsets.begin(), offsets.end()), offsets.end());
  in.clear();
  in.seekg(0, std::ios::end);
  const auto file_size = static_cast<std::uint64_t>(in.tellg());
  auto read_header = [&](std::uint64_t at) {
    if (at + header_bytes > file_size) throw Error(file.string() + ": appended data ends inside a block header (truncated)");
    in.seekg(static_cast<std::streamoff>(at));
    std::uint64_t value = 0;
    in.read(reinterpret_cast<char*>(&value), static_cast<std::streamsize>(header_bytes));
    return value;
  };
  for (std::size_t k = 0; k < offsets.size(); ++k) {
    const std::uint64_t begin = data_start + offsets[k];
    std::uint64_t end = 0;
    std::uint64_t bytes = 0;  // of the values, uncompressed
    if (!compressed) {
      bytes = read_header(begin);
      end = begin + header_bytes + bytes;
    } else {
      const std::uint64_t blocks = read_header(begin);
      if (blocks > file_size) throw Error(file.string() + ": appended block " + std::to_string(k) + " claims " + std::to_string(blocks) + " compressed blocks");
      const std::uint64_t block_size = read_header(begin + header_bytes), last = read_header(begin + 2 * header_bytes);
      bytes = blocks == 0 ? 0 : (blocks - 1) * block_size + (last == 0 ? block_size : last);
      end = begin + header_bytes * (3 + blocks);
      for (std::uint64_t b = 0; b < blocks && end <= file_size; ++b) end += read_header(begin + header_bytes * (3 + b));
    }
    if (const auto it = expected_bytes.find(offsets[k]); it != expected_bytes.end() && it->second != bytes)
      throw Error(file.string() + ": the appended array at offset " + std::to_string(offsets[k]) + " holds " +
                  std::to_string(bytes) + " bytes where its header says " + std::to_string(it->second));
    const std::uint64_t next = k + 1 < offsets.size() ? data_start + offsets[k + 1] : end;
    if (end > file_size || end < begin)
      throw Error(file.string() + ": appended block " + std::to_string(k) + " runs past the end of the file (truncated, or a header_type or byte_order that does not match the data)");
    if (end != next)
      throw Error(file.string() + ": appended blocks do not follow each other as header_type " +
                  (header_type.empty() ? "UInt32" : header_type) + " says (a damaged header?)");
  }
}

vtkSmartPointer<vtkUnstructuredGrid> read_vtu(const fs::path& file) {
  require_readable(file);
  check_appended_layout(file);
  auto reader = vtkSmartPointer<CheckedReader>::New();
  auto observer = vtkSmartPointer<ErrorObserver>::New();
  reader->AddObserver(vtkCommand::ErrorEvent, observer);
  reader->SetFileName(file.c_str());
  reader->Update();
  if (!observer->message.empty())
    throw Error(file.string() + ": " + one_line(observer->message));
  if (reader->failed()) throw Error(file.string() + ": cannot read its data (truncated or corrupt file)");
  vtkUnstructuredGrid* grid = reader->GetOutput();
  if (!grid) throw Error(file.string() + ": not a readable VTK unstructured grid");
  vtkSmartPointer<vtkUnstructuredGrid> out = grid;
  return out;
}

// The piece, if its coordinates are finite and it keeps the contract of docs/file-format.md
// (contract.hpp): every reader passes what it read through here once.
Mesh checked(Mesh piece, const std::string& file) {
  for (std::size_t n = 0; n < piece.coords.size(); ++n)
    if (!std::isfinite(piece.coords[n]))
      throw Error(file + ": point " + std::to_string(n / 3) + " has a non-finite coordinate");
  if (const auto defect = contract_defect(piece); !defect.empty()) throw Error(file + ": " + defect);
  return piece;
}

// Appends `piece` (ghosts removed) to `mesh`, sharing nodes by global id.
void append_owned(Mesh& mesh, Mesh piece, const std::string& file) {
  piece.remove_ghosts();
  if (mesh.node_gid.empty() && mesh.tet_gid.empty() && mesh.tri_gid.empty()) {
    mesh = std::move(piece);
    return;
  }
  if (!mesh.node_fields.same_layout(piece.node_fields) || !mesh.tet_fields.same_layout(piece.tet_fields))
    throw Error(file + ": has other arrays than the pieces read before it");
  std::unordered_map<GlobalId, LocalId> index;
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) index.emplace(mesh.node_gid[n], static_cast<LocalId>(n));
  std::vector<LocalId> map(piece.num_nodes());
  for (std::size_t n = 0; n < piece.num_nodes(); ++n) {
    auto [it, added] = index.emplace(piece.node_gid[n], static_cast<LocalId>(mesh.num_nodes()));
    map[n] = it->second;
    if (added) {
      mesh.node_gid.push_back(piece.node_gid[n]);
      mesh.coords.insert(mesh.coords.end(), piece.coords.begin() + 3 * n, piece.coords.begin() + 3 * n + 3);
      mesh.node_fields.append_from(piece.node_fields, n);
    } else if (std::memcmp(&mesh.coords[3 * it->second], &piece.coords[3 * n], 3 * sizeof(double)) != 0) {
      throw Error(file + ": shared node " + std::to_string(piece.node_gid[n]) +
                  " has other coordinates than in another piece");
    }
  }
  for (auto n : piece.tet_nodes) mesh.tet_nodes.push_back(map[n]);
  for (auto n : piece.tri_nodes) mesh.tri_nodes.push_back(map[n]);
  mesh.tet_gid.insert(mesh.tet_gid.end(), piece.tet_gid.begin(), piece.tet_gid.end());
  mesh.tet_ghost.insert(mesh.tet_ghost.end(), piece.tet_ghost.begin(), piece.tet_ghost.end());
  mesh.tri_gid.insert(mesh.tri_gid.end(), piece.tri_gid.begin(), piece.tri_gid.end());
  mesh.tri_ghost.insert(mesh.tri_ghost.end(), piece.tri_ghost.begin(), piece.tri_ghost.end());
  mesh.tri_patch.insert(mesh.tri_patch.end(), piece.tri_patch.begin(), piece.tri_patch.end());
  for (std::size_t k = 0; k < mesh.tet_fields.fields.size(); ++k) {
    auto& a = mesh.tet_fields.fields[k].bytes;
    const auto& b = piece.tet_fields.fields[k].bytes;
    a.insert(a.end(), b.begin(), b.end());
    auto& c = mesh.tri_fields.fields[k].bytes;
    const auto& d = piece.tri_fields.fields[k].bytes;
    c.insert(c.end(), d.begin(), d.end());
  }
}

// The arrays (names, types, widths) and field data of rank 0, as one string.
std::string layout_text(const Mesh& mesh) {
  std::ostringstream s;
  auto put = [&](const FieldSet& set) {
    s << set.fields.size() << "\n";
    for (const auto& f : set.fields) s << f.vtk_type << " " << f.components << " " << f.name << "\n";
  };
  put(mesh.node_fields);
  put(mesh.tet_fields);
  s << mesh.history.size() << "\n";
  for (const auto& h : mesh.history) s << one_line(h) << "\n";
  s << mesh.patch_names.size() << "\n";
  for (const auto& p : mesh.patch_names) s << one_line(p) << "\n";
  return s.str();
}

void adopt_layout(Mesh& mesh, const std::string& text) {
  std::istringstream s(text);
  auto get = [&](FieldSet& set) {
    std::size_t n = 0;
    s >> n;
    set.fields.clear();
    for (std::size_t k = 0; k < n; ++k) {
      Field f;
      s >> f.vtk_type >> f.components;
      s.get();
      std::getline(s, f.name);
      set.fields.push_back(f);
    }
  };
  get(mesh.node_fields);
  get(mesh.tet_fields);
  mesh.tri_fields = mesh.tet_fields.empty_like();
  auto lines = [&](std::vector<std::string>& out) {
    std::size_t n = 0;
    s >> n;
    s.get();
    out.resize(n);
    for (auto& line : out) std::getline(s, line);
  };
  lines(mesh.history);
  lines(mesh.patch_names);
}

// Every rank ends with rank 0's arrays and field data; a rank whose own arrays differ fails.
void agree_on_layout(Mesh& mesh, bool has_data, const std::string& where, const Comm& comm) {
  Mesh reference;
  adopt_layout(reference, comm.broadcast(layout_text(mesh), 0));
  std::string error;
  if (!has_data) {
    mesh.node_fields = reference.node_fields;
    mesh.tet_fields = reference.tet_fields;
    mesh.tri_fields = reference.tri_fields;
  } else if (!mesh.node_fields.same_layout(reference.node_fields) ||
             !mesh.tet_fields.same_layout(reference.tet_fields)) {
    error = where + ": the arrays of piece " + std::to_string(comm.rank()) + " (" +
            mesh.node_fields.describe() + "; " + mesh.tet_fields.describe() +
            ") differ from those of piece 0";
  }
  mesh.history = reference.history;
  mesh.patch_names = reference.patch_names;
  comm.raise_if_any(error);
}

}  // namespace

void validate_distributed(const Mesh& mesh, const Comm& comm, Topology* topology) {
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  topo.node_halo();
  topo.tet_halo();
  comm.agree([&] { triangle_tets(mesh, topo.node_tets()); });
}

std::vector<fs::path> pvtu_pieces(const fs::path& pvtu) {
  require_readable(pvtu);
  vtkSmartPointer<vtkXMLDataElement> root;
  root.TakeReference(vtkXMLUtilities::ReadElementFromFile(pvtu.c_str()));
  if (!root || std::string(root->GetName()) != "VTKFile" || !root->GetAttribute("type") ||
      std::string(root->GetAttribute("type")) != "PUnstructuredGrid")
    throw Error(pvtu.string() + ": not a PUnstructuredGrid .pvtu file");
  vtkXMLDataElement* grid = root->FindNestedElementWithName("PUnstructuredGrid");
  if (!grid) throw Error(pvtu.string() + ": no PUnstructuredGrid element");
  std::vector<fs::path> pieces;
  const fs::path folder = pvtu.parent_path();
  for (int k = 0; k < grid->GetNumberOfNestedElements(); ++k) {
    vtkXMLDataElement* e = grid->GetNestedElement(k);
    if (std::string(e->GetName()) != "Piece") continue;
    const char* source = e->GetAttribute("Source");
    if (!source) throw Error(pvtu.string() + ": piece " + std::to_string(pieces.size()) + " has no Source");
    const fs::path rel(source);
    bool leaves = rel.is_absolute() || rel.has_root_name() || rel.empty();
    for (const auto& part : rel.lexically_normal())
      if (part == "..") leaves = true;
    if (leaves)
      throw Error(pvtu.string() + ": piece path '" + source + "' leaves the folder of the .pvtu");
    pieces.push_back(folder / rel);
  }
  if (pieces.empty()) throw Error(pvtu.string() + ": lists no pieces");
  return pieces;
}

Mesh read_pvtu(const fs::path& pvtu, const Comm& comm, PieceCount count, Validation validation, Halos* halos) {
  const auto pieces = comm.agree([&] {
    auto listed = pvtu_pieces(pvtu);
    if (count == PieceCount::OnePerRank && listed.size() != static_cast<std::size_t>(comm.size()))
      throw Error(pvtu.string() + ": has " + std::to_string(listed.size()) + " pieces but the tool runs on " +
                  std::to_string(comm.size()) + " ranks; run it on " + std::to_string(listed.size()) +
                  " ranks, or redistribute with remesh-split");
    return listed;
  });
  std::string error;

  Mesh mesh;
  bool has_data = false;
  std::string reading = pvtu.string();
  try {
    if (count == PieceCount::OnePerRank) {
      reading = pieces[comm.rank()].string();
      mesh = checked(to_mesh(read_vtu(pieces[comm.rank()]), reading, true, validation), reading);
      has_data = true;
    } else {
      for (std::size_t p = comm.rank(); p < pieces.size(); p += comm.size()) {
        reading = pieces[p].string();
        append_owned(mesh, checked(to_mesh(read_vtu(pieces[p]), reading, true), reading), reading);
        has_data = true;
      }
    }
  } catch (const Error& e) {
    error = e.what();
  } catch (const std::exception& e) {  // out of memory on a piece claiming 10^12 points, say
    error = reading + ": cannot read: " + e.what();
  }
  comm.raise_if_any(error);
  agree_on_layout(mesh, has_data, pvtu.string(), comm);
  if (validation == Validation::Unnumbered) return mesh;
  try {
    Topology topology(mesh, comm);
    validate_distributed(mesh, comm, &topology);
    if (halos) *halos = topology.take_halos();
  } catch (const CollectiveError& e) {
    throw CollectiveError(pvtu.string() + ": " + e.what());
  }
  return mesh;
}

Mesh read_serial(const fs::path& file, const Comm& comm) {
  Mesh mesh;
  std::string error;
  if (comm.rank() == 0) {
    try {
      const auto ext = file.extension().string();
      if (ext == ".msh") {
        require_readable(file);
        mesh = checked(read_msh(file), file.string());
      } else if (ext == ".vtu") {
        mesh = read_vtu_here(file);
      } else {
        throw Error(file.string() + ": unknown mesh format (expected .pvtu, .vtu or .msh)");
      }
      if (mesh.num_tets() == 0) throw Error(file.string() + ": contains no tetrahedra");
      try {
        triangle_tets(mesh);  // every triangle a face of a tet, before the mesh is spread
      } catch (const Error& e) {
        throw Error(file.string() + ": " + e.what());
      }
    } catch (const Error& e) {
      error = e.what();
    } catch (const std::exception& e) {
      error = file.string() + ": cannot read: " + e.what();
    }
  }
  comm.raise_if_any(error);
  agree_on_layout(mesh, comm.rank() == 0, file.string(), comm);
  return mesh;
}

Mesh read_vtu_here(const fs::path& file) {
  Mesh mesh = checked(to_mesh(read_vtu(file), file.string(), false), file.string());
  mesh.remove_ghosts();
  return mesh;
}

Mesh read_any(const fs::path& file, const Comm& comm) {
  if (file.extension() == ".pvtu") return read_pvtu(file, comm, PieceCount::Any);
  return read_serial(file, comm);
}

namespace {

const char* xml_type_name(int vtk_type) {
  switch (vtk_type) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR: return "Int8";
    case VTK_UNSIGNED_CHAR: return "UInt8";
    case VTK_SHORT: return "Int16";
    case VTK_UNSIGNED_SHORT: return "UInt16";
    case VTK_INT: return "Int32";
    case VTK_UNSIGNED_INT: return "UInt32";
    case VTK_LONG:
    case VTK_LONG_LONG:
    case VTK_ID_TYPE: return "Int64";
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG: return "UInt64";
    case VTK_FLOAT: return "Float32";
    case VTK_DOUBLE: return "Float64";
    default: throw Error("no XML name for VTK type " + std::to_string(vtk_type));
  }
}

vtkSmartPointer<vtkDataArray> make_array(const std::string& name, int type, int components,
                                         std::size_t tuples) {
  vtkSmartPointer<vtkDataArray> a;
  a.TakeReference(vtkDataArray::CreateDataArray(type));
  a->SetName(name.c_str());
  a->SetNumberOfComponents(components);
  a->SetNumberOfTuples(static_cast<vtkIdType>(tuples));
  return a;
}

template <class T>
vtkSmartPointer<vtkDataArray> typed_array(const std::string& name, int type, const std::vector<T>& a,
                                          const std::vector<T>& b = {}) {
  auto out = make_array(name, type, 1, a.size() + b.size());
  auto* p = static_cast<T*>(out->GetVoidPointer(0));
  std::copy(a.begin(), a.end(), p);
  std::copy(b.begin(), b.end(), p + a.size());
  return out;
}

vtkSmartPointer<vtkStringArray> string_array(const char* name, const std::vector<std::string>& lines) {
  auto a = vtkSmartPointer<vtkStringArray>::New();
  a->SetName(name);
  for (const auto& line : lines) a->InsertNextValue(line);
  return a;
}

vtkSmartPointer<vtkUnstructuredGrid> to_grid(const Mesh& mesh) {
  auto grid = vtkSmartPointer<vtkUnstructuredGrid>::New();
  auto xyz = vtkSmartPointer<vtkDoubleArray>::New();
  xyz->SetNumberOfComponents(3);
  xyz->SetNumberOfTuples(static_cast<vtkIdType>(mesh.num_nodes()));
  std::copy(mesh.coords.begin(), mesh.coords.end(), xyz->GetPointer(0));
  auto points = vtkSmartPointer<vtkPoints>::New();
  points->SetData(xyz);
  grid->SetPoints(points);

  const std::size_t tets = mesh.num_tets(), tris = mesh.num_tris();
  auto offsets = vtkSmartPointer<vtkIdTypeArray>::New();
  auto connectivity = vtkSmartPointer<vtkIdTypeArray>::New();
  offsets->SetNumberOfValues(static_cast<vtkIdType>(tets + tris + 1));
  connectivity->SetNumberOfValues(static_cast<vtkIdType>(4 * tets + 3 * tris));
  vtkIdType* off = offsets->GetPointer(0);
  vtkIdType* con = connectivity->GetPointer(0);
  off[0] = 0;
  for (std::size_t t = 0; t < tets; ++t) off[t + 1] = off[t] + 4;
  for (std::size_t t = 0; t < tris; ++t) off[tets + t + 1] = off[tets + t] + 3;
  std::copy(mesh.tet_nodes.begin(), mesh.tet_nodes.end(), con);
  std::copy(mesh.tri_nodes.begin(), mesh.tri_nodes.end(), con + 4 * tets);
  auto cells = vtkSmartPointer<vtkCellArray>::New();
  cells->SetData(offsets, connectivity);
  auto types = vtkSmartPointer<vtkUnsignedCharArray>::New();
  types->SetNumberOfValues(static_cast<vtkIdType>(tets + tris));
  std::fill_n(types->GetPointer(0), tets, static_cast<unsigned char>(VTK_TETRA));
  std::fill_n(types->GetPointer(0) + tets, tris, static_cast<unsigned char>(VTK_TRIANGLE));
  grid->SetCells(types, cells);

  auto* pd = grid->GetPointData();
  auto pids = typed_array(kPointIds, VTK_ID_TYPE, mesh.node_gid);
  pd->SetGlobalIds(pids);
  for (const auto& f : mesh.node_fields.fields) {
    auto a = make_array(f.name, f.vtk_type, f.components, f.size());
    if (!f.bytes.empty()) std::memcpy(a->GetVoidPointer(0), f.bytes.data(), f.bytes.size());
    pd->AddArray(a);
  }
  auto* cd = grid->GetCellData();
  cd->SetGlobalIds(typed_array(kCellIds, VTK_ID_TYPE, mesh.tet_gid, mesh.tri_gid));
  auto ghost = typed_array(vtkDataSetAttributes::GhostArrayName(), VTK_UNSIGNED_CHAR, mesh.tet_ghost, mesh.tri_ghost);
  cd->AddArray(ghost);
  std::vector<std::int32_t> tet_patch(tets, 0);
  cd->AddArray(typed_array(kPatch, VTK_INT, tet_patch, mesh.tri_patch));
  for (std::size_t k = 0; k < mesh.tet_fields.fields.size(); ++k) {
    const auto& a = mesh.tet_fields.fields[k];
    const auto& b = mesh.tri_fields.fields[k];
    auto out = make_array(a.name, a.vtk_type, a.components, a.size() + b.size());
    auto* p = static_cast<std::byte*>(out->GetVoidPointer(0));
    if (!a.bytes.empty()) std::memcpy(p, a.bytes.data(), a.bytes.size());
    if (!b.bytes.empty()) std::memcpy(p + a.bytes.size(), b.bytes.data(), b.bytes.size());
    cd->AddArray(out);
  }
  auto fd = vtkSmartPointer<vtkFieldData>::New();
  fd->AddArray(string_array(kHistory, mesh.history));
  if (!mesh.patch_names.empty()) fd->AddArray(string_array(kPatchNames, mesh.patch_names));
  grid->SetFieldData(fd);
  return grid;
}

std::string piece_name(const fs::path& pvtu, int piece) {
  return pvtu.stem().string() + "_" + std::to_string(piece) + ".vtu";
}

std::string pvtu_text(const Mesh& mesh, const fs::path& pvtu, int pieces) {
  std::ostringstream s;
  s << "<?xml version=\"1.0\"?>\n"
    << "<VTKFile type=\"PUnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" "
       "header_type=\"UInt64\">\n"
    << "  <PUnstructuredGrid GhostLevel=\"1\">\n"
    << "    <PPointData GlobalIds=\"" << kPointIds << "\">\n"
    << "      <PDataArray type=\"Int64\" Name=\"" << kPointIds << "\" IdType=\"1\"/>\n";
  auto declare = [&](const Field& f) {
    s << "      <PDataArray type=\"" << xml_type_name(f.vtk_type) << "\" Name=\"" << f.name << "\"";
    if (f.components != 1) s << " NumberOfComponents=\"" << f.components << "\"";
    s << "/>\n";
  };
  for (const auto& f : mesh.node_fields.fields) declare(f);
  s << "    </PPointData>\n"
    << "    <PCellData GlobalIds=\"" << kCellIds << "\">\n"
    << "      <PDataArray type=\"Int64\" Name=\"" << kCellIds << "\" IdType=\"1\"/>\n"
    << "      <PDataArray type=\"UInt8\" Name=\"" << vtkDataSetAttributes::GhostArrayName() << "\"/>\n"
    << "      <PDataArray type=\"Int32\" Name=\"" << kPatch << "\"/>\n";
  for (const auto& f : mesh.tet_fields.fields) declare(f);
  s << "    </PCellData>\n"
    << "    <PPoints>\n"
    << "      <PDataArray type=\"Float64\" Name=\"Points\" NumberOfComponents=\"3\"/>\n"
    << "    </PPoints>\n";
  for (int p = 0; p < pieces; ++p) s << "    <Piece Source=\"" << piece_name(pvtu, p) << "\"/>\n";
  s << "  </PUnstructuredGrid>\n</VTKFile>\n";
  return s.str();
}

void rename_or_throw(const fs::path& from, const fs::path& to) {
  std::error_code ec;
  fs::rename(from, to, ec);
  if (ec) throw Error(to.string() + ": cannot move into place: " + ec.message());
}

}  // namespace

void write_pvtu(const Mesh& mesh, const fs::path& pvtu, const Comm& comm, const WriteOptions& options) {
  comm.raise_if_any(pvtu.extension() == ".pvtu" ? "" : pvtu.string() + ": output name must end in .pvtu");
  const fs::path folder = pvtu.parent_path().empty() ? fs::path(".") : pvtu.parent_path();
  // One tag per run, so two runs writing into one folder never share a temporary name.
  const std::string tag = comm.broadcast(std::to_string(::getpid()), 0);
  const fs::path piece = folder / piece_name(pvtu, comm.rank());
  const fs::path piece_tmp = folder / ("." + piece_name(pvtu, comm.rank()) + "." + tag + ".tmp");
  comm.agree([&] {
    auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
    auto observer = vtkSmartPointer<ErrorObserver>::New();
    writer->AddObserver(vtkCommand::ErrorEvent, observer);
    writer->SetInputData(to_grid(mesh));
    writer->SetFileName(piece_tmp.c_str());
    writer->SetHeaderTypeToUInt64();
    writer->SetIdTypeToInt64();
    writer->SetDataModeToAppended();
    writer->EncodeAppendedDataOff();
    if (options.compress)
      writer->SetCompressorTypeToZLib();
    else
      writer->SetCompressorTypeToNone();
    if (writer->Write() != 1 || !observer->message.empty())
      throw Error(piece.string() + ": cannot write: " + one_line(observer->message));
  });  // every temporary piece is complete before anything is renamed
  comm.agree(
      [&] {
        if (comm.rank() == 0 && fs::exists(pvtu)) fs::remove(pvtu);
      },
      pvtu.string() + ": cannot replace: ");
  comm.agree([&] { rename_or_throw(piece_tmp, piece); });
  comm.agree([&] {
    if (comm.rank() != 0) return;
    const fs::path tmp = folder / ("." + pvtu.filename().string() + "." + tag + ".tmp");
    {
      std::ofstream out(tmp, std::ios::binary);
      out << pvtu_text(mesh, pvtu, comm.size());
      out.flush();
      if (!out) throw Error(pvtu.string() + ": cannot write");
    }
    rename_or_throw(tmp, pvtu);
  });
}

void check_outputs(const std::vector<fs::path>& inputs, const fs::path& mesh_output, const fs::path& stats,
                   const Comm& comm) {
  std::string error;
  if (comm.rank() == 0) {
    // What is read: every input, and the pieces of an input .pvtu.
    std::vector<fs::path> read;
    for (const auto& in : inputs) {
      read.push_back(in);
      if (in.extension() == ".pvtu" && fs::is_regular_file(in)) {
        try {
          for (const auto& piece : pvtu_pieces(in)) read.push_back(piece);
        } catch (const Error&) {
          // An unreadable input is reported by the reader, with more detail.
        }
      }
    }
    // What is written: the .pvtu, a piece per rank, the stats file.
    std::vector<std::pair<fs::path, std::string>> written;  // path, what names it
    if (!mesh_output.empty()) {
      if (mesh_output.extension() != ".pvtu") error = mesh_output.string() + ": output name must end in .pvtu";
      written.emplace_back(mesh_output, mesh_output.string() + ": output");
      const fs::path folder = mesh_output.parent_path().empty() ? fs::path(".") : mesh_output.parent_path();
      for (int p = 0; p < comm.size(); ++p)
        written.emplace_back(folder / piece_name(mesh_output, p),
                             mesh_output.string() + ": its piece " + piece_name(mesh_output, p));
    }
    if (!stats.empty()) written.emplace_back(stats, stats.string() + ": the --stats file");
    auto same = [](const fs::path& a, const fs::path& b) {
      std::error_code ec;
      if (fs::exists(a, ec) && fs::exists(b, ec)) return fs::equivalent(a, b, ec);
      return fs::weakly_canonical(a, ec) == fs::weakly_canonical(b, ec);
    };
    for (std::size_t k = 0; k < written.size() && error.empty(); ++k) {
      const auto& [path, what] = written[k];
      for (const auto& in : read)
        if (same(path, in)) {
          error = what + " would overwrite the input " + in.string();
          break;
        }
      for (std::size_t j = 0; j < k && error.empty(); ++j)
        if (same(path, written[j].first)) error = what + " is also " + written[j].second;
      if (!error.empty()) break;
      const fs::path folder = path.parent_path().empty() ? fs::path(".") : path.parent_path();
      std::error_code ec;
      if (fs::is_directory(path, ec))
        error = what + " is a directory";
      else if (!fs::is_directory(folder, ec))
        error = what + ": the folder " + folder.string() + " does not exist";
      else if (::access(folder.c_str(), W_OK) != 0)
        error = what + ": the folder " + folder.string() + " is not writable";
    }
  }
  comm.raise_if_any(error);
}

}  // namespace remesh
