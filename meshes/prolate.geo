// Prolate spheroid, semi-axes 1.5 (x), 1, 1 (Walter, Salsac & Barthes-Biesel 2011 study
// prolate vs oblate capsules). Mesh size h = 0.15.
SetFactory("OpenCASCADE");
Sphere(1) = {0, 0, 0, 1};
Dilate {{0, 0, 0}, {1.5, 1, 1}} { Volume{1}; }
Mesh.MeshSizeMin = 0.15;
Mesh.MeshSizeMax = 0.15;
Mesh.Algorithm = 6;
