#include "remesh_regions.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <cstdio>
#include <map>

#include "adjacency.hpp"
#include "bytes.hpp"
#include "colour.hpp"
#include "hole.hpp"
#include "interpolate.hpp"
#include "mark.hpp"

namespace remesh {

namespace {

// A hole being worked on: a region, grown by enlargements and by the regions they reached.
struct Hole {
  GlobalId id = -1;
  std::vector<GlobalId> absorbed;
  std::vector<LocalId> tets;  // ascending
  int enlargements = 0;
  bool alive = true;  // false once another hole absorbed it
  std::vector<std::string> failures;
  double seconds = 0;
  HoleBoundary boundary;  // of the accepted fill
  FilledHole filled;
  std::vector<PoorSpot> finer;  // where earlier attempts were poor: the target size is halved there
};

std::array<std::array<double, 3>, 2> box(const Mesh& mesh, const std::vector<LocalId>& tets) {
  std::array<double, 3> lo = mesh.point(mesh.tet(static_cast<std::size_t>(tets.front()))[0]), hi = lo;
  for (auto t : tets)
    for (auto n : mesh.tet(static_cast<std::size_t>(t)))
      for (int k = 0; k < 3; ++k) {
        lo[k] = std::min(lo[k], mesh.coords[3 * n + k]);
        hi[k] = std::max(hi[k], mesh.coords[3 * n + k]);
      }
  return {lo, hi};
}

std::string describe(const Mesh& mesh, const Hole& hole) {
  const auto [lo, hi] = box(mesh, hole.tets);
  char text[256];
  std::snprintf(text, sizeof text, "region %lld (%zu tets, box [%g, %g, %g] - [%g, %g, %g])",
                static_cast<long long>(hole.id), hole.tets.size(), lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
  return text;
}

// The target edge length inside a hole: the spec's, or MeshSize blended like any point data;
// half the poor tet's edge within two edges of a spot where an earlier attempt was poor, but
// never below h / sigma: finer, the spot's tets would be off size for the next mark, which
// would cut them out again.
SizeAt target_size(const SizeSpec* spec, const Field* mesh_size, const OldCells& old,
                   const std::vector<PoorSpot>& finer, double sigma) {
  return [spec, mesh_size, &old, &finer, sigma](const Point& p) {
    double h = 0;
    if (spec) {
      h = spec->at(p);
    } else {
      for (const auto& [node, w] : old.node_weights(p)) h += w * mesh_size->value(static_cast<std::size_t>(node));
    }
    const double floor = h / sigma;
    for (const auto& s : finer)
      if (std::hypot(p[0] - s.at[0], p[1] - s.at[1], p[2] - s.at[2]) < 2 * s.edge)
        h = std::max(floor, std::min(h, s.edge / 2));
    return h;
  };
}

// Adds tets to a hole; a tet of another hole brings that whole hole along.
void grow(const Mesh& mesh, std::vector<Hole>& holes, std::size_t index, const std::vector<LocalId>& tets,
          std::vector<std::int32_t>& hole_of, const std::string& why) {
  Hole& hole = holes[index];
  for (auto t : tets) {
    if (mesh.tet_ghost[t] != kOwned)
      throw RegionFailure(describe(mesh, hole) + ": " + why + " reaches tets owned by another rank (run "
                          "remesh-repartition with a larger --margin)");
    const auto other = hole_of[t];
    if (other == static_cast<std::int32_t>(index)) continue;
    if (other < 0) {
      hole_of[t] = static_cast<std::int32_t>(index);
      hole.tets.push_back(t);
      continue;
    }
    Hole& absorbed = holes[other];
    absorbed.alive = false;
    for (auto u : absorbed.tets) hole_of[u] = static_cast<std::int32_t>(index);
    hole.tets.insert(hole.tets.end(), absorbed.tets.begin(), absorbed.tets.end());
    hole.absorbed.push_back(absorbed.id);
    hole.absorbed.insert(hole.absorbed.end(), absorbed.absorbed.begin(), absorbed.absorbed.end());
    hole.failures.insert(hole.failures.end(), absorbed.failures.begin(), absorbed.failures.end());
    hole.finer.insert(hole.finer.end(), absorbed.finer.begin(), absorbed.finer.end());
    hole.enlargements = std::max(hole.enlargements, absorbed.enlargements);
    hole.seconds += absorbed.seconds;
  }
  std::sort(hole.tets.begin(), hole.tets.end());
}

// Rounds of removing pinches and thin faces before a fill is tried anyway (each round takes
// a few tets).
constexpr int kClearingRounds = 8;
// Most places of a hole where the target size is halved after poor fills.
constexpr std::size_t kMaxFinerSpots = 64;
// Boundary triangles (not walls) with a smaller angle are moved out of the way (degrees).
constexpr double kMinInterfaceAngle = 12.0;

// Tries the hole until a fill is accepted or the enlargements run out; grows it in between.
void fill_hole(const Mesh& mesh, const Csr& node_tets, const std::vector<LocalId>& neighbour, std::vector<Hole>& holes,
               std::size_t index, std::vector<std::int32_t>& hole_of, std::vector<bool>& in_hole,
               const HoleFiller& filler, const RemeshOptions& options, const SizeSpec* spec, const Field* mesh_size) {
  const auto start = std::chrono::steady_clock::now();
  int clearing_rounds = 0;
  while (true) {
    Hole& hole = holes[index];
    for (auto t : hole.tets) in_hole[t] = true;
    std::string failure;
    std::vector<LocalId> in_the_way, near;  // near: mesh nodes where the fill was poor
    try {
      hole.boundary = hole_boundary(mesh, hole.tets, in_hole, neighbour);
      const auto points = boundary_points(mesh, hole.boundary);
      if (clearing_rounds < kClearingRounds) {
        in_the_way = pinch_tets(mesh, node_tets, hole.boundary, in_hole);
        if (in_the_way.empty()) in_the_way = tets_behind_thin_faces(hole.boundary, points, kMinInterfaceAngle);
      }
      if (in_the_way.empty()) {
        failure = boundary_defect(hole.boundary, points);
        if (failure.empty()) {
          const OldCells old(mesh, hole.tets, hole.boundary.nodes);
          const auto size = target_size(spec, mesh_size, old, hole.finer, options.fill.sigma);
          hole.filled = filler.fill(hole.boundary, points, size, hole.enlargements < options.max_enlarge);
        }
      }
    } catch (const FillFailure& e) {
      failure = e.what();
      for (auto i : e.near) near.push_back(hole.boundary.nodes[static_cast<std::size_t>(i)]);
      // The size callback looks at every spot: a few dozen are what a real fill needs.
      for (const auto& spot : e.spots)
        if (hole.finer.size() < kMaxFinerSpots) hole.finer.push_back(spot);
    } catch (const Error& e) {
      for (auto t : hole.tets) in_hole[t] = false;
      throw RegionFailure(describe(mesh, hole) + ": " + e.what());
    }
    for (auto t : hole.tets) in_hole[t] = false;
    if (!in_the_way.empty()) {
      ++clearing_rounds;
      grow(mesh, holes, index, in_the_way, hole_of, "taking in the tets at a pinch or a thin face of its boundary");
      continue;
    }
    if (failure.empty()) break;
    hole.failures.push_back(failure);
    if (hole.enlargements == options.max_enlarge)
      throw RegionFailure(describe(mesh, hole) + ": no valid fill after " + std::to_string(hole.enlargements) +
                          " enlargements; last attempt: " + failure);
    for (auto t : hole.tets) in_hole[t] = true;
    // Where a few tets were poor, the tets around their boundary corners go in (the trouble is
    // local); otherwise, or if there are none left there, a whole layer.
    auto layer = tets_around_nodes(node_tets, near, in_hole);
    if (layer.empty()) layer = hole_layer(mesh, node_tets, hole.tets, in_hole);
    for (auto t : hole.tets) in_hole[t] = false;
    ++hole.enlargements;
    clearing_rounds = 0;
    grow(mesh, holes, index, layer, hole_of, "enlargement " + std::to_string(hole.enlargements));
  }
  holes[index].seconds += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// Removes the holes' tets and puts their fills in, with data for what is new.
void replace_holes(Mesh& mesh, const std::vector<Hole>& holes, const std::vector<std::int32_t>& hole_of) {
  std::vector<bool> keep_tet(mesh.num_tets());
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) keep_tet[t] = mesh.tet_ghost[t] == kOwned && hole_of[t] < 0;
  std::vector<std::byte> record(mesh.tet_fields.record_bytes());
  for (const auto& hole : holes) {
    if (!hole.alive) continue;
    const OldCells old(mesh, hole.tets, hole.boundary.nodes);
    std::vector<LocalId> local(hole.boundary.nodes.begin(), hole.boundary.nodes.end());
    for (const auto& p : hole.filled.new_points) {
      local.push_back(static_cast<LocalId>(mesh.num_nodes()));
      mesh.coords.insert(mesh.coords.end(), p.begin(), p.end());
      mesh.node_gid.push_back(-1);
      append_interpolated(mesh.node_fields, old.node_weights(p));
    }
    for (std::size_t t = 0; t < hole.filled.num_tets(); ++t) {
      Point centroid{0, 0, 0};
      for (int v = 0; v < 4; ++v) {
        const LocalId n = local[static_cast<std::size_t>(hole.filled.tets[4 * t + v])];
        mesh.tet_nodes.push_back(n);
        for (int k = 0; k < 3; ++k) centroid[k] += mesh.coords[3 * n + k] / 4;
      }
      mesh.tet_gid.push_back(-1);
      mesh.tet_ghost.push_back(kOwned);
      mesh.tet_fields.write_record(static_cast<std::size_t>(old.cell_for(centroid)), record.data());
      mesh.tet_fields.append_record(record);
      keep_tet.push_back(true);
      const std::size_t added = mesh.num_tets() - 1;
      if (Field* mark = mesh.tet_fields.find(kRemeshMark)) mark->set(added, 0, 0);
      if (Field* region = mesh.tet_fields.find(kRegion)) region->set(added, 0, -1);
    }
  }
  if (Field* displacement = mesh.node_fields.find(kDisplacement))
    std::fill(displacement->bytes.begin(), displacement->bytes.end(), std::byte{0});
  std::vector<bool> keep_tri(mesh.num_tris());
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) keep_tri[s] = mesh.tri_ghost[s] == kOwned;
  mesh.keep(keep_tet, keep_tri);
}

}  // namespace

std::vector<RegionReport> remesh_regions(Mesh& mesh, const std::vector<GlobalId>& region, const RemeshOptions& options,
                                         const SizeSpec* spec) {
  const Field* mesh_size = mesh.node_fields.find(kMeshSize);
  if (!spec && !mesh_size) throw Error("no size specification given and no point array MeshSize");
  std::vector<Hole> holes;
  std::vector<std::int32_t> hole_of(mesh.num_tets(), -1);
  {
    std::map<GlobalId, std::vector<LocalId>> by_id;
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (region[t] >= 0 && mesh.tet_ghost[t] == kOwned) by_id[region[t]].push_back(static_cast<LocalId>(t));
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (region[t] >= 0 && mesh.tet_ghost[t] != kOwned && by_id.count(region[t]))
        throw RegionFailure("region " + std::to_string(region[t]) +
                            " is split between ranks (run remesh-repartition first)");
    for (auto& [id, tets] : by_id) {
      for (auto t : tets) hole_of[t] = static_cast<std::int32_t>(holes.size());
      Hole hole;
      hole.id = id;
      hole.tets = std::move(tets);
      holes.push_back(std::move(hole));
    }
  }
  if (holes.empty()) {
    replace_holes(mesh, holes, hole_of);
    return {};
  }
  const auto node_tets = node_to_tets(mesh);
  const auto neighbour = face_neighbours(mesh, node_tets);
  const HoleFiller filler(options.fill);
  std::vector<bool> in_hole(mesh.num_tets(), false);
  for (std::size_t i = 0; i < holes.size(); ++i)
    if (holes[i].alive)
      fill_hole(mesh, node_tets, neighbour, holes, i, hole_of, in_hole, filler, options, spec, mesh_size);

  std::vector<RegionReport> reports;
  for (const auto& hole : holes) {
    if (!hole.alive) continue;
    RegionReport r;
    r.id = hole.id;
    r.absorbed = hole.absorbed;
    r.tets_in = static_cast<std::int64_t>(hole.tets.size());
    r.tets_out = static_cast<std::int64_t>(hole.filled.num_tets());
    r.new_nodes = static_cast<std::int64_t>(hole.filled.new_points.size());
    r.enlargements = hole.enlargements;
    r.wall_triangles = std::count(hole.boundary.across.begin(), hole.boundary.across.end(), -1);
    r.failures = hole.failures;
    r.seconds = hole.seconds;
    r.min_dihedral = hole.filled.min_dihedral;
    r.max_sliver = hole.filled.max_sliver;
    r.max_skewness = hole.filled.max_skewness;
    r.mean_radius_ratio = hole.filled.mean_radius_ratio;
    r.size_conformity = hole.filled.size_conformity;
    r.filler = hole.filled.filler;
    r.algorithm = hole.filled.algorithm;
    r.why = hole.filled.why;
    const auto [lo, hi] = box(mesh, hole.tets);
    r.lo = lo;
    r.hi = hi;
    reports.push_back(r);
  }
  replace_holes(mesh, holes, hole_of);
  return reports;
}

namespace {
void put_text(ByteWriter& w, const std::string& text) {
  w.put(static_cast<std::uint64_t>(text.size()));
  std::memcpy(w.grow(text.size()), text.data(), text.size());
}
std::string get_text(ByteReader& r) {
  const auto n = r.get<std::uint64_t>();
  const auto bytes = r.take(n);
  return std::string(reinterpret_cast<const char*>(bytes.data()), n);
}
}  // namespace

std::vector<std::pair<int, RegionReport>> gather_reports(const std::vector<RegionReport>& reports, const Comm& comm) {
  std::vector<std::vector<std::byte>> out(comm.size());
  ByteWriter w(out[0]);
  w.put(static_cast<std::uint64_t>(reports.size()));
  for (const auto& r : reports) {
    w.put(r.id);
    w.put(r.tets_in);
    w.put(r.tets_out);
    w.put(r.new_nodes);
    w.put(r.enlargements);
    w.put(r.wall_triangles);
    w.put(r.seconds);
    w.put(r.min_dihedral);
    w.put(r.max_sliver);
    w.put(r.max_skewness);
    w.put(r.mean_radius_ratio);
    w.put(r.size_conformity);
    w.put(r.filler);
    w.put(r.algorithm);
    put_text(w, r.why);
    w.put(r.lo);
    w.put(r.hi);
    w.put(static_cast<std::uint64_t>(r.absorbed.size()));
    for (auto id : r.absorbed) w.put(id);
    w.put(static_cast<std::uint64_t>(r.failures.size()));
    for (const auto& f : r.failures) put_text(w, f);
  }
  const auto in = comm.exchange(out);
  std::vector<std::pair<int, RegionReport>> all;
  if (comm.rank() != 0) return all;
  for (int rank = 0; rank < comm.size(); ++rank) {
    ByteReader reader(in.from(rank));
    const auto count = reader.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < count; ++k) {
      RegionReport r;
      r.id = reader.get<GlobalId>();
      r.tets_in = reader.get<std::int64_t>();
      r.tets_out = reader.get<std::int64_t>();
      r.new_nodes = reader.get<std::int64_t>();
      r.enlargements = reader.get<int>();
      r.wall_triangles = reader.get<std::int64_t>();
      r.seconds = reader.get<double>();
      r.min_dihedral = reader.get<double>();
      r.max_sliver = reader.get<double>();
      r.max_skewness = reader.get<double>();
      r.mean_radius_ratio = reader.get<double>();
      r.size_conformity = reader.get<double>();
      r.filler = reader.get<Filler>();
      r.algorithm = reader.get<FillAlgorithm>();
      r.why = get_text(reader);
      r.lo = reader.get<std::array<double, 3>>();
      r.hi = reader.get<std::array<double, 3>>();
      r.absorbed.resize(reader.get<std::uint64_t>());
      for (auto& id : r.absorbed) id = reader.get<GlobalId>();
      r.failures.resize(reader.get<std::uint64_t>());
      for (auto& f : r.failures) f = get_text(reader);
      all.emplace_back(rank, std::move(r));
    }
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.second.id < b.second.id; });
  return all;
}

}  // namespace remesh
