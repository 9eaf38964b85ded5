// Complete sphere of radius R = 10 from eight octant patches (built-in kernel), N
// elements along every quarter great circle. Point groups pin the six rigid-body modes
// consistently with the radial exact solution: north/south poles (u_x = u_y = 0) and
// the east point (u_y = u_z = 0).
N = DefineNumber[8, Name "Parameters/N"];
R = 10;
Point(1) = {0, 0, 0};
Point(2) = {R, 0, 0};  Point(3) = {0, R, 0};  Point(4) = {0, 0, R};
Point(5) = {-R, 0, 0}; Point(6) = {0, -R, 0}; Point(7) = {0, 0, -R};
Circle(1) = {2, 1, 3};  Circle(2) = {3, 1, 5};  Circle(3) = {5, 1, 6};  Circle(4) = {6, 1, 2};
Circle(5) = {2, 1, 4};  Circle(6) = {3, 1, 4};  Circle(7) = {5, 1, 4};  Circle(8) = {6, 1, 4};
Circle(9) = {2, 1, 7};  Circle(10) = {3, 1, 7}; Circle(11) = {5, 1, 7}; Circle(12) = {6, 1, 7};
Curve Loop(1) = {1, 6, -5};  Surface(1) = {1};
Curve Loop(2) = {2, 7, -6};  Surface(2) = {2};
Curve Loop(3) = {3, 8, -7};  Surface(3) = {3};
Curve Loop(4) = {4, 5, -8};  Surface(4) = {4};
Curve Loop(5) = {1, 10, -9}; Surface(5) = {5};
Curve Loop(6) = {2, 11, -10}; Surface(6) = {6};
Curve Loop(7) = {3, 12, -11}; Surface(7) = {7};
Curve Loop(8) = {4, 9, -12}; Surface(8) = {8};
Transfinite Curve{1:12} = N + 1;
Physical Surface("sphere") = {1:8};
Physical Point("north") = {4};
Physical Point("south") = {7};
Physical Point("east") = {2};
