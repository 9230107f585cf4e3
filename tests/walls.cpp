#include "walls.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <nlohmann/json.hpp>
#include <set>

#include "cycle.hpp"
#include "geometry.hpp"
#include "hole.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "migrate.hpp"
#include "partition.hpp"
#include "quality.hpp"
#include "sizing.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

// The surface of the unit cube as a hole's boundary (normals out), each face an n x n grid of
// squares cut into two triangles; the bottom face (z = 0) is a wall of patch 1 and the top
// face, with `top_wall`, a wall of patch 2; the other faces face kept tets.
struct CubeHole {
  HoleBoundary boundary;
  std::vector<Point> points;
};

CubeHole cube_hole(int n, bool top_wall = false) {
  CubeHole c;
  std::map<std::array<long, 3>, std::int32_t> index;
  auto node = [&](const Point& p) {
    const std::array<long, 3> key{std::lround(p[0] * 1e6), std::lround(p[1] * 1e6), std::lround(p[2] * 1e6)};
    const auto [it, added] = index.try_emplace(key, static_cast<std::int32_t>(c.points.size()));
    if (added) c.points.push_back(p);
    return it->second;
  };
  // Each face: origin, two edge directions whose cross product points out.
  const Point faces[6][3] = {{{0, 0, 0}, {0, 1, 0}, {1, 0, 0}}, {{0, 0, 1}, {1, 0, 0}, {0, 1, 0}},
                             {{0, 0, 0}, {1, 0, 0}, {0, 0, 1}}, {{0, 1, 0}, {0, 0, 1}, {1, 0, 0}},
                             {{0, 0, 0}, {0, 0, 1}, {0, 1, 0}}, {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}}};
  for (int f = 0; f < 6; ++f) {
    const auto& [o, u, v] = faces[f];
    auto at = [&](int i, int j) {
      return node(
          {o[0] + (u[0] * i + v[0] * j) / n, o[1] + (u[1] * i + v[1] * j) / n, o[2] + (u[2] * i + v[2] * j) / n});
    };
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const auto a = at(i, j), b = at(i + 1, j), d = at(i + 1, j + 1), e = at(i, j + 1);
        for (const auto& t : {std::array<std::int32_t, 3>{a, b, d}, std::array<std::int32_t, 3>{a, d, e}}) {
          c.boundary.triangles.insert(c.boundary.triangles.end(), t.begin(), t.end());
          const bool wall = f == 0 || (top_wall && f == 1);
          c.boundary.across.push_back(wall ? -1 : 0);
        }
      }
  }
  for (std::size_t k = 0; k < c.points.size(); ++k) c.boundary.nodes.push_back(static_cast<LocalId>(k));
  find_shells(c.boundary, c.points);
  return c;
}

std::vector<std::int32_t> walls_of(const CubeHole& c, bool top_too = false) {
  std::vector<std::int32_t> patch(c.boundary.num_triangles(), 0);
  for (std::size_t t = 0; t < patch.size(); ++t) {
    if (c.boundary.across[t] >= 0) continue;
    const double z = c.points[c.boundary.triangles[3 * t]][2];
    patch[t] = z < 0.5 ? 1 : (top_too ? 2 : 0);
  }
  return patch;
}

struct Made {
  std::size_t triangles = 0;
  double min_angle = 180, conforming = 0;
};

// The new wall triangles, checked: on the plane z = `z`, normals down (out of the cube) or up.
Made made(const HoleBoundary& b, const std::vector<Point>& points, double z, const SizeAt& size) {
  Made m;
  std::size_t good = 0;
  for (std::size_t t = 0; t < b.num_triangles(); ++t) {
    if (b.new_wall_patch[t] == 0 || std::abs(points[b.triangles[3 * t]][2] - z) > 1e-12) continue;
    const Point &p = points[b.triangles[3 * t]], &q = points[b.triangles[3 * t + 1]],
                &r = points[b.triangles[3 * t + 2]];
    for (const auto* x : {&p, &q, &r}) CHECK((*x)[2] == z);
    const double nz = (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
    CHECK((z == 0 ? nz < 0 : nz > 0));
    ++m.triangles;
    m.min_angle = std::min(m.min_angle, triangle_min_angle(p, q, r));
    good += !off_size(triangle_size_ratio({p, q, r}, {size(p), size(q), size(r)}), 1.9);
  }
  m.conforming = m.triangles ? static_cast<double>(good) / static_cast<double>(m.triangles) : 0;
  return m;
}

std::vector<Point> points_of(const HoleBoundary& b, const std::vector<Point>& old) {
  std::vector<Point> p;
  for (auto n : b.nodes) p.push_back(old[static_cast<std::size_t>(n)]);
  p.insert(p.end(), b.wall_points.begin(), b.wall_points.end());
  return p;
}

// The corners of the triangles a wall remeshing made on `patch`.
std::vector<std::array<Point, 3>> made_on(const HoleBoundary& out, const std::vector<Point>& coords,
                                          std::int32_t patch) {
  std::vector<std::array<Point, 3>> made;
  for (std::size_t t = 0; t < out.num_triangles(); ++t)
    if (out.new_wall_patch[t] == patch) {
      const auto* v = &out.triangles[3 * t];
      made.push_back({coords[v[0]], coords[v[1]], coords[v[2]]});
    }
  return made;
}

// Whether a floor triangle (normal down, out of the cube) faces up: turned over.
bool faces_up(const std::array<Point, 3>& t) {
  return (t[1][0] - t[0][0]) * (t[2][1] - t[0][1]) - (t[1][1] - t[0][1]) * (t[2][0] - t[0][0]) > 0;
}

// The chosen wall triangles that face up at `points`, as remesh-mark finds them folded.
std::vector<char> turned_over(const CubeHole& cube, const std::vector<std::int32_t>& patch,
                              const std::vector<Point>& points) {
  std::vector<char> turned(patch.size(), 0);
  for (std::size_t t = 0; t < patch.size(); ++t)
    if (patch[t] > 0) {
      const auto* v = &cube.boundary.triangles[3 * t];
      turned[t] = faces_up({points[v[0]], points[v[1]], points[v[2]]});
    }
  return turned;
}

}  // namespace

TEST_CASE("walls: a wall is re-triangulated at the target size inside its kept edges") {
  const auto cube = cube_hole(8);
  for (const double h : {0.06, 0.25}) {  // finer and coarser than the grid's 0.125
    const SizeAt size = [h](const Point&) { return h; };
    WallReport report;
    const auto out = remesh_walls(cube.boundary, cube.points, walls_of(cube), size, nullptr, WallOptions{}, report);
    const auto points = points_of(out, cube.points);
    CHECK(boundary_defect(out, points).empty());  // closed, oriented, no self-intersection
    CHECK(out.volume() == Approx(1.0).epsilon(1e-12));
    const auto m = made(out, points, 0.0, size);
    CHECK(m.triangles == static_cast<std::size_t>(report.new_triangles));
    CHECK(m.min_angle > 12);                       // the least where a rim edge of 0.125 meets triangles of 0.06
    CHECK(m.conforming > (h < 0.1 ? 0.95 : 0.6));  // coarser than its kept rim of 0.125 allows only so far
    // Every kept triangle and every rim node is still there, bitwise.
    std::size_t kept = 0;
    for (std::size_t t = 0; t < out.num_triangles(); ++t) kept += out.new_wall_patch[t] == 0;
    CHECK(kept == cube.boundary.num_triangles() - 128);
    CHECK(report.old_triangles == 128);
    CHECK(report.max_distance < 1e-12);
    if (h < 0.1) CHECK(report.new_triangles > 400);
    if (h > 0.1) CHECK(report.new_triangles < 100);
  }
}

TEST_CASE("walls: a graded target refines a spot and the result stays a clean surface") {
  const auto cube = cube_hole(6);
  const SizeAt size = [](const Point& p) {
    const double r = std::hypot(p[0] - 0.5, p[1] - 0.5);
    return std::min(0.17, 0.04 + 0.3 * r);
  };
  WallReport report;
  const auto out = remesh_walls(cube.boundary, cube.points, walls_of(cube), size, nullptr, WallOptions{}, report);
  const auto points = points_of(out, cube.points);
  CHECK(boundary_defect(out, points).empty());
  const auto m = made(out, points, 0.0, size);
  CHECK(m.min_angle > 20);
  CHECK(m.conforming > 0.9);
}

TEST_CASE("walls: the edge between two remeshed walls is a curve both share, its ends kept") {
  const auto cube = cube_hole(4, /*top_wall=*/false);
  // The bottom (patch 1) and, as patch 1 too, the side y = 0: their common edge is a feature by
  // its angle alone; the side x = 0 as patch 2 meets both at a change of patch.
  std::vector<std::int32_t> patch(cube.boundary.num_triangles(), 0);
  HoleBoundary boundary = cube.boundary;
  for (std::size_t t = 0; t < patch.size(); ++t) {
    const auto* v = &boundary.triangles[3 * t];
    auto all = [&](int k, double x) {
      return cube.points[v[0]][k] == x && cube.points[v[1]][k] == x && cube.points[v[2]][k] == x;
    };
    if (all(2, 0) || all(1, 0)) patch[t] = 1;
    if (all(0, 0)) patch[t] = 2;
    if (patch[t] > 0) boundary.across[t] = -1;
  }
  const SizeAt size = [](const Point&) { return 0.1; };
  WallReport report;
  const auto out = remesh_walls(boundary, cube.points, patch, size, nullptr, WallOptions{}, report);
  const auto points = points_of(out, cube.points);
  CHECK(boundary_defect(out, points).empty());
  CHECK(out.volume() == Approx(1.0).epsilon(1e-12));
  std::set<double> on_shared_edge;  // x of the nodes on the edge y = z = 0
  for (std::size_t t = 0; t < out.num_triangles(); ++t) {
    if (out.new_wall_patch[t] == 0) continue;
    const Point &p = points[out.triangles[3 * t]], &q = points[out.triangles[3 * t + 1]],
                &r = points[out.triangles[3 * t + 2]];
    // Every new triangle lies flat in one of the three faces: none cuts across a feature.
    const bool flat = (p[2] == 0 && q[2] == 0 && r[2] == 0) || (p[1] == 0 && q[1] == 0 && r[1] == 0) ||
                      (p[0] == 0 && q[0] == 0 && r[0] == 0);
    CHECK(flat);
    CHECK(out.new_wall_patch[t] == (p[0] == 0 && q[0] == 0 && r[0] == 0 ? 2 : 1));
    for (const auto* x : {&p, &q, &r})
      if ((*x)[1] == 0 && (*x)[2] == 0) on_shared_edge.insert((*x)[0]);
    CHECK(triangle_min_angle(p, q, r) > 12);
  }
  // The shared edge from its corner (0, 0, 0) to (1, 0, 0), where it meets the kept faces,
  // re-discretised at about 0.1.
  CHECK(*on_shared_edge.begin() == 0);
  CHECK(*on_shared_edge.rbegin() == 1);
  CHECK(on_shared_edge.size() >= 9);
  CHECK(on_shared_edge.size() <= 13);
}

TEST_CASE("walls: a source added near the store's nose refines its walls on the CAD; removed, they coarsen back",
          "[Parallel][walls]") {
  Comm comm;
  Mesh mesh = read_serial(std::string(REMESH_DATA_DIR) + "/store.msh", comm);
  migrate(mesh, parts_by_position(mesh, comm), comm);
  migrate(mesh, partition_tets(mesh, comm), comm);
  const std::string store = R"("default": 1.968, "sources": [
      {"type": "patch", "patch": 3, "size": 0.0615, "inner": 0.05, "outer": 4.0},
      {"type": "patch", "patch": 2, "size": 0.246, "inner": 0.05, "outer": 4.0})";
  auto with_source = SizeSpec::parse("{" + store + R"(,
      {"type": "point", "at": [0, 0, 0], "size": 0.0154, "inner": 0.06, "outer": 0.3}]})",
                                     "finer.json");
  auto without = SizeSpec::parse("{" + store + "]}", "store.json");
  Geometry geometry(std::string(REMESH_DATA_DIR) + "/store.geo");
  CycleOptions options;
  options.fill.walls.remesh = true;
  HoleFiller filler(options.fill.fill);
  auto cycle = [&](SizeSpec& spec) {
    spec.attach(mesh, comm);
    nlohmann::json fill;
    run_cycle(
        mesh, comm, options, &spec, filler, nullptr,
        [&](const CycleStage& stage, Mesh& now) {
          if (stage.name == "fill") fill = nlohmann::json::parse(stage.report.stats.dump());
          if (stage.name != "repartition") return;
          // Every region is on one rank, its wall triangles with it: no wall group crosses ranks.
          const Field* region = now.tet_fields.find("Region");
          std::set<std::array<LocalId, 3>> region_faces;  // of the region tets owned here
          for (std::size_t t = 0; t < now.num_tets(); ++t)
            if (now.tet_ghost[t] == kOwned && region->value(t) >= 0)
              for (int f = 0; f < 4; ++f) region_faces.insert(sorted(tet_face(now, t, f)));
          std::int64_t elsewhere = 0, here = 0;
          for (std::size_t s = 0; s < now.num_tris(); ++s) {
            const auto v = now.tri(s);
            if (!region_faces.count(sorted({v[0], v[1], v[2]}))) continue;
            (now.tri_ghost[s] == kOwned ? here : elsewhere) += 1;
          }
          CHECK(comm.sum(here) > 0);
          CHECK(comm.sum(elsewhere) == 0);
        },
        &geometry);
    return fill;
  };
  auto at_nose = [&] {  // wall triangles within 0.05 of the nose tip
    std::int64_t count = 0;
    for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
      Point c{0, 0, 0};
      for (auto n : mesh.tri(s))
        for (int k = 0; k < 3; ++k) c[k] += mesh.point(n)[k] / 3;
      count += mesh.tri_ghost[s] == kOwned && std::hypot(c[0], c[1], c[2]) < 0.05;
    }
    return comm.sum(count);
  };
  // Per patch, how many owned wall triangles face out of the domain (away from their tet) and
  // how many into it: a mesher orients each CAD face its own way, the remeshing keeps it.
  auto facing = [&] {
    std::map<std::int32_t, std::array<std::int64_t, 2>> count;
    const auto behind = triangle_tets(mesh);
    for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
      if (mesh.tri_ghost[s] != kOwned) continue;
      const auto v = mesh.tri(s);
      LocalId apex = -1;
      for (auto n : mesh.tet(static_cast<std::size_t>(behind[s])))
        if (n != v[0] && n != v[1] && n != v[2]) apex = n;
      const bool out = orientation(mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(apex)) > 0;
      ++count[mesh.tri_patch[s]][out ? 0 : 1];
    }
    std::map<std::int32_t, std::array<std::int64_t, 2>> total;
    for (std::int32_t patch = 1; patch <= 3; ++patch)
      total[patch] = {comm.sum(count[patch][0]), comm.sum(count[patch][1])};
    return total;
  };
  auto one_way = [](const std::map<std::int32_t, std::array<std::int64_t, 2>>& count) {
    std::map<std::int32_t, bool> out;
    for (const auto& [patch, c] : count) {
      CHECK((c[0] == 0 || c[1] == 0));
      out[patch] = c[0] > 0;
    }
    return out;
  };
  const auto facing_before = one_way(facing());
  const auto before = at_nose();
  const auto refined = cycle(with_source);  // merge_stage checked the result: valid
  CHECK(at_nose() > 3 * before);
  if (comm.rank() == 0) {  // the fill's figures are gathered there
    CHECK(refined["wall_regions"].get<std::int64_t>() > 0);
    CHECK(refined["wall_size_conformity"].get<double>() > 0.7);
    CHECK(refined["wall_max_distance"].get<double>() < 1e-9);  // on the CAD, to its projection's convergence
    CHECK(refined["cad"]["by_groups"].get<bool>());
    CHECK(refined["cad"]["scale"].get<double>() == 1);
    for (const auto& p : refined["cad"]["patches"]) CHECK(p["faces"].size() > 0);
    CHECK(std::abs(refined["max_volume_change"].get<double>()) < 0.05);
  }
  CHECK(one_way(facing()) == facing_before);
  cycle(without);
  CHECK(at_nose() < 2 * before);
  CHECK(one_way(facing()) == facing_before);
}

TEST_CASE("walls: chosen walls that are no manifold surface are an error, not a remeshing") {
  auto cube = cube_hole(4);
  auto patch = walls_of(cube);
  // A second copy of a bottom triangle: its edges now have three wall triangles.
  std::size_t bottom = 0;
  while (patch[bottom] == 0) ++bottom;
  for (int k = 0; k < 3; ++k) cube.boundary.triangles.push_back(cube.boundary.triangles[3 * bottom + k]);
  cube.boundary.across.push_back(-1);
  patch.push_back(1);
  const SizeAt size = [](const Point&) { return 0.1; };
  WallReport report;
  CHECK_THROWS_WITH(remesh_walls(cube.boundary, cube.points, patch, size, nullptr, WallOptions{}, report),
                    Catch::Contains("not a manifold surface"));
}

TEST_CASE("walls: a planar wall the motion folded is triangulated afresh in its plane; a curved one is kept") {
  auto cube = cube_hole(4);
  const auto patch = walls_of(cube);
  // Drag the bottom's inner node at (0.25, 0.25, 0) in its plane past its neighbours at x = 0.5:
  // the triangles around it turn over, as a symmetry plane's do at a pitching body's root.
  std::int32_t dragged = -1;
  for (std::size_t k = 0; k < cube.points.size(); ++k)
    if (cube.points[k] == Point{0.25, 0.25, 0}) dragged = static_cast<std::int32_t>(k);
  REQUIRE(dragged >= 0);
  auto folded = cube.points;
  folded[static_cast<std::size_t>(dragged)] = {0.7, 0.3, 0};
  const auto turned = turned_over(cube, patch, folded);
  REQUIRE(std::count(turned.begin(), turned.end(), 1) > 0);
  const SizeAt size = [](const Point&) { return 0.25; };
  WallReport report;
  const auto out = remesh_walls(cube.boundary, folded, patch, size, nullptr, WallOptions{}, report, turned);
  CHECK(report.unfolded_patches == 1);
  const auto coords = points_of(out, folded);
  CHECK(boundary_defect(out, coords).empty());  // closed, oriented, not crossing itself
  const auto bottom = made_on(out, coords, 1);
  for (const auto& p : bottom) {
    CHECK_FALSE(faces_up(p));
    for (const auto& q : p) CHECK(q[2] == 0.0);  // in the plane, exactly
  }
  CHECK(bottom.size() > 0);
}

TEST_CASE("walls: a fold in a curved wall is laid flat around it, the rest of the wall kept") {
  auto cube = cube_hole(6);
  const auto patch = walls_of(cube);
  // The floor bent up into the cube (z = 0.3 x (1 - x)), then its node at (1/6, 1/2) dragged
  // along it past its neighbours to x = 0.45, as a body sliding on a curved wall drags it.
  auto floor = [](double x) { return 0.3 * x * (1 - x); };
  auto bent = cube.points;
  std::int32_t dragged = -1;
  for (std::size_t k = 0; k < bent.size(); ++k) {
    if (bent[k][2] == 0) bent[k][2] = floor(bent[k][0]);
    if (std::abs(bent[k][0] - 1.0 / 6) < 1e-12 && std::abs(bent[k][1] - 0.5) < 1e-12 && cube.points[k][2] == 0)
      dragged = static_cast<std::int32_t>(k);
  }
  REQUIRE(dragged >= 0);
  bent[static_cast<std::size_t>(dragged)] = {0.45, 0.52, floor(0.45)};
  const auto turned = turned_over(cube, patch, bent);
  REQUIRE(std::count(turned.begin(), turned.end(), 1) > 0);
  const SizeAt size = [](const Point&) { return 1.0 / 6; };
  WallReport report;
  const auto out = remesh_walls(cube.boundary, bent, patch, size, nullptr, WallOptions{}, report, turned);
  CHECK(report.unfolded_patches == 0);  // no plane: the pieces go onto the old walls
  const auto coords = points_of(out, bent);
  CHECK(boundary_defect(out, coords).empty());
  const auto floor_triangles = made_on(out, coords, 1);
  for (const auto& p : floor_triangles) {
    CHECK_FALSE(faces_up(p));
    for (const auto& q : p) CHECK(std::abs(q[2] - floor(q[0])) < 0.01);  // on the bent floor, to its chords
  }
  CHECK(floor_triangles.size() > 0);

  // A fold where the wall stands steep to the fold's plane is refused by name.
  auto steep = bent;
  for (std::size_t k = 0; k < steep.size(); ++k)
    if (cube.points[k][2] == 0) steep[k][2] = 10 * floor(steep[k][0]);
  CHECK_THROWS_WITH(remesh_walls(cube.boundary, steep, patch, size, nullptr, WallOptions{}, report, turned),
                    Catch::Contains("a wall triangle of patch 1 near") &&
                        Catch::Contains("is folded: its patch is too curved there"));
}
