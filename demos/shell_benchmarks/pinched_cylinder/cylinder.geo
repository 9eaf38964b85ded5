// Pinched cylinder with rigid diaphragms, one eighth: axis x, R = 300, half length 300,
// quarter circle from the crown (y = 0, z = R) to z = 0. N x N transfinite triangles.
N = DefineNumber[8, Name "Parameters/N"];
R = 300; L2 = 300;
Point(1) = {0, 0, 0};  Point(2) = {L2, 0, 0};
Point(3) = {0, 0, R};  Point(4) = {0, R, 0};
Point(5) = {L2, 0, R}; Point(6) = {L2, R, 0};
Circle(1) = {3, 1, 4}; Circle(2) = {5, 2, 6};
Line(3) = {3, 5}; Line(4) = {4, 6};
Curve Loop(1) = {1, 4, -2, -3}; Surface(1) = {1};
Transfinite Curve{1:4} = N + 1; Transfinite Surface{1};
Physical Surface("cylinder") = {1};
Physical Curve("sym_x") = {1};      // x = 0 (load plane)
Physical Curve("sym_y") = {3};      // y = 0
Physical Curve("sym_z") = {4};      // z = 0
Physical Curve("diaphragm") = {2};  // x = L/2
Physical Point("load") = {3};
