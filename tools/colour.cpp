// remesh-colour: the face-connected regions of marked tets, with ids that do not depend on the
// rank count (the smallest GlobalCellIds in each region), written as the cell array Region.
//
// Sample run (CI runs it, tests/tools.sh):
//   mpiexec.mpich -n 2 remesh-colour -i marked.pvtu -o coloured.pvtu --stats colour.json
#include <algorithm>
#include <cstdio>

#include "colour.hpp"
#include "io.hpp"
#include "mark.hpp"
#include "tool.hpp"

int main(int argc, char** argv) {
  std::string input, output, stats_path;
  bool compress = false;
  return remesh::run_tool(
      argc, argv, {"remesh-colour", "Find the connected regions of marked tets"},
      [&](CLI::App& app) {
        app.add_option("-i,--input", input, "marked mesh (.pvtu, with RemeshMark), one piece per rank")->required();
        app.add_option("-o,--output", output, "coloured mesh to write (.pvtu)")->required();
        app.add_option("--stats", stats_path, "write every region's size and bounding box as JSON");
        app.add_flag("--compress", compress, "zlib-compress the pieces");
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        remesh::ensure_not_input(input, output, comm);
        run.phase("read");
        remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        if (!mesh.tet_fields.find(remesh::kRemeshMark))
          throw remesh::CollectiveError(input + ": no cell array RemeshMark (run remesh-mark first)");
        run.phase("colour");
        const auto colouring = remesh::colour_regions(mesh, remesh::marked_tets(mesh), comm);
        remesh::store_regions(mesh, colouring.region);
        const auto regions = remesh::summarise_regions(mesh, colouring.region, comm);
        run.phase("write");
        run.record(mesh);
        remesh::write_pvtu(mesh, output, comm, {compress});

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
        run.write_stats(stats_path, stats);
        char line[200];
        std::snprintf(line, sizeof line, "%zu regions, %lld marked tets, largest region %lld tets (%lld rounds)",
                      regions.size(), static_cast<long long>(marked), static_cast<long long>(largest),
                      static_cast<long long>(colouring.rounds));
        run.say(line);
      });
}
