#include <catch2/catch.hpp>

#include <vtkType.h>

#include "check.hpp"
#include "colour.hpp"
#include "global_ids.hpp"
#include "mark.hpp"
#include "merge.hpp"
#include "migrate.hpp"
#include "remesh_regions.hpp"
#include "repartition.hpp"
#include "support.hpp"

using namespace remesh;

namespace {

// The cube on all ranks with a ball in the middle filled, the ball's region put on one rank
// first.
Mesh filled_cube(const Comm& comm) {
  Mesh mesh = test::split_cube(6, comm);
  mesh.node_fields.assign(kMeshSize, VTK_DOUBLE, 1, std::vector<double>(mesh.num_nodes(), 0.14));
  std::vector<GlobalId> region(mesh.num_tets(), -1);
  for (auto t : test::tets_around_centre(mesh, 0, 0.45)) region[t] = 0;
  store_regions(mesh, region);
  migrate(mesh, plan_repartition(mesh, regions_with_margin(mesh, region, 2, comm), comm).part, comm);
  remesh_regions(mesh, region_ids(mesh), RemeshOptions{}, nullptr);
  return mesh;
}

}  // namespace

TEST_CASE("merge numbers new entities above all ids and rebuilds a valid ghost layer", "[Parallel][merge]") {
  Comm comm;
  Mesh mesh = filled_cube(comm);
  Mesh again = mesh;
  GlobalId old_max = -1;
  for (auto g : mesh.node_gid) old_max = std::max(old_max, g);
  old_max = comm.max(old_max);
  std::int64_t fresh = 0;
  for (auto g : mesh.node_gid) fresh += g < 0;
  const auto counts = merge_filled(mesh, comm);
  CHECK(counts.new_nodes == comm.sum(fresh));
  CHECK(counts.new_nodes > 0);
  // The new node ids are exactly the next counts.new_nodes ids.
  std::vector<bool> seen(static_cast<std::size_t>(counts.new_nodes), false);
  for (auto g : mesh.node_gid)
    if (g > old_max) seen[static_cast<std::size_t>(g - old_max - 1)] = true;
  std::vector<int> local(seen.begin(), seen.end()), all(local.size());
  MPI_Allreduce(local.data(), all.data(), static_cast<int>(all.size()), MPI_INT, MPI_MAX, comm.raw());
  CHECK(std::count(all.begin(), all.end(), 1) == counts.new_nodes);
  const auto report = check_mesh(mesh, comm);
  CHECK(report.valid());
  if (comm.size() > 1) CHECK(report.ghost_tets > 0);
  CHECK(report.quality.volume == Approx(1.0).epsilon(1e-12));

  // Deterministic for a given input and rank count.
  merge_filled(again, comm);
  CHECK(content_digest(again, comm) == content_digest(mesh, comm));
}
