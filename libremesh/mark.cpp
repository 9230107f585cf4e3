#include "mark.hpp"

#include <vtkType.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <deque>
#include <optional>

#include "adjacency.hpp"
#include "colour.hpp"
#include "halo.hpp"
#include "intersect.hpp"
#include "migrate.hpp"
#include "pair_tests.hpp"
#include "quality.hpp"
#include "sizing.hpp"
#include "vector3.hpp"

namespace remesh {

Point old_point(const Mesh& mesh, const Field* disp, LocalId n) {
  Point p = mesh.point(n);
  if (disp)
    for (int k = 0; k < 3; ++k) p[k] -= disp->value(static_cast<std::size_t>(n), k);
  return p;
}

namespace {

using vec::distance;

TetPoints tet_points(const Mesh& mesh, std::size_t t) {
  const auto v = mesh.tet(t);
  return {mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2]), mesh.point(v[3])};
}

void store_marks(Mesh& mesh, const std::vector<std::uint8_t>& marks, const std::vector<std::uint8_t>& wall_marks) {
  mesh.tet_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, marks);
  mesh.tri_fields.assign(kRemeshMark, VTK_UNSIGNED_CHAR, 1, wall_marks);
  // Regions are components of the marks: those of earlier marks are void now.
  for (FieldSet* cells : {&mesh.tet_fields, &mesh.tri_fields})
    if (Field* region = cells->find(kRegion))
      for (std::size_t c = 0; c < region->size(); ++c) region->set(c, 0, -1);
}

// The pairs the walk has tested, kept by tet: a pair goes under a tet of it that this rank owns
// (the one with the smaller id if it owns both, so that either order finds it), else under the
// tet the walk considered. The walk's lookups follow the mesh, so the few cache lines of one
// tet's partners are at hand; a hash table of pairs made each lookup a cache and TLB miss, most
// of the walk's search. The chunks are kept in segments of fixed size: one growing array was
// copied into fresh pages at every doubling.
class TestedPairs {
 public:
  explicit TestedPairs(std::size_t tets) : head_(tets, kNone) {}
  // Adds `partner` to the partners of `tet`; false if it was there already.
  bool insert(LocalId tet, GlobalId partner) {
    std::int32_t& head = head_[static_cast<std::size_t>(tet)];
    for (std::int32_t c = head; c != kNone; c = chunk(c).next) {
      const Chunk& at = chunk(c);
      for (std::int32_t k = 0; k < at.size; ++k)
        if (at.partners[static_cast<std::size_t>(k)] == partner) return false;
    }
    if (head == kNone || chunk(head).size == kPerChunk) {
      if (segments_.empty() || segments_.back().size() == kPerSegment) segments_.emplace_back().reserve(kPerSegment);
      segments_.back().push_back(Chunk{{}, 0, head});
      head = static_cast<std::int32_t>((segments_.size() - 1) * kPerSegment + segments_.back().size() - 1);
    }
    Chunk& at = chunk(head);
    at.partners[static_cast<std::size_t>(at.size++)] = partner;
    return true;
  }

 private:
  static constexpr std::int32_t kNone = -1;
  static constexpr std::int32_t kPerChunk = 7;
  struct Chunk {  // one cache line
    std::array<GlobalId, kPerChunk> partners;
    std::int32_t size;
    std::int32_t next;  // the tet's older chunk
  };
  static constexpr std::size_t kPerSegment = std::size_t{1} << 15;  // 2 MB
  Chunk& chunk(std::int32_t c) {
    const auto at = static_cast<std::size_t>(c);
    return segments_[at / kPerSegment][at % kPerSegment];
  }
  std::vector<std::int32_t> head_;  // per local tet: its newest chunk
  std::vector<std::vector<Chunk>> segments_;
};

// A tet as the walk passes it between ranks: id, owner and the points after the motion.
struct TetRef {
  GlobalId gid;
  std::int32_t owner;
  LocalId at_owner;  // its local index on its owner
  bool moved;        // a corner moved: two tets that did not both stay where they were may overlap
  TetPoints points;
};

// Expand `tet` (on the receiving rank, its owner) against `other`.
struct Message {
  LocalId tet;
  TetRef other;
};

}  // namespace

const Field* accepted_quality(const Mesh& mesh) {
  const Field* f = mesh.tet_fields.find(kAcceptedQuality);
  if (f && (f->components != 2 || !f->floating()))
    throw Error(std::string("the cell array ") + kAcceptedQuality + " must be floating-point with two components");
  return f;
}

const Field* accepted_size(const Mesh& mesh) {
  const Field* f = mesh.tri_fields.find(kAcceptedSize);
  if (f && (f->components != 1 || !f->floating()))
    throw Error(std::string("the cell array ") + kAcceptedSize + " must be floating-point with one component");
  return f;
}

const Field* displacement_field(const Mesh& mesh) {
  const Field* d = mesh.node_fields.find(kDisplacement);
  if (d && d->components != 3) throw Error(std::string(kDisplacement) + " must have three components");
  return d;
}

namespace {

// Scales the nodes' spacing by one factor so that the tets it implies over the whole mesh
// (implied_tets at each tet's corner mean, `old` points) are the mesh's own count, so that the
// implied count the fill reports means the same with and without a spec (the mean edge at the
// nodes alone implies fewer: docs/design.md, "Size"). The sum is in fixed point, so that it is
// the same on any rank count.
void calibrate_to_count(const Mesh& mesh, const std::vector<Point>& old, std::vector<double>& size, const Comm& comm) {
  constexpr double kUnit = 4294967296.0;  // 2^32 per tet implied
  std::int64_t implied = 0, tets = 0;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const auto v = mesh.tet(t);
    const double h = (size[v[0]] + size[v[1]] + size[v[2]] + size[v[3]]) / 4;
    const double volume = std::abs(signed_volume(old[v[0]], old[v[1]], old[v[2]], old[v[3]]));
    implied += std::llround(std::min(implied_tets(volume, h), 1e6) * kUnit);
    ++tets;
  }
  implied = comm.sum(implied), tets = comm.sum(tets);
  if (implied <= 0 || tets == 0) return;
  const double scale = std::cbrt(static_cast<double>(implied) / kUnit / static_cast<double>(tets));
  for (auto& h : size) h *= scale;
}

}  // namespace

std::vector<double> assign_mesh_size(Mesh& mesh, const Comm& comm, const SizeSpec* spec, Topology* topology) {
  std::vector<double> size(mesh.num_nodes(), 0.0);
  if (spec) {
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) size[n] = spec->at(mesh.point(static_cast<LocalId>(n)));
  } else if (const Field* given = mesh.node_fields.find(kMeshSize)) {
    if (given->components != 1) throw Error(std::string(kMeshSize) + " must have one component");
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) size[n] = given->value(n);
  } else {
    // Mean edge length at each node in the last valid mesh, summed in global-id order so every
    // piece computes the same bits; ghost-only nodes, whose edges are not all here, get the
    // owner's value. The old points once per node, not through the displacement array at both
    // ends of every edge. Then scaled so that the mesh implies its own tet count
    // (calibrate_to_count).
    const Field* disp = displacement_field(mesh);
    std::vector<Point> old(mesh.num_nodes());
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) old[n] = old_point(mesh, disp, static_cast<LocalId>(n));
    std::optional<Topology> own;
    Topology& topo = shared_or_own(topology, own, mesh, comm);
    const auto neighbours = node_neighbours(mesh, topo.node_tets());
    std::vector<std::pair<GlobalId, double>> edges;
    for (std::size_t n = 0; n < mesh.num_nodes(); ++n) {
      edges.clear();
      for (auto m : neighbours.row(n)) edges.emplace_back(mesh.node_gid[m], distance(old[n], old[m]));
      std::sort(edges.begin(), edges.end());
      double sum = 0;
      for (const auto& e : edges) sum += e.second;
      size[n] = edges.empty() ? 0.0 : sum / static_cast<double>(edges.size());
    }
    topo.node_halo().sync(comm, size);
    calibrate_to_count(mesh, old, size, comm);
  }
  mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, size);
  return size;
}

namespace {

// Whether a corner of each tet moved, as its owner sees it, so that every rank filters the
// same pairs.
std::vector<std::uint8_t> moved_tets(const Mesh& mesh, const Comm& comm, const Field& disp, const Halo& halo) {
  std::vector<std::uint8_t> node_moved(mesh.num_nodes(), 0);
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n)
    node_moved[n] = disp.value(n, 0) != 0.0 || disp.value(n, 1) != 0.0 || disp.value(n, 2) != 0.0;
  std::vector<std::uint8_t> tet_moved(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    const auto v = mesh.tet(t);
    tet_moved[t] = node_moved[v[0]] | node_moved[v[1]] | node_moved[v[2]] | node_moved[v[3]];
  }
  halo.sync(comm, tet_moved);
  return tet_moved;
}

// The paper's walk for overlapping tets: from the moved tets that are inverted or on the
// boundary, pairs of tets that overlap expand to their face neighbours, round after round, on
// whichever ranks hold them, until no rank has anything left to expand.
class IntersectionWalk {
 public:
  IntersectionWalk(const Mesh& mesh, const Comm& comm, Topology& topology)
      : mesh_(mesh),
        comm_(comm),
        neighbour_(topology.face_neighbours()),
        halo_(topology.tet_halo()),
        at_owner_(mesh.num_tets()),
        tet_moved_(moved_tets(mesh, comm, *displacement_or_throw(mesh), halo_)),
        hit_(mesh.num_tets(), 0),
        outbox_(comm.size()),
        tested_(mesh.num_tets()),
        channel_(comm),
        round_tests_(channel_.comm()) {
    // Every tet's index on its owner, so that a pair found anywhere reaches its tets' owners
    // without a map of every tet's id (a hash map whose cost followed the mesh, not the motion).
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) at_owner_[t] = static_cast<LocalId>(t);
    halo_.sync(comm, at_owner_);
  }

  // Seeds: owned tets with a moved node that are inverted or on the boundary, against their
  // face neighbours.
  void seed_round() {
    std::vector<LocalId> seeds;
    for (std::size_t t = 0; t < mesh_.num_tets(); ++t) {
      if (mesh_.tet_ghost[t] != kOwned || !tet_moved_[t]) continue;
      ++moved_tets_;
      const auto p = tet_points(mesh_, t);
      bool seed = orientation(p[0], p[1], p[2], p[3]) <= 0;
      for (int f = 0; f < 4; ++f) seed = seed || neighbour_[4 * t + f] == kNoNeighbour;
      if (seed) seeds.push_back(static_cast<LocalId>(t));
    }
    run_round(4 * static_cast<std::int64_t>(seeds.size()), [&] {
      for (auto t : seeds)
        for (int f = 0; f < 4; ++f)
          if (const LocalId n = neighbour_[4 * static_cast<std::size_t>(t) + f]; n >= 0) consider(t, ref(n));
    });
  }

  // One round of expansions, those sent here included; false (on every rank) once no rank has
  // any left.
  bool expansion_round() {
    std::int64_t pending = static_cast<std::int64_t>(expansions_.size());
    for (const auto& box : outbox_) pending += static_cast<std::int64_t>(box.size());
    if (comm_.sum(pending) == 0) return false;
    ++rounds_;
    const auto received = comm_.exchange(outbox_);
    for (auto& box : outbox_) box.clear();
    for (const auto& m : received.data) expansions_.emplace_back(m.tet, m.other);
    std::int64_t load = 0;
    for (const auto& e : expansions_) load += hit_[e.first] ? 4 : 8;
    run_round(load, [&] {
      while (!expansions_.empty()) {
        const auto [t, other] = expansions_.front();
        expansions_.pop_front();
        expand_at(t, other);
      }
    });
    return true;
  }

  // Per local tet: it overlaps another (ghosts as their owners found). Collective.
  std::vector<bool> hits(MarkCounts* counts) {
    halo_.sync(comm_, hit_);
    if (counts) {
      counts->intersection_tests += comm_.sum(tests_);
      counts->intersection_tests_shipped += comm_.sum(shipped_tests_);
      counts->intersecting_pairs += comm_.sum(pairs_);
      counts->rounds += rounds_;
      counts->moved_tets += comm_.sum(moved_tets_);
      counts->intersection_seconds +=
          comm_.max(std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
    }
    return {hit_.begin(), hit_.end()};
  }

 private:
  static const Field* displacement_or_throw(const Mesh& mesh) {
    const Field* disp = displacement_field(mesh);
    if (!disp) throw Error(std::string("the intersection check needs the point array ") + kDisplacement);
    return disp;
  }

  TetRef ref(LocalId t) const {
    return TetRef{mesh_.tet_gid[t], halo_.owner[t], at_owner_[t], tet_moved_[t] != 0,
                  tet_points(mesh_, static_cast<std::size_t>(t))};
  }

  // Every tet of an overlapping pair expands at its owner, against the other one, and is
  // marked there (the halo gives its copies the mark at the end).
  void expand(const TetRef& tet, const TetRef& other) {
    if (tet.owner == comm_.rank())
      expansions_.emplace_back(tet.at_owner, other);
    else
      outbox_[tet.owner].push_back({tet.at_owner, other});
  }

  // A tet's face neighbours need testing against the tet itself once, at its first overlap,
  // and against each tet it overlaps. An expansion comes once per pair tested (two ranks
  // rarely test the same pair), so repeating one costs less than a set of expanded pairs would.
  void expand_at(LocalId t, const TetRef& other) {
    const bool first_overlap = hit_[t] == 0;
    hit_[t] = 1;
    const TetRef self = ref(t);
    for (int f = 0; f < 4; ++f) {
      const LocalId n = neighbour_[4 * static_cast<std::size_t>(t) + f];
      if (n < 0) continue;
      if (first_overlap) consider(n, self);
      consider(n, other);
    }
  }

  // `a` is always here; `b` may be known only by the reference the walk brought along. A pair
  // not seen before goes to the round's tests (PairTests, which share them out over the ranks
  // while the search goes on, served every few thousand pairs).
  void consider(LocalId a, const TetRef& b) {
    const GlobalId ga = mesh_.tet_gid[a];
    if (ga == b.gid) return;
    // Tets of the last valid mesh that are both still where they were do not overlap.
    if (!tet_moved_[a] && !b.moved) return;
    // Boxes apart is cheaper to see again than to remember.
    const auto points = tet_points(mesh_, static_cast<std::size_t>(a));
    if (boxes_apart(points, b.points)) return;
    const bool a_owned = mesh_.tet_ghost[a] == kOwned, b_owned = b.owner == comm_.rank();
    const bool under_b = b_owned && (!a_owned || b.gid < ga);
    if (!tested_.insert(under_b ? b.at_owner : a, under_b ? ga : b.gid)) return;
    candidates_.emplace_back(a, b);
    round_tests_.add(points, b.points);
    if (++unserved_ == kServeEvery) {
      round_tests_.serve();
      unserved_ = 0;
    }
  }

  // A round: the search proposes pairs, the new ones are tested, and those that overlap expand
  // in the next round, here or at the owner of their tet. `load`: the pairs this rank's search
  // will propose, about, for sharing out the tests.
  template <class Search>
  void run_round(std::int64_t load, Search&& search) {
    round_tests_.start(comm_.allgather(load));
    search();
    const auto& overlap = round_tests_.finish();
    shipped_tests_ += round_tests_.shipped();
    tests_ += static_cast<std::int64_t>(candidates_.size());
    for (std::size_t k = 0; k < candidates_.size(); ++k)
      if (overlap[k]) {
        ++pairs_;
        const TetRef a = ref(candidates_[k].first);
        expand(a, candidates_[k].second);
        expand(candidates_[k].second, a);
      }
    candidates_.clear();
  }

  static constexpr std::size_t kServeEvery = 4096;
  const Mesh& mesh_;
  const Comm& comm_;
  const std::vector<LocalId>& neighbour_;
  const Halo& halo_;
  const std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
  std::vector<LocalId> at_owner_;
  std::vector<std::uint8_t> tet_moved_, hit_;
  std::vector<std::vector<Message>> outbox_;
  std::deque<std::pair<LocalId, TetRef>> expansions_;  // (owned tet, the tet it overlaps)
  TestedPairs tested_;
  PrivateComm channel_;
  PairTests round_tests_;
  std::vector<std::pair<LocalId, TetRef>> candidates_;
  std::size_t unserved_ = 0;
  std::int64_t tests_ = 0, shipped_tests_ = 0, pairs_ = 0, moved_tets_ = 0, rounds_ = 0;
};

std::vector<bool> walk_intersections(const Mesh& mesh, const Comm& comm, Topology& topology, MarkCounts* counts) {
  IntersectionWalk walk(mesh, comm, topology);
  walk.seed_round();
  while (walk.expansion_round()) {
  }
  return walk.hits(counts);
}

}  // namespace

std::vector<bool> intersecting_tets(const Mesh& mesh, const Comm& comm, MarkCounts* counts) {
  Topology topology(mesh, comm);
  return walk_intersections(mesh, comm, topology, counts);
}

int room_needed(std::uint8_t mark, double swept, double edge) {
  if (mark == 0) return 0;
  if (swept > 0) return std::clamp(static_cast<int>(std::ceil(swept / edge)) + 1, kMinRoom, kMaxRoom);
  return (mark & (kMarkInvalid | kMarkMotion)) ? kMinRoom : 0;
}

void grow_marks(const Mesh& mesh, const Halo& tet_halo, std::vector<std::uint8_t>& marks, std::uint8_t added,
                std::vector<std::uint8_t> room, const Comm& comm) {
  const int layers = static_cast<int>(comm.max(static_cast<std::int64_t>(
      room.empty() ? 0 : *std::max_element(room.begin(), room.end()))));
  for (int layer = 0; layer < layers; ++layer) {
    std::vector<std::uint8_t> node_room(mesh.num_nodes(), 0);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      for (auto n : mesh.tet(t)) node_room[n] = std::max(node_room[n], room[t]);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
      if (mesh.tet_ghost[t] != kOwned) continue;
      std::uint8_t reach = 0;
      for (auto n : mesh.tet(t)) reach = std::max(reach, node_room[n]);
      if (reach == 0) continue;
      if (marks[t] == 0) marks[t] = added;
      // Room passes on through tets marked for their own reasons too: they are no wall.
      room[t] = std::max<std::uint8_t>(room[t], reach - 1);
    }
    tet_halo.sync(comm, marks);
    tet_halo.sync(comm, room);
  }
}

void grow_across_faces(const Mesh& mesh, const std::vector<LocalId>& neighbour, const Halo& tet_halo,
                       std::vector<std::uint8_t>& marks, std::uint8_t added, std::uint8_t from, const Comm& comm) {
  std::vector<std::uint8_t> grown = marks;
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned || marks[t] != 0) continue;
    for (int f = 0; f < 4; ++f)
      if (const LocalId n = neighbour[4 * t + f]; n >= 0 && (marks[static_cast<std::size_t>(n)] & from))
        grown[t] |= added;
  }
  marks = std::move(grown);
  tet_halo.sync(comm, marks);
}

namespace {

// Whether the triangle's normal now points against (or has no direction, unlike) its normal
// before the motion, while some of its corners moved and some did not: a wall that stays,
// dragged at a corner by a body that moves. A body's own triangles all move (a rigid turn of
// more than 90 degrees in one step is no fold).
bool turned_over(const std::array<Point, 3>& p, const Field& displacement, std::span<const LocalId, 3> v) {
  std::array<Point, 3> before;
  int moved = 0;
  for (int i = 0; i < 3; ++i) {
    bool corner_moved = false;
    for (int k = 0; k < 3; ++k) {
      const double d = displacement.value(static_cast<std::size_t>(v[i]), k);
      before[i][k] = p[i][k] - d;
      corner_moved = corner_moved || d != 0.0;
    }
    moved += corner_moved;
  }
  if (moved == 0 || moved == 3) return false;
  const auto now = vec::cross(vec::sub(p[1], p[0]), vec::sub(p[2], p[0]));
  const auto then = vec::cross(vec::sub(before[1], before[0]), vec::sub(before[2], before[0]));
  return vec::dot(then, then) > 0 && vec::dot(now, then) <= 0;
}

// Per local tet, the bits of the criteria a tet fails on its own (owned tets only). Quality and
// size marks only where a volume fill can change something: not on tets whose four corners
// are wall nodes (the fill keeps every wall triangle and node, so what the walls'
// discretisation forces there stays), and no quality mark on tets a fill already accepted
// past the limits (AcceptedQuality) unless they have become worse since.
std::vector<std::uint8_t> tet_marks(const Mesh& mesh, const MarkOptions& options, const std::vector<double>& size,
                                    const Field* disp) {
  std::vector<std::uint8_t> marks(mesh.num_tets(), 0);
  std::vector<bool> on_wall(mesh.num_nodes(), false);
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    for (auto n : mesh.tri(s)) on_wall[n] = true;
  const Field* accepted = accepted_quality(mesh);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    const auto p = tet_points(mesh, t);
    const auto v = mesh.tet(t);
    const bool positive = orientation(p[0], p[1], p[2], p[3]) > 0;
    if (options.invalid && !positive) marks[t] |= kMarkInvalid;
    const bool walls_only = on_wall[v[0]] && on_wall[v[1]] && on_wall[v[2]] && on_wall[v[3]];
    if (options.quality && positive && !walls_only) {
      const double lambda_limit = std::max(options.max_sliver, accepted ? accepted->value(t, 0) : 0.0);
      const double kappa_limit = std::max(options.max_skewness, accepted ? accepted->value(t, 1) : 0.0);
      if (sliver(p[0], p[1], p[2], p[3]) > lambda_limit || skewness(p[0], p[1], p[2], p[3]) > kappa_limit)
        marks[t] |= kMarkQuality;
    }
    if (options.size && !walls_only &&
        off_size(size_ratio(p, {size[v[0]], size[v[1]], size[v[2]], size[v[3]]}), options.sigma))
      marks[t] |= kMarkSize;
    if (options.max_volume_change) {
      const Point q[4] = {old_point(mesh, disp, v[0]), old_point(mesh, disp, v[1]), old_point(mesh, disp, v[2]),
                          old_point(mesh, disp, v[3])};
      const double before = signed_volume(q[0], q[1], q[2], q[3]);
      const double after = signed_volume(p[0], p[1], p[2], p[3]);
      if (before > 0 && std::abs(after - before) > *options.max_volume_change * before) marks[t] |= kMarkMotion;
    }
  }
  return marks;
}

// Per wall triangle, ghosts too (their criteria give every copy the same bits): poor angles,
// folds, size. An owned triangle's bits go onto its tet in `marks` too.
std::vector<std::uint8_t> wall_marks(const Mesh& mesh, Topology& topo, const MarkOptions& options,
                                     const std::vector<double>& size, const Field* disp,
                                     std::vector<std::uint8_t>& marks, MarkCounts& counts) {
  std::vector<std::uint8_t> walls(mesh.num_tris(), 0);
  if (!options.quality && !(options.size && options.walls) && !disp) return walls;
  const Field* accepted_ratio = accepted_size(mesh);
  const auto tri_tet = triangle_tets(mesh, topo.node_tets());
  for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
    const auto v = mesh.tri(s);
    const std::array<Point, 3> p{mesh.point(v[0]), mesh.point(v[1]), mesh.point(v[2])};
    if (options.quality && triangle_min_angle(p[0], p[1], p[2]) < options.min_angle) walls[s] |= kMarkQuality;
    if (disp && turned_over(p, *disp, v)) walls[s] |= kMarkFoldedWall;
    if (options.size && options.walls) {
      const double ratio = triangle_size_ratio(p, {size[v[0]], size[v[1]], size[v[2]]});
      const double kept = accepted_ratio ? accepted_ratio->value(s) : 0.0;
      // The accepted ratio, with 5% for a target that came from MeshSize blended at new nodes.
      const bool no_worse =
          kept > 0 && (ratio < 1 ? kept < 1 && ratio >= kept / 1.05 : kept > 1 && ratio <= kept * 1.05);
      if (off_size(ratio, options.sigma) && !no_worse) walls[s] |= kMarkSize;
    }
    if (mesh.tri_ghost[s] != kOwned) continue;  // its tet's mark comes from its owner (halo)
    marks[tri_tet[s]] |= walls[s];
    counts.wall_triangles += walls[s] != 0;
    counts.folded_walls += (walls[s] & kMarkFoldedWall) != 0;
  }
  return walls;
}

// The node layers each mark takes (room_needed), from how far its corners moved; with --grow,
// every invalid, overlapping or moved mark takes that many (the paper's loops).
std::vector<std::uint8_t> room_for(const Mesh& mesh, const MarkOptions& options, const Field* disp,
                                   const std::vector<std::uint8_t>& marks) {
  std::vector<std::uint8_t> room(mesh.num_tets(), 0);
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (marks[t] == 0) continue;
    const auto v = mesh.tet(t);
    std::array<Point, 4> before;
    double swept = 0;
    for (int k = 0; k < 4; ++k) {
      before[k] = old_point(mesh, disp, v[k]);
      swept = std::max(swept, distance(mesh.point(v[k]), before[k]));
    }
    if (options.grow_loops) {
      if (swept > 0 || (marks[t] & (kMarkInvalid | kMarkMotion))) room[t] = static_cast<std::uint8_t>(*options.grow_loops);
      continue;
    }
    room[t] = static_cast<std::uint8_t>(
        room_needed(marks[t], swept, mean_edge_length(before[0], before[1], before[2], before[3])));
  }
  return room;
}

// The owned tets by the bits they carry, summed over the ranks with the wall counts.
void count_marks(const Mesh& mesh, const Comm& comm, const std::vector<std::uint8_t>& marks, MarkCounts& counts) {
  for (std::size_t t = 0; t < mesh.num_tets(); ++t) {
    if (mesh.tet_ghost[t] != kOwned) continue;
    counts.quality += (marks[t] & kMarkQuality) != 0;
    counts.invalid += (marks[t] & kMarkInvalid) != 0;
    counts.size += (marks[t] & kMarkSize) != 0;
    counts.motion += (marks[t] & kMarkMotion) != 0;
    counts.grown += (marks[t] & kMarkGrown) != 0;
    counts.marked += marks[t] != 0;
  }
  for (auto* c : {&counts.quality, &counts.invalid, &counts.size, &counts.motion, &counts.grown, &counts.marked,
                 &counts.wall_triangles, &counts.folded_walls})
    *c = comm.sum(*c);
}

}  // namespace

MarkCounts mark(Mesh& mesh, const Comm& comm, const MarkOptions& options, const SizeSpec* spec, Stopwatch* clock,
                Topology* topology) {
  if ((options.motion || options.max_volume_change) && !displacement_field(mesh))
    throw Error(std::string("--motion and --max-volume-change need the point array ") + kDisplacement);
  auto phase = [clock](const char* name) {
    if (clock) clock->phase(name);
  };
  MarkCounts counts;
  phase("halo");
  std::optional<Topology> own;
  Topology& topo = shared_or_own(topology, own, mesh, comm);
  const Halo& halo = topo.tet_halo();
  phase("size");
  const std::vector<double> size = options.size ? assign_mesh_size(mesh, comm, spec, &topo) : std::vector<double>{};
  const Field* disp = displacement_field(mesh);  // after MeshSize, which may have moved the point arrays
  phase("criteria");
  auto marks = tet_marks(mesh, options, size, disp);
  const auto walls = wall_marks(mesh, topo, options, size, disp, marks, counts);
  phase("intersections");
  if (options.motion) {
    const auto hit = walk_intersections(mesh, comm, topo, &counts);
    for (std::size_t t = 0; t < mesh.num_tets(); ++t)
      if (hit[t] && mesh.tet_ghost[t] == kOwned) marks[t] |= kMarkMotion;
  }
  halo.sync(comm, marks);
  phase("grow");
  // Node layers by need, then the tets across the faces of every mark (all an unmoved poor or
  // off-size tet gets).
  grow_marks(mesh, halo, marks, kMarkGrown, room_for(mesh, options, disp, marks), comm);
  grow_across_faces(mesh, topo.face_neighbours(), halo, marks, kMarkGrown, static_cast<std::uint8_t>(~kMarkGrown),
                    comm);
  count_marks(mesh, comm, marks, counts);
  store_marks(mesh, marks, walls);
  return counts;
}

}  // namespace remesh
