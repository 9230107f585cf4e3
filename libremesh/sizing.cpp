#include "sizing.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "io.hpp"

namespace remesh {

namespace {
double length(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }
}  // namespace

double SizeSource::distance(const Point& p) const {
  switch (shape) {
    case Shape::Spot:
      return length(p[0] - a[0], p[1] - a[1], p[2] - a[2]);
    case Shape::Segment: {
      const double d[3] = {b[0] - a[0], b[1] - a[1], b[2] - a[2]};
      const double dd = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
      double t = dd > 0 ? ((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1] + (p[2] - a[2]) * d[2]) / dd : 0.0;
      t = std::clamp(t, 0.0, 1.0);
      return length(p[0] - a[0] - t * d[0], p[1] - a[1] - t * d[1], p[2] - a[2] - t * d[2]);
    }
    case Shape::Box: {
      double out[3];
      for (int k = 0; k < 3; ++k) out[k] = std::max({a[k] - p[k], 0.0, p[k] - b[k]});
      return length(out[0], out[1], out[2]);
    }
  }
  return 0;
}

double SizeSource::at(const Point& p, double default_size) const {
  const double d = distance(p);
  if (d <= inner) return size;
  if (d >= outer) return default_size;
  const double t = (d - inner) / (outer - inner);
  return size + t * (default_size - size);
}

BackgroundMesh::BackgroundMesh(std::vector<double> coords, std::vector<std::int32_t> tets, std::vector<double> sizes)
    : coords_(std::move(coords)), tets_(std::move(tets)), sizes_(std::move(sizes)) {
  lo_ = {coords_[0], coords_[1], coords_[2]};
  hi_ = lo_;
  for (std::size_t n = 0; n < coords_.size() / 3; ++n)
    for (int k = 0; k < 3; ++k) {
      lo_[k] = std::min(lo_[k], coords_[3 * n + k]);
      hi_[k] = std::max(hi_[k], coords_[3 * n + k]);
    }
  // About one tet per bucket, buckets as cubic as the box allows.
  const std::size_t count = tets_.size() / 4;
  const double extent[3] = {hi_[0] - lo_[0], hi_[1] - lo_[1], hi_[2] - lo_[2]};
  const double volume = std::max(extent[0] * extent[1] * extent[2], 1e-300);
  const double side = std::cbrt(volume / static_cast<double>(std::max<std::size_t>(count, 1)));
  for (int k = 0; k < 3; ++k) cells_[k] = std::clamp(static_cast<int>(extent[k] / side), 1, 512);
  auto cell_of = [&](double x, int k) {
    const double t = extent[k] > 0 ? (x - lo_[k]) / extent[k] : 0.0;
    return std::clamp(static_cast<int>(t * cells_[k]), 0, cells_[k] - 1);
  };
  std::vector<std::array<int, 6>> range(count);
  bucket_offset_.assign(static_cast<std::size_t>(cells_[0]) * cells_[1] * cells_[2] + 1, 0);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::int64_t> fill(bucket_offset_.begin(), bucket_offset_.end() - 1);
    for (std::size_t t = 0; t < count; ++t) {
      if (pass == 0) {
        std::array<int, 6> r{};
        for (int k = 0; k < 3; ++k) {
          double mn = coords_[3 * tets_[4 * t] + k], mx = mn;
          for (int v = 1; v < 4; ++v) {
            mn = std::min(mn, coords_[3 * tets_[4 * t + v] + k]);
            mx = std::max(mx, coords_[3 * tets_[4 * t + v] + k]);
          }
          r[k] = cell_of(mn, k);
          r[3 + k] = cell_of(mx, k);
        }
        range[t] = r;
      }
      const auto& r = range[t];
      for (int i = r[0]; i <= r[3]; ++i)
        for (int j = r[1]; j <= r[4]; ++j)
          for (int k = r[2]; k <= r[5]; ++k) {
            if (pass == 0)
              ++bucket_offset_[bucket(i, j, k) + 1];
            else
              bucket_tets_[fill[bucket(i, j, k)]++] = static_cast<std::int32_t>(t);
          }
    }
    if (pass == 0) {
      for (std::size_t b = 1; b < bucket_offset_.size(); ++b) bucket_offset_[b] += bucket_offset_[b - 1];
      bucket_tets_.resize(bucket_offset_.back());
    }
  }
}

std::size_t BackgroundMesh::bucket(int i, int j, int k) const {
  return (static_cast<std::size_t>(k) * cells_[1] + j) * cells_[0] + i;
}

std::optional<double> BackgroundMesh::at(const Point& p) const {
  int c[3];
  for (int k = 0; k < 3; ++k) {
    if (p[k] < lo_[k] || p[k] > hi_[k]) return std::nullopt;
    const double extent = hi_[k] - lo_[k];
    c[k] = std::clamp(static_cast<int>(extent > 0 ? (p[k] - lo_[k]) / extent * cells_[k] : 0.0), 0, cells_[k] - 1);
  }
  const std::size_t b = bucket(c[0], c[1], c[2]);
  for (std::int64_t e = bucket_offset_[b]; e < bucket_offset_[b + 1]; ++e) {
    const std::size_t t = static_cast<std::size_t>(bucket_tets_[e]);
    const double* v[4];
    for (int k = 0; k < 4; ++k) v[k] = &coords_[3 * tets_[4 * t + k]];
    // Barycentric coordinates from the sub-volumes; a point on a shared face takes either tet.
    auto det = [](const double* p0, const double* p1, const double* p2, const double* p3) {
      const double u[3] = {p1[0] - p0[0], p1[1] - p0[1], p1[2] - p0[2]}, w[3] = {p2[0] - p0[0], p2[1] - p0[1], p2[2] - p0[2]},
                   z[3] = {p3[0] - p0[0], p3[1] - p0[1], p3[2] - p0[2]};
      return u[0] * (w[1] * z[2] - w[2] * z[1]) - u[1] * (w[0] * z[2] - w[2] * z[0]) + u[2] * (w[0] * z[1] - w[1] * z[0]);
    };
    const double total = det(v[0], v[1], v[2], v[3]);
    if (total == 0) continue;
    const double* q = p.data();
    const double l[4] = {det(q, v[1], v[2], v[3]) / total, det(v[0], q, v[2], v[3]) / total,
                         det(v[0], v[1], q, v[3]) / total, det(v[0], v[1], v[2], q) / total};
    const double tolerance = -1e-12;
    if (l[0] < tolerance || l[1] < tolerance || l[2] < tolerance || l[3] < tolerance) continue;
    double size = 0;
    for (int k = 0; k < 4; ++k) size += l[k] * sizes_[tets_[4 * t + k]];
    return size;
  }
  return std::nullopt;
}

double SizeSpec::at(const Point& p) const {
  double size = default_size;
  for (const auto& s : sources) size = std::min(size, s.at(p, default_size));
  if (background)
    if (const auto b = background->at(p)) size = std::min(size, *b);
  return size;
}

SizeSpec SizeSpec::load(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file.string() + ": cannot open size specification");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), file);
}

namespace {

using nlohmann::json;

class Fields {
 public:
  Fields(const json& object, std::string where, const std::string& file) : object_(object), where_(std::move(where)), file_(file) {
    if (!object_.is_object()) fail("must be an object");
  }
  [[noreturn]] void fail(const std::string& problem) const { throw Error(file_ + ": " + where_ + ": " + problem); }
  const json& need(const char* key) const {
    if (!object_.contains(key)) fail(std::string("missing field '") + key + "'");
    return object_.at(key);
  }
  double number(const char* key) const {
    const json& v = need(key);
    if (!v.is_number()) fail(std::string("'") + key + "' must be a number");
    const double x = v.get<double>();
    if (!std::isfinite(x)) fail(std::string("'") + key + "' must be finite");
    return x;
  }
  double positive(const char* key) const {
    const double x = number(key);
    if (!(x > 0)) fail(std::string("'") + key + "' must be positive, got " + std::to_string(x));
    return x;
  }
  double non_negative(const char* key) const {
    const double x = number(key);
    if (x < 0) fail(std::string("'") + key + "' must not be negative, got " + std::to_string(x));
    return x;
  }
  Point point(const char* key) const {
    const json& v = need(key);
    if (!v.is_array() || v.size() != 3) fail(std::string("'") + key + "' must be [x, y, z]");
    Point p{};
    for (int k = 0; k < 3; ++k) {
      if (!v[k].is_number()) fail(std::string("'") + key + "' must be [x, y, z]");
      p[k] = v[k].get<double>();
    }
    return p;
  }
  std::string text(const char* key) const {
    const json& v = need(key);
    if (!v.is_string()) fail(std::string("'") + key + "' must be a string");
    return v.get<std::string>();
  }

 private:
  const json& object_;
  std::string where_;
  const std::string& file_;
};

}  // namespace

SizeSpec SizeSpec::parse(const std::string& text, const std::filesystem::path& file) {
  const std::string name = file.string();
  json root;
  try {
    root = json::parse(text);
  } catch (const json::parse_error& e) {
    throw Error(name + ": not valid JSON: " + e.what());
  }
  const Fields top(root, "size specification", name);
  SizeSpec spec;
  spec.default_size = top.positive("default");
  if (root.contains("sources")) {
    const json& list = root.at("sources");
    if (!list.is_array()) top.fail("'sources' must be an array");
    for (std::size_t k = 0; k < list.size(); ++k) {
      const Fields f(list[k], "sources[" + std::to_string(k) + "]", name);
      SizeSource s;
      const std::string type = f.text("type");
      if (type == "point") {
        s.shape = SizeSource::Shape::Spot;
        s.a = f.point("at");
      } else if (type == "segment" || type == "line") {
        s.shape = SizeSource::Shape::Segment;
        s.a = f.point("from");
        s.b = f.point("to");
      } else if (type == "box") {
        s.shape = SizeSource::Shape::Box;
        s.a = f.point("min");
        s.b = f.point("max");
        for (int c = 0; c < 3; ++c)
          if (s.a[c] > s.b[c]) f.fail("'min' must not exceed 'max'");
      } else {
        f.fail("unknown type '" + type + "' (point, segment or box)");
      }
      s.size = f.positive("size");
      s.inner = f.non_negative("inner");
      s.outer = f.non_negative("outer");
      if (s.outer < s.inner) f.fail("'outer' must not be smaller than 'inner'");
      spec.sources.push_back(s);
    }
  }
  if (root.contains("background")) {
    const Fields f(root.at("background"), "background", name);
    std::filesystem::path mesh_file = f.text("file");
    if (mesh_file.is_relative()) mesh_file = file.parent_path() / mesh_file;
    const std::string array = f.text("array");
    Mesh mesh = read_vtu_here(mesh_file);
    const Field* sizes = mesh.node_fields.find(array);
    if (!sizes) f.fail(mesh_file.string() + " has no point array '" + array + "'");
    if (sizes->components != 1) f.fail("'" + array + "' must have one component");
    std::vector<double> values(mesh.num_nodes());
    for (std::size_t n = 0; n < values.size(); ++n) {
      values[n] = sizes->value(n);
      if (!(values[n] > 0) || !std::isfinite(values[n]))
        f.fail(mesh_file.string() + ": size " + std::to_string(values[n]) + " at point " + std::to_string(n) +
               " must be positive");
    }
    if (mesh.num_tets() == 0) f.fail(mesh_file.string() + " has no tetrahedra");
    spec.background.emplace(std::move(mesh.coords), std::move(mesh.tet_nodes), std::move(values));
  }
  return spec;
}

}  // namespace remesh
