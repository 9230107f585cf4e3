#pragma once
// User arrays carried through every tool by name, untouched: a type tag (VTK's type id), a
// component count and raw bytes, so every value round-trips bitwise whatever its type.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <vector>

namespace remesh {

struct Field {
  std::string name;
  int vtk_type = 0;  // VTK_DOUBLE, VTK_INT, ...: decides the width and the XML type name
  int components = 1;
  std::vector<std::byte> bytes;

  std::size_t tuple_bytes() const;
  std::size_t size() const { return tuple_bytes() == 0 ? 0 : bytes.size() / tuple_bytes(); }
  // One value converted to double, whatever the stored type.
  double value(std::size_t i, int component = 0) const;
  // Stores v converted to the stored type (integer types truncate).
  void set(std::size_t i, int component, double v);
  bool floating() const;  // Float32 or Float64: values that can be blended
  std::span<const std::byte> tuple(std::size_t i) const {
    return {bytes.data() + i * tuple_bytes(), tuple_bytes()};
  }
};

// Width in bytes of one value of a VTK scalar type; throws for types the tools cannot carry.
std::size_t vtk_type_width(int vtk_type);

// Arrays of one kind of entity (nodes, tets or triangles), all with the same tuple count.
struct FieldSet {
  std::vector<Field> fields;

  // Sum of the tuple sizes: the bytes one entity carries.
  std::size_t record_bytes() const;
  // The same arrays, no tuples: the layout to append into.
  FieldSet empty_like() const;
  void append_record(std::span<const std::byte> record);
  void write_record(std::size_t i, std::byte* out) const;
  // Keeps the tuples at `order` (indices into the current tuples), in that order.
  void select(std::span<const std::int32_t> order);
  // Appends tuple i of `other`, which has the same layout.
  void append_from(const FieldSet& other, std::size_t i);
  // Sets the array `name` (added at the end if missing) to `values`, `components` per entity.
  template <class T>
  void assign(const std::string& name, int vtk_type, int components, const std::vector<T>& values) {
    Field* f = find(name);
    if (!f) {
      fields.push_back(Field{name, vtk_type, components, {}});
      f = &fields.back();
    }
    f->vtk_type = vtk_type;
    f->components = components;
    f->bytes.resize(values.size() * sizeof(T));
    if (!values.empty()) std::memcpy(f->bytes.data(), values.data(), f->bytes.size());
  }
  const Field* find(const std::string& name) const;
  Field* find(const std::string& name);
  bool same_layout(const FieldSet& other) const;
  std::string describe() const;  // "name:type:components,..." for error messages and checks
};

}  // namespace remesh
