// Store separation demo: a store (body of revolution, ogive nose, boat tail, four tail fins in
// an X) hanging under a pylon below a wing-like slab, in a far-field box. Units: metres.
// Patches (physical surfaces): 1 far field, 2 aircraft (wing and pylon), 3 store.
//
//   gmsh -3 -format msh22 data/store.geo -o data/store.msh            # the embedded ~50k tets
//   gmsh -3 -format msh22 -setnumber refine 4 data/store.geo -o big.msh
// `refine` divides every size; tet counts grow about as refine^3.
SetFactory("OpenCASCADE");

DefineConstant[
  refine = {1, Name "Parameters/refine (sizes divided by this)"},
  algorithm3d = {1, Name "Parameters/Gmsh 3D algorithm (1 Delaunay, 10 HXT)"},
  h_far = {1.6, Name "Parameters/far-field size"},
  h_aircraft = {0.2, Name "Parameters/aircraft size"},
  h_store = {0.05, Name "Parameters/store size"},
  store_length = {3.0, Name "Parameters/store length"},
  store_radius = {0.17, Name "Parameters/store radius"},
  gap = {0.18, Name "Parameters/gap between store and pylon"},
  optimize = {1, Name "Parameters/Gmsh's tet optimisation (0: off, scattered slivers are left)"}
];

General.Terminal = 1;
Mesh.Algorithm = 6;     // Frontal-Delaunay on surfaces
Mesh.Algorithm3D = algorithm3d;  // 1 Delaunay (deterministic), 10 HXT
Mesh.Optimize = optimize;

nose = 0.8;   // ogive length
tail = 0.45;  // boat-tail length
x0 = 0.0;     // nose tip; the store axis is the x axis
r = store_radius;

// Body of revolution about the x axis: a half-ellipsoid nose (an ogive-like, tangent-continuous
// profile), a cylinder and a conical boat tail. Built from OCC primitives: revolving a profile
// through a full turn leaves a degenerate seam that the surface mesher stalls on.
nose_ball = newv;
Sphere(nose_ball) = {x0 + nose, 0, 0, r};
Dilate{{x0 + nose, 0, 0}, {nose / r, 1, 1}}{ Volume{nose_ball}; }
cut = newv;
Box(cut) = {x0 + nose, -2 * r, -2 * r, nose + 2 * r, 4 * r, 4 * r};
nose_part[] = BooleanDifference{ Volume{nose_ball}; Delete; }{ Volume{cut}; Delete; };
middle = newv;
Cylinder(middle) = {x0 + nose, 0, 0, store_length - nose - tail, 0, 0, r};
boat_tail = newv;
Cone(boat_tail) = {x0 + store_length - tail, 0, 0, tail, 0, 0, r, 0.6 * r};
body[] = BooleanUnion{ Volume{nose_part[]}; Delete; }{ Volume{middle, boat_tail}; Delete; };

// Four fins in an X, so none reaches up towards the pylon.
fin_chord = 0.42;
fin_span = 0.30;
fin_thick = 0.025;
fin = newv;
Box(fin) = {x0 + store_length - tail - 0.05, -fin_thick / 2, 0.5 * r, fin_chord, fin_thick, fin_span + 0.5 * r};
Rotate{{1, 0, 0}, {0, 0, 0}, Pi / 4}{ Volume{fin}; }
fins[] = {fin};
For k In {1:3}
  copy[] = Rotate{{1, 0, 0}, {0, 0, 0}, k * Pi / 2}{ Duplicata{ Volume{fin}; } };
  fins[] += copy[];
EndFor
store[] = BooleanUnion{ Volume{body[]}; Delete; }{ Volume{fins[]}; Delete; };

// Aircraft: a wing-like slab and a pylon down to just above the store.
wing_z = r + gap + 0.35;
wing = newv;
Box(wing) = {-1.0, -3.5, wing_z, 3.6, 7.0, 0.16};
pylon = newv;
Box(pylon) = {0.7, -0.06, r + gap, 1.5, 0.12, wing_z - (r + gap) + 0.02};
aircraft[] = BooleanUnion{ Volume{wing}; Delete; }{ Volume{pylon}; Delete; };

far = newv;
Box(far) = {-6, -6, -7, 16, 12, 11};
fluid[] = BooleanDifference{ Volume{far}; Delete; }{ Volume{aircraft[], store[]}; Delete; };

e = 1e-3;
// The fins reach z = 0.34 (just below the pylon at r + gap): the box must take their tips too.
// OpenCASCADE's box of the dilated-sphere nose is its whole untrimmed surface, x from -0.8 to
// 1.6 (a box from x0 - 1e-3 left the nose in the far-field patch, so a moved store tore its
// surface): the box starts at x0 - 0.9, where nothing else is below the pylon.
store_faces[] = Surface In BoundingBox{x0 - 0.9, -0.6, -0.6, x0 + store_length + 0.1, 0.6, r + gap - 0.005};
aircraft_faces[] = Surface In BoundingBox{-1.0 - e, -3.5 - e, r + gap - e, 2.6 + e, 3.5 + e, wing_z + 0.16 + e};
all_faces[] = Boundary{ Volume{fluid[]}; };
far_faces[] = all_faces[];
far_faces[] -= store_faces[];
far_faces[] -= aircraft_faces[];

Physical Surface("farfield", 1) = far_faces[];
Physical Surface("aircraft", 2) = aircraft_faces[];
Physical Surface("store", 3) = store_faces[];
Physical Volume("fluid", 10) = fluid[];

MeshSize{ PointsOf{ Surface{far_faces[]}; } } = h_far / refine;
MeshSize{ PointsOf{ Surface{aircraft_faces[]}; } } = h_aircraft / refine;
MeshSize{ PointsOf{ Surface{store_faces[]}; } } = h_store / refine;

// Keep the store's neighbourhood fine out to a few store radii, then grade to the far field.
Field[1] = Distance;
Field[1].SurfacesList = {store_faces[]};
Field[2] = Threshold;
Field[2].InField = 1;
Field[2].SizeMin = h_store / refine;
Field[2].SizeMax = h_far / refine;
Field[2].DistMin = 0.05;
Field[2].DistMax = 4.0;
Field[3] = Distance;
Field[3].SurfacesList = {aircraft_faces[]};
Field[4] = Threshold;
Field[4].InField = 3;
Field[4].SizeMin = h_aircraft / refine;
Field[4].SizeMax = h_far / refine;
Field[4].DistMin = 0.05;
Field[4].DistMax = 4.0;
Field[5] = Min;
Field[5].FieldsList = {2, 4};
Background Field = 5;
Mesh.MeshSizeExtendFromBoundary = 0;
Mesh.MeshSizeFromPoints = 0;
