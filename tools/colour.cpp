// remesh-colour: the face-connected regions of marked tets, with ids that do not depend on the
// rank count (the smallest GlobalCellIds in each region), written as the cell array Region.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-colour -i marked.pvtu -o coloured.pvtu --stats colour.json
#include <algorithm>
#include <cstdio>

#include "colour.hpp"
#include "mark.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  remesh::StageFiles files;
  return remesh::run_tool(
      argc, argv, {"remesh-colour", "Find the connected regions of marked tets"},
      [&](CLI::App& app) {
        files.declare(app, "marked mesh (.pvtu, with RemeshMark), one piece per rank", "coloured mesh to write (.pvtu)");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::Mesh mesh = files.read(run);
        if (!mesh.tet_fields.find(remesh::kRemeshMark))
          throw remesh::CollectiveError(files.input + ": no cell array RemeshMark (run remesh-mark first)");
        run.phase("colour");
        const auto colouring = remesh::colour_regions(mesh, remesh::marked_tets(mesh), comm);
        remesh::store_regions(mesh, colouring.region);
        const auto regions = remesh::summarise_regions(mesh, colouring.region, comm);
        files.write(run, mesh);

        std::int64_t largest = 0, marked = 0;
        std::vector<remesh::Json> items;
        for (const auto& r : regions) {
          largest = std::max(largest, r.tets);
          marked += r.tets;
          remesh::Json item;
          item["id"] = r.id;
          item["tets"] = r.tets;
          item["min"] = std::vector<double>(r.lo.begin(), r.lo.end());
          item["max"] = std::vector<double>(r.hi.begin(), r.hi.end());
          items.push_back(item);
        }
        remesh::Json stats;
        stats["regions"] = static_cast<std::int64_t>(regions.size());
        stats["marked_tets"] = marked;
        stats["largest_region_tets"] = largest;
        stats["rounds"] = colouring.rounds;
        stats["region_list"] = items;
        run.write_stats(files.stats, stats);
        char line[200];
        std::snprintf(line, sizeof line, "%zu regions, %lld marked tets, largest region %lld tets (%lld rounds)",
                      regions.size(), static_cast<long long>(marked), static_cast<long long>(largest),
                      static_cast<long long>(colouring.rounds));
        run.say(line);
      });
}
