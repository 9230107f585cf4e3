// remesh-bench-cad: what a CAD costs and how exactly points go onto it. Loads the file,
// projects points taken off its faces (Gmsh's own evaluation of each face at random parameters
// inside the trimmed face, moved off along the normal) back onto it, and measures where they
// land against where they came from and against OpenCASCADE's own projection (a second
// account of the faces that shares nothing with Geometry's). With -i, also every wall node of
// a mesh on the patches the match gave the CAD, against OpenCASCADE. Driven by
// bench/cad; not a stage of the cycle.
//   mpiexec.mpich -n 1 build/bench/remesh-bench-cad -g ../shared/cad/wing_fuselage.step [-i mesh.pvtu]
#include <gmsh.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>

#include "cad_match.hpp"
#include "gmsh_session.hpp"
#include "vtu_read.hpp"
#include "vtu_write.hpp"
#include "tool.hpp"
#include "vector3.hpp"

namespace {

using remesh::Point;

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// OpenCASCADE's distance from p (CAD coordinates) to the faces: the nearest of its projections
// that lie on a trimmed face, or on one of the faces' curves (a node on a face's edge), so an
// upper bound of the distance; infinity if it found none.
double occ_distance(const Point& p, const std::vector<int>& faces) {
  double best = std::numeric_limits<double>::infinity();
  auto consider = [&](int dim, int tag) {
    std::vector<double> closest, parameters;
    try {
      gmsh::model::getClosestPoint(dim, tag, {p[0], p[1], p[2]}, closest, parameters);
      if (closest.size() != 3) return;
      // The parameters it returns are not always those isInside expects (points Gmsh itself put
      // on a face came out "outside"); ask for them anew.
      if (dim == 2) gmsh::model::getParametrization(2, tag, closest, parameters);
    } catch (...) {
      return;
    }
    if (dim == 1 || gmsh::model::isInside(dim, tag, parameters) > 0)
      best = std::min(best, remesh::vec::distance(p, {closest[0], closest[1], closest[2]}));
  };
  for (int face : faces) {
    // OpenCASCADE takes 1-2 ms a projection: only the faces whose box is near.
    double lo[3], hi[3];
    gmsh::model::getBoundingBox(2, face, lo[0], lo[1], lo[2], hi[0], hi[1], hi[2]);
    const double reach = 1e-3 * std::hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) + 1e-9;
    if (p[0] < lo[0] - reach || p[0] > hi[0] + reach || p[1] < lo[1] - reach || p[1] > hi[1] + reach ||
        p[2] < lo[2] - reach || p[2] > hi[2] + reach)
      continue;
    consider(2, face);
    std::vector<int> up, down;
    gmsh::model::getAdjacencies(2, face, up, down);
    for (int curve : down) consider(1, std::abs(curve));
  }
  return best;
}

}  // namespace

int main(int argc, char** argv) {
  std::string cad, input, before;
  int per_face = 20;
  return remesh::run_tool(
      argc, argv, {"remesh-bench-cad", "Time and check projections onto a CAD"},
      [&](CLI::App& app) {
        app.add_option("-g,--geometry", cad, "CAD file")->required();
        app.add_option("-i,--input", input, "a distributed mesh whose walls lie on the CAD (.pvtu)");
        app.add_option("--before", before, "the mesh -i came from: only the wall nodes it did not have are measured");
        app.add_option("--per-face", per_face, "points per face")->capture_default_str();
      },
      [&](remesh::ToolRun& run) {
        const auto& comm = run.comm();
        auto start = std::chrono::steady_clock::now();
        remesh::Geometry geometry(cad);
        const double load = seconds_since(start);
        const std::vector<int> faces(geometry.faces().begin(), geometry.faces().end());
        char line[400];
        std::snprintf(line, sizeof line, "%s: read in %.3f s, %zu faces, box diagonal %.4g (CAD units)", cad.c_str(),
                      load, faces.size(), geometry.size());
        run.say(line);

        // Points on the faces and their normals, from Gmsh's own model of the same file.
        const remesh::GmshSession session;
        std::string own;
        gmsh::model::getCurrent(own);
        gmsh::model::add("truth");
        gmsh::open(cad);
        std::mt19937 random(11);
        std::uniform_real_distribution<double> unit(0.02, 0.98);
        std::vector<Point> at, off;
        for (int face : faces) {
          std::vector<double> lo, hi;
          gmsh::model::getParametrizationBounds(2, face, lo, hi);
          for (int k = 0, tries = 0; k < per_face && tries < 50 * per_face; ++tries) {
            const std::vector<double> uv{lo[0] + (hi[0] - lo[0]) * unit(random),
                                         lo[1] + (hi[1] - lo[1]) * unit(random)};
            if (gmsh::model::isInside(2, face, uv) == 0) continue;
            std::vector<double> xyz, n;
            gmsh::model::getValue(2, face, uv, xyz);
            gmsh::model::getNormal(face, uv, n);
            if (n.size() != 3 || !std::isfinite(n[0] + n[1] + n[2])) continue;
            const double d = 1e-5 * geometry.size();
            at.push_back({xyz[0], xyz[1], xyz[2]});
            off.push_back({xyz[0] + d * n[0], xyz[1] + d * n[1], xyz[2] + d * n[2]});
            ++k;
          }
        }
        start = std::chrono::steady_clock::now();
        std::vector<Point> found(off.size());
        std::int64_t failed = 0;
        for (std::size_t k = 0; k < off.size(); ++k) {
          const auto on = geometry.nearest_face(faces, off[k]);
          failed += !on;
          found[k] = on ? on->at : off[k];
        }
        const double per_point = seconds_since(start) / static_cast<double>(std::max<std::size_t>(1, off.size()));
        double from_truth = 0, from_occ = 0;
        for (std::size_t k = 0; k < off.size(); ++k) {
          from_truth = std::max(from_truth, remesh::vec::distance(found[k], at[k]));
          from_occ = std::max(from_occ, occ_distance(found[k], faces));
        }
        std::snprintf(line, sizeof line,
                      "%zu points 1e-5 of the box off the faces: %.1f us each onto the CAD, %lld failed; landed "
                      "within %.3g of where they came from, %.3g from the faces by OpenCASCADE (%.2g of the box)",
                      off.size(), 1e6 * per_point, static_cast<long long>(failed), from_truth, from_occ,
                      from_occ / geometry.size());
        run.say(line);
        gmsh::model::remove();
        gmsh::model::setCurrent(own);
        if (input.empty()) return;

        remesh::GlobalId known = -1;  // nodes up to this id were there before
        if (!before.empty()) {
          const remesh::Mesh old = remesh::read_pvtu(before, comm, remesh::PieceCount::OnePerRank);
          for (auto id : old.node_gid) known = std::max(known, id);
          known = comm.max(known);
        }
        remesh::Mesh mesh = remesh::read_pvtu(input, comm, remesh::PieceCount::OnePerRank);
        const auto match = remesh::match_cad(geometry, mesh, comm, {});
        run.say(match.summary(cad));
        gmsh::model::add("truth");
        gmsh::open(cad);
        double worst = 0;
        std::int64_t nodes = 0, unresolved = 0;  // nodes OpenCASCADE projects onto none of their faces
        std::vector<char> seen(mesh.num_nodes(), 0);
        for (std::size_t s = 0; s < mesh.num_tris(); ++s) {
          const auto it = geometry.patch_faces().find(mesh.tri_patch[s]);
          if (it == geometry.patch_faces().end()) continue;
          for (auto n : mesh.tri(s)) {
            if (seen[n] || mesh.node_gid[n] <= known) continue;
            seen[n] = 1;
            const Point p = mesh.point(n);
            const double scale = match.scale;
            const double d = scale * occ_distance({p[0] / scale, p[1] / scale, p[2] / scale}, it->second);
            if (std::isfinite(d))
              worst = std::max(worst, d);
            else
              ++unresolved;
            ++nodes;
          }
        }
        nodes = comm.sum(nodes);
        unresolved = comm.sum(unresolved);
        worst = comm.max(worst);
        std::snprintf(line, sizeof line,
                      "%lld %swall nodes on the CAD's patches: at most %.3g from their faces by OpenCASCADE (mesh "
                      "units); %lld it projected onto none",
                      static_cast<long long>(nodes), before.empty() ? "" : "new ", worst,
                      static_cast<long long>(unresolved));
        run.say(line);
        gmsh::model::remove();
      });
}
