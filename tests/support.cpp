#include "support.hpp"

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <unistd.h>

#include "error.hpp"
#include "migrate.hpp"
#include "msh.hpp"
#include "quality.hpp"
#include "partition.hpp"

namespace remesh::test {

namespace {
template <class T>
void append(Field& f, T value) {
  const auto* p = reinterpret_cast<const std::byte*>(&value);
  f.bytes.insert(f.bytes.end(), p, p + sizeof(T));
}
}  // namespace

Mesh cube_mesh(int n, const Comm& comm) {
  Mesh mesh;
  mesh.node_fields.fields.push_back({"Temperature", VTK_DOUBLE, 1, {}});
  mesh.tet_fields.fields.push_back({"Zone", VTK_INT, 1, {}});
  mesh.tri_fields = mesh.tet_fields.empty_like();
  if (comm.rank() != 0) return mesh;
  const int m = n + 1;
  auto id = [m](int i, int j, int k) { return static_cast<LocalId>(i + m * (j + m * k)); };
  for (int k = 0; k < m; ++k)
    for (int j = 0; j < m; ++j)
      for (int i = 0; i < m; ++i) {
        const double x = double(i) / n, y = double(j) / n, z = double(k) / n;
        mesh.coords.insert(mesh.coords.end(), {x, y, z});
        mesh.node_gid.push_back(id(i, j, k));
        append(mesh.node_fields.fields[0], x + 2 * y + 3 * z);
      }
  // Kuhn's six tets of a cube: paths from corner 0 to corner 7 through the cube's corners.
  static constexpr int paths[6][4] = {{0, 1, 3, 7}, {0, 1, 5, 7}, {0, 2, 3, 7},
                                      {0, 2, 6, 7}, {0, 4, 5, 7}, {0, 4, 6, 7}};
  for (int k = 0; k < n; ++k)
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        auto corner = [&](int c) { return id(i + (c & 1), j + ((c >> 1) & 1), k + ((c >> 2) & 1)); };
        for (const auto& p : paths) {
          LocalId v[4] = {corner(p[0]), corner(p[1]), corner(p[2]), corner(p[3])};
          auto pt = [&](LocalId a) { return mesh.point(a); };
          const auto a = pt(v[0]), b = pt(v[1]), c = pt(v[2]), d = pt(v[3]);
          const double det = (b[0] - a[0]) * ((c[1] - a[1]) * (d[2] - a[2]) - (c[2] - a[2]) * (d[1] - a[1])) -
                             (b[1] - a[1]) * ((c[0] - a[0]) * (d[2] - a[2]) - (c[2] - a[2]) * (d[0] - a[0])) +
                             (b[2] - a[2]) * ((c[0] - a[0]) * (d[1] - a[1]) - (c[1] - a[1]) * (d[0] - a[0]));
          if (det < 0) std::swap(v[2], v[3]);
          mesh.tet_nodes.insert(mesh.tet_nodes.end(), v, v + 4);
          mesh.tet_gid.push_back(static_cast<GlobalId>(mesh.tet_gid.size()));
          mesh.tet_ghost.push_back(kOwned);
          append(mesh.tet_fields.fields[0], static_cast<std::int32_t>(i < n / 2 ? 1 : 2));
        }
      }
  // Boundary triangles: for each side, the faces of boundary tets lying in that side.
  const auto tets = static_cast<GlobalId>(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const auto face = tet_face(mesh, t, f);
      for (int axis = 0; axis < 3; ++axis)
        for (int side = 0; side < 2; ++side) {
          bool on = true;
          for (auto v : face) on = on && mesh.coords[3 * v + axis] == double(side);
          if (!on) continue;
          mesh.tri_nodes.insert(mesh.tri_nodes.end(), face.begin(), face.end());
          mesh.tri_gid.push_back(tets + static_cast<GlobalId>(mesh.tri_gid.size()));
          mesh.tri_ghost.push_back(kOwned);
          mesh.tri_patch.push_back(1 + 2 * axis + side);
          append(mesh.tri_fields.fields[0], std::int32_t{0});
        }
    }
  return mesh;
}

Mesh loose_tets(const std::vector<std::array<std::array<double, 3>, 4>>& tets, const Comm& comm) {
  Mesh mesh;
  if (comm.rank() != 0) return mesh;
  for (const auto& t : tets) {
    const auto base = static_cast<LocalId>(mesh.num_nodes());
    for (const auto& p : t) {
      mesh.coords.insert(mesh.coords.end(), p.begin(), p.end());
      mesh.node_gid.push_back(static_cast<GlobalId>(mesh.node_gid.size()));
    }
    for (LocalId k = 0; k < 4; ++k) mesh.tet_nodes.push_back(base + k);
    mesh.tet_gid.push_back(static_cast<GlobalId>(mesh.tet_gid.size()));
    mesh.tet_ghost.push_back(kOwned);
  }
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    for (int f = 0; f < 4; ++f) {
      const auto face = tet_face(mesh, t, f);
      mesh.tri_nodes.insert(mesh.tri_nodes.end(), face.begin(), face.end());
      mesh.tri_gid.push_back(static_cast<GlobalId>(tets.size() + mesh.tri_gid.size()));
      mesh.tri_ghost.push_back(kOwned);
      mesh.tri_patch.push_back(1);
    }
  return mesh;
}

std::map<GlobalId, std::int64_t> by_global_id(const Mesh& mesh, const Comm& comm,
                                              const std::function<std::int64_t(std::size_t)>& value_of) {
  struct Entry {
    GlobalId tet;
    std::int64_t value;
  };
  std::vector<std::vector<Entry>> send(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (mesh.tet_ghost[t] == kOwned)
      for (int r = 0; r < comm.size(); ++r) send[r].push_back({mesh.tet_gid[t], value_of(t)});
  std::map<GlobalId, std::int64_t> out;
  for (const auto& e : comm.exchange(send).data) out[e.tet] = e.value;
  return out;
}

std::vector<GlobalId> flagged_ids(const Mesh& mesh, const std::vector<bool>& flag, const Comm& comm) {
  std::vector<std::vector<GlobalId>> send(comm.size());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (flag[t] && mesh.tet_ghost[t] == kOwned)
      for (int r = 0; r < comm.size(); ++r) send[r].push_back(mesh.tet_gid[t]);
  auto ids = comm.exchange(send).data;
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<LocalId> tets_around(const Mesh& mesh, const Point& centre, double r_in, double r_out) {
  std::vector<LocalId> tets;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    double c[3] = {0, 0, 0};
    for (auto n : mesh.tet(t))
      for (int k = 0; k < 3; ++k) c[k] += mesh.coords[3 * n + k] / 4;
    const double r = std::hypot(c[0] - centre[0], c[1] - centre[1], c[2] - centre[2]);
    if (r >= r_in && r < r_out) tets.push_back(static_cast<LocalId>(t));
  }
  return tets;
}

std::vector<LocalId> tets_around_centre(const Mesh& mesh, double r_in, double r_out) {
  return tets_around(mesh, {0.5, 0.5, 0.5}, r_in, r_out);
}

double tets_volume(const Mesh& mesh, const std::vector<LocalId>& tets) {
  double v = 0;
  for (auto t : tets) {
    const auto n = mesh.tet(static_cast<std::size_t>(t));
    v += signed_volume(mesh.point(n[0]), mesh.point(n[1]), mesh.point(n[2]), mesh.point(n[3]));
  }
  return v;
}

namespace {
CutHole cut(Mesh mesh, const Point& centre, double r_in, double r_out) {
  CutHole c{std::move(mesh), {}, {}};
  const auto hole = tets_around(c.mesh, centre, r_in, r_out);
  std::vector<bool> in_hole(c.mesh.num_tets(), false);
  for (auto t : hole) in_hole[t] = true;
  c.boundary = hole_boundary(c.mesh, hole, in_hole, face_neighbours(c.mesh));
  c.points = boundary_points(c.mesh, c.boundary);
  return c;
}
}  // namespace

CutHole cut_hole(int n, double r_in, double r_out, const Comm& comm) {
  return cut(cube_mesh(n, comm), {0.5, 0.5, 0.5}, r_in, r_out);
}

CutHole demo_hole(const Point& centre, double r_in, double r_out) {
  return cut(read_msh(std::filesystem::path(REMESH_DATA_DIR) / "store.msh"), centre, r_in, r_out);
}

CutHole schonhardt_prism() {
  CutHole c;
  for (int level = 0; level < 2; ++level)
    for (int i = 0; i < 3; ++i) {
      const double angle = (120.0 * i + 30.0 * level) * M_PI / 180.0;
      c.points.push_back({std::cos(angle), std::sin(angle), static_cast<double>(level)});
    }
  // Bottom a_i = i, top b_i = 3 + i; outward normals. Each side (a_i, a_i+1, b_i+1, b_i) is cut
  // along a_i-b_i+1, the diagonal nearer the axis: the reflex one.
  c.boundary.triangles = {0, 2, 1, 3, 4, 5};
  for (int i = 0; i < 3; ++i) {
    const int j = (i + 1) % 3;
    c.boundary.triangles.insert(c.boundary.triangles.end(), {i, j, 3 + j, i, 3 + j, 3 + i});
  }
  for (LocalId n = 0; n < 6; ++n) c.boundary.nodes.push_back(n);
  c.boundary.shell.assign(c.boundary.num_triangles(), 0);
  c.boundary.across.assign(c.boundary.num_triangles(), -1);
  double volume = 0;  // the cones from the origin over the outward triangles
  for (std::size_t t = 0; t < c.boundary.num_triangles(); ++t)
    volume += signed_volume({0, 0, 0}, c.points[c.boundary.triangles[3 * t]], c.points[c.boundary.triangles[3 * t + 1]],
                            c.points[c.boundary.triangles[3 * t + 2]]);
  c.boundary.shell_volume = {volume};
  return c;
}

Mesh split_cube(int n, const Comm& comm) {
  Mesh mesh = cube_mesh(n, comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  return mesh;
}

std::string scratch_folder(const Comm& comm, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path folder = fs::temp_directory_path() /
                          ("remesh-test-" + name + "-" + std::to_string(comm.size()) + "-" +
                           comm.broadcast(std::to_string(::getpid()), 0));
  if (comm.rank() == 0) {
    fs::remove_all(folder);
    fs::create_directories(folder);
  }
  comm.barrier();
  return folder.string();
}

std::string error_of(const std::function<void()>& work) {
  try {
    work();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

}  // namespace remesh::test
