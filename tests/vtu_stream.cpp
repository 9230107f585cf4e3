#include <catch2/catch.hpp>

#include <vtkCellData.h>
#include <vtkPointData.h>
#include <vtkSmartPointer.h>
#include <vtkType.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include "migrate.hpp"
#include "check.hpp"
#include "error.hpp"
#include "import.hpp"
#include "vtu_read.hpp"
#include "vtu_stream.hpp"
#include "vtu_write.hpp"

using namespace remesh;
namespace fs = std::filesystem;

namespace {

// A folder every rank agrees on, removed at the end.
struct Folder {
  explicit Folder(const Comm& ranks) : comm(ranks) {
    path = fs::temp_directory_path() /
           ("remesh-vtu-stream-" + std::to_string(comm.size()) + "-" + comm.broadcast(std::to_string(::getpid()), 0));
    if (comm.rank() == 0) fs::create_directories(path);
    comm.barrier();
  }
  ~Folder() {
    comm.barrier();
    if (comm.rank() == 0) fs::remove_all(path);
  }
  const Comm& comm;
  fs::path path;
};

// The demo with arrays of several types, history and ReferenceTets, as one piece read back
// by VTK's reader: the grid VTK's writer then writes in each encoding.
vtkSmartPointer<vtkUnstructuredGrid> demo_grid(const fs::path& folder) {
  const Comm self(MPI_COMM_SELF);
  Mesh mesh = read_serial(fs::path(REMESH_DATA_DIR) / "store.msh", self);
  std::vector<float> displacement(3 * mesh.num_nodes());
  for (std::size_t k = 0; k < displacement.size(); ++k) displacement[k] = static_cast<float>(mesh.coords[k] * 0.01);
  mesh.node_fields.assign("Displacement", VTK_FLOAT, 3, displacement);
  std::vector<std::int16_t> level(mesh.num_nodes());
  for (std::size_t n = 0; n < level.size(); ++n) level[n] = static_cast<std::int16_t>(n % 7 - 3);
  mesh.node_fields.assign("Level", VTK_SHORT, 1, level);
  std::vector<std::int32_t> tet_mark(mesh.num_tets()), tri_mark(mesh.num_tris());
  for (std::size_t t = 0; t < tet_mark.size(); ++t) tet_mark[t] = static_cast<std::int32_t>(t % 5);
  for (std::size_t t = 0; t < tri_mark.size(); ++t) tri_mark[t] = -static_cast<std::int32_t>(t % 3);
  mesh.tet_fields.assign("Mark", VTK_INT, 1, tet_mark);
  mesh.tri_fields.assign("Mark", VTK_INT, 1, tri_mark);
  mesh.history = {"remesh-split 1 | remesh-split -i a.msh -o b.pvtu | ranks 2", "remesh-mark 1 | x"};
  mesh.reference_tets = 53000;
  write_pvtu(mesh, folder / "demo.pvtu", self);
  auto reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  reader->SetFileName((folder / "demo_0.vtu").c_str());
  reader->Update();
  vtkSmartPointer<vtkUnstructuredGrid> grid = reader->GetOutput();
  return grid;
}

struct Encoding {
  std::string label;
  int mode;  // vtkXMLWriter::Ascii, Binary or Appended
  bool base64, zlib, wide;
};

void write_grid(vtkUnstructuredGrid* grid, const fs::path& file, const Encoding& e) {
  auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
  writer->SetInputData(grid);
  writer->SetFileName(file.c_str());
  writer->SetDataMode(e.mode);
  writer->SetEncodeAppendedData(e.base64);
  if (e.zlib)
    writer->SetCompressorTypeToZLib();
  else
    writer->SetCompressorTypeToNone();
  writer->SetBlockSize(1 << 14);  // several blocks per array
  if (e.wide)
    writer->SetHeaderTypeToUInt64();
  else
    writer->SetHeaderTypeToUInt32();
  REQUIRE(writer->Write() == 1);
}

const std::vector<Encoding> kEncodings = {
    {"ascii", vtkXMLWriter::Ascii, false, false, true},
    {"inline base64", vtkXMLWriter::Binary, false, false, false},
    {"inline base64 zlib (meshio's default)", vtkXMLWriter::Binary, false, true, false},
    {"appended raw", vtkXMLWriter::Appended, false, false, true},
    {"appended raw zlib UInt32", vtkXMLWriter::Appended, false, true, false},
    {"appended raw zlib UInt64", vtkXMLWriter::Appended, false, true, true},
    {"appended base64 (VTK's default)", vtkXMLWriter::Appended, true, true, false},
    {"appended base64 uncompressed", vtkXMLWriter::Appended, true, false, true},
};

// The grid with the arrays of docs/file-format.md taken off, as another generator writes it.
vtkSmartPointer<vtkUnstructuredGrid> foreign(vtkUnstructuredGrid* grid) {
  auto copy = vtkSmartPointer<vtkUnstructuredGrid>::New();
  copy->DeepCopy(grid);
  copy->GetPointData()->RemoveArray("GlobalPointIds");
  copy->GetCellData()->RemoveArray("GlobalCellIds");
  copy->GetCellData()->RemoveArray("Patch");
  return copy;
}

// `foreign` with copies of its first 100 cells appended as ghost cells.
vtkSmartPointer<vtkUnstructuredGrid> with_ghosts(vtkUnstructuredGrid* grid) {
  auto copy = foreign(grid);
  vtkCellData* cd = copy->GetCellData();
  const vtkIdType cells = copy->GetNumberOfCells();
  for (vtkIdType c = 0; c < 100; ++c) {
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    copy->GetCellPoints(c, n, pts);
    const std::vector<vtkIdType> corners(pts, pts + n);
    copy->InsertNextCell(copy->GetCellType(c), n, corners.data());
    for (int a = 0; a < cd->GetNumberOfArrays(); ++a) cd->GetArray(a)->InsertNextTuple(c, cd->GetArray(a));
  }
  auto ghosts = vtkSmartPointer<vtkUnsignedCharArray>::New();
  ghosts->SetName(vtkDataSetAttributes::GhostArrayName());
  ghosts->SetNumberOfValues(copy->GetNumberOfCells());
  for (vtkIdType c = 0; c < copy->GetNumberOfCells(); ++c)
    ghosts->SetValue(c, c < cells ? 0 : vtkDataSetAttributes::DUPLICATECELL);
  cd->AddArray(ghosts);
  return copy;
}

// The file streamed over the ranks, against the same file read whole by VTK's reader.
void check_same_as_vtk(const fs::path& file, const Comm& comm) {
  const Mesh whole = read_serial(file, comm);
  for (const std::size_t batch : {std::size_t{1} << 18, ImportOptions{}.batch_bytes}) {
    INFO("batch of " << batch << " bytes");
    const Mesh mesh = import_file(file, comm, {batch});
    CHECK(content_digest(mesh, comm) == content_digest(whole, comm));
    CHECK(comm.sum(static_cast<std::int64_t>(mesh.num_tets())) == comm.sum(static_cast<std::int64_t>(whole.num_tets())));
    CHECK(mesh.node_fields.describe() == whole.node_fields.describe());
    CHECK(mesh.tet_fields.describe() == whole.tet_fields.describe());
    CHECK(mesh.tri_fields.describe() == whole.tri_fields.describe());
    CHECK(mesh.patch_names == whole.patch_names);
    CHECK(mesh.history == whole.history);
    CHECK(mesh.reference_tets == whole.reference_tets);
    CHECK_NOTHROW(triangle_tets(mesh));
  }
}

}  // namespace

TEST_CASE("a serial .vtu in every encoding VTK writes streams in as VTK reads it", "[Parallel][vtu_stream]") {
  Comm comm;
  Folder folder(comm);
  vtkSmartPointer<vtkUnstructuredGrid> grid;
  if (comm.rank() == 0) grid = demo_grid(folder.path);
  for (const auto& e : kEncodings) {
    INFO(e.label);
    const fs::path file = folder.path / "serial.vtu";
    if (comm.rank() == 0) write_grid(grid, file, e);
    comm.barrier();
    CHECK(comm.agree([&] { return vtu_streamable(file); }));
    check_same_as_vtk(file, comm);
    comm.barrier();
  }
  SECTION("without ids or patches, as another generator writes it; ghost cells skipped") {
    for (const auto& e : {kEncodings[2], kEncodings[6]}) {
      INFO(e.label);
      const fs::path plain = folder.path / "plain.vtu", ghosts = folder.path / "ghosts.vtu";
      if (comm.rank() == 0) {
        write_grid(foreign(grid), plain, e);
        write_grid(with_ghosts(grid), ghosts, e);
      }
      comm.barrier();
      check_same_as_vtk(plain, comm);
      check_same_as_vtk(ghosts, comm);
      const Mesh mesh = import_file(plain, comm);
      CHECK(std::all_of(mesh.tri_patch.begin(), mesh.tri_patch.end(), [](auto patch) { return patch == 1; }));
      comm.barrier();
    }
  }
  SECTION("an LZ4 file is left to VTK's reader") {
    const fs::path file = folder.path / "lz4.vtu";
    if (comm.rank() == 0) {
      auto writer = vtkSmartPointer<vtkXMLUnstructuredGridWriter>::New();
      writer->SetInputData(grid);
      writer->SetFileName(file.c_str());
      writer->SetCompressorTypeToLZ4();
      REQUIRE(writer->Write() == 1);
    }
    comm.barrier();
    CHECK_FALSE(comm.agree([&] { return vtu_streamable(file); }));
    CHECK(content_digest(read_any(file, comm), comm) == content_digest(read_serial(file, comm), comm));
  }
}

TEST_CASE("a broken serial .vtu ends every rank with one line naming it", "[Parallel][vtu_stream]") {
  Comm comm;
  Folder folder(comm);
  const fs::path good = folder.path / "good.vtu";
  if (comm.rank() == 0) write_grid(demo_grid(folder.path), good, kEncodings[4]);
  comm.barrier();
  std::string text;
  if (comm.rank() == 0) {
    std::ifstream in(good, std::ios::binary);
    text.assign(std::istreambuf_iterator<char>(in), {});
  }
  text = comm.broadcast(text, 0);
  const auto appended = text.find("<AppendedData");
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string out = text;
    const auto at = out.find(from);
    REQUIRE(at != std::string::npos);
    return out.replace(at, from.size(), to);
  };
  std::string zlib_damaged = text;
  const std::size_t middle = appended + (text.size() - appended) / 2;
  for (std::size_t k = middle; k < middle + 40; ++k) zlib_damaged[k] = static_cast<char>(zlib_damaged[k] ^ 0x5a);
  const std::vector<std::tuple<std::string, std::string, std::string>> cases = {
      {"truncated", text.substr(0, appended + (text.size() - appended) / 2), "ends before its values do"},
      {"inflate", zlib_damaged, "does not inflate"},
      {"more points", replaced("NumberOfPoints=\"", "NumberOfPoints=\"9"), "ends before its values do"},
      {"no piece", replaced("<Piece", "<Peace"), "0 pieces"},
      {"no types", replaced("Name=\"types\"", "Name=\"kinds\""), "has no types array"},
      {"header", replaced("header_type=\"UInt32\"", "header_type=\"UInt16\""), "unknown header_type"},
      {"polydata", replaced("type=\"UnstructuredGrid\"", "type=\"PolyData\""), "not a VTK UnstructuredGrid"},
      {"string cells", replaced("type=\"Int32\" Name=\"Mark\"", "type=\"String\" Name=\"Mark\""),
       "cell array 'Mark' is not numeric"},
      {"ascii", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">"
                "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"ascii\">0 0 0 1 0 0 0 1 0 0 0 x"
                "</DataArray></Points><Cells><DataArray type=\"Int32\" Name=\"connectivity\">0 1 2 3</DataArray>"
                "<DataArray type=\"Int32\" Name=\"offsets\">4</DataArray><DataArray type=\"UInt8\" Name=\"types\">10"
                "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>",
       "has \"x\", not a number"},
      {"base64", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">"
                 "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\" format=\"binary\">AAAA*AAA"
                 "</DataArray></Points><Cells><DataArray type=\"Int32\" Name=\"connectivity\">0 1 2 3</DataArray>"
                 "<DataArray type=\"Int32\" Name=\"offsets\">4</DataArray><DataArray type=\"UInt8\" Name=\"types\">10"
                 "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>",
       "is not valid base64"},
      {"point out of range", "<VTKFile type=\"UnstructuredGrid\"><UnstructuredGrid><Piece NumberOfPoints=\"4\" NumberOfCells=\"1\">"
                 "<Points><DataArray type=\"Float64\" NumberOfComponents=\"3\">0 0 0 1 0 0 0 1 0 0 0 1"
                 "</DataArray></Points><Cells><DataArray type=\"Int32\" Name=\"connectivity\">0 1 2 4</DataArray>"
                 "<DataArray type=\"Int32\" Name=\"offsets\">4</DataArray><DataArray type=\"UInt8\" Name=\"types\">10"
                 "</DataArray></Cells></Piece></UnstructuredGrid></VTKFile>",
       "cell 0 refers to point 4, out of range [0, 4)"},
  };
  for (const auto& [label, content, message] : cases) {
    INFO(label);
    const fs::path file = folder.path / (label + ".vtu");
    if (comm.rank() == 0) std::ofstream(file, std::ios::binary) << content;
    comm.barrier();
    CHECK_THROWS_WITH(read_any(file, comm), Catch::Contains(file.string()) && Catch::Contains(message));
  }
}
