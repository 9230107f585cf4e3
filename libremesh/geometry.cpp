#include "geometry.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "error.hpp"
#include "gmsh_session.hpp"
#include "vector3.hpp"

namespace remesh {

using namespace vec;

namespace {

// A .geo file is a script: it may set any option, and the hole fills rely on theirs (sizes from
// the callback only, no terminal output). These are put back after reading.
constexpr const char* kKeptOptions[] = {
    "General.Terminal",           "General.Verbosity",
    "General.NumThreads",         "Mesh.Algorithm",
    "Mesh.Algorithm3D",           "Mesh.Optimize",
    "Mesh.OptimizeThreshold",     "Mesh.MeshSizeFromPoints",
    "Mesh.MeshSizeFromCurvature", "Mesh.MeshSizeExtendFromBoundary",
    "Mesh.MeshSizeMin",           "Mesh.MeshSizeMax",
    "Mesh.MeshSizeFactor",        "Mesh.MeshOnlyVisible",
    "Mesh.MeshOnlyEmpty",
};

// Puts Gmsh's options back as they were when the scope began.
class KeptOptions {
 public:
  explicit KeptOptions(std::span<const char* const> names) : names_(names) {
    for (const char* name : names_) {
      double value = 0;
      gmsh::option::getNumber(name, value);
      values_.push_back(value);
    }
  }
  ~KeptOptions() {
    try {
      for (std::size_t k = 0; k < names_.size(); ++k) gmsh::option::setNumber(names_[k], values_[k]);
    } catch (...) {
    }
  }
  KeptOptions(const KeptOptions&) = delete;
  KeptOptions& operator=(const KeptOptions&) = delete;

 private:
  std::span<const char* const> names_;
  std::vector<double> values_;
};

// Makes the geometry's model current for its scope, the one before it again afterwards.
class CurrentModel {
 public:
  explicit CurrentModel(const std::string& name) {
    gmsh::model::getCurrent(previous_);
    gmsh::model::setCurrent(name);
  }
  ~CurrentModel() {
    try {
      gmsh::model::setCurrent(previous_);
    } catch (...) {
    }
  }

 private:
  std::string previous_;
};

// Samples of a face: a grid in its parameters, this many apart at most (in 3D, relative to the
// face's box), within these counts; a curve's polyline: split until a chord is this close to
// the curve relative to its length, within this count. Bounded either way.
constexpr double kFaceSpacing = 1.0 / 48;
constexpr int kFirstGrid = 17, kMostGrid = 257, kMostFaceSamples = 16384;
constexpr double kChordError = 1e-3;
constexpr std::size_t kFirstCurveSamples = 65, kMostCurveSamples = 4097;
// Gauss-Newton steps, and halvings of a step that does not bring the point nearer.
constexpr int kSteps = 24, kHalvings = 8;

double clamp(double x, double lo, double hi) { return x < lo ? lo : x > hi ? hi : x; }

std::vector<double> values(int dim, int tag, const std::vector<double>& parameters) {
  std::vector<double> xyz;
  gmsh::model::getValue(dim, tag, parameters, xyz);
  if (xyz.size() != parameters.size() / static_cast<std::size_t>(dim) * 3) throw std::runtime_error("no value");
  return xyz;
}

Point value(int dim, int tag, const std::vector<double>& parameters) {
  const auto xyz = values(dim, tag, parameters);
  return {xyz[0], xyz[1], xyz[2]};
}

std::size_t nearest_sample(std::span<const Point> samples, const Point& q) {
  std::size_t best = 0;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const double dx = samples[i][0] - q[0], dy = samples[i][1] - q[1], dz = samples[i][2] - q[2];
    if (const double d2 = dx * dx + dy * dy + dz * dz; d2 < best_d2) best_d2 = d2, best = i;
  }
  return best;
}

}  // namespace

Geometry::Geometry(const std::filesystem::path& file)
    : file_(file), model_("geometry"), session_(std::make_unique<GmshSession>()) {
  if (!std::filesystem::is_regular_file(file)) throw Error(file.string() + ": no such file");
  std::string previous;
  gmsh::model::getCurrent(previous);
  gmsh::model::add(model_);
  GmshSession::clear_log();
  std::string failure;
  {
    const KeptOptions kept(kKeptOptions);
    try {
      gmsh::option::setNumber("General.Verbosity", 1);
      gmsh::open(file.string());
    } catch (const std::string& e) {
      failure = e;
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (failure.empty()) failure = GmshSession::first_error();
  }
  // gmsh::open reads into the current model, which it may have replaced: find ours again.
  std::string current;
  gmsh::model::getCurrent(current);
  model_ = current;
  if (failure.empty()) {
    try {
      read_entities();
    } catch (const std::string& e) {
      failure = e;
    } catch (const std::exception& e) {
      failure = e.what();
    }
    if (failure.empty() && faces_.empty()) failure = "it has no surface";
  }
  if (!previous.empty() && previous != model_) gmsh::model::setCurrent(previous);
  if (!failure.empty()) {
    try {
      CurrentModel scope(model_);
      gmsh::model::remove();
    } catch (...) {
    }
    throw Error(file.string() + ": cannot be read as geometry: " + failure);
  }
  GmshSession::keep_model(true);
}

void Geometry::read_entities() {
  auto& [lo, hi] = extent_;
  gmsh::model::getBoundingBox(-1, -1, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  size_ = distance(lo, hi);
  auto box_of = [](int dim, int tag) {
    Box box;
    gmsh::model::getBoundingBox(dim, tag, box.lo[0], box.lo[1], box.lo[2], box.hi[0], box.hi[1], box.hi[2]);
    return box;
  };
  gmsh::vectorpair entities;
  gmsh::model::getEntities(entities, 2);
  for (const auto& [dim, tag] : entities) {
    Face f;
    f.tag = tag;
    std::vector<double> min, max;
    try {  // a face without a parametrisation is left to the mesh's own triangles
      gmsh::model::getParametrizationBounds(2, tag, min, max);
    } catch (...) {
      continue;
    }
    if (min.size() != 2 || max.size() != 2 || !std::isfinite(min[0] + min[1] + max[0] + max[1])) continue;
    f.lo = {min[0], min[1]};
    f.hi = {max[0], max[1]};
    f.box = box_of(2, tag);
    std::string type;
    gmsh::model::getType(2, tag, type);
    if (type == "Plane") {
      const std::vector<double> middle{(min[0] + max[0]) / 2, (min[1] + max[1]) / 2};
      std::vector<double> normal;
      gmsh::model::getNormal(tag, middle, normal);
      const Point at = value(2, tag, middle);
      f.scale_free = normal.size() == 3 && std::abs(dot({normal[0], normal[1], normal[2]}, at)) <= 1e-9 * size_;
    }
    std::vector<int> up, down;
    gmsh::model::getAdjacencies(2, tag, up, down);
    for (int c : down) f.curves.push_back(std::abs(c));
    faces_.push_back(std::move(f));
  }
  std::sort(faces_.begin(), faces_.end(), [](const Face& a, const Face& b) { return a.tag < b.tag; });
  for (const auto& f : faces_) face_tags_.push_back(f.tag);
  gmsh::model::getEntities(entities, 1);
  for (const auto& [dim, tag] : entities) {
    Curve c;
    c.tag = tag;
    std::vector<double> min, max;
    try {
      gmsh::model::getParametrizationBounds(1, tag, min, max);
    } catch (...) {
      continue;
    }
    if (min.size() != 1 || max.size() != 1 || !std::isfinite(min[0] + max[0]) || !(max[0] > min[0])) continue;
    c.lo = min[0], c.hi = max[0];
    c.box = box_of(1, tag);
    curves_.push_back(std::move(c));
  }
  std::sort(curves_.begin(), curves_.end(), [](const Curve& a, const Curve& b) { return a.tag < b.tag; });
  gmsh::vectorpair groups;
  gmsh::model::getPhysicalGroups(groups, 2);
  for (const auto& [dim, tag] : groups) {
    std::vector<int> surfaces;
    gmsh::model::getEntitiesForPhysicalGroup(2, tag, surfaces);
    std::vector<int> known;
    for (int s : surfaces)
      if (std::binary_search(face_tags_.begin(), face_tags_.end(), s)) known.push_back(s);
    groups_[tag] = known;
  }
  patch_faces_ = groups_;
}

Geometry::~Geometry() {
  GmshSession::keep_model(false);
  try {
    gmsh::model::setCurrent(model_);
    gmsh::model::remove();
  } catch (...) {
  }
}

void Geometry::assign(double scale, std::map<std::int32_t, std::vector<int>> patch_faces) {
  if (!(scale > 0) || !std::isfinite(scale)) throw Error(file_.string() + ": the CAD scale must be positive");
  scale_ = scale;
  patch_faces_ = std::move(patch_faces);
  shared_curves_.clear();
}

double Geometry::Box::distance(const Point& p) const {
  double d2 = 0;
  for (int k = 0; k < 3; ++k) {
    const double out = std::max({lo[k] - p[k], p[k] - hi[k], 0.0});
    d2 += out * out;
  }
  return std::sqrt(d2);
}

const Geometry::Face& Geometry::face(int tag) const {
  const auto it = std::lower_bound(faces_.begin(), faces_.end(), tag, [](const Face& f, int t) { return f.tag < t; });
  if (it == faces_.end() || it->tag != tag) throw Error(file_.string() + ": no face " + std::to_string(tag));
  return *it;
}

std::array<Point, 2> Geometry::box(int tag) const {
  const Face& f = face(tag);
  return {to_mesh(f.box.lo), to_mesh(f.box.hi)};
}

const Geometry::Curve* Geometry::find_curve(int tag) const {
  const auto it =
      std::lower_bound(curves_.begin(), curves_.end(), tag, [](const Curve& c, int t) { return c.tag < t; });
  return it == curves_.end() || it->tag != tag ? nullptr : &*it;
}

const Geometry::Curve& Geometry::curve(int tag) const {
  if (const Curve* c = find_curve(tag)) return *c;
  throw Error(file_.string() + ": no curve " + std::to_string(tag));
}

void Geometry::sample(const Face& f) const {
  if (!f.samples.empty()) return;
  auto grid = [&](int nu, int nv) {
    std::vector<double> uv;
    uv.reserve(2 * static_cast<std::size_t>(nu * nv));
    for (int j = 0; j < nv; ++j)
      for (int i = 0; i < nu; ++i)
        uv.insert(uv.end(),
                  {f.lo[0] + (f.hi[0] - f.lo[0]) * i / (nu - 1), f.lo[1] + (f.hi[1] - f.lo[1]) * j / (nv - 1)});
    return uv;
  };
  int nu = kFirstGrid, nv = kFirstGrid;
  auto uv = grid(nu, nv);
  auto xyz = values(2, f.tag, uv);
  auto at = [&](int i, int j) {
    const std::size_t k = 3 * static_cast<std::size_t>(j * nu + i);
    return Point{xyz[k], xyz[k + 1], xyz[k + 2]};
  };
  // As many samples along each parameter as its longest iso-line needs at the spacing.
  double along_u = 0, along_v = 0;
  for (int j = 0; j < nv; ++j) {
    double length = 0;
    for (int i = 1; i < nu; ++i) length += distance(at(i - 1, j), at(i, j));
    along_u = std::max(along_u, length);
  }
  for (int i = 0; i < nu; ++i) {
    double length = 0;
    for (int j = 1; j < nv; ++j) length += distance(at(i, j - 1), at(i, j));
    along_v = std::max(along_v, length);
  }
  const double spacing = kFaceSpacing * std::max(distance(f.box.lo, f.box.hi), 1e-12 * size_);
  int want_u = std::clamp(static_cast<int>(std::ceil(along_u / spacing)) + 1, kFirstGrid, kMostGrid);
  int want_v = std::clamp(static_cast<int>(std::ceil(along_v / spacing)) + 1, kFirstGrid, kMostGrid);
  while (want_u * want_v > kMostFaceSamples) {
    if (want_u >= want_v) want_u = std::max(kFirstGrid, want_u * 3 / 4);
    if (want_u * want_v > kMostFaceSamples && want_v > want_u) want_v = std::max(kFirstGrid, want_v * 3 / 4);
  }
  if (want_u != nu || want_v != nv) {
    nu = want_u, nv = want_v;
    uv = grid(nu, nv);
    xyz = values(2, f.tag, uv);
  }
  f.samples.resize(uv.size() / 2);
  f.sample_uv.resize(uv.size() / 2);
  for (std::size_t k = 0; k < f.samples.size(); ++k) {
    f.samples[k] = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
    f.sample_uv[k] = {uv[2 * k], uv[2 * k + 1]};
  }
}

void Geometry::sample(const Curve& c) const {
  if (!c.samples.empty()) return;
  std::vector<double> t(kFirstCurveSamples);
  for (std::size_t k = 0; k < t.size(); ++k) t[k] = c.lo + (c.hi - c.lo) * static_cast<double>(k) / (t.size() - 1);
  auto xyz = values(1, c.tag, t);
  std::vector<Point> at(t.size());
  for (std::size_t k = 0; k < t.size(); ++k) at[k] = {xyz[3 * k], xyz[3 * k + 1], xyz[3 * k + 2]};
  // Halve the segments whose midpoint is off their chord, while the count allows.
  for (bool split = true; split && at.size() < kMostCurveSamples;) {
    std::vector<double> mid(t.size() - 1);
    for (std::size_t k = 0; k + 1 < t.size(); ++k) mid[k] = (t[k] + t[k + 1]) / 2;
    const auto mxyz = values(1, c.tag, mid);
    std::vector<double> next_t{t[0]};
    std::vector<Point> next_at{at[0]};
    split = false;
    for (std::size_t k = 0; k + 1 < t.size(); ++k) {
      const Point m{mxyz[3 * k], mxyz[3 * k + 1], mxyz[3 * k + 2]};
      const double chord = distance(at[k], at[k + 1]);
      const bool off = distance(m, closest_on_segment(m, at[k], at[k + 1])) > kChordError * chord;
      if (off && next_at.size() + (t.size() - k) < kMostCurveSamples) {
        next_t.push_back(mid[k]);
        next_at.push_back(m);
        split = true;
      }
      next_t.push_back(t[k + 1]);
      next_at.push_back(at[k + 1]);
    }
    t = std::move(next_t);
    at = std::move(next_at);
  }
  c.samples = std::move(at);
  c.sample_t = std::move(t);
}

template <std::size_t N, class Direction>
double Geometry::descend(int tag, const Point& q, std::array<double, N>& parameters, Point& at,
                         const std::array<double, N>& lo, const std::array<double, N>& hi,
                         const Direction& direction) const {
  double d = distance(at, q);
  for (int step = 0; step < kSteps && d > 0; ++step) {
    const auto towards = direction(parameters, at);
    if (!towards) break;
    bool nearer = false;
    for (int halving = 0; halving < kHalvings && !nearer; ++halving) {
      std::array<double, N> next;
      for (std::size_t i = 0; i < N; ++i)
        next[i] = clamp(parameters[i] + std::ldexp((*towards)[i], -halving), lo[i], hi[i]);
      const Point there = value(static_cast<int>(N), tag, std::vector<double>(next.begin(), next.end()));
      if (const double dn = distance(there, q); dn < d) {
        const double moved = distance(there, at);
        parameters = next, at = there, d = dn, nearer = true;
        if (moved <= 1e-14 * size_) step = kSteps;  // converged
      }
    }
    if (!nearer) break;
  }
  return d;
}

std::optional<Geometry::Foot> Geometry::onto(const Face& f, const Point& q) const {
  try {
    sample(f);
    const std::size_t seed = nearest_sample(f.samples, q);
    std::array<double, 2> uv = f.sample_uv[seed];
    Point at = f.samples[seed];
    const double d = descend(f.tag, q, uv, at, f.lo, f.hi, [&](const std::array<double, 2>& p, const Point& x) {
      std::vector<double> derivatives;
      gmsh::model::getDerivative(2, f.tag, {p[0], p[1]}, derivatives);
      if (derivatives.size() != 6) return std::optional<std::array<double, 2>>();
      const V su{derivatives[0], derivatives[1], derivatives[2]}, sv{derivatives[3], derivatives[4], derivatives[5]};
      const V r = sub(x, q);
      const double a = dot(su, su), b = dot(su, sv), c = dot(sv, sv), g1 = dot(su, r), g2 = dot(sv, r);
      const double det = a * c - b * b;
      if (det > 1e-12 * a * c && det > 0)
        return std::optional<std::array<double, 2>>({-(c * g1 - b * g2) / det, -(a * g2 - b * g1) / det});
      if (a + c > 0)  // a pole or a degenerate edge: down the gradient
        return std::optional<std::array<double, 2>>({-g1 / (a + c), -g2 / (a + c)});
      return std::optional<std::array<double, 2>>();
    });
    if (!std::isfinite(d)) return std::nullopt;
    return Foot{{at, d, f.tag}, uv};
  } catch (...) {  // Gmsh throws strings, OpenCASCADE its own exceptions
    return std::nullopt;
  }
}

std::optional<OnCad> Geometry::onto(const Curve& c, const Point& q) const {
  try {
    sample(c);
    const std::size_t seed = nearest_sample(c.samples, q);
    std::array<double, 1> t{c.sample_t[seed]};
    Point at = c.samples[seed];
    const double d = descend(c.tag, q, t, at, {c.lo}, {c.hi}, [&](const std::array<double, 1>& p, const Point& x) {
      std::vector<double> derivative;
      gmsh::model::getDerivative(1, c.tag, {p[0]}, derivative);
      if (derivative.size() != 3) return std::optional<std::array<double, 1>>();
      const V ct{derivative[0], derivative[1], derivative[2]};
      const double a = dot(ct, ct);
      if (!(a > 0)) return std::optional<std::array<double, 1>>();
      return std::optional<std::array<double, 1>>({-dot(ct, sub(x, q)) / a});
    });
    if (!std::isfinite(d)) return std::nullopt;
    return OnCad{at, d, c.tag};
  } catch (...) {
    return std::nullopt;
  }
}

bool Geometry::holds(const Face& f, const std::array<double, 2>& uv) const {
  try {
    return gmsh::model::isInside(2, f.tag, {uv[0], uv[1]}) > 0;
  } catch (...) {
    return true;  // nothing known against it
  }
}

std::optional<OnCad> Geometry::nearest_face(std::span<const int> tags, const Point& p) const {
  CurrentModel scope(model_);
  const Point q = to_cad(p);
  std::vector<std::pair<double, const Face*>> order;
  for (int tag : tags) {
    const Face& f = face(tag);
    order.emplace_back(f.box.distance(q), &f);
  }
  std::sort(order.begin(), order.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  // Faces whose untrimmed surface comes within twice the best distance pass about as near: the
  // trimmed face decides between them.
  const double rounding = 1e-9 * size_;
  auto window = [&](double best) { return 2 * best + rounding; };
  std::vector<Foot> found;
  double best = std::numeric_limits<double>::infinity();
  for (const auto& [box, f] : order) {
    if (box > window(best)) break;
    if (auto foot = onto(*f, q)) {
      best = std::min(best, foot->on.distance);
      found.push_back(*foot);
    }
  }
  if (found.empty()) return std::nullopt;
  std::sort(found.begin(), found.end(), [](const Foot& a, const Foot& b) { return a.on.distance < b.on.distance; });
  const auto near =
      std::count_if(found.begin(), found.end(), [&](const Foot& f) { return f.on.distance <= window(best); });
  const Foot* chosen = &found.front();
  if (near > 1)
    for (auto it = found.begin(); it != found.begin() + near; ++it)
      if (holds(face(it->on.entity), it->uv)) {
        chosen = &*it;
        break;
      }
  return OnCad{to_mesh(chosen->on.at), chosen->on.distance * scale_, chosen->on.entity};
}

std::optional<OnCad> Geometry::on_trimmed_face(int tag, const Point& p) const {
  CurrentModel scope(model_);
  const Face& f = face(tag);
  const auto foot = onto(f, to_cad(p));
  if (!foot || !holds(f, foot->uv)) return std::nullopt;
  return OnCad{to_mesh(foot->on.at), foot->on.distance * scale_, tag};
}

std::optional<Point> Geometry::on_surface(std::int32_t patch, const Point& p) const {
  const auto it = patch_faces_.find(patch);
  if (it == patch_faces_.end()) return std::nullopt;
  const auto found = nearest_face(it->second, p);
  if (!found) return std::nullopt;
  return found->at;
}

std::optional<Point> Geometry::on_curve(std::int32_t patch, std::int32_t other, const Point& p) const {
  if (!covers(patch) || !covers(other)) return std::nullopt;
  CurrentModel scope(model_);
  const Point q = to_cad(p);
  std::optional<OnCad> best;
  for (int tag : shared_curves(patch, other))
    if (const auto found = onto(curve(tag), q); found && (!best || found->distance < best->distance)) best = found;
  if (!best) return std::nullopt;
  return to_mesh(best->at);
}

const std::vector<int>& Geometry::shared_curves(std::int32_t patch, std::int32_t other) const {
  const auto [it, added] = shared_curves_.try_emplace({patch, other});
  if (!added) return it->second;
  const auto& a = patch_faces_.at(patch);
  const auto& b = patch_faces_.at(other);
  for (int fa : a)
    for (int fb : b) {
      if (fa == fb) continue;
      const auto& ca = face(fa).curves;
      const auto& cb = face(fb).curves;
      for (int c : ca)
        if (std::find(cb.begin(), cb.end(), c) != cb.end() &&
            std::find(it->second.begin(), it->second.end(), c) == it->second.end() && find_curve(c))
          it->second.push_back(c);
    }
  return it->second;
}

bool Geometry::along_curve(const Point& a, const Point& b) const {
  CurrentModel scope(model_);
  const Point qa = to_cad(a), qb = to_cad(b);
  const double length = distance(qa, qb);
  // Mesh nodes on a curve are on it to the mesher's precision; a tenth of the edge allows for
  // the chord of a curved one at the midpoint.
  const double on = 1e-3 * length + 1e-9 * size_;
  const Point mid{(qa[0] + qb[0]) / 2, (qa[1] + qb[1]) / 2, (qa[2] + qb[2]) / 2};
  for (const auto& c : curves_) {
    if (c.box.distance(qa) > on || c.box.distance(qb) > on) continue;
    const auto at_a = onto(c, qa);
    if (!at_a || at_a->distance > on) continue;
    const auto at_b = onto(c, qb);
    if (!at_b || at_b->distance > on) continue;
    if (const auto at_mid = onto(c, mid); at_mid && at_mid->distance <= 0.1 * length) return true;
  }
  return false;
}

std::vector<int> Geometry::faces_at(std::int32_t patch, const Point& p, double within) const {
  std::vector<int> out;
  const auto it = patch_faces_.find(patch);
  if (it == patch_faces_.end()) return out;
  CurrentModel scope(model_);
  const Point q = to_cad(p);
  const double reach = within / scale_ + 1e-9 * size_;
  for (int tag : it->second) {
    const Face& f = face(tag);
    if (f.box.distance(q) > reach) continue;
    if (const auto foot = onto(f, q); foot && foot->on.distance <= reach && holds(f, foot->uv)) out.push_back(tag);
  }
  return out;
}

std::optional<std::array<int, 2>> Geometry::junction(std::span<const int> at_a, std::span<const int> at_b,
                                                     const Point& a, const Point& b) const {
  std::vector<int> both;
  for (int tag : at_a)
    if (std::find(at_b.begin(), at_b.end(), tag) != at_b.end()) both.push_back(tag);
  if (both.size() < 2) return std::nullopt;
  CurrentModel scope(model_);
  const Point qa = to_cad(a), qb = to_cad(b);
  const double length = distance(qa, qb);
  const Point mid{(qa[0] + qb[0]) / 2, (qa[1] + qb[1]) / 2, (qa[2] + qb[2]) / 2};
  auto near_mid = [&](int tag) {
    const auto foot = onto(face(tag), mid);
    return foot && foot->on.distance <= 0.1 * length;
  };
  for (std::size_t i = 0; i < both.size(); ++i)
    for (std::size_t j = i + 1; j < both.size(); ++j) {
      const auto& ci = face(both[i]).curves;
      const auto& cj = face(both[j]).curves;
      const bool share =
          std::any_of(ci.begin(), ci.end(), [&](int c) { return std::find(cj.begin(), cj.end(), c) != cj.end(); });
      if (!share && near_mid(both[i]) && near_mid(both[j])) return std::array<int, 2>{both[i], both[j]};
    }
  return std::nullopt;
}

std::optional<Point> Geometry::on_junction(const std::array<int, 2>& faces, const Point& p) const {
  CurrentModel scope(model_);
  Point q = to_cad(p);
  const double converged = 1e-12 * size_;
  for (int step = 0; step < 24; ++step) {
    std::array<Point, 2> foot;
    std::array<V, 2> normal;
    for (int k = 0; k < 2; ++k) {
      const auto on = onto(face(faces[k]), q);
      if (!on) return std::nullopt;
      std::vector<double> n;
      try {
        gmsh::model::getNormal(faces[k], {on->uv[0], on->uv[1]}, n);
      } catch (...) {
        return std::nullopt;
      }
      if (n.size() != 3) return std::nullopt;
      foot[k] = on->on.at;
      normal[k] = {n[0], n[1], n[2]};
      const double length = norm(normal[k]);
      if (!(length > 0)) return std::nullopt;
      for (auto& x : normal[k]) x /= length;
    }
    if (distance(foot[0], q) <= converged && distance(foot[1], q) <= converged) return to_mesh(q);
    // The nearest point to q on both tangent planes: q + alpha n0 + beta n1.
    const double c = dot(normal[0], normal[1]);
    const double det = 1 - c * c;
    if (det < 1e-6) return std::nullopt;  // about tangent: no line to go to
    const double r0 = dot(normal[0], sub(foot[0], q)), r1 = dot(normal[1], sub(foot[1], q));
    const double alpha = (r0 - c * r1) / det, beta = (r1 - c * r0) / det;
    for (int k = 0; k < 3; ++k) q[k] += alpha * normal[0][k] + beta * normal[1][k];
  }
  return std::nullopt;
}

}  // namespace remesh
