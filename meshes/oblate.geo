// Oblate spheroid, semi-axes 1, 1, 0.5 (z). Mesh size h = 0.1.
SetFactory("OpenCASCADE");
Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {1, 1, 0.5}} { Volume{1}; }
Mesh.MeshSizeMin = 0.1;
Mesh.MeshSizeMax = 0.1;
Mesh.Algorithm = 6;
