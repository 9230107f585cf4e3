// A wing on a symmetry plane: a NACA 0012 section of chord 1, span 1.5, rising from the plane
// y = 0 into a half far-field box. Units: metres. Patches: 1 far field, 2 wing, 3 symmetry
// plane. A body on a symmetry plane that pitches leaves the plane's triangles at its root
// folded (RemeshMark 32): the case for the fill's repair of folded walls.
//   gmsh -3 -format msh22 data/wing.geo -o wing.msh
SetFactory("OpenCASCADE");
DefineConstant[
  h_wing = {0.04, Name "Parameters/size at the wing"},
  h_edge = {0.01, Name "Parameters/size at the trailing edge"},
  h_far = {0.6, Name "Parameters/far-field size"},
  span = {1.5, Name "Parameters/span"}
];
n = 40;  // points per side of the section
For i In {0 : n}
  x = 0.5 * (1 - Cos(Pi * i / n));  // clustered at both edges
  t = 0.6 * (0.2969 * Sqrt(x) - 0.1260 * x - 0.3516 * x^2 + 0.2843 * x^3 - 0.1036 * x^4);
  upper[i] = newp; Point(upper[i]) = {x, 0, t};
  If (i > 0 && i < n)
    lower[i] = newp; Point(lower[i]) = {x, 0, -t};
  EndIf
EndFor
lower[0] = upper[0];
lower[n] = upper[n];
top = newc; Spline(top) = upper[];
bottom = newc; Spline(bottom) = lower[];
loop = newll; Curve Loop(loop) = {top, -bottom};
section = news; Plane Surface(section) = {loop};
wing[] = Extrude{0, span, 0}{ Surface{section}; };
Box(100) = {-4, 0, -4, 9, 5, 8};
fluid[] = BooleanDifference{ Volume{100}; Delete; }{ Volume{wing[1]}; Delete; };
e = 1e-6;
symmetry[] = Surface In BoundingBox{-4 - e, -e, -4 - e, 5 + e, e, 4 + e};
walls[] = Surface In BoundingBox{-e, -e, -1, 1 + e, span + e, 1};
all[] = Abs(Boundary{ Volume{fluid[]}; });
far[] = all[];
far[] -= symmetry[];
far[] -= walls[];
Physical Volume(1) = {fluid[]};
Physical Surface(1) = {far[]};
Physical Surface(2) = {walls[]};
Physical Surface(3) = {symmetry[]};
Field[1] = Distance;
Field[1].SurfacesList = {walls[]};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_wing;
Field[2].SizeMax = h_far;
Field[2].DistMin = 0.02;
Field[2].DistMax = 2.5;
Field[3] = Box;  // finer along the trailing edge
Field[3].VIn = h_edge;
Field[3].VOut = h_far;
Field[3].XMin = 0.9; Field[3].XMax = 1.05; Field[3].YMin = 0; Field[3].YMax = span + 0.05;
Field[3].ZMin = -0.05; Field[3].ZMax = 0.05;
Field[4] = Min;
Field[4].FieldsList = {2, 3};
Background Field = 4;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
Mesh.Algorithm3D = 1;
