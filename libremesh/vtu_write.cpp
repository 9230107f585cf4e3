#include "vtu_write.hpp"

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
#include "json.hpp"
#include "migrate.hpp"
#include "msh.hpp"

#include "vtu_common.hpp"

namespace fs = std::filesystem;

namespace remesh {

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
  if (mesh.reference_tets > 0) fd->AddArray(string_array(kReferenceTets, {std::to_string(mesh.reference_tets)}));
  grid->SetFieldData(fd);
  return grid;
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

}  // namespace

void write_pvtu(const Mesh& mesh, const fs::path& pvtu, const Comm& comm, const WriteOptions& options) {
  comm.raise_if_any(pvtu.extension() == ".pvtu" ? "" : pvtu.string() + ": output name must end in .pvtu");
  const fs::path folder = pvtu.parent_path().empty() ? fs::path(".") : pvtu.parent_path();
  // One tag per run, so two runs writing into one folder never share a temporary name.
  const std::string tag = comm.broadcast(std::to_string(::getpid()), 0);
  const fs::path piece = folder / piece_name(pvtu, comm.rank());
  const fs::path piece_tmp = temporary_beside(piece, tag);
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
  comm.agree([&] { move_into_place(piece_tmp, piece); });
  comm.agree([&] {
    if (comm.rank() != 0) return;
    const fs::path tmp = temporary_beside(pvtu, tag);
    {
      std::ofstream out(tmp, std::ios::binary);
      out << pvtu_text(mesh, pvtu, comm.size());
      out.flush();
      if (!out) throw Error(pvtu.string() + ": cannot write");
    }
    move_into_place(tmp, pvtu);
  });
}

}  // namespace remesh
