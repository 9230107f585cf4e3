#include <catch2/catch.hpp>

#include <cgnslib.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <map>

#include "cgns.hpp"
#include "check.hpp"
#include "error.hpp"
#include "quality.hpp"
#include "vector3.hpp"
#include "import.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "support.hpp"
#include "vtu_read.hpp"

using namespace remesh;
namespace fs = std::filesystem;

namespace {

fs::path temporary(const std::string& label, const Comm& comm) {
  const std::string pid = comm.broadcast(std::to_string(::getpid()), 0);
  return fs::temp_directory_path() / ("remesh-cgns-" + label + "-" + std::to_string(comm.size()) + "-" + pid + ".cgns");
}

// What renumbering keeps: tets, their volume, and per patch name the triangles and their area.
struct Shape {
  std::int64_t tets = 0;
  double volume = 0;
  std::map<std::string, std::pair<std::int64_t, double>> patches;
};

Shape shape_of(const Mesh& mesh, const Comm& comm) {
  std::map<std::int32_t, std::string> names;
  for (const auto& entry : mesh.patch_names) names[std::stoi(entry)] = entry.substr(entry.find('=') + 1);
  Shape s;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned) {
      const auto v = mesh.tet(t);
      s.volume += signed_volume(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3]));
      ++s.tets;
    }
  std::map<std::int32_t, std::pair<std::int64_t, double>> local;
  for (std::size_t k = 0; k < mesh.num_tris(); ++k)
    if (mesh.tri_ghost[k] == kOwned) {
      const auto v = mesh.tri(k);
      auto& p = local[mesh.tri_patch[k]];
      ++p.first;
      p.second += 0.5 * vec::norm(vec::cross(vec::sub(mesh.point(v[1]), mesh.point(v[0])), vec::sub(mesh.point(v[2]), mesh.point(v[0]))));
    }
  s.tets = comm.sum(s.tets);
  s.volume = comm.sum(s.volume);
  for (const auto& [id, name] : names) {
    auto it = local.find(id);
    s.patches[name] = {comm.sum(it == local.end() ? std::int64_t{0} : it->second.first),
                       comm.sum(it == local.end() ? 0.0 : it->second.second)};
  }
  return s;
}

void require_same(const Shape& a, const Shape& b) {
  CHECK(a.tets == b.tets);
  CHECK(a.volume == Approx(b.volume).epsilon(1e-12));
  REQUIRE(a.patches.size() == b.patches.size());
  for (const auto& [name, p] : a.patches) {
    INFO(name);
    REQUIRE(b.patches.count(name) == 1);
    CHECK(b.patches.at(name).first == p.first);
    CHECK(b.patches.at(name).second == Approx(p.second).epsilon(1e-12));
  }
}

void ok(int status) {
  if (status != CG_OK) FAIL(cg_get_error());
}

}  // namespace

TEST_CASE("a mesh written as CGNS reads back with its patches and their names", "[Parallel][cgns]") {
  Comm comm;
  Mesh mesh = test::split_cube(4, comm);
  mesh.patch_names = {"1=inlet", "2=outlet", "3=wall/lower", "4=wall upper", "6=a name far longer than CGNS's 32 characters"};
  const fs::path file = temporary("round-trip", comm);
  write_cgns(mesh, file, comm);
  Mesh back = import_file(file, comm);
  if (comm.rank() == 0) fs::remove(file);
  migrate(back, partition_tets(back, comm), comm);
  CHECK(check_mesh(back, comm).valid());
  // The names as CGNS keeps them: '/' cannot be in a node name, 32 characters at most, and
  // patch 5 had no name.
  mesh.patch_names = {"1=inlet", "2=outlet", "3=wall_lower", "4=wall upper", "5=patch_5",
                      "6=a name far longer than CGNS's _6"};
  const Shape written = shape_of(mesh, comm), read = shape_of(back, comm);
  require_same(written, read);
  CHECK(read.patches.size() == 6);
}

TEST_CASE("zones meeting at matched vertices, BCs by element and by vertex, families", "[cgns]") {
  const Comm self(MPI_COMM_SELF);
  const Mesh cube = test::cube_mesh(2, self);
  const fs::path file = temporary("zones", self);
  // Zone 1 the tets with centroid x < 0.5, zone 2 the rest; each zone numbers its own vertices.
  int fn = 0, base = 0;
  ok(cg_open(file.c_str(), CG_MODE_WRITE, &fn));
  ok(cg_base_write(fn, "Base", 3, 3, &base));
  std::vector<std::vector<cgsize_t>> vertex_of(2, std::vector<cgsize_t>(cube.num_nodes(), 0));
  std::vector<int> zone_of_tet(cube.num_tets());
  for (std::size_t t = 0; t < cube.num_tets(); ++t) {
    double x = 0;
    for (auto n : cube.tet(t)) x += cube.point(n)[0] / 4;
    zone_of_tet[t] = x < 0.5 ? 0 : 1;
  }
  const auto bounded = triangle_tets(cube);
  for (int z = 0; z < 2; ++z) {
    std::vector<double> xyz[3];
    std::vector<cgsize_t> tets, tris;
    std::vector<std::size_t> tri_index;
    for (std::size_t t = 0; t < cube.num_tets(); ++t) {
      if (zone_of_tet[t] != z) continue;
      for (auto n : cube.tet(t)) {
        if (vertex_of[z][n] == 0) {
          for (int k = 0; k < 3; ++k) xyz[k].push_back(cube.point(n)[k]);
          vertex_of[z][n] = static_cast<cgsize_t>(xyz[0].size());
        }
        tets.push_back(vertex_of[z][n]);
      }
    }
    for (std::size_t s = 0; s < cube.num_tris(); ++s)
      if (zone_of_tet[bounded[s]] == z) {
        for (auto n : cube.tri(s)) tris.push_back(vertex_of[z][n]);
        tri_index.push_back(s);
      }
    int zone = 0, coord = 0, section = 0, bc = 0;
    const cgsize_t nv = static_cast<cgsize_t>(xyz[0].size()), nt = static_cast<cgsize_t>(tets.size() / 4),
                   ns = static_cast<cgsize_t>(tris.size() / 3);
    cgsize_t size[3] = {nv, nt, 0};
    ok(cg_zone_write(fn, base, z == 0 ? "left" : "right", size, Unstructured, &zone));
    ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateX", xyz[0].data(), &coord));
    ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateY", xyz[1].data(), &coord));
    ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateZ", xyz[2].data(), &coord));
    ok(cg_section_write(fn, base, zone, "cells", TETRA_4, 1, nt, 0, tets.data(), &section));
    ok(cg_section_write(fn, base, zone, "skin", TRI_3, nt + 1, nt + ns, 0, tris.data(), &section));
    // Patch 1 (x = 0) by element list with a family; patch 2 (x = 1) by vertex list with a
    // family; the rest stay the section's.
    for (std::int32_t patch : {1, 2}) {
      std::vector<cgsize_t> points;
      for (std::size_t k = 0; k < tri_index.size(); ++k)
        if (cube.tri_patch[tri_index[k]] == patch) {
          if (z == 0) {
            points.push_back(nt + 1 + static_cast<cgsize_t>(k));
          } else {
            for (auto n : cube.tri(tri_index[k])) points.push_back(vertex_of[z][n]);
          }
        }
      if (points.empty()) continue;
      std::sort(points.begin(), points.end());
      points.erase(std::unique(points.begin(), points.end()), points.end());
      const std::string name = patch == 1 ? "xlow" : "xhigh";
      ok(cg_boco_write(fn, base, zone, (name + "-bc").c_str(), FamilySpecified, PointList,
                       static_cast<cgsize_t>(points.size()), points.data(), &bc));
      ok(cg_boco_gridlocation_write(fn, base, zone, bc, z == 0 ? FaceCenter : Vertex));
      ok(cg_goto(fn, base, "Zone_t", zone, "ZoneBC_t", 1, "BC_t", bc, "end"));
      ok(cg_famname_write(name.c_str()));
    }
  }
  // Only the right zone names the interface (left is the donor): one direction is enough.
  std::vector<cgsize_t> mine, theirs;
  for (std::size_t n = 0; n < cube.num_nodes(); ++n)
    if (vertex_of[0][n] != 0 && vertex_of[1][n] != 0) {
      mine.push_back(vertex_of[1][n]);
      theirs.push_back(vertex_of[0][n]);
    }
  int conn = 0;
  ok(cg_conn_write(fn, base, 2, "interface", Vertex, Abutting1to1, PointList, static_cast<cgsize_t>(mine.size()),
                   mine.data(), "left", Unstructured, PointListDonor, Integer, static_cast<cgsize_t>(theirs.size()),
                   theirs.data(), &conn));
  ok(cg_close(fn));

  Mesh mesh = import_file(file, self);
  fs::remove(file);
  CHECK(mesh.num_tets() == cube.num_tets());
  CHECK(mesh.num_nodes() == cube.num_nodes());  // the interface's vertices are one node each
  migrate(mesh, partition_tets(mesh, self), self);
  CHECK(check_mesh(mesh, self).valid());
  // Ids in the order the names are first met: the left zone's triangles come first.
  CHECK(mesh.patch_names == std::vector<std::string>{"1=skin", "2=xlow", "3=xhigh"});
  std::map<std::string, std::int64_t> count;
  for (auto p : mesh.tri_patch) ++count[mesh.patch_names[static_cast<std::size_t>(p - 1)].substr(2)];
  CHECK(count["xlow"] == 8);
  CHECK(count["xhigh"] == 8);
  CHECK(count["skin"] == 32);
}

TEST_CASE("prisms, a BC off the zone, no tets, a damaged file: one line naming the file", "[Parallel][cgns]") {
  Comm comm;
  auto one_tet = [&](const std::string& label, ElementType_t extra, cgsize_t bc_vertex) {
    const fs::path file = temporary(label, comm);
    if (comm.rank() == 0) {
      int fn = 0, base = 0, zone = 0, coord = 0, section = 0, bc = 0;
      ok(cg_open(file.c_str(), CG_MODE_WRITE, &fn));
      ok(cg_base_write(fn, "Base", 3, 3, &base));
      const double x[] = {0, 1, 0, 0, 1, 0}, y[] = {0, 0, 1, 0, 0, 1}, z[] = {0, 0, 0, 1, 1, 1};
      cgsize_t size[3] = {6, extra == TETRA_4 ? 1 : 2, 0};
      ok(cg_zone_write(fn, base, "block", size, Unstructured, &zone));
      ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateX", x, &coord));
      ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateY", y, &coord));
      ok(cg_coord_write(fn, base, zone, RealDouble, "CoordinateZ", z, &coord));
      const cgsize_t tet[] = {1, 2, 3, 4}, prism[] = {1, 2, 3, 4, 5, 6}, tri[] = {1, 3, 2};
      if (extra != NODE) ok(cg_section_write(fn, base, zone, "cells", TETRA_4, 1, 1, 0, tet, &section));
      if (extra == PENTA_6) ok(cg_section_write(fn, base, zone, "prisms", PENTA_6, 2, 2, 0, prism, &section));
      ok(cg_section_write(fn, base, zone, "skin", TRI_3, 3, 3, 0, tri, &section));
      const cgsize_t points[] = {1, 2, bc_vertex};
      ok(cg_boco_write(fn, base, zone, "floor", BCWall, PointList, 3, points, &bc));
      ok(cg_close(fn));
    }
    comm.barrier();
    return file;
  };
  const std::vector<std::tuple<std::string, ElementType_t, cgsize_t, std::string>> cases = {
      {"prisms", PENTA_6, 3, "zone 'block' holds 1 TRI_3, 1 TETRA_4, 1 PENTA_6: only TETRA_4 cells and TRI_3 boundary faces are read"},
      {"bc", TETRA_4, 9, "BC 'floor' names vertex 9 of zone 'block', which has 6"},
      {"empty", NODE, 3, "contains no tetrahedra"},
  };
  for (const auto& [label, extra, vertex, message] : cases) {
    INFO(label);
    const fs::path file = one_tet(label, extra, vertex);
    CHECK_THROWS_AS(import_file(file, comm), CollectiveError);
    CHECK_THROWS_WITH(import_file(file, comm), Catch::Contains(file.string()) && Catch::Contains(message));
    comm.barrier();
    if (comm.rank() == 0) {
      // The same file cut short.
      const auto bytes = fs::file_size(file);
      fs::resize_file(file, bytes / 2);
    }
    comm.barrier();
    CHECK_THROWS_WITH(import_file(file, comm), Catch::Contains(file.string()));
    comm.barrier();
    if (comm.rank() == 0) fs::remove(file);
  }
}
