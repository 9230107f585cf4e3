// A third kind of case: a butterfly valve, a thin disc in a pipe, turning about its shaft (the
// z axis). Its rim sweeps the tets between it and the pipe wall, in a gap of a few cells: a
// disc turned 15 degrees in one step moves its rim 0.12 m, about five of its cells. Units:
// metres. Patches (physical surfaces): 1 pipe wall, 2 inlet and outlet, 3 disc.
//
//   gmsh -3 -format msh22 data/valve.geo -o valve.msh          # about 150k tets
//   remesh-move ... --patch 3 --rotate 15 0 0 1 --about 0 0 0   # the disc turned
SetFactory("OpenCASCADE");

DefineConstant[
  refine = {1, Name "Parameters/refine (sizes divided by this)"},
  h_pipe = {0.06, Name "Parameters/pipe size"},
  h_disc = {0.02, Name "Parameters/disc size"},
  radius = {0.5, Name "Parameters/pipe radius"},
  disc_radius = {0.45, Name "Parameters/disc radius"},
  disc_thickness = {0.03, Name "Parameters/disc thickness"}
];

General.Terminal = 1;
Mesh.Algorithm = 6;

pipe = newv;
Cylinder(pipe) = {-2, 0, 0, 4, 0, 0, radius};
disc = newv;
Cylinder(disc) = {-disc_thickness / 2, 0, 0, disc_thickness, 0, 0, disc_radius};
fluid[] = BooleanDifference{ Volume{pipe}; Delete; }{ Volume{disc}; Delete; };

e = 1e-6;
ends[] = Surface In BoundingBox{-2 - e, -radius - e, -radius - e, -2 + e, radius + e, radius + e};
ends[] += Surface In BoundingBox{2 - e, -radius - e, -radius - e, 2 + e, radius + e, radius + e};
discs[] = Surface In BoundingBox{-disc_thickness, -disc_radius - e, -disc_radius - e, disc_thickness,
                                 disc_radius + e, disc_radius + e};
walls[] = Boundary{ Volume{fluid[]}; };
walls[] -= ends[];
walls[] -= discs[];
Physical Surface(1) = {walls[]};
Physical Surface(2) = {ends[]};
Physical Surface(3) = {discs[]};
Physical Volume(1) = {fluid[]};

MeshSize{ PointsOf{ Volume{fluid[]}; } } = h_pipe / refine;
MeshSize{ PointsOf{ Surface{discs[]}; } } = h_disc / refine;
