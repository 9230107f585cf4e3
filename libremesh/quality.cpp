#include "quality.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "vector3.hpp"

namespace remesh {

namespace {
using namespace vec;
constexpr double kInf = std::numeric_limits<double>::infinity();
const double kRegularVolumeFactor = std::sqrt(2.0) / 12.0;
}  // namespace

double signed_volume(const Point& a, const Point& b, const Point& c, const Point& d) {
  return dot(sub(b, a), cross(sub(c, a), sub(d, a))) / 6.0;
}

double triangle_min_angle(const Point& a, const Point& b, const Point& c) {
  const Point* p[3] = {&a, &b, &c};
  double smallest = 180.0;
  for (int k = 0; k < 3; ++k) {
    const V u = sub(*p[(k + 1) % 3], *p[k]), w = sub(*p[(k + 2) % 3], *p[k]);
    const double nu = norm(u), nw = norm(w);
    if (nu == 0.0 || nw == 0.0) return 0.0;
    // atan2 of |u x w| and u.w stays accurate for angles near 0 and 180 degrees.
    const double angle = std::atan2(norm(cross(u, w)), dot(u, w)) * 180.0 / kPi;
    smallest = std::min(smallest, angle);
  }
  return smallest;
}

double mean_edge_length(const Point& a, const Point& b, const Point& c, const Point& d) {
  return (norm(sub(b, a)) + norm(sub(c, a)) + norm(sub(d, a)) + norm(sub(c, b)) + norm(sub(d, b)) + norm(sub(d, c))) /
         6.0;
}

double sliver(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double volume = signed_volume(a, b, c, d);
  if (!(volume > 0.0)) return kInf;
  const double mean = mean_edge_length(a, b, c, d);
  return kRegularVolumeFactor * mean * mean * mean / volume;
}

namespace {
// Circumcentre relative to a: solves 2 [u w z]^T x = (|u|^2, |w|^2, |z|^2).
double circumradius(const Point& a, const Point& b, const Point& c, const Point& d) {
  const V u = sub(b, a), w = sub(c, a), z = sub(d, a);
  const V wz = cross(w, z), zu = cross(z, u), uw = cross(u, w);
  const double denominator = 2.0 * dot(u, wz);
  const double uu = dot(u, u), ww = dot(w, w), zz = dot(z, z);
  const V centre = {(uu * wz[0] + ww * zu[0] + zz * uw[0]) / denominator,
                    (uu * wz[1] + ww * zu[1] + zz * uw[1]) / denominator,
                    (uu * wz[2] + ww * zu[2] + zz * uw[2]) / denominator};
  return norm(centre);
}
}  // namespace

double skewness(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double volume = signed_volume(a, b, c, d);
  if (!(volume > 0.0)) return kInf;
  const double edge = circumradius(a, b, c, d) / std::sqrt(3.0 / 8.0);
  return std::cbrt(kRegularVolumeFactor * edge * edge * edge / volume);
}

double radius_ratio(const Point& a, const Point& b, const Point& c, const Point& d) {
  const double volume = signed_volume(a, b, c, d);
  if (!(volume > 0.0)) return 0.0;
  const double area = (norm(cross(sub(b, a), sub(c, a))) + norm(cross(sub(b, a), sub(d, a))) +
                       norm(cross(sub(c, a), sub(d, a))) + norm(cross(sub(c, b), sub(d, b)))) / 2.0;
  const double inradius = 3.0 * volume / area;
  return 3.0 * inradius / circumradius(a, b, c, d);
}

DihedralRange dihedral_angles(const Point& a, const Point& b, const Point& c, const Point& d) {
  // The angle at the edge two faces share is 180 degrees less the angle between their outward
  // normals (all inward for an inverted tet: the same angles), so the smallest and largest
  // come from the largest and smallest cosine: two acos for the tet, where an atan2 per edge
  // cost more than twice as much for results that differ by rounding near flat tets. A face
  // without area makes its edges' angles 0.
  const Point* p[4] = {&a, &b, &c, &d};
  static constexpr int face[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};  // opposite each corner
  V normal[4];
  double length[4];
  for (int i = 0; i < 4; ++i) {
    normal[i] = cross(sub(*p[face[i][1]], *p[face[i][0]]), sub(*p[face[i][2]], *p[face[i][0]]));
    length[i] = norm(normal[i]);
  }
  double lowest = 1, highest = -1;
  for (int k = 0; k < 4; ++k)
    for (int l = k + 1; l < 4; ++l) {
      const double cosine = length[k] > 0 && length[l] > 0
                                ? std::clamp(-dot(normal[k], normal[l]) / (length[k] * length[l]), -1.0, 1.0)
                                : 1.0;
      lowest = std::min(lowest, cosine);
      highest = std::max(highest, cosine);
    }
  return {std::acos(highest) * 180.0 / kPi, std::acos(lowest) * 180.0 / kPi};
}

namespace {

// The least of measure(a, b, c, apex) over apexes g + L (u e1 + v e2 + h n): a 9 x 9 x 8 grid
// over the triangle's box and up to 1.5 L above it, then a 3 x 3 x 3 stencil around the best,
// its step halved five times.
template <class Measure>
double least_over_apexes(const Point& a, const Point& b, const Point& c, const Measure& measure) {
  const double length = std::max({norm(sub(b, a)), norm(sub(c, b)), norm(sub(a, c))});
  const V normal_raw = cross(sub(b, a), sub(c, a));
  const double area2 = norm(normal_raw);
  if (!(area2 > 0) || !(length > 0)) return kInf;
  const V n{normal_raw[0] / area2, normal_raw[1] / area2, normal_raw[2] / area2};
  const V e1 = [&] {
    const V d = sub(b, a);
    const double l = norm(d);
    return V{d[0] / l, d[1] / l, d[2] / l};
  }();
  const V e2 = cross(n, e1);
  const Point g{(a[0] + b[0] + c[0]) / 3, (a[1] + b[1] + c[1]) / 3, (a[2] + b[2] + c[2]) / 3};
  auto at = [&](double u, double v, double h) {  // h > 0: the side a b c turns positive to
    return measure(a, b, c,
                   Point{g[0] + length * (u * e1[0] + v * e2[0] + h * n[0]),
                         g[1] + length * (u * e1[1] + v * e2[1] + h * n[1]),
                         g[2] + length * (u * e1[2] + v * e2[2] + h * n[2])});
  };
  double best = kInf, bu = 0, bv = 0, bh = 0.5;
  for (int i = -4; i <= 4; ++i)
    for (int j = -4; j <= 4; ++j)
      for (int k = 0; k < 8; ++k)
        if (const double q = at(0.125 * i, 0.125 * j, 0.1 + 0.2 * k); q < best) best = q, bu = 0.125 * i, bv = 0.125 * j, bh = 0.1 + 0.2 * k;
  for (double step = 0.0625; step > 0.002; step /= 2) {
    const double cu = bu, cv = bv, ch = bh;
    for (int i = -1; i <= 1; ++i)
      for (int j = -1; j <= 1; ++j)
        for (int k = -1; k <= 1; ++k) {
          const double h = ch + step * k;
          if (h <= 0) continue;
          if (const double q = at(cu + step * i, cv + step * j, h); q < best) best = q, bu = cu + step * i, bv = cv + step * j, bh = h;
        }
  }
  return best;
}

}  // namespace

double best_badness_on(const Point& a, const Point& b, const Point& c, double max_sliver, double max_skewness) {
  return least_over_apexes(a, b, c, [&](const Point& p, const Point& q, const Point& r, const Point& s) {
    return std::max(sliver(p, q, r, s) / max_sliver, skewness(p, q, r, s) / max_skewness);
  });
}

}  // namespace remesh
