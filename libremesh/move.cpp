#include "move.hpp"

#include <vtkType.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>

#include "halo.hpp"
#include "mark.hpp"
#include "quality.hpp"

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

}  // namespace

MoveResult move_patch(Mesh& mesh, const RigidMotion& motion, const Comm& comm) {
  if (!(motion.decay >= 0)) throw Error("the decay distance must not be negative");
  const Halo halo = build_node_halo(mesh, comm);
  std::vector<std::uint8_t> on_patch(mesh.num_nodes(), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_patch[s] == motion.patch)
      for (auto n : mesh.tri(s)) on_patch[n] = 1;
  halo.sync(comm, on_patch);  // the owner sees every triangle at its node; copies may not

  MoveResult result;
  std::vector<double> patch_xyz;  // every patch node once, on every rank: the patch is a surface
  {
    std::vector<std::vector<double>> send(comm.size());
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
      if (on_patch[n] && halo.owned(n, comm))
        for (int r = 0; r < comm.size(); ++r) send[r].insert(send[r].end(), &mesh.coords[3 * n], &mesh.coords[3 * n] + 3);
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
    if (on_patch[n]) {
      w = 1;
    } else if (nearest) {
      const double t = nearest->distance(p) / motion.decay;
      if (t < 1) w = (1 - t) * (1 - t) * (1 + 2 * t);
    }
    if (w == 0) continue;
    const Point q = rigid(motion, p);
    for (int k = 0; k < 3; ++k) move[3 * n + k] = w * (q[k] - p[k]);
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
  result.max_displacement = comm.max(result.max_displacement);
  return result;
}

}  // namespace remesh
