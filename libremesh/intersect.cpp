#include "intersect.hpp"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>
#include <CGAL/Mpzf.h>

#include <algorithm>
#include <cmath>
#include <tuple>

#include "mesh.hpp"

namespace remesh {

namespace {

// Sums and products of doubles, exactly: all a determinant of coordinate differences needs.
using Exact = CGAL::Mpzf;

// det(p - q, u1 - u0, v1 - v0) exactly: its sign says on which side of the plane through q with
// normal (u1 - u0) x (v1 - v0) the point p lies.
Exact exact_side_determinant(const Point& p, const Point& q, const Point& u0, const Point& u1, const Point& v0,
                             const Point& v1) {
  Exact a[3], u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = Exact(p[k]) - Exact(q[k]);
    u[k] = Exact(u1[k]) - Exact(u0[k]);
    v[k] = Exact(v1[k]) - Exact(v0[k]);
  }
  return a[0] * (u[1] * v[2] - u[2] * v[1]) - a[1] * (u[0] * v[2] - u[2] * v[0]) + a[2] * (u[0] * v[1] - u[1] * v[0]);
}

// Shewchuk's bound for orient3d evaluated in doubles from rounded coordinate differences,
// (7 + 56 eps) eps times the permanent, rounded up: beyond it the double's sign is exact.
constexpr double kSideErrorBound = 7.8e-16;

// A candidate separating direction (u1 - u0) x (v1 - v0), with its cofactors in doubles, so
// that the sign of each det(p - q, u, v) costs a dot product and, only when that is too close
// to zero to trust, exact arithmetic (interval arithmetic on every sign slowed the walk).
struct Direction {
  const Point &u0, &u1, &v0, &v1;
  double cofactor[3], magnitude[3];
  Direction(const Point& u0_, const Point& u1_, const Point& v0_, const Point& v1_) : u0(u0_), u1(u1_), v0(v0_), v1(v1_) {
    double u[3], v[3];
    for (int k = 0; k < 3; ++k) u[k] = u1[k] - u0[k], v[k] = v1[k] - v0[k];
    cofactor[0] = u[1] * v[2] - u[2] * v[1];
    cofactor[1] = u[0] * v[2] - u[2] * v[0];
    cofactor[2] = u[0] * v[1] - u[1] * v[0];
    magnitude[0] = std::abs(u[1] * v[2]) + std::abs(u[2] * v[1]);
    magnitude[1] = std::abs(u[0] * v[2]) + std::abs(u[2] * v[0]);
    magnitude[2] = std::abs(u[0] * v[1]) + std::abs(u[1] * v[0]);
  }
  int side(const Point& p, const Point& q) const {
    const double a[3] = {p[0] - q[0], p[1] - q[1], p[2] - q[2]};
    const double det = a[0] * cofactor[0] - a[1] * cofactor[1] + a[2] * cofactor[2];
    const double permanent =
        std::abs(a[0]) * magnitude[0] + std::abs(a[1]) * magnitude[1] + std::abs(a[2]) * magnitude[2];
    const double bound = kSideErrorBound * permanent;
    if (det > bound) return 1;
    if (det < -bound) return -1;
    if (zero_by_construction(p, q)) return 0;
    return static_cast<int>(CGAL::sign(exact_side_determinant(p, q, u0, u1, v0, v1)));
  }
  // Whether p - q lies in the span of the two edges because of which corners the points are:
  // the tets of a pair tested by the walk share corners, so most determinants too close to
  // zero for the filter are zero this way, and need no exact arithmetic.
  bool zero_by_construction(const Point& p, const Point& q) const {
    auto on = [](const Point& x, const Point& e0, const Point& e1) { return x == e0 || x == e1; };
    if (p == q) return true;
    const bool p_on_u = on(p, u0, u1), q_on_u = on(q, u0, u1), p_on_v = on(p, v0, v1), q_on_v = on(q, v0, v1);
    if ((p_on_u && q_on_u) || (p_on_v && q_on_v)) return true;  // p - q is 0 or +-u or +-v
    // Edges with a common end span the plane of their three ends, which holds p and q.
    const bool hinged = on(u0, v0, v1) || on(u1, v0, v1);
    return hinged && (p_on_u || p_on_v) && (q_on_u || q_on_v);
  }
};

// Is (u1 - u0) x (v1 - v0) exactly the zero vector (parallel edges)? Then it is no direction.
bool zero_axis(const Point& u0, const Point& u1, const Point& v0, const Point& v1) {
  Exact u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    u[k] = Exact(u1[k]) - Exact(u0[k]);
    v[k] = Exact(v1[k]) - Exact(v0[k]);
  }
  return u[1] * v[2] - u[2] * v[1] == 0 && u[2] * v[0] - u[0] * v[2] == 0 && u[0] * v[1] - u[1] * v[0] == 0;
}

// Does the direction (u1 - u0) x (v1 - v0) separate the tets (touching allowed)? All
// differences b_j - a_i must project with one sign (or zero).
bool separates(const TetPoints& a, const TetPoints& b, const Point& u0, const Point& u1, const Point& v0,
               const Point& v1) {
  const Direction direction(u0, u1, v0, v1);
  bool some_positive = false, some_negative = false;
  for (const auto& p : b)
    for (const auto& q : a) {
      const int s = direction.side(p, q);
      some_positive = some_positive || s > 0;
      some_negative = some_negative || s < 0;
      if (some_positive && some_negative) return false;
    }
  return !(some_positive == false && some_negative == false && zero_axis(u0, u1, v0, v1));
}

constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};

}  // namespace

bool boxes_apart(const TetPoints& a, const TetPoints& b) {
  for (int k = 0; k < 3; ++k) {
    double amin = a[0][k], amax = a[0][k], bmin = b[0][k], bmax = b[0][k];
    for (int v = 1; v < 4; ++v) {
      amin = std::min(amin, a[v][k]);
      amax = std::max(amax, a[v][k]);
      bmin = std::min(bmin, b[v][k]);
      bmax = std::max(bmax, b[v][k]);
    }
    if (amax <= bmin || bmax <= amin) return true;
  }
  return false;
}

bool tets_overlap(const TetPoints& a, const TetPoints& b) {
  if (boxes_apart(a, b)) return false;  // the common quick exit
  // Face neighbours, the walk's commonest pair: they overlap exactly when their fourth
  // vertices lie strictly on the same side of the common face.
  int shared = 0, a_apex = -1, b_apex = -1;
  for (int i = 0; i < 4; ++i) {
    bool common = false;
    for (int j = 0; j < 4; ++j) common = common || a[i] == b[j];
    if (common)
      ++shared;
    else
      a_apex = i;
  }
  if (shared == 3) {
    for (int j = 0; j < 4; ++j) {
      bool common = false;
      for (int i = 0; i < 4; ++i) common = common || a[i] == b[j];
      if (!common) b_apex = j;
    }
    const Point& f0 = a[kTetFaces[a_apex][0]];
    const Point& f1 = a[kTetFaces[a_apex][1]];
    const Point& f2 = a[kTetFaces[a_apex][2]];
    const Direction face(f0, f1, f0, f2);
    const int sa = face.side(a[a_apex], f0), sb = face.side(b[b_apex], f0);
    if (sa != 0 && sb != 0) return sa == sb;
  }
  // A face plane separates when the other tet lies wholly on its outer side (or on it). The
  // same signs show a vertex strictly inside the other tet, which proves the overlap without
  // the edge directions (a good part of the pairs tested overlap, and those would pay all 36
  // edge directions).
  bool vertex_inside = false;
  int sides[2][4][4] = {};  // [which][face][vertex of other]: +1 inner, -1 outer, 0 on
  int which = -1;
  for (const auto& [t, other] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    ++which;
    int inside[4] = {0, 0, 0, 0};  // faces of t that see each vertex of `other` on their inner side
    bool flat = false;
    for (int f = 0; f < 4; ++f) {
      const Point &p = (*t)[kTetFaces[f][0]], &q = (*t)[kTetFaces[f][1]], &r = (*t)[kTetFaces[f][2]];
      // side(x, p) is the sign of det(x - p, q - p, r - p), orientation(p, q, r, x): the
      // face's normal is computed once for the five points tested against it.
      const Direction face(p, q, p, r);
      const int inner = face.side((*t)[f], p);
      if (inner == 0) {  // a flat tet: its plane is still a direction to try
        if (separates(a, b, p, q, p, r)) return false;
        flat = true;
        continue;
      }
      bool apart = true;
      for (int x = 0; x < 4; ++x) {
        const int side = face.side((*other)[x], p);
        sides[which][f][x] = side == 0 ? 0 : (side == inner ? 1 : -1);
        apart = apart && side != inner;
        inside[x] += side == inner;
      }
      if (apart) return false;
    }
    for (int x = 0; x < 4 && !flat; ++x) vertex_inside = vertex_inside || inside[x] == 4;
  }
  if (vertex_inside) return true;
  // An edge of one tet through the inside of a face of the other (its ends strictly on either
  // side of the face's plane, the line strictly inside the triangle) puts points of that edge
  // inside the other tet: overlap, again without the edge directions (on the demo's walk,
  // every overlapping pair without a vertex inside was found so).
  which = -1;
  for (const auto& [t, other] : {std::pair{&a, &b}, std::pair{&b, &a}}) {
    ++which;
    for (int f = 0; f < 4; ++f) {
      const Point &p = (*t)[kTetFaces[f][0]], &q = (*t)[kTetFaces[f][1]], &r = (*t)[kTetFaces[f][2]];
      for (const auto& e : kEdges) {
        const int s0 = sides[which][f][e[0]], s1 = sides[which][f][e[1]];
        if (s0 == 0 || s0 != -s1) continue;
        const Point &x = (*other)[e[0]], &y = (*other)[e[1]];
        const int o1 = orientation(x, y, p, q);
        if (o1 == 0) continue;
        if (orientation(x, y, q, r) != o1 || orientation(x, y, r, p) != o1) continue;
        return true;
      }
    }
  }
  for (const auto& ea : kEdges)
    for (const auto& eb : kEdges)
      if (separates(a, b, a[ea[0]], a[ea[1]], b[eb[0]], b[eb[1]])) return false;
  return true;
}

namespace {

using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 cgal(const Point& p) { return {p[0], p[1], p[2]}; }

// Two triangles of a surface given by their corners' indices: do they meet beyond what they
// share? Sharing an edge, they overlap only if coplanar with the free corners on one side.
// Sharing one corner v, the intersection (if more than v) is a segment from v that ends on an
// edge opposite v of one of them, so testing each opposite edge against the other triangle
// decides. Sharing nothing, any contact counts.
bool improper_contact(std::span<const Point> points, const std::int32_t* a, const std::int32_t* b) {
  int shared = 0, a_shared[3] = {0, 0, 0}, b_shared[3] = {0, 0, 0};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (a[i] == b[j]) {
        ++shared;
        a_shared[i] = 1;
        b_shared[j] = 1;
      }
  auto p = [&](std::int32_t i) { return cgal(points[static_cast<std::size_t>(i)]); };
  if (shared == 3) return true;
  if (shared == 2) {
    int free_a = 0, free_b = 0, e0 = -1, e1 = -1;
    for (int i = 0; i < 3; ++i) {
      if (!a_shared[i]) free_a = i;
      if (!b_shared[i]) free_b = i;
    }
    for (int i = 0; i < 3; ++i)
      if (a_shared[i]) (e0 < 0 ? e0 : e1) = i;
    const auto q0 = p(a[e0]), q1 = p(a[e1]), fa = p(a[free_a]), fb = p(b[free_b]);
    if (CGAL::orientation(q0, q1, fa, fb) != CGAL::COPLANAR) return false;
    return CGAL::coplanar_orientation(q0, q1, fa, fb) == CGAL::POSITIVE;
  }
  if (shared == 1) {
    std::int32_t ra[2], rb[2];
    for (int i = 0, ka = 0, kb = 0; i < 3; ++i) {
      if (!a_shared[i]) ra[ka++] = a[i];
      if (!b_shared[i]) rb[kb++] = b[i];
    }
    const Kernel::Triangle_3 ta(p(a[0]), p(a[1]), p(a[2])), tb(p(b[0]), p(b[1]), p(b[2]));
    return CGAL::do_intersect(Kernel::Segment_3(p(ra[0]), p(ra[1])), tb) ||
           CGAL::do_intersect(Kernel::Segment_3(p(rb[0]), p(rb[1])), ta);
  }
  return CGAL::do_intersect(Kernel::Triangle_3(p(a[0]), p(a[1]), p(a[2])),
                            Kernel::Triangle_3(p(b[0]), p(b[1]), p(b[2])));
}

// Axis-aligned bounds of a triangle.
struct Bounds {
  double lo[3], hi[3];
};

// Pairs of boxes that meet (touching counts), by a uniform grid of cells about the median
// triangle's size, coarsened while there are more cells than two per triangle or the triangles
// would fill more than 16 cells each on average: CGAL's box_self_intersection_d was most of the
// check, where most boxes meet only their neighbours'. A pair is found in the one cell holding
// the low corner of the boxes' common part, so once.
class BoxGrid {
 public:
  BoxGrid(const std::vector<Bounds>& bounds, std::vector<double> extents) : bounds_(bounds) {
    const std::size_t count = bounds.size();
    for (int k = 0; k < 3; ++k) {
      lo_[k] = bounds[0].lo[k];
      hi_[k] = bounds[0].hi[k];
      for (const auto& b : bounds) lo_[k] = std::min(lo_[k], b.lo[k]), hi_[k] = std::max(hi_[k], b.hi[k]);
    }
    std::nth_element(extents.begin(), extents.begin() + static_cast<std::ptrdiff_t>(count / 2), extents.end());
    cell_ = std::max(extents[count / 2], 1e-300);
    while (true) {
      double total = 1;
      for (int k = 0; k < 3; ++k) total *= std::floor((hi_[k] - lo_[k]) / cell_) + 1;
      if (total <= 2.0 * static_cast<double>(count)) {
        for (int k = 0; k < 3; ++k) cells_[k] = static_cast<int>((hi_[k] - lo_[k]) / cell_) + 1;
        if (entries() <= 16 * count) break;
      }
      cell_ *= 2;
    }
    fill_rows();
  }

  // Calls meet(i, j), i < j, for every pair of meeting boxes, cell by cell, until it returns false.
  template <class Meet>
  void each_meeting_pair(Meet&& meet) {
    for (std::size_t c = 0; c + 1 < offset_.size(); ++c) {
      const auto first = items_.begin() + offset_[c], last = items_.begin() + offset_[c + 1];
      if (last - first < 2) continue;
      std::sort(first, last, [&](std::int32_t x, std::int32_t y) {
        return std::tie(bounds_[x].lo[0], x) < std::tie(bounds_[y].lo[0], y);
      });
      const int ci = static_cast<int>(c % static_cast<std::size_t>(cells_[0]));
      const int cj = static_cast<int>(c / static_cast<std::size_t>(cells_[0]) % static_cast<std::size_t>(cells_[1]));
      const int ck = static_cast<int>(c / (static_cast<std::size_t>(cells_[0]) * static_cast<std::size_t>(cells_[1])));
      for (auto x = first; x != last; ++x)
        for (auto y = x + 1; y != last && bounds_[*y].lo[0] <= bounds_[*x].hi[0]; ++y) {
          const auto &bx = bounds_[*x], &by = bounds_[*y];
          if (bx.lo[1] > by.hi[1] || by.lo[1] > bx.hi[1] || bx.lo[2] > by.hi[2] || by.lo[2] > bx.hi[2]) continue;
          if (cell_of(std::max(bx.lo[0], by.lo[0]), 0) != ci || cell_of(std::max(bx.lo[1], by.lo[1]), 1) != cj ||
              cell_of(std::max(bx.lo[2], by.lo[2]), 2) != ck)
            continue;  // found in the cell of their common part's low corner
          if (!meet(std::min(*x, *y), std::max(*x, *y))) return;
        }
    }
  }

 private:
  int cell_of(double x, int k) const { return std::clamp(static_cast<int>((x - lo_[k]) / cell_), 0, cells_[k] - 1); }

  std::size_t cell_index(int i, int j, int k) const {
    return (static_cast<std::size_t>(k) * static_cast<std::size_t>(cells_[1]) + static_cast<std::size_t>(j)) *
               static_cast<std::size_t>(cells_[0]) +
           static_cast<std::size_t>(i);
  }

  // Cell entries of all boxes at the current cell size.
  std::size_t entries() const {
    std::size_t total = 0;
    for (const auto& b : bounds_) {
      std::size_t n = 1;
      for (int k = 0; k < 3; ++k) n *= static_cast<std::size_t>(cell_of(b.hi[k], k) - cell_of(b.lo[k], k) + 1);
      total += n;
    }
    return total;
  }

  // The cells' triangles as compressed rows: counted, then placed.
  void fill_rows() {
    offset_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2] + 1, 0);
    for (int pass = 0; pass < 2; ++pass) {
      std::vector<std::int64_t> cursor;
      if (pass == 1) {
        for (std::size_t c = 1; c < offset_.size(); ++c) offset_[c] += offset_[c - 1];
        items_.resize(static_cast<std::size_t>(offset_.back()));
        cursor.assign(offset_.begin(), offset_.end() - 1);
      }
      for (std::size_t t = 0; t < bounds_.size(); ++t) {
        const auto& b = bounds_[t];
        for (int k = cell_of(b.lo[2], 2); k <= cell_of(b.hi[2], 2); ++k)
          for (int j = cell_of(b.lo[1], 1); j <= cell_of(b.hi[1], 1); ++j)
            for (int i = cell_of(b.lo[0], 0); i <= cell_of(b.hi[0], 0); ++i) {
              const auto c = cell_index(i, j, k);
              if (pass == 0)
                ++offset_[c + 1];
              else
                items_[static_cast<std::size_t>(cursor[c]++)] = static_cast<std::int32_t>(t);
            }
      }
    }
  }

  const std::vector<Bounds>& bounds_;
  double lo_[3], hi_[3], cell_ = 0;
  int cells_[3] = {1, 1, 1};
  std::vector<std::int64_t> offset_;
  std::vector<std::int32_t> items_;
};

}  // namespace

std::vector<std::pair<std::int32_t, std::int32_t>> surface_self_intersections(std::span<const Point> points,
                                                                            std::span<const std::int32_t> triangles,
                                                                            std::size_t limit) {
  std::vector<std::pair<std::int32_t, std::int32_t>> found;
  const std::size_t count = triangles.size() / 3;
  // Degenerate triangles first (a triangle paired with itself), and every triangle's box.
  std::vector<Bounds> bounds(count);
  std::vector<double> extents(count);
  for (std::size_t t = 0; t < count && found.size() < limit; ++t) {
    const auto* v = &triangles[3 * t];
    const Point &a = points[v[0]], &b = points[v[1]], &c = points[v[2]];
    if (CGAL::collinear(cgal(a), cgal(b), cgal(c)))
      found.emplace_back(static_cast<std::int32_t>(t), static_cast<std::int32_t>(t));
    double extent = 0;
    for (int k = 0; k < 3; ++k) {
      bounds[t].lo[k] = std::min({a[k], b[k], c[k]});
      bounds[t].hi[k] = std::max({a[k], b[k], c[k]});
      extent = std::max(extent, bounds[t].hi[k] - bounds[t].lo[k]);
    }
    extents[t] = extent;
  }
  if (found.size() >= limit || count < 2) return found;
  BoxGrid(bounds, std::move(extents)).each_meeting_pair([&](std::int32_t i, std::int32_t j) {
    const auto* ti = &triangles[3 * static_cast<std::size_t>(i)];
    if (improper_contact(points, ti, &triangles[3 * static_cast<std::size_t>(j)])) found.emplace_back(i, j);
    return found.size() < limit;
  });
  std::sort(found.begin(), found.end());
  return found;
}

}  // namespace remesh
