#include "mesh/surface_mesh.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <unordered_map>

namespace capsule::mesh
{
namespace
{
using Vec3 = std::array<double, 3>;

Vec3 node(const SurfaceMesh& m, std::int32_t i)
{
  return {m.x[3 * i], m.x[3 * i + 1], m.x[3 * i + 2]};
}

Vec3 cross(const Vec3& a, const Vec3& b)
{
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
          a[0] * b[1] - a[1] * b[0]};
}

double triangle_area(const SurfaceMesh& m, std::size_t t)
{
  const auto* v = &m.triangles[3 * t];
  Vec3 a = node(m, v[0]), b = node(m, v[1]), c = node(m, v[2]);
  Vec3 e1{b[0] - a[0], b[1] - a[1], b[2] - a[2]};
  Vec3 e2{c[0] - a[0], c[1] - a[1], c[2] - a[2]};
  Vec3 n = cross(e1, e2);
  return 0.5 * std::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
}

std::uint64_t edge_key(std::int32_t a, std::int32_t b)
{
  if (a > b)
    std::swap(a, b);
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint32_t>(b);
}

[[noreturn]] void fail(const SurfaceMesh& m, const std::string& what)
{
  throw MeshError("mesh '" + m.source + "': " + what);
}

void flip(SurfaceMesh& m, std::size_t t)
{
  std::swap(m.triangles[3 * t + 1], m.triangles[3 * t + 2]);
}
} // namespace

MeshRepair check_surface_mesh(SurfaceMesh& m, bool closed)
{
  MeshRepair rep;
  const std::size_t nn = m.num_nodes(), nt = m.num_triangles();
  if (m.x.size() % 3 != 0 || m.triangles.size() % 3 != 0)
    fail(m, "coordinate or triangle array is not a multiple of 3");
  if (nt < 4)
    fail(m, "has " + std::to_string(nt) + " triangles; a closed surface needs at least 4");
  // Sizes far from 1 overflow or underflow the areas, volumes and moduli (|x|^4 for the
  // second moments): refuse them rather than give D12 = null.
  double xmax = 0;
  for (double c : m.x)
  {
    if (!std::isfinite(c))
      fail(m, "a node coordinate is not finite");
    xmax = std::max(xmax, std::abs(c));
  }
  if (xmax > 1e6 || xmax < 1e-6)
    fail(m, "node coordinates of size " + std::to_string(xmax)
                + " are outside [1e-6, 1e6]: rescale the mesh (lengths are in units of the "
                  "capsule radius)");
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
    {
      auto i = m.triangles[3 * t + k];
      if (i < 0 || static_cast<std::size_t>(i) >= nn)
        fail(m, "triangle " + std::to_string(t) + " refers to node index "
                    + std::to_string(i) + " outside [0, " + std::to_string(nn) + ")");
    }

  // Remove nodes that no triangle uses (e.g. gmsh's geometry points).
  std::vector<std::int32_t> newid(nn, -1);
  std::int32_t count = 0;
  for (auto i : m.triangles)
    if (newid[i] < 0)
      newid[i] = count++;
  if (static_cast<std::size_t>(count) != nn)
  {
    std::vector<double> x(3 * count);
    std::vector<std::int64_t> tags(m.node_tags.empty() ? 0 : count);
    for (std::size_t i = 0; i < nn; ++i)
      if (newid[i] >= 0)
      {
        for (int d = 0; d < 3; ++d)
          x[3 * newid[i] + d] = m.x[3 * i + d];
        if (!tags.empty())
          tags[newid[i]] = m.node_tags[i];
      }
    if (m.node_tags.empty())
    {
      tags.resize(count);
      for (std::size_t i = 0; i < nn; ++i)
        if (newid[i] >= 0)
          tags[newid[i]] = static_cast<std::int64_t>(i);
    }
    for (auto& i : m.triangles)
      i = newid[i];
    for (auto& [name, nodes] : m.node_groups)
    {
      std::vector<std::int32_t> kept;
      for (auto i : nodes)
        if (newid[i] >= 0)
          kept.push_back(newid[i]);
      nodes = std::move(kept);
    }
    rep.removed_unused_nodes = nn - count;
    m.x = std::move(x);
    m.node_tags = std::move(tags);
  }

  // Degenerate triangles.
  double mean_area = surface_area(m) / nt;
  for (std::size_t t = 0; t < nt; ++t)
  {
    const auto* v = &m.triangles[3 * t];
    if (v[0] == v[1] || v[1] == v[2] || v[0] == v[2]
        || triangle_area(m, t) < 1e-10 * mean_area)
      fail(m, "degenerate triangle " + std::to_string(t) + " (nodes "
                  + std::to_string(m.tag(v[0])) + ", " + std::to_string(m.tag(v[1]))
                  + ", " + std::to_string(m.tag(v[2])) + ")");
  }

  // Edges: each must be shared by exactly two triangles.
  std::unordered_map<std::uint64_t, std::vector<std::int32_t>> edges;
  edges.reserve(3 * nt);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      edges[edge_key(m.triangles[3 * t + k], m.triangles[3 * t + (k + 1) % 3])]
          .push_back(static_cast<std::int32_t>(t));
  // Report non-manifold edges before boundary edges: a stray triangle makes both.
  for (bool pass_boundary : {false, true})
    for (const auto& [key, tris] : edges)
    {
      if (tris.size() == 2 || (tris.size() == 1) != pass_boundary
          || (tris.size() == 1 && !closed))
        continue;
      auto a = static_cast<std::int32_t>(key >> 32);
      auto b = static_cast<std::int32_t>(key & 0xffffffffu);
      std::string e = "between nodes " + std::to_string(m.tag(a)) + " and "
                      + std::to_string(m.tag(b));
      if (tris.size() == 1)
        fail(m, "boundary edge " + e + " (the surface is not closed)");
      fail(m, "non-manifold edge " + e + " shared by " + std::to_string(tris.size())
                  + " triangles");
    }

  // Vertices: the triangles around each node must form a single fan.
  {
    std::vector<std::vector<std::int32_t>> node_tris(m.num_nodes());
    for (std::size_t t = 0; t < nt; ++t)
      for (int k = 0; k < 3; ++k)
        node_tris[m.triangles[3 * t + k]].push_back(static_cast<std::int32_t>(t));
    for (std::size_t i = 0; i < m.num_nodes(); ++i)
    {
      const auto& tris = node_tris[i];
      // Walk around the node through shared edges incident to it.
      std::vector<char> seen(tris.size(), 0);
      std::queue<std::size_t> q;
      q.push(0);
      seen[0] = 1;
      std::size_t reached = 1;
      while (!q.empty())
      {
        std::size_t a = q.front();
        q.pop();
        const auto* va = &m.triangles[3 * tris[a]];
        for (std::size_t b = 0; b < tris.size(); ++b)
        {
          if (seen[b])
            continue;
          const auto* vb = &m.triangles[3 * tris[b]];
          int shared = 0;
          for (int r = 0; r < 3; ++r)
            for (int s = 0; s < 3; ++s)
              shared += (va[r] == vb[s]);
          if (shared == 2)
          {
            seen[b] = 1;
            ++reached;
            q.push(b);
          }
        }
      }
      if (reached != tris.size())
        fail(m, "non-manifold vertex at node "
                    + std::to_string(m.tag(static_cast<std::int32_t>(i)))
                    + " (two surface sheets touch there)");
    }
  }

  // Consistent orientation by breadth-first propagation across edges.
  std::vector<int> state(nt, 0); // 0 unvisited, 1 visited
  std::size_t components = 0;
  for (std::size_t seed = 0; seed < nt; ++seed)
  {
    if (state[seed])
      continue;
    ++components;
    std::queue<std::size_t> q;
    q.push(seed);
    state[seed] = 1;
    while (!q.empty())
    {
      std::size_t t = q.front();
      q.pop();
      for (int k = 0; k < 3; ++k)
      {
        auto a = m.triangles[3 * t + k], b = m.triangles[3 * t + (k + 1) % 3];
        const auto& tris = edges[edge_key(a, b)];
        if (tris.size() < 2)
          continue; // boundary edge of an open surface
        std::size_t s = tris[0] == static_cast<std::int32_t>(t) ? tris[1] : tris[0];
        // Consistent neighbour traverses the edge as b -> a.
        bool same_dir = false;
        for (int r = 0; r < 3; ++r)
          if (m.triangles[3 * s + r] == a && m.triangles[3 * s + (r + 1) % 3] == b)
            same_dir = true;
        if (!state[s])
        {
          if (same_dir)
          {
            flip(m, s);
            ++rep.flipped_triangles;
          }
          state[s] = 1;
          q.push(s);
        }
        else if (same_dir)
          fail(m, "surface is not orientable (conflict across the edge between nodes "
                      + std::to_string(m.tag(a)) + " and " + std::to_string(m.tag(b))
                      + ")");
      }
    }
  }
  if (components != 1)
    fail(m, "has " + std::to_string(components)
                + " disconnected surfaces; a capsule is one closed surface");

  // Outward: positive enclosed volume.
  if (closed && enclosed_volume(m) < 0)
  {
    for (std::size_t t = 0; t < nt; ++t)
      flip(m, t);
    rep.flipped_triangles = nt - rep.flipped_triangles;
  }
  // A closed surface that encloses (almost) nothing, e.g. a flattened sphere: the ratio
  // to the volume of the sphere of the same area (1 for a sphere, 0.04 for a 30:1 disc).
  if (closed)
  {
    const double A = surface_area(m), V = enclosed_volume(m);
    const double V_sphere = std::pow(A, 1.5) / (6 * std::sqrt(M_PI));
    if (!(V > 1e-3 * V_sphere))
      fail(m, "encloses a volume of " + std::to_string(V / V_sphere)
                  + " times that of the sphere of the same area (below 1e-3): the surface "
                    "is flat or collapsed");
  }
  return rep;
}

double surface_area(const SurfaceMesh& m)
{
  double a = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
    a += triangle_area(m, t);
  return a;
}

double enclosed_volume(const SurfaceMesh& m)
{
  double v = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
  {
    const auto* i = &m.triangles[3 * t];
    Vec3 a = node(m, i[0]), b = node(m, i[1]), c = node(m, i[2]);
    Vec3 n = cross(b, c);
    v += (a[0] * n[0] + a[1] * n[1] + a[2] * n[2]) / 6.0;
  }
  return v;
}

double table1_mesh_size(const SurfaceMesh& m)
{
  return std::sqrt(4.0 * surface_area(m) / (std::sqrt(3.0) * m.num_triangles()));
}

double mean_edge_length(const SurfaceMesh& m)
{
  double s = 0;
  for (std::size_t t = 0; t < m.num_triangles(); ++t)
    for (int k = 0; k < 3; ++k)
    {
      Vec3 a = node(m, m.triangles[3 * t + k]);
      Vec3 b = node(m, m.triangles[3 * t + (k + 1) % 3]);
      s += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1])
                     + (a[2] - b[2]) * (a[2] - b[2]));
    }
  return s / (3.0 * m.num_triangles()); // every edge counted twice over 3 N_E slots
}

} // namespace capsule::mesh
