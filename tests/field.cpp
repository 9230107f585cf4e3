#include <catch2/catch.hpp>
#include <vtkType.h>

#include <cstring>

#include "field.hpp"

using namespace remesh;

namespace {
Field doubles(const std::string& name, std::vector<double> values, int components) {
  Field f{name, VTK_DOUBLE, components, std::vector<std::byte>(values.size() * sizeof(double))};
  std::memcpy(f.bytes.data(), values.data(), f.bytes.size());
  return f;
}
double at(const Field& f, std::size_t i) {
  double v;
  std::memcpy(&v, f.bytes.data() + i * sizeof(double), sizeof v);
  return v;
}
}  // namespace

TEST_CASE("field sets select, pack and unpack records bitwise", "[field]") {
  FieldSet set;
  set.fields.push_back(doubles("Velocity", {1, 2, 3, 4, 5, 6, 7, 8, 9}, 3));
  set.fields.push_back(doubles("Pressure", {10, 20, 30}, 1));
  REQUIRE(set.record_bytes() == 4 * sizeof(double));
  REQUIRE(set.fields[0].size() == 3);

  std::vector<std::byte> record(set.record_bytes());
  set.write_record(2, record.data());
  FieldSet copy = set.empty_like();
  copy.append_record(record);
  copy.append_from(set, 0);
  CHECK(copy.fields[0].size() == 2);
  CHECK(at(copy.fields[0], 0) == 7);
  CHECK(at(copy.fields[0], 5) == 3);
  CHECK(at(copy.fields[1], 0) == 30);
  CHECK(at(copy.fields[1], 1) == 10);

  const std::vector<std::int32_t> order = {2, 0};
  set.select(order);
  CHECK(set.fields[0].bytes == copy.fields[0].bytes);
  CHECK(set.fields[1].bytes == copy.fields[1].bytes);
  CHECK(set.same_layout(copy));
  CHECK(set.describe() == "Velocity:11:3,Pressure:11:1");
}

TEST_CASE("field widths follow VTK types and strange types are refused", "[field]") {
  CHECK(vtk_type_width(VTK_UNSIGNED_CHAR) == 1);
  CHECK(vtk_type_width(VTK_FLOAT) == 4);
  CHECK(vtk_type_width(VTK_ID_TYPE) == 8);
  CHECK_THROWS(vtk_type_width(VTK_STRING));
}
