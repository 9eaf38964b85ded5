// Scordelis-Lo roof, quarter model: cylinder axis x, R = 25, half length 25, half angle
// 40 deg (crown at z = R). N x N transfinite triangles.
N = DefineNumber[8, Name "Parameters/N"];
R = 25; L2 = 25; phi = 40 * Pi / 180;
Point(1) = {0, 0, 0};  Point(2) = {L2, 0, 0};
Point(3) = {0, 0, R};  Point(4) = {0, R * Sin(phi), R * Cos(phi)};
Point(5) = {L2, 0, R}; Point(6) = {L2, R * Sin(phi), R * Cos(phi)};
Circle(1) = {3, 1, 4}; Circle(2) = {5, 2, 6};
Line(3) = {3, 5}; Line(4) = {4, 6};
Curve Loop(1) = {1, 4, -2, -3}; Surface(1) = {1};
Transfinite Curve{1:4} = N + 1; Transfinite Surface{1};
Physical Surface("roof") = {1};
Physical Curve("sym_x") = {1};      // x = 0: symmetry
Physical Curve("crown") = {3};      // y = 0: symmetry
Physical Curve("diaphragm") = {2};  // x = L/2: rigid diaphragm
Physical Point("A") = {4};          // free-edge midpoint
