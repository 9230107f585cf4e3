#include "fill.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <limits>
#include <optional>
#include <set>
#include <tuple>

#include "adjacency.hpp"
#include "cores.hpp"
#include "fill_cgal.hpp"
#include "fill_gmsh.hpp"
#include "quality.hpp"
#include "sizing.hpp"

namespace remesh {

namespace {

// A face as its sorted corners and whether its orientation is an even permutation of them.
std::tuple<std::int32_t, std::int32_t, std::int32_t, bool> face_key(std::int32_t a, std::int32_t b, std::int32_t c) {
  bool even = true;
  if (a > b) std::swap(a, b), even = !even;
  if (b > c) std::swap(b, c), even = !even;
  if (a > b) std::swap(a, b), even = !even;
  return {a, b, c, even};
}

// Sorts records whose first member is a node below `nodes`, as std::sort would.
template <class Record>
void sort_by_first_node(std::vector<Record>& records, std::size_t nodes, int threads) {
  sort_by_node(records, nodes, [](const Record& r) { return std::get<0>(r); }, threads);
}

// The target size at every node of the fill: boundary nodes first, then the new ones.
std::vector<double> node_targets(const FilledHole& filled, std::span<const Point> points, const SizeAt& size,
                                 int threads) {
  std::vector<double> target(points.size() + filled.new_points.size());
  parallel_for(threads, target.size(), [&](std::size_t begin, std::size_t end, std::size_t) {
    for (std::size_t n = begin; n < end; ++n)
      target[n] = size(n < points.size() ? points[n] : filled.new_points[n - points.size()]);
  });
  return target;
}

// The size criterion over the fill's tets: the share within sigma of every tet, and the mean
// ratio and its spread over the tets with a new corner (those the size asked of Gmsh made);
// the tets the target implies (implied_tets, each tet at the mean of its corners' targets);
// the tets with four new corners.
struct SizeFigures {
  double conformity = 1, mean = 0, spread = 0;
  std::int64_t tets = 0;
  double implied = 0;
  std::int64_t inner_tets = 0;
};

SizeFigures size_figures(const FilledHole& filled, std::span<const Point> points, const std::vector<double>& target,
                         double sigma, int threads) {
  const auto limit = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  struct Sums {
    std::size_t conforming = 0;
    std::int64_t tets = 0, inner_tets = 0;
    double sum = 0, squares = 0, implied = 0;
  };
  const auto all = parallel_reduce(
      threads, filled.num_tets(), Sums{},
      [&](std::size_t begin, std::size_t end, Sums& part) {
        for (std::size_t t = begin; t < end; ++t) {
          const auto* v = &filled.tets[4 * t];
          const std::array<double, 4> h{target[v[0]], target[v[1]], target[v[2]], target[v[3]]};
          const std::array<Point, 4> p{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
          const double ratio = size_ratio(p, h);
          const double implied = implied_tets(signed_volume(p[0], p[1], p[2], p[3]), (h[0] + h[1] + h[2] + h[3]) / 4);
          part.conforming += !off_size(ratio, sigma);
          part.implied += implied;
          if (*std::max_element(v, v + 4) < limit) continue;
          ++part.tets;
          part.sum += ratio;
          part.squares += ratio * ratio;
          if (*std::min_element(v, v + 4) < limit) continue;
          ++part.inner_tets;
        }
      },
      [](Sums& into, const Sums& part) {
        into.conforming += part.conforming;
        into.tets += part.tets;
        into.inner_tets += part.inner_tets;
        into.sum += part.sum;
        into.squares += part.squares;
        into.implied += part.implied;
      });
  SizeFigures figures;
  figures.tets = all.tets;
  figures.inner_tets = all.inner_tets;
  figures.implied = all.implied;
  if (filled.num_tets())
    figures.conformity = static_cast<double>(all.conforming) / static_cast<double>(filled.num_tets());
  if (figures.tets) {
    const double count = static_cast<double>(figures.tets);
    figures.mean = all.sum / count;
    figures.spread = std::sqrt(std::max(0.0, all.squares / count - figures.mean * figures.mean));
  }
  return figures;
}

}  // namespace

void relax_poor_nodes(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, double max_sliver,
                      double max_skewness, int threads) {
  const auto boundary_nodes = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  const std::size_t nodes = points.size() + filled.new_points.size();
  const Csr around = node_to_tets(filled.tets, nodes);
  auto tet_points = [&](std::size_t t) {
    const auto* v = &filled.tets[4 * t];
    return std::array<Point, 4>{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
  };
  auto badness = [&](std::size_t t) {
    const auto p = tet_points(t);
    return std::max(sliver(p[0], p[1], p[2], p[3]), skewness(p[0], p[1], p[2], p[3]) * max_sliver / max_skewness);
  };
  auto worst_around = [&](std::int32_t n) {
    double worst = 0;
    for (auto t : around.row(static_cast<std::size_t>(n))) {
      const auto p = tet_points(static_cast<std::size_t>(t));
      if (orientation(p[0], p[1], p[2], p[3]) <= 0) return std::numeric_limits<double>::infinity();
      worst = std::max(worst, badness(static_cast<std::size_t>(t)));
    }
    return worst;
  };
  // Each tet's badness, kept as nodes move, instead of evaluated afresh for every tet in every
  // pass: on large fills the relaxation runs twice per attempt.
  std::vector<double> bad(filled.num_tets());
  parallel_for(threads, filled.num_tets(), [&](std::size_t begin, std::size_t end, std::size_t) {
    for (std::size_t t = begin; t < end; ++t) bad[t] = badness(t);
  });
  bool any_moved = false;
  for (int pass = 0; pass < 4; ++pass) {
    bool moved = false;
    for (std::size_t t = 0; t < filled.num_tets(); ++t) {
      if (bad[t] <= max_sliver) continue;
      for (int v = 0; v < 4; ++v) {
        const std::int32_t n = filled.tets[4 * t + v];
        if (n < boundary_nodes) continue;
        Point centroid{0, 0, 0};
        std::size_t count = 0;
        for (auto u : around.row(static_cast<std::size_t>(n)))
          for (int w = 0; w < 4; ++w)
            if (const auto m = filled.tets[4 * static_cast<std::size_t>(u) + w]; m != n) {
              for (int k = 0; k < 3; ++k) centroid[k] += point(m)[k];
              ++count;
            }
        for (auto& c : centroid) c /= static_cast<double>(count);
        // Targets: the centroid, and the apex of the regular tet on the face opposite n.
        std::array<Point, 2> targets{centroid, centroid};
        {
          const auto q = tet_points(t);
          const Point &a = q[(v + 1) % 4], &b = q[(v + 2) % 4], &c = q[(v + 3) % 4];
          const double u[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]}, w[3] = {c[0] - a[0], c[1] - a[1], c[2] - a[2]};
          double normal[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
          const double length = std::sqrt(normal[0] * normal[0] + normal[1] * normal[1] + normal[2] * normal[2]);
          const Point& here = q[v];
          const double side = normal[0] * (here[0] - a[0]) + normal[1] * (here[1] - a[1]) + normal[2] * (here[2] - a[2]);
          const double edge = (std::hypot(u[0], u[1], u[2]) + std::hypot(w[0], w[1], w[2]) +
                               std::hypot(c[0] - b[0], c[1] - b[1], c[2] - b[2])) / 3;
          if (length > 0)
            for (int k = 0; k < 3; ++k)
              targets[1][k] = (a[k] + b[k] + c[k]) / 3 + (side < 0 ? -1 : 1) * normal[k] / length * edge * std::sqrt(2.0 / 3.0);
        }
        Point& p = filled.new_points[static_cast<std::size_t>(n - boundary_nodes)];
        const Point start = p;
        double best = worst_around(n);
        Point best_at = start;
        for (const auto& target : targets)
          for (double step : {1.0, 0.5, 0.25, 0.1}) {
            for (int k = 0; k < 3; ++k) p[k] = start[k] + step * (target[k] - start[k]);
            if (const double worst = worst_around(n); worst < best) best = worst, best_at = p;
          }
        p = best_at;
        if (best_at == start) continue;
        moved = true;
        for (auto u : around.row(static_cast<std::size_t>(n))) bad[static_cast<std::size_t>(u)] = badness(static_cast<std::size_t>(u));
      }
    }
    any_moved = any_moved || moved;
    if (!moved) break;
  }
  if (any_moved) measure_fill(filled, boundary, points, threads);
}

namespace {

using FaceKey = std::tuple<std::int32_t, std::int32_t, std::int32_t, bool>;

// The faces of the fill's tets (corners below `nodes`) that no other of its tets shares,
// sorted; false if a face is shared by more than two tets or by two of one orientation.
bool open_faces(const FilledHole& filled, std::size_t nodes, std::vector<FaceKey>& open, int threads) {
  std::vector<FaceKey> faces(4 * filled.num_tets());
  parallel_for(threads, filled.num_tets(), [&](std::size_t begin, std::size_t end, std::size_t) {
    for (std::size_t t = begin; t < end; ++t) {
      const auto* v = &filled.tets[4 * t];
      for (int f = 0; f < 4; ++f)
        faces[4 * t + f] = face_key(v[kTetFaces[f][0]], v[kTetFaces[f][1]], v[kTetFaces[f][2]]);
    }
  });
  sort_by_first_node(faces, nodes, threads);
  open.clear();
  for (std::size_t k = 0; k < faces.size();) {
    const auto [a, b, c, even] = faces[k];
    std::size_t end = k + 1;
    while (end < faces.size() && std::get<0>(faces[end]) == a && std::get<1>(faces[end]) == b &&
           std::get<2>(faces[end]) == c)
      ++end;
    if (end - k == 1)
      open.push_back(faces[k]);
    else if (end - k != 2 || std::get<3>(faces[k]) == std::get<3>(faces[k + 1]))
      return false;
    k = end;
  }
  return true;
}

std::vector<FaceKey> boundary_faces(const HoleBoundary& boundary) {
  std::vector<FaceKey> faces;
  faces.reserve(boundary.num_triangles());
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    faces.push_back(face_key(boundary.triangles[3 * t], boundary.triangles[3 * t + 1], boundary.triangles[3 * t + 2]));
  std::sort(faces.begin(), faces.end());
  return faces;
}

}  // namespace

std::string fill_defect(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled,
                        int threads) {
  const std::size_t boundary_nodes = boundary.num_nodes();
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  const auto limit = static_cast<std::int32_t>(boundary_nodes + filled.new_points.size());
  if (filled.tets.empty()) return "no tets";
  // The first tet with a corner that does not exist or not positive, as a serial loop finds it.
  struct Bad {
    std::size_t tet = std::numeric_limits<std::size_t>::max();
    bool missing_node = false;
  };
  const auto bad = parallel_reduce(
      threads, filled.num_tets(), Bad{},
      [&](std::size_t begin, std::size_t end, Bad& first) {
        for (std::size_t t = begin; t < end; ++t) {
          const auto* v = &filled.tets[4 * t];
          if (std::any_of(v, v + 4, [&](std::int32_t n) { return n < 0 || n >= limit; })) {
            first = {t, true};
            return;
          }
          if (orientation(point(v[0]), point(v[1]), point(v[2]), point(v[3])) <= 0) {
            first = {t, false};
            return;
          }
        }
      },
      [](Bad& first, const Bad& later) {
        if (later.tet < first.tet) first = later;
      });
  if (bad.tet != std::numeric_limits<std::size_t>::max())
    return bad.missing_node ? "a tet refers to a node that does not exist"
                            : "tet " + std::to_string(bad.tet) + " of the fill is not positive";
  std::vector<FaceKey> open;
  if (!open_faces(filled, static_cast<std::size_t>(limit), open, threads))
    return "a face of the fill is not shared by exactly two tets of opposite orientation";
  if (open != boundary_faces(boundary)) return "the fill's outer faces are not the hole's boundary triangles";
  if (const double off = volume_mismatch(boundary, points, filled); !(off <= kSameVolume))
    return "the fill's volume differs from the hole's by " + std::to_string(off) + " relative";
  return "";
}

double volume_mismatch(const HoleBoundary& boundary, std::span<const Point> points, const FilledHole& filled) {
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  double volume = 0;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    volume += signed_volume(point(v[0]), point(v[1]), point(v[2]), point(v[3]));
  }
  const double hole = boundary.volume();
  return std::abs(volume - hole) / std::abs(hole);
}

std::vector<std::array<std::int32_t, 3>> gap_faces(const HoleBoundary& boundary, const FilledHole& filled,
                                                   int threads) {
  std::vector<FaceKey> open;
  if (!open_faces(filled, boundary.num_nodes() + filled.new_points.size(), open, threads)) return {};
  const auto expected = boundary_faces(boundary);
  std::vector<FaceKey> gaps;
  std::set_difference(open.begin(), open.end(), expected.begin(), expected.end(), std::back_inserter(gaps));
  std::vector<std::array<std::int32_t, 3>> faces;
  faces.reserve(gaps.size());
  for (const auto& [a, b, c, even] : gaps) faces.push_back(even ? std::array{a, b, c} : std::array{a, c, b});
  return faces;
}

namespace {

// Per boundary node, whether it is a corner of a wall triangle (one with no tet behind it).
std::vector<bool> wall_nodes(const HoleBoundary& boundary) {
  std::vector<bool> on_wall(boundary.num_nodes(), false);
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t)
    if (boundary.across[t] < 0)
      for (int k = 0; k < 3; ++k) on_wall[static_cast<std::size_t>(boundary.triangles[3 * t + k])] = true;
  return on_wall;
}

// Whether all four corners of a fill's tet are wall nodes: what the walls allow, no fill's choice.
bool on_walls_only(const std::int32_t* corners, const std::vector<bool>& on_wall) {
  return std::all_of(corners, corners + 4, [&](std::int32_t n) {
    return static_cast<std::size_t>(n) < on_wall.size() && on_wall[static_cast<std::size_t>(n)];
  });
}

}  // namespace

void measure_fill(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, int threads) {
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  const auto on_wall = wall_nodes(boundary);
  struct Worst {
    double min_dihedral = 180, max_sliver = 1, max_skewness = 1;
    double max_sliver_off_walls = 1, max_skewness_off_walls = 1;
    double ratios = 0;
  };
  const auto all = parallel_reduce(
      threads, filled.num_tets(), Worst{},
      [&](std::size_t begin, std::size_t end, Worst& w) {
        for (std::size_t t = begin; t < end; ++t) {
          const auto* v = &filled.tets[4 * t];
          const Point &a = point(v[0]), &b = point(v[1]), &c = point(v[2]), &d = point(v[3]);
          const double lambda = sliver(a, b, c, d), kappa = skewness(a, b, c, d);
          w.min_dihedral = std::min(w.min_dihedral, dihedral_angles(a, b, c, d).min);
          w.max_sliver = std::max(w.max_sliver, lambda);
          w.max_skewness = std::max(w.max_skewness, kappa);
          const bool walls_only = on_walls_only(v, on_wall);
          if (!walls_only) {
            w.max_sliver_off_walls = std::max(w.max_sliver_off_walls, lambda);
            w.max_skewness_off_walls = std::max(w.max_skewness_off_walls, kappa);
          }
          w.ratios += radius_ratio(a, b, c, d);
        }
      },
      [](Worst& into, const Worst& w) {
        into.min_dihedral = std::min(into.min_dihedral, w.min_dihedral);
        into.max_sliver = std::max(into.max_sliver, w.max_sliver);
        into.max_skewness = std::max(into.max_skewness, w.max_skewness);
        into.max_sliver_off_walls = std::max(into.max_sliver_off_walls, w.max_sliver_off_walls);
        into.max_skewness_off_walls = std::max(into.max_skewness_off_walls, w.max_skewness_off_walls);
        into.ratios += w.ratios;
      });
  filled.min_dihedral = all.min_dihedral;
  filled.max_sliver = all.max_sliver;
  filled.max_skewness = all.max_skewness;
  filled.max_sliver_off_walls = all.max_sliver_off_walls;
  filled.max_skewness_off_walls = all.max_skewness_off_walls;
  filled.mean_radius_ratio = filled.num_tets() ? all.ratios / static_cast<double>(filled.num_tets()) : 0.0;
}

bool within_limits(const FilledHole& filled, const FillOptions& options) {
  return filled.max_sliver <= options.max_sliver && filled.max_skewness <= options.max_skewness;
}

bool within_limits_off_walls(const FilledHole& filled, const FillOptions& options) {
  return filled.max_sliver_off_walls <= options.max_sliver && filled.max_skewness_off_walls <= options.max_skewness;
}

bool poor_only_near(const FilledHole& filled, std::span<const Point> points, const std::vector<bool>& held) {
  if (filled.poor_tets.empty()) return true;
  std::vector<bool> near(points.size() + filled.new_points.size(), false);
  std::copy(held.begin(), held.end(), near.begin());
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    if (std::any_of(v, v + 4, [&](std::int32_t i) { return static_cast<std::size_t>(i) < held.size() && held[i]; }))
      for (int k = 0; k < 4; ++k) near[static_cast<std::size_t>(v[k])] = true;
  }
  for (auto t : filled.poor_tets) {
    const auto* v = &filled.tets[4 * t];
    if (!std::any_of(v, v + 4, [&](std::int32_t i) { return near[static_cast<std::size_t>(i)]; })) return false;
  }
  return true;
}

// How near the best tet a wall triangle allows a fill's tet on it must be to count as forced.
constexpr double kNearBest = 1.1;

bool worst_forced_by_walls(const FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points,
                           const FillOptions& options) {
  const auto boundary_nodes = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  const auto on_wall = wall_nodes(boundary);
  std::set<std::array<std::int32_t, 3>> walls;
  for (std::size_t t = 0; t < boundary.num_triangles(); ++t) {
    if (boundary.across[t] >= 0) continue;
    std::array<std::int32_t, 3> v{boundary.triangles[3 * t], boundary.triangles[3 * t + 1], boundary.triangles[3 * t + 2]};
    std::sort(v.begin(), v.end());
    walls.insert(v);
  }
  // The worst badness the walls force, and the worst of the other tets past the limits.
  double forced = 0, unforced = 0;
  for (std::size_t t = 0; t < filled.num_tets(); ++t) {
    const auto* v = &filled.tets[4 * t];
    const double badness = std::max(sliver(point(v[0]), point(v[1]), point(v[2]), point(v[3])) / options.max_sliver,
                                    skewness(point(v[0]), point(v[1]), point(v[2]), point(v[3])) / options.max_skewness);
    if (badness <= 1) continue;
    bool held = on_walls_only(v, on_wall);
    for (int f = 0; f < 4 && !held; ++f) {
      std::array<std::int32_t, 3> face{v[(f + 1) % 4], v[(f + 2) % 4], v[(f + 3) % 4]};
      std::sort(face.begin(), face.end());
      if (face[2] >= boundary_nodes || !walls.count(face)) continue;
      const double least = best_badness_on(points[face[0]], points[face[1]], points[face[2]], options.max_sliver,
                                           options.max_skewness);
      held = least > 1 && badness <= kNearBest * least;
    }
    double& worst = held ? forced : unforced;
    worst = std::max(worst, badness);
  }
  return forced > 1 && unforced <= forced;
}

// A fill that puts the worst removed tet back on its four kept nodes measures it from its
// corners in another order: equal up to rounding, and an exact comparison failed a region on
// "no worse" after its enlargements had only made it worse.
constexpr double kSameQuality = 1e-9;  // relative
double target_tets(const FilledHole& filled, const ReplacedQuality& replaced) {
  if (replaced.removed_tets <= 0) return filled.implied_tets;
  return replaced.count_scale * (replaced.removed_per_implied > 0 ? replaced.removed_per_implied * replaced.removed_implied
                                                                  : static_cast<double>(replaced.removed_tets));
}

double count_error(const FilledHole& filled, const ReplacedQuality& replaced) {
  const double target = target_tets(filled, replaced);
  return target > 0 ? std::abs(static_cast<double>(filled.num_tets()) / target - 1) : 0.0;
}

bool no_worse(const FilledHole& filled, const ReplacedQuality& replaced, const FillOptions& options) {
  return filled.max_sliver_off_walls <= std::max(options.max_sliver, replaced.max_sliver) * (1 + kSameQuality) &&
         filled.max_skewness_off_walls <= std::max(options.max_skewness, replaced.max_skewness) * (1 + kSameQuality);
}

double badness(const FilledHole& filled, const FillOptions& options) {
  return std::max(filled.max_sliver / options.max_sliver, filled.max_skewness / options.max_skewness);
}

FilledHole& better_fill(FilledHole& a, FilledHole& b, const FillOptions& options) {
  return badness(b, options) < badness(a, options) ? b : a;
}

void finish_fill(FilledHole& filled, const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                 const FillOptions& options) {
  const int threads = options.threads;
  if (!within_limits(filled, options))
    relax_poor_nodes(filled, boundary, points, options.max_sliver, options.max_skewness, threads);
  if (const auto defect = fill_defect(boundary, points, filled, threads); !defect.empty())
    throw FillFailure("verification: " + defect);
  const auto limit = static_cast<std::int32_t>(points.size());
  auto point = [&](std::int32_t i) -> const Point& { return filled.point(i, points); };
  auto corners = [&](std::size_t t) {
    const auto* v = &filled.tets[4 * t];
    return std::array<Point, 4>{point(v[0]), point(v[1]), point(v[2]), point(v[3])};
  };
  filled.poor_near.clear();
  filled.poor_spots.clear();
  filled.poor_tets.clear();
  if (!within_limits(filled, options)) {
    filled.poor_tets = parallel_reduce(
        threads, filled.num_tets(), std::vector<std::size_t>{},
        [&](std::size_t begin, std::size_t end, std::vector<std::size_t>& found) {
          for (std::size_t t = begin; t < end; ++t) {
            const auto p = corners(t);
            if (sliver(p[0], p[1], p[2], p[3]) > options.max_sliver ||
                skewness(p[0], p[1], p[2], p[3]) > options.max_skewness)
              found.push_back(t);
          }
        },
        [](std::vector<std::size_t>& all, const std::vector<std::size_t>& found) {
          all.insert(all.end(), found.begin(), found.end());
        });
    for (const auto t : filled.poor_tets) {
      const auto* v = &filled.tets[4 * t];
      const auto p = corners(t);
      int on_boundary = 0;
      for (int k = 0; k < 4; ++k)
        if (v[k] < limit) filled.poor_near.push_back(v[k]), ++on_boundary;
      if (on_boundary < 4) continue;
      PoorSpot spot;
      for (int i = 0; i < 4; ++i) {
        for (int k = 0; k < 3; ++k) spot.at[k] += p[i][k] / 4;
        for (int j = i + 1; j < 4; ++j)
          spot.edge += std::hypot(p[i][0] - p[j][0], p[i][1] - p[j][1], p[i][2] - p[j][2]) / 6;
      }
      filled.poor_spots.push_back(spot);
    }
  }
  // Gmsh's sizing: the new edges against the target asked for, at their ends.
  const auto target = node_targets(filled, points, size, threads);
  // The new edges, each tet's in tet order: counted per block, then written in place.
  using Edge = std::pair<std::int32_t, std::int32_t>;
  auto for_new_edges = [&](std::size_t t, auto&& take) {
    const auto* v = &filled.tets[4 * t];
    for (int i = 0; i < 4; ++i)
      for (int j = i + 1; j < 4; ++j)
        if (v[i] >= limit || v[j] >= limit) take(Edge{std::min(v[i], v[j]), std::max(v[i], v[j])});
  };
  std::vector<std::size_t> edge_offset(block_count(filled.num_tets()) + 1, 0);
  parallel_for(threads, filled.num_tets(), [&](std::size_t begin, std::size_t end, std::size_t block) {
    std::size_t count = 0;
    for (std::size_t t = begin; t < end; ++t) for_new_edges(t, [&](const Edge&) { ++count; });
    edge_offset[block + 1] = count;
  });
  for (std::size_t b = 1; b < edge_offset.size(); ++b) edge_offset[b] += edge_offset[b - 1];
  std::vector<Edge> edges(edge_offset.back());
  parallel_for(threads, filled.num_tets(), [&](std::size_t begin, std::size_t end, std::size_t block) {
    std::size_t at = edge_offset[block];
    for (std::size_t t = begin; t < end; ++t) for_new_edges(t, [&](const Edge& e) { edges[at++] = e; });
  });
  const auto figures = size_figures(filled, points, target, options.sigma, threads);
  filled.size_conformity = figures.conformity;
  filled.size_ratio_mean = figures.mean;
  filled.size_ratio_spread = figures.spread;
  filled.sized_tets = figures.tets;
  filled.implied_tets = figures.implied;
  filled.inner_sized_tets = figures.inner_tets;
  sort_by_first_node(edges, static_cast<std::size_t>(limit) + filled.new_points.size(), threads);
  edges.erase(std::unique(edges.begin(), edges.end()), edges.end());
  double sum = 0, squares = 0;
  for (const auto& [a, b] : edges) {
    const Point &p = point(a), &q = point(b);
    const double ratio = std::hypot(p[0] - q[0], p[1] - q[1], p[2] - q[2]) / ((target[a] + target[b]) / 2);
    sum += ratio;
    squares += ratio * ratio;
  }
  filled.new_edges = static_cast<std::int64_t>(edges.size());
  const double count = static_cast<double>(std::max<std::size_t>(edges.size(), 1));
  filled.edge_ratio_mean = sum / count;
  filled.edge_ratio_spread = std::sqrt(std::max(0.0, squares / count - filled.edge_ratio_mean * filled.edge_ratio_mean));
}

void judge_by_target(FilledHole& filled, std::span<const Point> points, const SizeAt& size, double sigma) {
  const auto figures = size_figures(filled, points, node_targets(filled, points, size, 1), sigma, 1);
  filled.size_conformity = figures.conformity;
  filled.implied_tets = figures.implied;
}

std::string quality_text(const FilledHole& filled, const FillOptions& options) {
  char text[160];
  std::snprintf(text, sizeof text, "worst tet of the fill has lambda %.3g, kappa %.3g (limits %g, %g)",
                filled.max_sliver, filled.max_skewness, options.max_sliver, options.max_skewness);
  return text;
}

FillNumbering::FillNumbering(std::span<const Point> points, FilledHole& filled)
    : points_(points), filled_(filled), by_position_(points.size()) {
  for (std::size_t i = 0; i < by_position_.size(); ++i) by_position_[i] = static_cast<std::int32_t>(i);
  std::sort(by_position_.begin(), by_position_.end(), [&](auto a, auto b) { return points_[a] < points_[b]; });
}

std::int32_t FillNumbering::index(const Point& p) {
  const auto it = std::lower_bound(by_position_.begin(), by_position_.end(), p,
                                   [&](std::int32_t i, const Point& q) { return points_[i] < q; });
  if (it != by_position_.end() && points_[*it] == p) return *it;
  filled_.new_points.push_back(p);
  return static_cast<std::int32_t>(points_.size() + filled_.new_points.size() - 1);
}

const char* filler_name(Filler filler) { return filler == Filler::Cgal ? "cgal" : "gmsh"; }

const char* algorithm_name(FillAlgorithm algorithm) { return algorithm == FillAlgorithm::Hxt ? "hxt" : "delaunay"; }

HoleFiller::HoleFiller(FillOptions options) : options_(options), gmsh_(std::make_unique<GmshFiller>(options)) {}

HoleFiller::~HoleFiller() = default;

void HoleFiller::start_stage() const { gmsh_->forget_learned(); }

void HoleFiller::use_threads(int threads) {
  options_.threads = threads;
  gmsh_->use_threads(threads);
}

FilledHole HoleFiller::fill(const HoleBoundary& boundary, std::span<const Point> points, const SizeAt& size,
                            const ReplacedQuality& replaced, bool may_enlarge) const {
  std::string why = "chosen";
  std::optional<FilledHole> poor_cgal;
  if (options_.filler == Filler::Cgal) {
    try {
      auto filled = cgal_fill(boundary, points, size, options_);
      finish_fill(filled, boundary, points, size, options_);
      filled.filler = Filler::Cgal;
      filled.why = "chosen";
      if (within_limits(filled, options_)) return filled;
      // Enlarging around CGAL's poor tets did not help (around the moved demo store: three
      // enlargements, then Gmsh anyway), so a poor CGAL fill goes to Gmsh at once, and the
      // better of the two is kept.
      why = "cgal: quality: " + quality_text(filled, options_);
      poor_cgal = std::move(filled);
    } catch (const BoundaryNotRecovered& e) {
      // Around the moved demo store, one enlargement around its lost interface triangles let
      // CGAL fill the smaller region.
      if (may_enlarge && e.walls_lost == 0) throw FillFailure(std::string("cgal: ") + e.what(), e.near);
      why = std::string("cgal: ") + e.what();
    } catch (const std::exception& e) {  // CGAL's own assertions included
      why = std::string("cgal: ") + e.what();
    }
  }
  try {
    auto filled = gmsh_->fill(boundary, points, size, replaced);
    filled.why = why;
    return poor_cgal ? better_fill(*poor_cgal, filled, options_) : filled;
  } catch (const FillFailure& gmsh) {
    if (poor_cgal) return *poor_cgal;
    if (options_.filler == Filler::Cgal) throw;
    return cgal_after_gmsh(gmsh, boundary, points, size);
  }
}

// The other backend for a hole neither of Gmsh's algorithms filled (on the store separation,
// a hole where HXT failed and Delaunay lost boundary triangles was filled by CGAL). Where
// CGAL loses interface triangles too, their corners are where an enlargement helps: the tets
// around them, not a whole layer around the hole.
FilledHole HoleFiller::cgal_after_gmsh(const FillFailure& gmsh, const HoleBoundary& boundary,
                                       std::span<const Point> points, const SizeAt& size) const {
  const std::string what = gmsh.what();
  try {
    auto filled = cgal_fill(boundary, points, size, options_);
    finish_fill(filled, boundary, points, size, options_);
    filled.filler = Filler::Cgal;
    filled.why = what;
    return filled;
  } catch (const BoundaryNotRecovered& e) {
    throw FillFailure(what + "; cgal: " + e.what(), e.near);
  } catch (const std::exception& e) {  // CGAL's own assertions included
    throw FillFailure(what + "; cgal: " + e.what(), gmsh.near);
  }
}

}  // namespace remesh
