// Unit sphere for Capsule (capsule.mesh = "meshes/sphere.geo"). Mesh size h: change
// Mesh.MeshSizeMax (0.15 ~ Table I's N_E = 1280).
SetFactory("OpenCASCADE");
Sphere(1) = {0, 0, 0, 1};
Mesh.MeshSizeMin = 0.15;
Mesh.MeshSizeMax = 0.15;
Mesh.Algorithm = 6;
