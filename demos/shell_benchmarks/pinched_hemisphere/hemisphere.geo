// Full hemisphere (no hole), quarter model: R = 10, z >= 0, x >= 0, y >= 0; N elements
// along each of the three bounding quarter circles.
N = DefineNumber[8, Name "Parameters/N"];
R = 10;
Point(1) = {0, 0, 0}; Point(2) = {R, 0, 0}; Point(3) = {0, R, 0}; Point(4) = {0, 0, R};
Circle(1) = {2, 1, 3}; Circle(2) = {3, 1, 4}; Circle(3) = {4, 1, 2};
Curve Loop(1) = {1, 2, 3}; Surface(1) = {1};
Transfinite Curve{1:3} = N + 1;
Physical Surface("hemisphere") = {1};
Physical Curve("sym_y") = {3};   // meridian in the plane y = 0
Physical Curve("sym_x") = {2};   // meridian in the plane x = 0
Physical Point("pole") = {4};
Physical Point("A") = {2};       // load point on the x axis (outward load)
Physical Point("B") = {3};       // load point on the y axis (inward load)
