#pragma once
// Gmsh .msh import (formats 2.x and 4.1, ASCII or binary), parsed here in one sequential pass
// that hands out node and element records as it meets them: a serial mesh never has to be
// held whole to be spread over the ranks (import.hpp).
#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <vector>

#include "mesh.hpp"

namespace remesh {

// Receives what a serial mesh file holds, record by record, in file order. Node ids are the
// file's own tags; element records name their nodes by those tags. A format that carries
// arrays (a .vtu) declares them once with layout(); every record then brings its values of
// them, packed in layout order (FieldSet::record_bytes() each); others pass no values.
class MeshSink {
 public:
  virtual ~MeshSink() = default;
  // At most this many tets are still to come, counted from the file's headers (an estimate
  // that only falls, for dealing tets out before their total is known).
  virtual void expect_tets(std::int64_t at_most) = 0;
  virtual void layout(const FieldSet& node_fields, const FieldSet& cell_fields) = 0;
  virtual void node(GlobalId id, const double (&xyz)[3], std::span<const std::byte> values) = 0;
  virtual void tet(GlobalId id, const GlobalId (&nodes)[4], std::span<const std::byte> values) = 0;
  virtual void triangle(GlobalId id, std::int32_t patch, const GlobalId (&nodes)[3],
                        std::span<const std::byte> values) = 0;
  virtual void patch_name(std::int32_t patch, const std::string& name) = 0;
  // The RemeshHistory and ReferenceTets a file carries (mesh.hpp).
  virtual void field_data(const std::vector<std::string>& history, std::int64_t reference_tets) = 0;
};

// Tetrahedra become the volume, triangles the boundary with their physical surface tag as
// patch (the entity tag where a surface has no physical group), physical surface names the
// patch names; points and lines are dropped, other element types refused. Throws Error naming
// the file and what is wrong with it.
void read_msh(const std::filesystem::path& file, MeshSink& sink);

// The whole file as one serial mesh (ids are Gmsh's node and element tags), nodes no element
// uses dropped.
Mesh read_msh(const std::filesystem::path& file);

}  // namespace remesh
