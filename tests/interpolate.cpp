#include <catch2/catch.hpp>

#include <vtkType.h>

#include "interpolate.hpp"
#include "support.hpp"

using namespace remesh;

TEST_CASE("new nodes get a linear field exactly and integer data from the nearest node", "[interpolate]") {
  const Comm comm;
  if (comm.size() > 1) return;
  Mesh mesh = test::cube_mesh(4, comm);
  std::vector<std::int32_t> label(mesh.num_nodes());
  for (std::size_t n = 0; n < mesh.num_nodes(); ++n) label[n] = static_cast<std::int32_t>(7 * n);
  mesh.node_fields.assign("Label", VTK_INT, 1, label);
  const auto hole = test::tets_around_centre(mesh, 0, 0.3);
  const OldCells old(mesh, hole, std::vector<LocalId>{mesh.tet(static_cast<std::size_t>(hole[0]))[0]});
  FieldSet fields = mesh.node_fields;
  const std::size_t before = fields.fields[0].size();
  const Point p{0.47, 0.52, 0.55};
  const auto weights = old.node_weights(p);
  append_interpolated(fields, weights);
  const Field* temperature = fields.find("Temperature");  // x + 2y + 3z in cube_mesh
  REQUIRE(temperature->size() == before + 1);
  CHECK(temperature->value(before) == Approx(p[0] + 2 * p[1] + 3 * p[2]).epsilon(1e-14));
  const Field* copied = fields.find("Label");
  LocalId heaviest = weights[0].first;
  double best = -1;
  for (const auto& [n, w] : weights)
    if (w > best) best = w, heaviest = n;
  CHECK(copied->value(before) == 7 * heaviest);
  // Outside every removed tet: the nearest boundary node's values.
  const auto outside = old.node_weights({5, 5, 5});
  REQUIRE(outside.size() == 1);
  CHECK(outside[0].second == 1.0);
}
