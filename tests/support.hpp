#pragma once
// Meshes with known answers for the tests, built in memory.
#include <array>
#include <cstdint>
#include <functional>
#include <map>
#include <vector>
#include <string>

#include "comm.hpp"
#include "hole.hpp"
#include "mesh.hpp"

namespace remesh::test {

// The unit cube split into n^3 small cubes of six tets each (all positive), with the twelve
// boundary triangles of each side face tagged patch 1..6 (x-, x+, y-, y+, z-, z+). Node ids are
// i + (n+1) (j + (n+1) k); tets and triangles are numbered 0.. in order, triangles after tets.
// A point array "Temperature" (x + 2y + 3z) and a cell array "Zone" (Int32) come along. Built
// on rank 0 only: the other ranks get an empty mesh with the same arrays.
Mesh cube_mesh(int n, const Comm& comm);

// cube_mesh(n) spread over the ranks and partitioned with PT-Scotch, ghosts built. Collective.
Mesh split_cube(int n, const Comm& comm);

// The local tets whose centroid lies at a distance in [r_in, r_out) from `centre`: a ball, or a
// hollow ball; tets_around_centre about (0.5, 0.5, 0.5), the centre of cube_mesh.
std::vector<LocalId> tets_around(const Mesh& mesh, const Point& centre, double r_in, double r_out);
std::vector<LocalId> tets_around_centre(const Mesh& mesh, double r_in, double r_out);

// The summed signed volume of the local tets `tets`.
double tets_volume(const Mesh& mesh, const std::vector<LocalId>& tets);

// The hole tets_around_centre(r_in, r_out) leaves in cube_mesh(n) (built on this rank alone),
// its boundary and the boundary's points.
struct CutHole {
  Mesh mesh;
  HoleBoundary boundary;
  std::vector<Point> points;
};
CutHole cut_hole(int n, double r_in, double r_out, const Comm& comm);

// The hole of the demo mesh (data/store.msh, read here) made of the tets whose centroid lies
// at a distance in [r_in, r_out) from `centre`.
CutHole demo_hole(const Point& centre, double r_in, double r_out);

// The Schönhardt prism as a hole boundary (no mesh): a triangle at z = 0 and its copy at z = 1
// turned by 30 degrees, each side split along its inward diagonal, so that no tetrahedralisation
// of its six corners exists.
CutHole schonhardt_prism();

// Separate tets, each with its own four nodes and its four faces as boundary triangles
// (patch 1), ids in list order. On rank 0; the others get an empty mesh.
Mesh loose_tets(const std::vector<std::array<std::array<double, 3>, 4>>& tets, const Comm& comm);

// value_of(t) for every owned tet t of the whole mesh, by global id, on every rank. Collective.
std::map<GlobalId, std::int64_t> by_global_id(const Mesh& mesh, const Comm& comm,
                                              const std::function<std::int64_t(std::size_t)>& value_of);

// The global ids of the owned tets flagged, gathered on every rank, sorted. Collective.
std::vector<GlobalId> flagged_ids(const Mesh& mesh, const std::vector<bool>& flag, const Comm& comm);


// A fresh empty folder for this test run, the same on every rank. Collective.
std::string scratch_folder(const Comm& comm, const std::string& name);

// The message of the Error that `work` throws, or "" if it throws none.
std::string error_of(const std::function<void()>& work);

}  // namespace remesh::test
