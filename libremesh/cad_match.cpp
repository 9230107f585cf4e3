#include "cad_match.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>

#include "error.hpp"
#include "vector3.hpp"

namespace remesh {

namespace {

constexpr double kOnFace = 0.1;
constexpr std::int64_t kSamplesPerPatch = 200;
constexpr std::int64_t kProbesPerPatch = 24;  // for telling the scale
constexpr double kScales[] = {1, 1e-3, 1e-2, 1e-1, 1 / 25.4, 1 / 304.8, 10, 100, 1000, 25.4};
// At a scale, this share of the probes on faces ends the search early: no other unit puts
// that many walls on a CAD as well.
constexpr double kClearly = 0.9;
constexpr double kCovered = 0.5;
// A unit that makes the CAD this much larger than the walls, or puts it beside them, is not
// the CAD's: a plane through the origin at a thousandfold scale holds any wall on that plane.
constexpr double kLargerThanWalls = 100;
// The walls on the faces at the right unit span much of the CAD; a wrong one that still puts
// some on it puts them on a corner of it. (Walls on a plane through the origin, which holds a
// symmetry plane's walls at any scale, are not counted at all.)
constexpr double kSpans = 0.3;
// A face no sampled triangle lies on (a fin's tip, a sliver face) is tried with at most this
// many of each rank's wall triangles in its box.
constexpr int kPerSmallFace = 16;

std::uint64_t mix(std::uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}

struct Sample {
  std::size_t patch = 0;  // index into the patch list
  Point centroid{};
  double edge = 0;  // longest
  bool probe = false;
};

// A wall triangle as the match sees it: its centroid, to lie on a face within a tenth of its
// longest edge.
void measure(const Mesh& mesh, std::size_t s, Sample& out) {
  const auto v = mesh.tri(s);
  const Point a = mesh.point(v[0]), b = mesh.point(v[1]), c = mesh.point(v[2]);
  for (int i = 0; i < 3; ++i) out.centroid[i] = (a[i] + b[i] + c[i]) / 3;
  out.edge = std::max({vec::distance(a, b), vec::distance(b, c), vec::distance(c, a)});
}

using Votes = std::map<int, std::map<std::int32_t, std::int64_t>>;  // face -> patch -> triangles on it

// Adds every rank's (patch, face) -> count to `votes`. Collective.
void add_votes(const std::map<std::pair<std::int32_t, int>, std::int64_t>& local, const Comm& comm, Votes& votes) {
  std::vector<std::int64_t> flat;
  for (const auto& [key, n] : local) flat.insert(flat.end(), {key.first, key.second, n});
  const auto in = comm.exchange(std::vector<std::vector<std::int64_t>>(comm.size(), flat));
  for (std::size_t i = 0; i + 2 < in.data.size(); i += 3)
    votes[static_cast<int>(in.data[i + 1])][static_cast<std::int32_t>(in.data[i])] += in.data[i + 2];
}

std::vector<std::int32_t> all_patches(const Mesh& mesh, const Comm& comm) {
  std::vector<std::int32_t> mine(mesh.tri_patch.begin(), mesh.tri_patch.end());
  std::sort(mine.begin(), mine.end());
  mine.erase(std::unique(mine.begin(), mine.end()), mine.end());
  std::vector<std::int64_t> wide(mine.begin(), mine.end());
  const auto in = comm.exchange(std::vector<std::vector<std::int64_t>>(comm.size(), wide));
  std::vector<std::int32_t> all(in.data.begin(), in.data.end());
  std::sort(all.begin(), all.end());
  all.erase(std::unique(all.begin(), all.end()), all.end());
  return all;
}

// The box of the mesh's wall nodes (every rank's).
std::array<Point, 2> wall_box(const Mesh& mesh, const Comm& comm) {
  constexpr double kFar = std::numeric_limits<double>::infinity();
  std::array<Point, 2> box{Point{kFar, kFar, kFar}, Point{-kFar, -kFar, -kFar}};
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    for (auto n : mesh.tri(s))
      for (int k = 0; k < 3; ++k) {
        box[0][k] = std::min(box[0][k], mesh.coords[3 * n + k]);
        box[1][k] = std::max(box[1][k], mesh.coords[3 * n + k]);
      }
  for (int k = 0; k < 3; ++k) box[0][k] = comm.min(box[0][k]), box[1][k] = comm.max(box[1][k]);
  return box;
}

// Whether the CAD at this scale could be the walls': not far larger than they are, and meeting
// their box.
bool plausible(const Geometry& geometry, double scale, const std::array<Point, 2>& walls) {
  const double diagonal = vec::distance(walls[0], walls[1]);
  if (scale * geometry.size() > kLargerThanWalls * diagonal) return false;
  const auto& [lo, hi] = geometry.extent();
  const double slack = 0.01 * diagonal;
  for (int k = 0; k < 3; ++k)
    if (scale * lo[k] > walls[1][k] + slack || scale * hi[k] < walls[0][k] - slack) return false;
  return true;
}

std::vector<Sample> samples(const Mesh& mesh, const Comm& comm, const std::vector<std::int32_t>& patches) {
  auto index = [&](std::int32_t patch) {
    return static_cast<std::size_t>(std::lower_bound(patches.begin(), patches.end(), patch) - patches.begin());
  };
  std::vector<std::int64_t> count(patches.size(), 0);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_ghost[s] == kOwned) ++count[index(mesh.tri_patch[s])];
  count = comm.sum(count);
  std::vector<Sample> out;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    if (mesh.tri_ghost[s] != kOwned) continue;
    const std::size_t k = index(mesh.tri_patch[s]);
    const auto every = [&](std::int64_t wanted) {
      return static_cast<std::uint64_t>(std::max<std::int64_t>(1, (count[k] + wanted - 1) / wanted));
    };
    const std::uint64_t h = mix(static_cast<std::uint64_t>(mesh.tri_gid[s]));
    const bool sample = h % every(kSamplesPerPatch) == 0, probe = (h >> 32) % every(kProbesPerPatch) == 0;
    if (!sample && !probe) continue;
    Sample one;
    one.patch = k;
    measure(mesh, s, one);
    one.probe = probe;
    out.push_back(one);
  }
  return out;
}

// Adds the votes of wall triangles for the faces that have none yet, from the triangles inside
// each such face's box that lie on the trimmed face.
void vote_small_faces(const Geometry& geometry, const Mesh& mesh, const Comm& comm, Votes& votes) {
  std::vector<std::pair<std::size_t, Sample>> owned;  // (triangle, measured), once for every face
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_ghost[s] == kOwned) measure(mesh, s, owned.emplace_back(s, Sample{}).second);
  std::map<std::pair<std::int32_t, int>, std::int64_t> local;
  for (int face : geometry.faces()) {
    if (votes.count(face)) continue;
    const auto [lo, hi] = geometry.box(face);
    int tried = 0;
    for (auto it = owned.begin(); it != owned.end() && tried < kPerSmallFace; ++it) {
      const auto& [triangle, t] = *it;
      const double reach = kOnFace * t.edge;
      bool inside = true;
      for (int k = 0; k < 3; ++k) inside = inside && t.centroid[k] >= lo[k] - reach && t.centroid[k] <= hi[k] + reach;
      if (!inside) continue;
      ++tried;
      if (const auto found = geometry.on_trimmed_face(face, t.centroid); found && found->distance <= reach)
        ++local[{mesh.tri_patch[triangle], face}];
    }
  }
  add_votes(local, comm, votes);
}

CollectiveError no_wall_on(const Geometry& geometry, const CadOptions& options) {
  char scale[64];
  std::snprintf(scale, sizeof scale, "%g", options.scale);
  return CollectiveError(
      geometry.file().string() + ": no wall of the mesh lies on its faces (" +
      (options.scale > 0 ? "at --cad-scale " + std::string(scale) : std::string("at any usual unit scale")) +
      "): the CAD of another body, or walls that moved since?");
}

}  // namespace

CadMatch match_cad(Geometry& geometry, const Mesh& mesh, const Comm& comm, const CadOptions& options) {
  const auto start = std::chrono::steady_clock::now();
  CadMatch match;
  match.by_groups = !options.match_patches && !geometry.groups().empty();
  const auto patches = all_patches(mesh, comm);
  const auto tried = samples(mesh, comm, patches);
  std::vector<std::vector<int>> candidates(patches.size());
  for (std::size_t k = 0; k < patches.size(); ++k) {
    if (!match.by_groups) {
      candidates[k].assign(geometry.faces().begin(), geometry.faces().end());
    } else if (const auto it = geometry.groups().find(patches[k]); it != geometry.groups().end()) {
      candidates[k] = it->second;
    }
  }
  auto on_face = [&](const Sample& s) -> std::optional<OnCad> {
    if (candidates[s.patch].empty()) return std::nullopt;
    auto found = geometry.nearest_face(candidates[s.patch], s.centroid);
    const double rounding = 1e-9 * geometry.size() * geometry.scale();
    if (found && found->distance <= kOnFace * s.edge + rounding) return found;
    return std::nullopt;
  };

  std::vector<double> scales;
  if (options.scale > 0) {
    scales.push_back(options.scale);
  } else {
    const auto walls = wall_box(mesh, comm);
    for (double scale : kScales)
      if (plausible(geometry, scale, walls)) scales.push_back(scale);
  }
  if (scales.empty()) throw no_wall_on(geometry, options);
  std::int64_t probes = 0;
  for (const auto& s : tried) probes += s.probe;
  probes = comm.sum(probes);
  std::int64_t best_on = 0;
  match.scale = options.scale > 0 ? options.scale : 1;
  for (double scale : scales) {
    geometry.assign(scale, {});
    std::int64_t on = 0;
    constexpr double kFar = std::numeric_limits<double>::infinity();
    Point lo{kFar, kFar, kFar}, hi{-kFar, -kFar, -kFar};  // of the probes on faces
    for (const auto& s : tried) {
      if (!s.probe) continue;
      const auto found = on_face(s);
      if (!found || geometry.scale_free(found->entity)) continue;
      ++on;
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], s.centroid[k]), hi[k] = std::max(hi[k], s.centroid[k]);
    }
    on = comm.sum(on);
    for (int k = 0; k < 3; ++k) lo[k] = comm.min(lo[k]), hi[k] = comm.max(hi[k]);
    const bool spans = on > 0 && vec::distance(lo, hi) >= kSpans * scale * geometry.size();
    if (spans && on > best_on) best_on = on, match.scale = scale;
    if (spans && on >= kClearly * static_cast<double>(probes)) break;
  }
  if (best_on == 0 && options.scale <= 0) throw no_wall_on(geometry, options);
  match.scale_found = options.scale <= 0;
  geometry.assign(match.scale, {});

  std::vector<std::int64_t> tried_count(patches.size(), 0), on_count(patches.size(), 0);
  std::vector<double> worst(patches.size(), 0);
  std::map<std::pair<std::int32_t, int>, std::int64_t> local_votes;  // (patch, face)
  for (const auto& s : tried) {
    ++tried_count[s.patch];
    const auto found = on_face(s);
    if (!found) continue;
    ++on_count[s.patch];
    worst[s.patch] = std::max(worst[s.patch], found->distance);
    ++local_votes[{patches[s.patch], found->entity}];
  }
  tried_count = comm.sum(tried_count);
  on_count = comm.sum(on_count);
  for (auto& w : worst) w = comm.max(w);
  Votes votes;
  add_votes(local_votes, comm, votes);
  if (!match.by_groups) vote_small_faces(geometry, mesh, comm, votes);

  std::map<std::int32_t, std::vector<int>> patch_faces;
  for (std::size_t k = 0; k < patches.size(); ++k) {
    PatchOnCad p;
    p.patch = patches[k];
    p.samples = tried_count[k];
    p.on_faces = on_count[k];
    p.worst = worst[k];
    const bool covered = p.samples > 0 && p.on_faces >= kCovered * static_cast<double>(p.samples);
    if (covered && match.by_groups) {
      p.faces = candidates[k];
    } else if (covered) {
      for (const auto& [face, by_patch] : votes) {
        const auto most = std::max_element(by_patch.begin(), by_patch.end(),
                                           [](const auto& a, const auto& b) { return a.second < b.second; });
        if (most->first == p.patch) p.faces.push_back(face);
      }
    }
    if (!p.faces.empty()) patch_faces[p.patch] = p.faces;
    match.patches.push_back(std::move(p));
  }
  match.seconds = comm.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  if (patch_faces.empty()) throw no_wall_on(geometry, options);
  geometry.assign(match.scale, std::move(patch_faces));
  return match;
}

std::string CadMatch::summary(const std::string& file) const {
  char head[160];
  std::snprintf(head, sizeof head, "%s: scale %g (%s), patches by %s:", file.c_str(), scale,
                scale_found ? "found" : "given", by_groups ? "physical groups" : "their walls");
  std::string line = head;
  for (const auto& p : patches) {
    char part[160];
    if (p.faces.empty())
      std::snprintf(part, sizeof part, " %d -> own triangles (%lld of %lld on the CAD);", p.patch,
                    static_cast<long long>(p.on_faces), static_cast<long long>(p.samples));
    else
      std::snprintf(part, sizeof part, " %d -> %zu face%s (worst %.2g);", p.patch, p.faces.size(),
                    p.faces.size() == 1 ? "" : "s", p.worst);
    line += part;
  }
  char tail[48];
  std::snprintf(tail, sizeof tail, " %.2f s", seconds);
  return line + tail;
}

Json CadMatch::json() const {
  Json out;
  out["scale"] = scale;
  out["scale_found"] = scale_found;
  out["by_groups"] = by_groups;
  out["seconds"] = seconds;
  std::vector<Json> list;
  for (const auto& p : patches) {
    Json one;
    one["patch"] = static_cast<int>(p.patch);
    one["faces"] = p.faces;
    one["samples"] = p.samples;
    one["on_faces"] = p.on_faces;
    one["worst_distance"] = p.worst;
    list.push_back(one);
  }
  out["patches"] = list;
  return out;
}

}  // namespace remesh
