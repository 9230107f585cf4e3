// A second case, unlike the store: a thin wedge wing section with a sharp trailing edge
// (2.3 degrees) and a flat underside flying low over a ground wall, so that the gap below it
// is under two cells high, and a fin thinner than a sixth of a cell on its upper side. Gmsh's
// own mesh of it already breaks lambda <= 5 (11 tets, the worst 6.1, at refine 1): the tests
// run the remeshing cycle on it after motions that invert tets. Units: metres.
// Patches (physical surfaces): 1 far field, 2 ground, 3 wedge (body and fin).
//
//   gmsh -3 -format msh22 data/wedge.geo -o wedge.msh        # about 9k tets
//   gmsh -3 -format msh22 -setnumber refine 2 data/wedge.geo -o wedge2.msh
//   gmsh -3 -format msh22 -setnumber optimize 0 data/wedge.geo -o raw.msh  # slivers everywhere
//   gmsh -3 -format msh22 -setnumber edge_grading 0.25 data/wedge.geo -o graded.msh  # 25% per layer
SetFactory("OpenCASCADE");

DefineConstant[
  refine = {1, Name "Parameters/refine (sizes divided by this)"},
  algorithm3d = {1, Name "Parameters/Gmsh 3D algorithm (1 Delaunay, 10 HXT)"},
  h_far = {0.5, Name "Parameters/far-field size"},
  h_body = {0.05, Name "Parameters/wedge size"},
  gap = {0.08, Name "Parameters/height of the underside above the ground"},
  thickness = {0.04, Name "Parameters/wedge thickness at the leading edge"},
  fin_thickness = {0.008, Name "Parameters/fin thickness"},
  optimize = {1, Name "Parameters/Gmsh's tet optimisation (0: off, scattered slivers are left)"},
  edge_grading = {0, Name "Parameters/size growth per unit distance from the wedge's edges (0: off)"}
];

General.Terminal = 1;
Mesh.Algorithm = 6;
Mesh.Algorithm3D = algorithm3d;
Mesh.Optimize = optimize;

chord = 1.0;
span = 0.8;
// Right angle at the leading edge's foot: underside flat at z = gap, upper side falling to the
// trailing edge at x = chord.
body = newv;
Wedge(body) = {0, -span / 2, gap, chord, span, thickness, 0};
fin = newv;
Box(fin) = {0.1, -fin_thickness / 2, gap + 0.01, 0.3, fin_thickness, thickness + 0.12};
wedge[] = BooleanUnion{ Volume{body}; Delete; }{ Volume{fin}; Delete; };

far = newv;
Box(far) = {-1.5, -1.5, 0, 4.5, 3, 1.6};
fluid[] = BooleanDifference{ Volume{far}; Delete; }{ Volume{wedge[]}; Delete; };

e = 1e-3;
ground[] = Surface In BoundingBox{-1.5 - e, -1.5 - e, -e, 3 + e, 1.5 + e, e};
wedge_faces[] = Surface In BoundingBox{-e, -span / 2 - e, gap - e, chord + e, span / 2 + e, gap + thickness + 0.2};
all_faces[] = Boundary{ Volume{fluid[]}; };
far_faces[] = all_faces[];
far_faces[] -= ground[];
far_faces[] -= wedge_faces[];

Physical Surface("farfield", 1) = far_faces[];
Physical Surface("ground", 2) = ground[];
Physical Surface("wedge", 3) = wedge_faces[];
Physical Volume("fluid", 10) = fluid[];

Field[1] = Distance;
Field[1].SurfacesList = {wedge_faces[]};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_body / refine;
Field[2].SizeMax = h_far / refine;
Field[2].DistMin = 0.02;
Field[2].DistMax = 1.5;
Background Field = 2;
If (edge_grading > 0)
  // Refined towards the wedge's edges (a quarter of its size there), the size growing by
  // edge_grading per unit distance from them: 0.25 makes each element layer there about 25%
  // larger than the one before, as meshes refined towards sharp edges are.
  edges[] = Abs(Boundary{ Surface{wedge_faces[]}; });
  Field[3] = Distance;
  Field[3].CurvesList = {edges[]};
  Field[3].NumPointsPerCurve = 40;
  Field[4] = MathEval;
  Field[4].F = Sprintf("%g + %g * F3", h_body / 4 / refine, edge_grading);
  Field[5] = Min;
  Field[5].FieldsList = {2, 4};
  Background Field = 5;
EndIf
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
