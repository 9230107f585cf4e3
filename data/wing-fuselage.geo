// The wing-fuselage of ../shared/cad (a public STEP file made elsewhere: two solids, B-spline,
// revolved and planar faces) in a far-field box, as a user's .geo would put it. Units: metres
// (the STEP is in metres; OpenCASCADE would read it in millimetres unless told). Patches:
// 1 far field, 2 the aircraft, 3 with `-setnumber half 1` the symmetry plane y = 0. The tools
// are given the STEP itself as --geometry: no physical groups, millimetres; the match finds
// both.
//   gmsh -3 -format msh22 -setnumber h_body 0.012 data/wing-fuselage.geo -o wing-fuselage.msh
SetFactory("OpenCASCADE");
Geometry.OCCTargetUnit = "M";
DefineConstant[
  h_body = {0.012, Name "Parameters/size at the aircraft"},
  h_far = {0.2, Name "Parameters/far-field size"},
  half = {0, Name "Parameters/half model: the box cut at the symmetry plane y = 0 (patch 3)"}
];
body() = ShapeFromFile("../../shared/cad/wing_fuselage.step");
y0 = half ? 0 : -1;
Box(100) = {-1.0, y0, -0.6, 2.6, 1 - y0, 1.2};
fluid() = BooleanDifference{ Volume{100}; Delete; }{ Volume{body()}; Delete; };
e = 1e-3;
far() = Surface In BoundingBox{-1 - e, y0 - e, -0.6 - e, -1 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{1.6 - e, y0 - e, -0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{-1 - e, 1 - e, -0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
far() += Surface In BoundingBox{-1 - e, y0 - e, -0.6 - e, 1.6 + e, 1 + e, -0.6 + e};
far() += Surface In BoundingBox{-1 - e, y0 - e, 0.6 - e, 1.6 + e, 1 + e, 0.6 + e};
sym() = Surface In BoundingBox{-1 - e, y0 - e, -0.6 - e, 1.6 + e, y0 + e, 0.6 + e};
If (!half)
  far() += sym();
EndIf
walls() = Abs(Boundary{ Volume{fluid()}; });
walls() -= far();
If (half)
  walls() -= sym();
EndIf
Physical Volume(1) = {fluid()};
Physical Surface(1) = {far()};
Physical Surface(2) = {walls()};
If (half)
  Physical Surface(3) = {sym()};
EndIf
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
