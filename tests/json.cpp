#include <catch2/catch.hpp>

#include <limits>

#include "json.hpp"

using namespace remesh;

TEST_CASE("JSON keeps key order, escapes strings and writes no infinity", "[json]") {
  Json j;
  j["tool"] = "remesh-\"check\"";
  j["tets"] = std::int64_t{12};
  j["counts"] = std::vector<std::int64_t>{1, 2};
  j["max_sliver"] = std::numeric_limits<double>::infinity();
  j["nested"]["ok"] = true;
  CHECK(j.dump() ==
        "{\n  \"tool\": \"remesh-\\\"check\\\"\",\n  \"tets\": 12,\n  \"counts\": [1, 2],\n"
        "  \"max_sliver\": null,\n  \"nested\": {\n    \"ok\": true\n  }\n}");
}
