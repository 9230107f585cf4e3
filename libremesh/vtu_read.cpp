#include "vtu_read.hpp"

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
#include "import.hpp"
#include "migrate.hpp"
#include "msh.hpp"
#include "vtu_stream.hpp"

#include "vtu_common.hpp"
#include "vtu_layout.hpp"

namespace fs = std::filesystem;

namespace remesh {

namespace {

// The reader, with its own verdict on the data it read: a truncated appended block sets
// ReadError or DataError even where no error event gets through.
class CheckedReader : public vtkXMLUnstructuredGridReader {
 public:
  static CheckedReader* New() { return new CheckedReader; }  // VTK's factory idiom
  bool failed() const { return ReadError != 0 || DataError != 0; }
};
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

// The points, their ids (by position without them, unless required) and point arrays.
void read_points(vtkUnstructuredGrid* grid, const std::string& file, bool ids_required, GlobalId lowest_id,
                 Mesh& mesh) {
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
}

// The grid's rows of each kind of cell.
struct CellRows {
  std::vector<vtkIdType> tets, tris;
};

// The tets' and triangles' nodes; any other cell, a wrong point count or a point out of range
// is refused.
CellRows read_cells(vtkUnstructuredGrid* grid, const std::string& file, Mesh& mesh) {
  const vtkIdType num_points = grid->GetNumberOfPoints();
  CellRows rows;
  for (vtkIdType c = 0; c < grid->GetNumberOfCells(); ++c) {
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
    (type == VTK_TETRA ? rows.tets : rows.tris).push_back(c);
  }
  return rows;
}

// The cells' ids (by position without them, unless required), ghost flags and patches.
void read_cell_ids(vtkCellData* cd, const std::string& file, bool ids_required, GlobalId lowest_id,
                   const CellRows& rows, vtkIdType num_cells, Mesh& mesh) {
  auto split_ids = [&](const std::vector<GlobalId>& all) {
    for (auto c : rows.tets) mesh.tet_gid.push_back(all[c]);
    for (auto c : rows.tris) mesh.tri_gid.push_back(all[c]);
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
  mesh.tet_ghost.assign(rows.tets.size(), kOwned);
  mesh.tri_ghost.assign(rows.tris.size(), kOwned);
  if (auto* ghosts = cd->GetArray(vtkDataSetAttributes::GhostArrayName())) {
    auto* g = vtkUnsignedCharArray::SafeDownCast(ghosts);
    if (!g) throw Error(file + ": vtkGhostType must be UInt8");
    for (std::size_t k = 0; k < rows.tets.size(); ++k) mesh.tet_ghost[k] = g->GetValue(rows.tets[k]) ? kGhost : kOwned;
    for (std::size_t k = 0; k < rows.tris.size(); ++k) mesh.tri_ghost[k] = g->GetValue(rows.tris[k]) ? kGhost : kOwned;
  }
}

// The patch array's name: ours or another writer's (kPatchAliases), "" if there is none.
std::string patch_array(vtkCellData* cd) {
  for (const char* alias : kPatchAliases)
    if (cd->GetArray(alias)) return alias;
  return "";
}

// The triangles' patches (1 without a patch array) and the other cell arrays, split by kind.
void read_cell_arrays(vtkCellData* cd, const std::string& file, const CellRows& rows, Mesh& mesh) {
  const std::string patch_name = patch_array(cd);
  mesh.tri_patch.assign(rows.tris.size(), 1);
  if (!patch_name.empty()) {
    const auto patch = to_int64(cd->GetArray(patch_name.c_str()), file + ": " + patch_name);
    for (std::size_t k = 0; k < rows.tris.size(); ++k)
      mesh.tri_patch[k] = static_cast<std::int32_t>(patch[rows.tris[k]]);
  }
  for (int k = 0; k < cd->GetNumberOfArrays(); ++k) {
    vtkAbstractArray* abstract = cd->GetAbstractArray(k);
    const std::string name = abstract->GetName() ? abstract->GetName() : "";
    if (name == kCellIds || name == vtkDataSetAttributes::GhostArrayName() || name == patch_name) continue;
    auto* a = vtkDataArray::SafeDownCast(abstract);
    if (!a) throw Error(file + ": cell array '" + name + "' is not numeric");
    vtk_type_width(a->GetDataType());
    mesh.tet_fields.fields.push_back(to_field(a, rows.tets));
    mesh.tri_fields.fields.push_back(to_field(a, rows.tris));
  }
}

// Converts one piece. Without ids, nodes and cells are numbered by position from the offsets.
Mesh to_mesh(vtkUnstructuredGrid* grid, const std::string& file, bool ids_required,
             Validation validation = Validation::Full) {
  const GlobalId lowest_id = validation == Validation::Unnumbered ? -1 : 0;
  Mesh mesh;
  read_points(grid, file, ids_required, lowest_id, mesh);
  const auto rows = read_cells(grid, file, mesh);
  read_cell_ids(grid->GetCellData(), file, ids_required, lowest_id, rows, grid->GetNumberOfCells(), mesh);
  read_cell_arrays(grid->GetCellData(), file, rows, mesh);
  mesh.history = strings(grid->GetFieldData(), kHistory);
  mesh.patch_names = strings(grid->GetFieldData(), kPatchNames);
  mesh.reference_tets = parse_reference_tets(strings(grid->GetFieldData(), kReferenceTets), file);
  return mesh;
}
vtkSmartPointer<vtkUnstructuredGrid> read_grid(const fs::path& file) {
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
  s << mesh.reference_tets << "\n";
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
  s >> mesh.reference_tets;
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
  mesh.reference_tets = reference.reference_tets;
  comm.raise_if_any(error);
}

}  // namespace

void broadcast_layout(Mesh& mesh, const Comm& comm) { adopt_layout(mesh, comm.broadcast(layout_text(mesh), 0)); }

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
      mesh = checked(to_mesh(read_grid(pieces[comm.rank()]), reading, true, validation), reading);
      has_data = true;
    } else {
      for (std::size_t p = comm.rank(); p < pieces.size(); p += comm.size()) {
        reading = pieces[p].string();
        append_owned(mesh, checked(to_mesh(read_grid(pieces[p]), reading, true), reading), reading);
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
        throw Error(file.string() + ": unknown mesh format (expected .pvtu, .vtu, .msh or .cgns)");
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
  comm.wait_for_all();  // the others sleep while rank 0 reads, rather than spin in a reduction
  comm.raise_if_any(error);
  agree_on_layout(mesh, comm.rank() == 0, file.string(), comm);
  return mesh;
}

Mesh read_vtu_here(const fs::path& file) {
  Mesh mesh = checked(to_mesh(read_grid(file), file.string(), false), file.string());
  mesh.remove_ghosts();
  return mesh;
}

Mesh read_any(const fs::path& file, const Comm& comm) {
  const auto ext = file.extension();
  if (ext == ".pvtu") return read_pvtu(file, comm, PieceCount::Any);
  if (ext != ".msh" && ext != ".cgns" && ext != ".vtu") return read_serial(file, comm);
  std::string verdict, error;
  if (comm.rank() == 0) {
    try {
      require_readable(file);
      verdict = ext != ".vtu" || vtu_streamable(file) ? "stream" : "whole";
    } catch (const Error& e) {
      error = e.what();
    }
  }
  comm.raise_if_any(error);
  if (comm.broadcast(verdict, 0) == "whole") return read_serial(file, comm);
  return import_file(file, comm);
}

}  // namespace remesh
