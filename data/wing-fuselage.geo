// The wing-fuselage of ../shared/cad (a public STEP file made elsewhere: two solids, B-spline,
// revolved and planar faces) in a far-field box, as a user's .geo would put it. Units: metres
// (the STEP is in metres; OpenCASCADE would read it in millimetres unless told). Patches:
// 1 far field, 2 the aircraft. The tools are given the STEP itself as --geometry: no physical
// groups, millimetres; the match finds both.
//   gmsh -3 -format msh22 -setnumber h_body 0.012 data/wing-fuselage.geo -o wing-fuselage.msh
SetFactory("OpenCASCADE");
Geometry.OCCTargetUnit = "M";
DefineConstant[
  h_body = {0.012, Name "Parameters/size at the aircraft"},
  h_far = {0.2, Name "Parameters/far-field size"}
];
body() = ShapeFromFile("../../shared/cad/wing_fuselage.step");
Box(100) = {-1.0, -1.0, -0.6, 2.6, 2.0, 1.2};
fluid() = BooleanDifference{ Volume{100}; Delete; }{ Volume{body()}; Delete; };
e = 1e-3;
far() = Surface In BoundingBox{-1 - e, -1 - e, -0.6 - e, -1 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{1.6 - e, -1 - e, -0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{-1 - e, -1 - e, -0.6 - e, 1.6 + e, -1 + e, 0.6 + e};
far() += Surface In BoundingBox{-1 - e, 1 - e, -0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{-1 - e, -1 - e, -0.6 - e, 1.6 + e, 1 + e, -0.6 + e};
far() += Surface In BoundingBox{-1 - e, -1 - e, 0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
walls() = Abs(Boundary{ Volume{fluid()}; });
walls() -= far();
Physical Volume(1) = {fluid()};
Physical Surface(1) = {far()};
Physical Surface(2) = {walls()};
// Graded from the aircraft out (data/wing-fuselage-size.json says the same as a size spec).
Field[1] = Distance;
Field[1].SurfacesList = {walls()};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_body;
Field[2].SizeMax = h_far;
Field[2].DistMin = 0.02;
Field[2].DistMax = 0.6;
Background Field = 2;
Mesh.MeshSizeMax = h_far;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.Algorithm3D = 1;
