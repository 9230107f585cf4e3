#include "move.hpp"

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <string>
#include <unordered_map>

#include "halo.hpp"
#include "mark.hpp"
#include "quality.hpp"
#include "vector3.hpp"

namespace remesh {

namespace {

// Where the rigid motion takes p.
Point rigid(const RigidMotion& m, const Point& p) {
  const double norm = std::sqrt(m.axis[0] * m.axis[0] + m.axis[1] * m.axis[1] + m.axis[2] * m.axis[2]);
  const double k[3] = {m.axis[0] / norm, m.axis[1] / norm, m.axis[2] / norm};
  const double c = std::cos(m.degrees * kPi / 180), s = std::sin(m.degrees * kPi / 180);
  const double v[3] = {p[0] - m.about[0], p[1] - m.about[1], p[2] - m.about[2]};
  const double kv = k[0] * v[0] + k[1] * v[1] + k[2] * v[2];
  const double kxv[3] = {k[1] * v[2] - k[2] * v[1], k[2] * v[0] - k[0] * v[2], k[0] * v[1] - k[1] * v[0]};
  Point out{};
  for (int a = 0; a < 3; ++a) out[a] = m.about[a] + v[a] * c + kxv[a] * s + k[a] * kv * (1 - c) + m.translate[a];
  return out;
}

// Nearest-point distances to a replicated point set, by buckets of side `reach`.
class NearestPoint {
 public:
  NearestPoint(const std::vector<double>& xyz, double reach) : xyz_(xyz), side_(reach) {
    for (std::size_t i = 0; i < xyz_.size() / 3; ++i) buckets_[key(cell(&xyz_[3 * i]))].push_back(i);
  }
  // Distance to the nearest point if it is closer than `reach`, else reach.
  double distance(const Point& p) const {
    const auto c = cell(p.data());
    double best = side_;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const auto it = buckets_.find(key({c[0] + i, c[1] + j, c[2] + k}));
          if (it == buckets_.end()) continue;
          for (auto n : it->second) {
            const double* q = &xyz_[3 * n];
            best = std::min(best, std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) +
                                            (p[2] - q[2]) * (p[2] - q[2])));
          }
        }
    return best;
  }

 private:
  std::array<std::int64_t, 3> cell(const double* p) const {
    return {static_cast<std::int64_t>(std::floor(p[0] / side_)), static_cast<std::int64_t>(std::floor(p[1] / side_)),
            static_cast<std::int64_t>(std::floor(p[2] / side_))};
  }
  static std::int64_t key(const std::array<std::int64_t, 3>& c) {
    return (c[0] * 73856093) ^ (c[1] * 19349663) ^ (c[2] * 83492791);
  }
  const std::vector<double>& xyz_;
  double side_;
  std::unordered_map<std::int64_t, std::vector<std::size_t>> buckets_;
};

// A node's walls: the moving patch, a wall that stays, or sliding patch k (bit kSliding + k).
constexpr std::uint32_t kOnMoving = 1, kOnFixed = 2;
constexpr int kSliding = 2;
constexpr std::size_t kMostSliding = 30;

// A sliding patch's plane, from its owned triangles (collective).
struct Plane {
  vec::V normal;
  Point at;
};

Plane patch_plane(const Mesh& mesh, int patch, const Comm& comm) {
  vec::V normal{0, 0, 0};
  constexpr double kFar = std::numeric_limits<double>::infinity();
  Point sum{0, 0, 0}, lo{kFar, kFar, kFar}, hi{-kFar, -kFar, -kFar};
  std::int64_t corners = 0;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_patch[s] != patch || mesh.tri_ghost[s] != kOwned) continue;
    const auto v = mesh.tri(s);
    const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]);
    const auto n = vec::cross(vec::sub(b, a), vec::sub(c, a));
    for (int k = 0; k < 3; ++k) normal[k] += n[k];
    for (const Point& p : {a, b, c}) {
      for (int k = 0; k < 3; ++k) sum[k] += p[k], lo[k] = std::min(lo[k], p[k]), hi[k] = std::max(hi[k], p[k]);
      ++corners;
    }
  }
  const std::string name = "--slide: patch " + std::to_string(patch);
  if (comm.sum(corners) == 0) throw CollectiveError(name + " has no triangles");
  Plane plane;
  for (int k = 0; k < 3; ++k) {
    normal[k] = comm.sum(normal[k]);
    plane.at[k] = comm.sum(sum[k]) / static_cast<double>(comm.sum(corners));
    lo[k] = comm.min(lo[k]), hi[k] = comm.max(hi[k]);
  }
  const double length = vec::norm(normal);
  if (!(length > 0)) throw CollectiveError(name + " is not planar: its triangles' normals cancel");
  for (auto& x : normal) x /= length;
  plane.normal = normal;
  // Rounding of the mesher's coordinates is far below this; a curved wall far above it.
  double off = 0;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_patch[s] == patch)
      for (auto n : mesh.tri(s)) off = std::max(off, std::abs(vec::dot(vec::sub(mesh.point(n), plane.at), normal)));
  off = comm.max(off);
  const double extent = vec::distance(lo, hi);
  if (off > 1e-9 * extent) {
    char text[160];
    std::snprintf(text, sizeof text, " is not planar: a node lies %.3g off its mean plane (extent %.3g)", off, extent);
    throw CollectiveError(name + text);
  }
  return plane;
}

// The part of d within every plane whose bit is set: in one plane, along the line where two
// meet, none at a corner of three. Coplanar patches (a symmetry plane in two parts) count once.
vec::V within_planes(const vec::V& d, std::uint32_t walls, const std::vector<Plane>& planes) {
  std::vector<vec::V> normals;
  for (std::size_t k = 0; k < planes.size(); ++k) {
    if (!(walls >> (kSliding + k) & 1u)) continue;
    const auto& n = planes[k].normal;
    if (std::none_of(normals.begin(), normals.end(),
                     [&](const vec::V& m) { return vec::norm(vec::cross(m, n)) < 1e-9; }))
      normals.push_back(n);
  }
  if (normals.size() == 1) {
    const auto& n = normals[0];
    const double along = vec::dot(d, n);
    return {d[0] - along * n[0], d[1] - along * n[1], d[2] - along * n[2]};
  }
  if (normals.size() == 2) {
    auto line = vec::cross(normals[0], normals[1]);
    const double length = vec::norm(line);
    for (auto& x : line) x /= length;
    const double along = vec::dot(d, line);
    return {along * line[0], along * line[1], along * line[2]};
  }
  return {0, 0, 0};
}

}  // namespace

MoveResult move_patch(Mesh& mesh, const RigidMotion& motion, const Comm& comm) {
  if (!(motion.decay >= 0)) throw Error("the decay distance must not be negative");
  if (motion.slide.size() > kMostSliding)
    throw CollectiveError("--slide: at most " + std::to_string(kMostSliding) + " patches");
  for (int patch : motion.slide)
    if (patch == motion.patch)
      throw CollectiveError("--slide: patch " + std::to_string(patch) + " is the moving patch");
  const Halo halo = build_node_halo(mesh, comm);
  std::vector<std::uint32_t> walls(mesh.num_nodes(), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    const int patch = mesh.tri_patch[s];
    const auto sliding = std::find(motion.slide.begin(), motion.slide.end(), patch);
    const std::uint32_t bit = patch == motion.patch           ? kOnMoving
                              : sliding != motion.slide.end() ? 1u << (kSliding + (sliding - motion.slide.begin()))
                                                              : kOnFixed;
    for (auto n : mesh.tri(s)) walls[n] |= bit;
  }
  halo.sync(comm, walls);  // the owner sees every triangle at its node; copies may not
  std::vector<Plane> planes;
  for (int patch : motion.slide) planes.push_back(patch_plane(mesh, patch, comm));

  MoveResult result;
  std::vector<double> patch_xyz;  // every patch node once, on every rank: the patch is a surface
  {
    std::vector<std::vector<double>> send(comm.size());
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      if (walls[n] & kOnMoving && halo.owned(n, comm))
        for (int r = 0; r < comm.size(); ++r)
          send[r].insert(send[r].end(), &mesh.coords[3 * n], &mesh.coords[3 * n] + 3);
    patch_xyz = comm.exchange(send).data;
  }
  result.patch_nodes = static_cast<std::int64_t>(patch_xyz.size() / 3);
  if (result.patch_nodes == 0) throw Error("patch " + std::to_string(motion.patch) + " has no triangles");

  std::vector<double> move(3 * mesh.num_nodes(), 0.0);
  std::optional<NearestPoint> nearest;
  if (motion.decay > 0) nearest.emplace(patch_xyz, motion.decay);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    const Point p = mesh.point(static_cast<LocalId>(n));
    double w = 0;
    if (walls[n] & kOnMoving) {
      w = 1;
    } else if (nearest) {
      const double t = nearest->distance(p) / motion.decay;
      if (t < 1) w = (1 - t) * (1 - t) * (1 + 2 * t);
    }
    if (w == 0) continue;
    const bool owned = halo.owned(n, comm);
    if (!(walls[n] & kOnMoving) && walls[n] & kOnFixed) {
      result.held_nodes += owned;
      continue;
    }
    const Point q = rigid(motion, p);
    vec::V d{w * (q[0] - p[0]), w * (q[1] - p[1]), w * (q[2] - p[2])};
    if (!(walls[n] & kOnMoving) && walls[n] != 0) {
      d = within_planes(d, walls[n], planes);
      result.slid_nodes += owned;
    }
    for (int k = 0; k < 3; ++k) move[3 * n + k] = d[k];
  }

  const Field* before_disp = displacement_field(mesh);
  std::vector<double> total(move.size());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
    double length = 0;
    for (int k = 0; k < 3; ++k) {
      const double before = mesh.coords[3 * n + k];
      mesh.coords[3 * n + k] = before + move[3 * n + k];
      // Accumulate what the points really moved by, so points - Displacement is exact.
      total[3 * n + k] = (before_disp ? before_disp->value(n, k) : 0.0) + (mesh.coords[3 * n + k] - before);
      length += move[3 * n + k] * move[3 * n + k];
    }
    if (length > 0 && halo.owned(n, comm)) ++result.moved_nodes;
    result.max_displacement = std::max(result.max_displacement, std::sqrt(length));
  }
  mesh.node_fields.assign(kDisplacement, VTK_DOUBLE, 3, total);
  result.moved_nodes = comm.sum(result.moved_nodes);
  result.held_nodes = comm.sum(result.held_nodes);
  result.slid_nodes = comm.sum(result.slid_nodes);
  result.max_displacement = comm.max(result.max_displacement);
  return result;
}

}  // namespace remesh
