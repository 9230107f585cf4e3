#include "contract.hpp"

#include <cmath>

#include "colour.hpp"
#include "mark.hpp"

namespace remesh {

namespace {

constexpr int kAllMarkBits = kMarkQuality | kMarkInvalid | kMarkSize | kMarkMotion | kMarkGrown | kMarkFoldedWall | kMarkNearCut;

template <std::size_t N>
std::string repeated_corner(std::span<const LocalId, N> v, std::size_t cell, const char* what) {
  for (std::size_t a = 0; a < N; ++a)
    for (std::size_t b = a + 1; b < N; ++b)
      if (v[a] == v[b]) return std::string(what) + " " + std::to_string(cell) + " repeats node " + std::to_string(v[a]);
  return "";
}

// `f`'s values, checked one by one: "" or the phrase of the first that `ok` refuses.
template <class Ok>
std::string values_defect(const Field& f, std::size_t count, const char* kind, const std::string& wanted, Ok ok) {
  for (std::size_t i = 0; i < count; ++i)
    for (int c = 0; c < f.components; ++c)
      if (const double v = f.value(i, c); !ok(v))
        return std::string(kind) + " array " + f.name + ": value " + std::to_string(v) + " at " +
               std::to_string(i) + " is not " + wanted;
  return "";
}

std::string shape_defect(const Field& f, const char* kind, int components, bool floating) {
  if (f.components != components)
    return std::string(kind) + " array " + f.name + " must have " + std::to_string(components) + " component" +
           (components > 1 ? "s" : "") + ", not " + std::to_string(f.components);
  if (f.floating() != floating)
    return std::string(kind) + " array " + f.name + " must be " + (floating ? "floating-point" : "an integer array");
  return "";
}

bool integral(double v) { return std::isfinite(v) && v == std::floor(v); }

}  // namespace

std::string contract_defect(const Mesh& mesh) {
  for (std::size_t k = 0; k < mesh.coords.size(); ++k)
    if (!std::isfinite(mesh.coords[k]))
      return "point " + std::to_string(k / 3) + " (id " + std::to_string(mesh.node_gid[k / 3]) +
             ") has a non-finite coordinate";
  for (std::size_t t = 0; t < mesh.num_tets(); ++t)
    if (auto d = repeated_corner(mesh.tet(t), t, "tet"); !d.empty()) return d;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (auto d = repeated_corner(mesh.tri(s), s, "triangle"); !d.empty()) return d;
  for (std::size_t s = 0; s < mesh.num_tris(); ++s)
    if (mesh.tri_patch[s] <= 0)
      return "triangle " + std::to_string(s) + " has patch " + std::to_string(mesh.tri_patch[s]) +
             " (boundary patches are > 0)";
  const std::size_t nodes = mesh.num_nodes(), tets = mesh.num_tets();
  if (const Field* f = mesh.node_fields.find(kDisplacement)) {
    if (auto d = shape_defect(*f, "point", 3, true); !d.empty()) return d;
    if (auto d = values_defect(*f, nodes, "point", "finite", [](double v) { return std::isfinite(v); }); !d.empty())
      return d;
  }
  if (const Field* f = mesh.node_fields.find(kMeshSize)) {
    if (auto d = shape_defect(*f, "point", 1, true); !d.empty()) return d;
    auto positive = [](double v) { return std::isfinite(v) && v > 0; };
    if (auto d = values_defect(*f, nodes, "point", "a finite size > 0", positive); !d.empty()) return d;
  }
  const Field* marks = mesh.tet_fields.find(kRemeshMark);
  if (marks) {
    if (auto d = shape_defect(*marks, "cell", 1, false); !d.empty()) return d;
    auto bits = [](double v) { return integral(v) && v >= 0 && (static_cast<int>(v) & ~kAllMarkBits) == 0 && v <= kAllMarkBits; };
    if (auto d = values_defect(*marks, tets, "cell", "a set of RemeshMark bits (1, 2, 4, 8, 16, 32)", bits); !d.empty())
      return d;
  }
  if (const Field* f = mesh.tet_fields.find(kRegion)) {
    if (auto d = shape_defect(*f, "cell", 1, false); !d.empty()) return d;
    auto id = [](double v) { return integral(v) && v >= -1; };
    if (auto d = values_defect(*f, tets, "cell", "a region id (>= 0) or -1", id); !d.empty()) return d;
    if (marks)
      for (std::size_t t = 0; t < tets; ++t)
        if (f->value(t) >= 0 && marks->value(t) == 0)
          return "cell array " + f->name + ": tet " + std::to_string(t) + " is in region " +
                 std::to_string(static_cast<GlobalId>(f->value(t))) + " but not marked (RemeshMark 0)";
  }
  auto finite_positive = [](double v) { return std::isfinite(v) && v >= 0; };
  if (const Field* f = mesh.tet_fields.find(kAcceptedQuality)) {
    if (auto d = shape_defect(*f, "cell", 2, true); !d.empty()) return d;
    if (auto d = values_defect(*f, tets, "cell", "a finite quality >= 0", finite_positive); !d.empty()) return d;
  }
  if (const Field* f = mesh.tri_fields.find(kAcceptedSize)) {
    if (auto d = shape_defect(*f, "cell", 1, true); !d.empty()) return d;
    if (auto d = values_defect(*f, mesh.num_tris(), "cell", "a finite size ratio >= 0", finite_positive); !d.empty())
      return d;
  }
  return "";
}

}  // namespace remesh
