#include "field.hpp"

#include <vtkType.h>

#include <cstring>

#include "error.hpp"

namespace remesh {

std::size_t vtk_type_width(int vtk_type) {
  switch (vtk_type) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR:
    case VTK_UNSIGNED_CHAR:
      return 1;
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
      return 2;
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_FLOAT:
      return 4;
    case VTK_LONG:
    case VTK_UNSIGNED_LONG:
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_ID_TYPE:
    case VTK_DOUBLE:
      return 8;
    default:
      throw Error("unsupported array value type (VTK type " + std::to_string(vtk_type) + ")");
  }
}

std::size_t Field::tuple_bytes() const {
  return vtk_type_width(vtk_type) * static_cast<std::size_t>(components);
}

namespace {
// Calls f with a value of the C++ type in which a VTK scalar type is stored.
template <class F>
decltype(auto) with_stored_type(int vtk_type, F&& f) {
  switch (vtk_type) {
    case VTK_CHAR:
    case VTK_SIGNED_CHAR: return f(std::int8_t{});
    case VTK_UNSIGNED_CHAR: return f(std::uint8_t{});
    case VTK_SHORT: return f(std::int16_t{});
    case VTK_UNSIGNED_SHORT: return f(std::uint16_t{});
    case VTK_INT: return f(std::int32_t{});
    case VTK_UNSIGNED_INT: return f(std::uint32_t{});
    case VTK_FLOAT: return f(float{});
    case VTK_DOUBLE: return f(double{});
    case VTK_UNSIGNED_LONG:
    case VTK_UNSIGNED_LONG_LONG: return f(std::uint64_t{});
    default: return f(std::int64_t{});
  }
}
}  // namespace

double Field::value(std::size_t i, int component) const {
  const std::byte* p = bytes.data() + (i * static_cast<std::size_t>(components) + component) * vtk_type_width(vtk_type);
  return with_stored_type(vtk_type, [p](auto zero) {
    decltype(zero) v;
    std::memcpy(&v, p, sizeof v);
    return static_cast<double>(v);
  });
}

void Field::set(std::size_t i, int component, double v) {
  std::byte* p = bytes.data() + (i * static_cast<std::size_t>(components) + component) * vtk_type_width(vtk_type);
  with_stored_type(vtk_type, [p, v](auto zero) {
    const auto converted = static_cast<decltype(zero)>(v);
    std::memcpy(p, &converted, sizeof converted);
  });
}

bool Field::floating() const { return vtk_type == VTK_FLOAT || vtk_type == VTK_DOUBLE; }

std::size_t FieldSet::record_bytes() const {
  std::size_t sum = 0;
  for (const auto& f : fields) sum += f.tuple_bytes();
  return sum;
}

FieldSet FieldSet::empty_like() const {
  FieldSet out;
  for (const auto& f : fields) out.fields.push_back(Field{f.name, f.vtk_type, f.components, {}});
  return out;
}

void FieldSet::append_record(std::span<const std::byte> record) {
  std::size_t at = 0;
  for (auto& f : fields) {
    const std::size_t n = f.tuple_bytes();
    f.bytes.insert(f.bytes.end(), record.begin() + at, record.begin() + at + n);
    at += n;
  }
}

void FieldSet::write_record(std::size_t i, std::byte* out) const {
  for (const auto& f : fields) {
    const std::size_t n = f.tuple_bytes();
    std::memcpy(out, f.bytes.data() + i * n, n);
    out += n;
  }
}

void FieldSet::select(std::span<const std::int32_t> order) {
  for (auto& f : fields) {
    const std::size_t n = f.tuple_bytes();
    std::vector<std::byte> kept(order.size() * n);
    for (std::size_t k = 0; k < order.size(); ++k)
      std::memcpy(kept.data() + k * n, f.bytes.data() + static_cast<std::size_t>(order[k]) * n, n);
    f.bytes = std::move(kept);
  }
}

void FieldSet::append_from(const FieldSet& other, std::size_t i) {
  for (std::size_t k = 0; k < fields.size(); ++k) {
    const auto t = other.fields[k].tuple(i);
    fields[k].bytes.insert(fields[k].bytes.end(), t.begin(), t.end());
  }
}

const Field* FieldSet::find(const std::string& name) const {
  for (const auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

Field* FieldSet::find(const std::string& name) {
  for (auto& f : fields)
    if (f.name == name) return &f;
  return nullptr;
}

bool FieldSet::same_layout(const FieldSet& other) const { return describe() == other.describe(); }

std::string FieldSet::describe() const {
  std::string out;
  for (const auto& f : fields) {
    if (!out.empty()) out += ",";
    out += f.name + ":" + std::to_string(f.vtk_type) + ":" + std::to_string(f.components);
  }
  return out;
}

}  // namespace remesh
