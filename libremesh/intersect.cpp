#include "intersect.hpp"

#include <CGAL/Mpzf.h>
#include <CGAL/Interval_nt.h>

#include <algorithm>

namespace remesh {

namespace {

using Interval = CGAL::Interval_nt<false>;
// Sums and products of doubles, exactly: all a determinant of coordinate differences needs.
using Exact = CGAL::Mpzf;

// det(p - q, u1 - u0, v1 - v0) in the number type T: its sign says on which side of the plane
// through q with normal (u1 - u0) x (v1 - v0) the point p lies.
template <class T>
T side_determinant(const Point& p, const Point& q, const Point& u0, const Point& u1, const Point& v0, const Point& v1) {
  T a[3], u[3], v[3];
  for (int k = 0; k < 3; ++k) {
    a[k] = T(p[k]) - T(q[k]);
    u[k] = T(u1[k]) - T(u0[k]);
    v[k] = T(v1[k]) - T(v0[k]);
  }
  return a[0] * (u[1] * v[2] - u[2] * v[1]) - a[1] * (u[0] * v[2] - u[2] * v[0]) + a[2] * (u[0] * v[1] - u[1] * v[0]);
}

// The sign of that determinant: interval arithmetic first, exact arithmetic when the interval
// straddles zero. Needs the rounding mode Interval::Protector sets (tets_overlap holds one).
int side(const Point& p, const Point& q, const Point& u0, const Point& u1, const Point& v0, const Point& v1) {
  const Interval d = side_determinant<Interval>(p, q, u0, u1, v0, v1);
  if (d.inf() > 0) return 1;
  if (d.sup() < 0) return -1;
  if (d.inf() == 0 && d.sup() == 0) return 0;  // a shared vertex: exactly zero
  return static_cast<int>(CGAL::sign(side_determinant<Exact>(p, q, u0, u1, v0, v1)));
}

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
  bool some_positive = false, some_negative = false;
  for (const auto& p : b)
    for (const auto& q : a) {
      const int s = side(p, q, u0, u1, v0, v1);
      some_positive = some_positive || s > 0;
      some_negative = some_negative || s < 0;
      if (some_positive && some_negative) return false;
    }
  return !(some_positive == false && some_negative == false && zero_axis(u0, u1, v0, v1));
}

constexpr int kEdges[6][2] = {{0, 1}, {0, 2}, {0, 3}, {1, 2}, {1, 3}, {2, 3}};
constexpr int kFaces[4][3] = {{1, 2, 3}, {0, 3, 2}, {0, 1, 3}, {0, 2, 1}};

}  // namespace

bool tets_overlap(const TetPoints& a, const TetPoints& b) {
  // Boxes apart (touching allowed): exact on double coordinates, and the common quick exit.
  for (int k = 0; k < 3; ++k) {
    double amin = a[0][k], amax = a[0][k], bmin = b[0][k], bmax = b[0][k];
    for (int v = 1; v < 4; ++v) {
      amin = std::min(amin, a[v][k]);
      amax = std::max(amax, a[v][k]);
      bmin = std::min(bmin, b[v][k]);
      bmax = std::max(bmax, b[v][k]);
    }
    if (amax <= bmin || bmax <= amin) return false;
  }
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
    const Point& f0 = a[kFaces[a_apex][0]];
    const Point& f1 = a[kFaces[a_apex][1]];
    const Point& f2 = a[kFaces[a_apex][2]];
    const int sa = orientation(f0, f1, f2, a[a_apex]), sb = orientation(f0, f1, f2, b[b_apex]);
    if (sa != 0 && sb != 0) return sa == sb;
  }
  // A face plane separates when the other tet lies wholly on its outer side (or on it).
  for (const auto& [t, other] : {std::pair{&a, &b}, std::pair{&b, &a}})
    for (int f = 0; f < 4; ++f) {
      const Point &p = (*t)[kFaces[f][0]], &q = (*t)[kFaces[f][1]], &r = (*t)[kFaces[f][2]];
      const int inner = orientation(p, q, r, (*t)[f]);
      if (inner == 0) {  // a flat tet: its plane is still a direction to try
        const Interval::Protector protect;
        if (separates(a, b, p, q, p, r)) return false;
        continue;
      }
      bool apart = true;
      for (const auto& x : *other) apart = apart && orientation(p, q, r, x) != inner;
      if (apart) return false;
    }
  const Interval::Protector protect;
  for (const auto& ea : kEdges)
    for (const auto& eb : kEdges)
      if (separates(a, b, a[ea[0]], a[ea[1]], b[eb[0]], b[eb[1]])) return false;
  return true;
}

}  // namespace remesh
