#include "sizing.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>

#include "error.hpp"
#include "quality.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"

namespace remesh {

namespace {
double length(double x, double y, double z) { return std::sqrt(x * x + y * y + z * z); }
}  // namespace

double size_ratio(const std::array<Point, 4>& corners, const std::array<double, 4>& corner_sizes) {
  double mean_edge = 0, h = 0;
  for (int a = 0; a < 4; ++a) {
    h += corner_sizes[a] / 4;
    for (int b = a + 1; b < 4; ++b)
      mean_edge += length(corners[a][0] - corners[b][0], corners[a][1] - corners[b][1], corners[a][2] - corners[b][2]) / 6;
  }
  return mean_edge / h;
}

double triangle_size_ratio(const std::array<Point, 3>& corners, const std::array<double, 3>& corner_sizes) {
  double mean_edge = 0, h = 0;
  for (int a = 0; a < 3; ++a) {
    const int b = (a + 1) % 3;
    h += corner_sizes[a] / 3;
    mean_edge += length(corners[a][0] - corners[b][0], corners[a][1] - corners[b][1], corners[a][2] - corners[b][2]) / 3;
  }
  return mean_edge / h;
}

namespace {
double regular_tet_volume(double edge) { return edge * edge * edge / (6 * std::sqrt(2.0)); }
}  // namespace

double implied_tets(double volume, double h) { return volume / (kFilledTetShape * regular_tet_volume(h)); }

double implied_tets(const std::array<Point, 4>& corners, const std::array<double, 4>& corner_sizes) {
  double h = 0;
  for (const double size : corner_sizes) h += size / 4;
  return implied_tets(signed_volume(corners[0], corners[1], corners[2], corners[3]), h);
}

double SizeSource::distance(const Point& p, double limit) const {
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
    case Shape::Patch:
      if (!surface) throw Error("size source on patch " + std::to_string(patch) + " used before SizeSpec::attach");
      return surface->distance(p, limit);
  }
  return 0;
}

double SizeSource::at(const Point& p, double default_size, double below) const {
  if (size >= below) return below;
  // The size grows from `size` at `inner` to the default at `outer`: beyond `reach` it is not
  // below `below`.
  const double reach =
      default_size > below ? inner + (below - size) / (default_size - size) * (outer - inner) : outer;
  const double d = distance(p, std::min(reach, outer));
  if (d <= inner) return size;
  if (d >= outer || d >= reach) return std::min(below, default_size);
  const double t = (d - inner) / (outer - inner);
  return std::min(below, size + t * (default_size - size));
}

namespace {
std::vector<TetCorners> corners(const std::vector<double>& coords, const std::vector<std::int32_t>& tets) {
  std::vector<TetCorners> out(tets.size() / 4);
  for (std::size_t t = 0; t < out.size(); ++t)
    for (int v = 0; v < 4; ++v) {
      const auto n = static_cast<std::size_t>(tets[4 * t + v]);
      out[t][v] = {coords[3 * n], coords[3 * n + 1], coords[3 * n + 2]};
    }
  return out;
}
}  // namespace

BackgroundMesh::BackgroundMesh(std::vector<double> coords, std::vector<std::int32_t> tets, std::vector<double> sizes)
    : tets_(std::move(tets)), sizes_(std::move(sizes)), locator_(corners(coords, tets_)) {}

std::optional<double> BackgroundMesh::at(const Point& p) const {
  const auto at = locator_.find(p);
  if (!at) return std::nullopt;
  double size = 0;
  for (int k = 0; k < 4; ++k) size += at->weights[k] * sizes_[tets_[4 * static_cast<std::size_t>(at->tet) + k]];
  return size;
}

double SizeSpec::at(const Point& p) const {
  double size = default_size;
  for (const auto& s : sources) size = s.at(p, default_size, size);
  if (background)
    if (const auto b = background->at(p)) size = std::min(size, *b);
  return size;
}

void SizeSpec::attach(const Mesh& mesh, const Comm& comm) {
  for (auto& source : sources) {
    if (source.shape != SizeSource::Shape::Patch) continue;
    std::vector<std::array<Point, 3>> mine;
    for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
      if (mesh.tri_ghost[s] != kOwned || mesh.tri_patch[s] != source.patch) continue;
      const auto v = mesh.tri(s);
      mine.push_back({mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2])});
    }
    const auto all = comm.exchange(std::vector<std::vector<std::array<Point, 3>>>(comm.size(), mine));
    if (all.data.empty())  // every rank sees the same: all of them throw this
      throw CollectiveError(file + ": patch " + std::to_string(source.patch) + " has no boundary triangles in the mesh");
    source.surface = std::make_shared<const SurfaceDistance>(all.data);
  }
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
      if (!std::isfinite(p[k])) fail(std::string("'") + key + "' must be finite");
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

std::vector<std::filesystem::path> SizeSpec::files() const {
  std::vector<std::filesystem::path> out{file};
  if (!background_file.empty()) out.emplace_back(background_file);
  return out;
}

SizeSpec SizeSpec::parse(const std::string& text, const std::filesystem::path& file) {
  const std::string name = file.string();
  json root;
  try {
    root = json::parse(text);
  } catch (const json::exception& e) {  // syntax, and numbers past the double range (1e400)
    throw Error(name + ": not valid JSON: " + e.what());
  }
  const Fields top(root, "size specification", name);
  SizeSpec spec;
  spec.file = name;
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
      } else if (type == "patch") {
        s.shape = SizeSource::Shape::Patch;
        const double id = f.number("patch");
        if (id != std::floor(id) || id < 0 || id > 2147483647.0) f.fail("'patch' must be a patch id (an integer >= 0)");
        s.patch = static_cast<std::int32_t>(id);
      } else {
        f.fail("unknown type '" + type + "' (point, segment, box or patch)");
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
    spec.background_file = mesh_file.string();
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
