#include "region_report.hpp"

#include <algorithm>
#include <cmath>
#include <concepts>
#include <cstring>
#include <type_traits>

#include "bytes.hpp"
#include "format.hpp"

namespace remesh {

const char* acceptance_name(Acceptance acceptance) {
  switch (acceptance) {
    case Acceptance::NoWorse: return "no worse";
    case Acceptance::KeptAsItWas: return "kept as it was";
    case Acceptance::Limits: break;
  }
  return "limits";
}

EdgeLengths edge_lengths(std::vector<double> lengths) {
  EdgeLengths e;
  if (lengths.empty()) return e;
  const auto at = [&](double q) {
    const auto k = static_cast<std::size_t>(q * static_cast<double>(lengths.size() - 1));
    std::nth_element(lengths.begin(), lengths.begin() + static_cast<std::ptrdiff_t>(k), lengths.end());
    return lengths[k];
  };
  double sum = 0;
  for (double l : lengths) sum += l;
  e.mean = sum / static_cast<double>(lengths.size());
  e.p10 = at(0.1);
  e.p90 = at(0.9);
  return e;
}

namespace {

template <class T, class Record>
concept same_record = std::same_as<std::remove_const_t<T>, Record>;

// The field lists, each field with its JSON name, in the order the transport sends them.
template <same_record<SizeTry> T, class Visit>
void each_field(T& t, Visit&& visit) {
  visit("size_factor", t.factor), visit("count_ratio", t.count_ratio);
  visit("density_ratio", t.density_ratio);
  visit("seconds", t.seconds), visit("tets", t.tets), visit("closed_gaps", t.closed_gaps);
  visit("threads", t.threads), visit("failure", t.failure);
}

template <same_record<ReplacedQuality> T, class Visit>
void each_field(T& q, Visit&& visit) {
  visit("max_lambda", q.max_sliver), visit("max_kappa", q.max_skewness), visit("removed_tets", q.removed_tets),
      visit("count_scale", q.count_scale), visit("removed_per_implied", q.removed_per_implied),
      visit("removed_implied", q.removed_implied);
}

template <same_record<EdgeLengths> T, class Visit>
void each_field(T& e, Visit&& visit) {
  visit("p10", e.p10), visit("mean", e.mean), visit("p90", e.p90);
}

template <same_record<WallReport> T, class Visit>
void each_field(T& w, Visit&& visit) {
  visit("triangles_replaced", w.old_triangles), visit("triangles_made", w.new_triangles);
  visit("nodes_made", w.new_nodes), visit("max_distance", w.max_distance), visit("max_shift", w.max_shift);
  visit("size_conformity", w.size_conformity), visit("min_size_ratio", w.min_size_ratio);
  visit("max_size_ratio", w.max_size_ratio), visit("volume_change", w.volume_change);
  visit("cad_fallbacks", w.cad_fallbacks), visit("unfolded_patches", w.unfolded_patches);
}

template <same_record<RegionReport> T, class Visit>
void each_field(T& r, Visit&& visit) {
  visit("id", r.id), visit("absorbed", r.absorbed), visit("tets_in", r.tets_in), visit("tets_out", r.tets_out);
  visit("implied_tets", r.implied_tets), visit("removed_edges", r.removed_edges);
  visit("created_edges", r.created_edges);
  visit("new_nodes", r.new_nodes), visit("retries", r.enlargements), visit("wall_triangles", r.wall_triangles);
  visit("failures", r.failures), visit("seconds", r.seconds), visit("min_dihedral_deg", r.min_dihedral);
  visit("max_lambda", r.max_sliver), visit("max_kappa", r.max_skewness);
  visit("mean_radius_ratio", r.mean_radius_ratio), visit("size_conformity", r.size_conformity);
  visit("edge_ratio_mean", r.edge_ratio_mean), visit("edge_ratio_spread", r.edge_ratio_spread);
  visit("new_edges", r.new_edges), visit("size_ratio_mean", r.size_ratio_mean);
  visit("size_ratio_spread", r.size_ratio_spread), visit("sized_tets", r.sized_tets);
  visit("size_tries", r.size_tries), visit("accepted", r.acceptance), visit("replaced", r.replaced);
  visit("filler", r.filler), visit("algorithm", r.algorithm), visit("why", r.why), visit("min", r.lo);
  visit("max", r.hi), visit("walls_remeshed", r.walls_remeshed), visit("walls", r.walls);
}

template <class T>
concept record = requires(T& t) { each_field(t, [](const char*, auto&) {}); };

// Declared before their definitions, which call one another through the field lists.
template <class T>
void put_field(ByteWriter& w, const T& value);
void put_field(ByteWriter& w, const std::string& text);
template <class T>
void put_field(ByteWriter& w, const std::vector<T>& items);
template <class T>
void get_field(ByteReader& r, T& value);
void get_field(ByteReader& r, std::string& text);
template <class T>
void get_field(ByteReader& r, std::vector<T>& items);
template <class T>
Json json_of(const T& value);
template <std::size_t N>
Json json_of(const std::array<char, N>& text);
Json json_of(const std::array<double, 3>& x);
template <class T>
Json json_of(const std::vector<T>& items);

template <class T>
void put_field(ByteWriter& w, const T& value) {
  if constexpr (record<T>)
    each_field(value, [&](const char*, const auto& field) { put_field(w, field); });
  else
    w.put(value);
}
void put_field(ByteWriter& w, const std::string& text) {
  w.put(static_cast<std::uint64_t>(text.size()));
  std::memcpy(w.grow(text.size()), text.data(), text.size());
}
template <class T>
void put_field(ByteWriter& w, const std::vector<T>& items) {
  w.put(static_cast<std::uint64_t>(items.size()));
  for (const auto& item : items) put_field(w, item);
}

template <class T>
void get_field(ByteReader& r, T& value) {
  if constexpr (record<T>)
    each_field(value, [&](const char*, auto& field) { get_field(r, field); });
  else
    value = r.get<T>();
}
void get_field(ByteReader& r, std::string& text) {
  const auto n = r.get<std::uint64_t>();
  const auto bytes = r.take(n);
  text.assign(reinterpret_cast<const char*>(bytes.data()), n);
}
template <class T>
void get_field(ByteReader& r, std::vector<T>& items) {
  items.resize(r.get<std::uint64_t>());
  for (auto& item : items) get_field(r, item);
}

template <class T>
Json json_of(const T& value) {
  if constexpr (record<T>) {
    Json object;
    each_field(value, [&](const char* name, const auto& field) { object[name] = json_of(field); });
    return object;
  } else if constexpr (std::is_same_v<T, Acceptance>) {
    return acceptance_name(value);
  } else if constexpr (std::is_same_v<T, Filler>) {
    return filler_name(value);
  } else if constexpr (std::is_same_v<T, FillAlgorithm>) {
    return algorithm_name(value);
  } else {
    return Json(value);
  }
}
template <std::size_t N>
Json json_of(const std::array<char, N>& text) {
  return std::string(text.data(), strnlen(text.data(), N));
}
Json json_of(const std::array<double, 3>& x) { return std::vector<double>(x.begin(), x.end()); }
template <class T>
Json json_of(const std::vector<T>& items) {
  std::vector<Json> array;
  for (const auto& item : items) array.push_back(json_of(item));
  return array;
}

}  // namespace

std::vector<std::pair<int, RegionReport>> gather_reports(const std::vector<RegionReport>& reports, const Comm& comm) {
  std::vector<std::vector<std::byte>> out(comm.size());
  ByteWriter w(out[0]);
  put_field(w, reports);
  const auto in = comm.exchange(out);
  std::vector<std::pair<int, RegionReport>> all;
  if (comm.rank() != 0) return all;
  for (int rank = 0; rank < comm.size(); ++rank) {
    ByteReader reader(in.from(rank));
    std::vector<RegionReport> theirs;
    get_field(reader, theirs);
    for (auto& r : theirs) all.emplace_back(rank, std::move(r));
  }
  std::sort(all.begin(), all.end(), [](const auto& a, const auto& b) { return a.second.id < b.second.id; });
  return all;
}

Json to_json(const RegionReport& report, int rank) {
  Json item = json_of(report);
  item["rank"] = rank;
  return item;
}

void RegionTotals::PooledRatio::add(double mean, double spread, std::int64_t n) {
  const auto weight = static_cast<double>(n);
  sum += mean * weight;
  squares += (spread * spread + mean * mean) * weight;
  count += n;
}
double RegionTotals::PooledRatio::mean() const { return count > 0 ? sum / static_cast<double>(count) : 0.0; }
double RegionTotals::PooledRatio::spread() const {
  return count > 0 ? std::sqrt(std::max(0.0, squares / static_cast<double>(count) - mean() * mean())) : 0.0;
}

void RegionTotals::add(const RegionReport& r) {
  ++regions_;
  enlargements_ += r.enlargements;
  if (r.acceptance == Acceptance::KeptAsItWas) {
    ++kept_;
    kept_tets_ += r.tets_in;
    kept_sliver_ = std::max(kept_sliver_, r.max_sliver);
    kept_skewness_ = std::max(kept_skewness_, r.max_skewness);
    return;
  }
  tets_in_ += r.tets_in;
  tets_out_ += r.tets_out;
  implied_ += r.implied_tets;
  if (r.tets_in >= kLargeRegion) {
    const double ratio = static_cast<double>(r.tets_out) / static_cast<double>(r.tets_in);
    large_ratio_lo_ = large_regions_ == 0 ? ratio : std::min(large_ratio_lo_, ratio);
    large_ratio_hi_ = std::max(large_ratio_hi_, ratio);
    ++large_regions_;
  }
  new_nodes_ += r.new_nodes;
  min_dihedral_ = std::min(min_dihedral_, r.min_dihedral);
  max_sliver_ = std::max(max_sliver_, r.max_sliver);
  max_skewness_ = std::max(max_skewness_, r.max_skewness);
  radius_ratio_ += r.mean_radius_ratio * static_cast<double>(r.tets_out);
  conforming_ += r.size_conformity * static_cast<double>(r.tets_out);
  by_cgal_ += r.filler == Filler::Cgal;
  edge_ratio_.add(r.edge_ratio_mean, r.edge_ratio_spread, r.new_edges);
  size_ratio_.add(r.size_ratio_mean, r.size_ratio_spread, r.sized_tets);
  if (r.acceptance == Acceptance::NoWorse) {
    ++no_worse_;
    no_worse_sliver_ = std::max(no_worse_sliver_, r.max_sliver);
    no_worse_skewness_ = std::max(no_worse_skewness_, r.max_skewness);
    replaced_sliver_ = std::max(replaced_sliver_, r.replaced.max_sliver);
    replaced_skewness_ = std::max(replaced_skewness_, r.replaced.max_skewness);
  }
  if (!r.walls_remeshed) return;
  const auto& w = r.walls;
  unfolded_ += w.unfolded_patches;
  wall_min_ratio_ = wall_regions_ == 0 ? w.min_size_ratio : std::min(wall_min_ratio_, w.min_size_ratio);
  wall_max_ratio_ = std::max(wall_max_ratio_, w.max_size_ratio);
  ++wall_regions_;
  walls_in_ += w.old_triangles;
  walls_out_ += w.new_triangles;
  wall_distance_ = std::max(wall_distance_, w.max_distance);
  wall_shift_ = std::max(wall_shift_, w.max_shift);
  wall_conforming_ += w.size_conformity * static_cast<double>(w.new_triangles);
  wall_volume_change_ = std::max(wall_volume_change_, std::abs(w.volume_change));
}

void RegionTotals::put(Json& stats, bool walls_asked) const {
  const auto per_tet = [&](double sum) { return tets_out_ > 0 ? sum / static_cast<double>(tets_out_) : 0.0; };
  stats["regions_filled_by_cgal"] = by_cgal_;
  stats["regions"] = regions_;
  stats["regions_within_limits"] = regions_ - no_worse_ - kept_;
  stats["regions_accepted_no_worse"] = no_worse_;
  stats["regions_kept_as_they_were"] = kept_;
  stats["kept_tets"] = kept_tets_;
  stats["kept_max_lambda"] = kept_sliver_;
  stats["kept_max_kappa"] = kept_skewness_;
  stats["no_worse_max_lambda"] = no_worse_sliver_;
  stats["no_worse_max_kappa"] = no_worse_skewness_;
  stats["no_worse_replaced_max_lambda"] = replaced_sliver_;
  stats["no_worse_replaced_max_kappa"] = replaced_skewness_;
  stats["tets_in"] = tets_in_;
  stats["tets_out"] = tets_out_;
  stats["implied_tets"] = implied_;
  stats["created_per_removed"] = tets_in_ > 0 ? static_cast<double>(tets_out_) / static_cast<double>(tets_in_) : 0.0;
  stats["created_per_implied"] = implied_ > 0 ? static_cast<double>(tets_out_) / implied_ : 0.0;
  stats["large_regions"] = large_regions_;
  stats["large_created_per_removed_range"] = std::vector<double>{large_ratio_lo_, large_ratio_hi_};
  stats["new_nodes"] = new_nodes_;
  stats["retries"] = enlargements_;
  stats["min_dihedral_deg"] = min_dihedral_;
  stats["max_lambda"] = max_sliver_;
  stats["max_kappa"] = max_skewness_;
  stats["mean_radius_ratio"] = per_tet(radius_ratio_);
  stats["size_conformity"] = per_tet(conforming_);
  stats["new_edges"] = edge_ratio_.count;
  stats["edge_ratio_mean"] = edge_ratio_.mean();
  stats["edge_ratio_spread"] = edge_ratio_.spread();
  stats["sized_tets"] = size_ratio_.count;
  stats["size_ratio_mean"] = size_ratio_.mean();
  stats["size_ratio_spread"] = size_ratio_.spread();
  if (!walls_asked && wall_regions_ == 0) return;
  stats["wall_regions"] = wall_regions_;
  stats["wall_unfolded_patches"] = unfolded_;
  stats["wall_triangles_replaced"] = walls_in_;
  stats["wall_triangles_made"] = walls_out_;
  stats["wall_max_distance"] = wall_distance_;
  stats["wall_max_shift"] = wall_shift_;
  stats["wall_size_conformity"] = walls_out_ > 0 ? wall_conforming_ / static_cast<double>(walls_out_) : 1.0;
  stats["wall_size_ratio_range"] = std::vector<double>{wall_min_ratio_, wall_max_ratio_};
  stats["max_volume_change"] = wall_volume_change_;
}

std::string RegionTotals::summary(bool cgal_asked, bool walls_asked) const {
  const auto count = [](std::int64_t n) { return static_cast<long long>(n); };
  const std::string by = cgal_asked ? " (" + std::to_string(by_cgal_) + " by cgal)" : std::string();
  std::string accepted;
  if (no_worse_ > 0 || kept_ > 0)
    accepted = format("; %lld within the limits, %lld accepted no worse (their worst lambda %.2f, kappa %.2f; "
                      "replaced %.2f, %.2f)",
                      count(regions_ - no_worse_ - kept_), count(no_worse_), no_worse_sliver_, no_worse_skewness_,
                      replaced_sliver_, replaced_skewness_);
  if (kept_ > 0)
    accepted += format(", %lld kept as they were (%lld tets, worst lambda %.2f, kappa %.2f)", count(kept_),
                       count(kept_tets_), kept_sliver_, kept_skewness_);
  auto text = format(
      "%lld regions filled%s: %lld tets removed, %lld created (%.2f per removed, %.2f of what the target "
      "implies), %lld new nodes, %lld retries; min dihedral %.1f deg, max lambda %.2f, max kappa %.2f%s",
      count(regions_), by.c_str(), count(tets_in_), count(tets_out_),
      tets_in_ > 0 ? static_cast<double>(tets_out_) / static_cast<double>(tets_in_) : 0.0,
      implied_ > 0 ? static_cast<double>(tets_out_) / implied_ : 0.0, count(new_nodes_), count(enlargements_),
      min_dihedral_, max_sliver_, max_skewness_, accepted.c_str());
  // Without --remesh-walls the only walls a fill changes are folded ones it repaired.
  if (walls_asked || wall_regions_ > 0)
    text += format("; %s in %lld regions: %lld triangles replaced by %lld%s",
                   walls_asked ? "walls remeshed" : "folded walls repaired", count(wall_regions_), count(walls_in_),
                   count(walls_out_), walls_asked ? "" : " (walls changed only to restore validity)");
  return text;
}

}  // namespace remesh
