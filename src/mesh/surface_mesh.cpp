#include "mesh/surface_mesh.h"

#include "mesh/quadratic_triangle.h"
#include "numerics/vec3.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <queue>
#include <unordered_map>

namespace capsule::mesh
{
namespace
{
using numerics::cross;
using numerics::Vec3;

Vec3 node(const SurfaceMesh& m, std::int32_t i) { return numerics::point(m.x, i); }

double triangle_area(const SurfaceMesh& m, std::size_t t)
{
  const auto* v = &m.triangles[m.nodes_per_triangle() * t];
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

namespace
{
/// check_surface_mesh for six-node triangles: the flat mesh of the vertices is checked
/// (and oriented) as a P1 mesh, its flips are applied to the six-node triangles; every
/// edge must have one mid-edge node, shared by its two triangles and used by nothing
/// else; no curved triangle may fold (its parametric normal y_s x y_t must keep the
/// side of its flat triangle's normal at the six nodes and the centroid).
MeshRepair check_quadratic_surface_mesh(SurfaceMesh& m, bool closed)
{
  if (m.x.size() % 3 != 0 || m.triangles.size() % 6 != 0)
    fail(m, "coordinate array not a multiple of 3 or six-node triangle array not a "
            "multiple of 6");
  const std::size_t nn = m.num_nodes(), nt = m.num_triangles();
  for (auto i : m.triangles)
    if (i < 0 || static_cast<std::size_t>(i) >= nn)
      fail(m, "a triangle refers to node index " + std::to_string(i) + " (there are "
                  + std::to_string(nn) + " nodes)");
  // Roles: vertex or mid-edge node, one edge per mid-edge node.
  std::vector<char> role(nn, 0); // 0 unused, 1 vertex, 2 mid-edge
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      role[m.triangles[6 * t + k]] = 1;
  std::unordered_map<std::uint64_t, std::int32_t> mid_of_edge;
  std::unordered_map<std::int32_t, std::uint64_t> edge_of_mid;
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
    {
      const std::int32_t a = m.triangles[6 * t + k], b = m.triangles[6 * t + (k + 1) % 3];
      const std::int32_t c = m.triangles[6 * t + 3 + k];
      if (role[c] == 1)
        fail(m, "node " + std::to_string(m.tag(c)) + " is a vertex of one triangle and the "
                    "mid-edge node of another");
      role[c] = 2;
      const std::uint64_t key = edge_key(a, b);
      auto [it, fresh] = mid_of_edge.emplace(key, c);
      if (!fresh && it->second != c)
        fail(m, "the edge between nodes " + std::to_string(m.tag(a)) + " and "
                    + std::to_string(m.tag(b)) + " has two mid-edge nodes ("
                    + std::to_string(m.tag(it->second)) + " and " + std::to_string(m.tag(c))
                    + ")");
      auto [jt, fresh2] = edge_of_mid.emplace(c, key);
      if (!fresh2 && jt->second != key)
        fail(m, "mid-edge node " + std::to_string(m.tag(c)) + " sits on two edges");
    }
  for (std::size_t i = 0; i < nn; ++i)
    if (role[i] == 0)
      fail(m, "node " + std::to_string(m.tag(static_cast<std::int32_t>(i)))
                  + " belongs to no triangle (six-node meshes must have no unused nodes)");
  // The flat vertex mesh, compactly numbered, checked and oriented as a P1 mesh.
  SurfaceMesh flat;
  flat.source = m.source;
  std::vector<std::int32_t> vid(nn, -1);
  for (std::size_t i = 0; i < nn; ++i)
    if (role[i] == 1)
    {
      vid[i] = static_cast<std::int32_t>(flat.x.size() / 3);
      flat.x.insert(flat.x.end(), {m.x[3 * i], m.x[3 * i + 1], m.x[3 * i + 2]});
      flat.node_tags.push_back(m.tag(static_cast<std::int32_t>(i)));
    }
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
      flat.triangles.push_back(vid[m.triangles[6 * t + k]]);
  const std::vector<std::int32_t> before = flat.triangles;
  MeshRepair rep = check_surface_mesh(flat, closed);
  for (std::size_t t = 0; t < nt; ++t)
    if (flat.triangles[3 * t + 1] != before[3 * t + 1]) // flipped: v1 <-> v2, m01 <-> m20
    {
      std::swap(m.triangles[6 * t + 1], m.triangles[6 * t + 2]);
      std::swap(m.triangles[6 * t + 3], m.triangles[6 * t + 5]);
    }
  // Folds.
  for (std::size_t t = 0; t < nt; ++t)
  {
    const std::int32_t* v = &m.triangles[6 * t];
    Vec3 p[6];
    for (int k = 0; k < 6; ++k)
      p[k] = node(m, v[k]);
    const Vec3 nf = cross({p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]},
                          {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]});
    const double nf2 = nf[0] * nf[0] + nf[1] * nf[1] + nf[2] * nf[2];
    double worst = INFINITY;
    for (int k = 0; k <= 6; ++k)
    {
      const double s = k < 6 ? p2_node_points[k][0] : 1.0 / 3;
      const double u = k < 6 ? p2_node_points[k][1] : 1.0 / 3;
      double N[6], Ns[6], Nt[6];
      p2_shape(s, u, N, Ns, Nt);
      Vec3 ys{0, 0, 0}, yt{0, 0, 0};
      for (int j = 0; j < 6; ++j)
        for (int d = 0; d < 3; ++d)
          ys[d] += Ns[j] * p[j][d], yt[d] += Nt[j] * p[j][d];
      const Vec3 n = cross(ys, yt);
      worst = std::min(worst, (n[0] * nf[0] + n[1] * nf[1] + n[2] * nf[2]) / nf2);
    }
    if (!(worst > 0))
      fail(m, "curved triangle " + std::to_string(t) + " (vertices "
                  + std::to_string(m.tag(v[0])) + ", " + std::to_string(m.tag(v[1])) + ", "
                  + std::to_string(m.tag(v[2])) + ") folds: its mid-edge nodes are too far "
                  "off the flat triangle (Jacobian ratio " + std::to_string(worst) + ")");
  }
  return rep;
}
} // namespace

MeshRepair check_surface_mesh(SurfaceMesh& m, bool closed)
{
  if (m.order == 2)
    return check_quadratic_surface_mesh(m, closed);
  if (m.order != 1)
    fail(m, "triangles of order " + std::to_string(m.order) + " (1 or 2 only)");
  MeshRepair rep;
  const std::size_t nn = m.num_nodes(), nt = m.num_triangles();
  if (m.x.size() % 3 != 0 || m.triangles.size() % 3 != 0)
    fail(m, "coordinate or triangle array is not a multiple of 3");
  if (nt < 4)
    fail(m, "has " + std::to_string(nt) + " triangles; "
                + (closed ? "a closed surface needs at least 4"
                          : "an open surface needs at least 4 for a wall solve"));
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
    const auto* i = &m.triangles[m.nodes_per_triangle() * t];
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
      const std::size_t npt = m.nodes_per_triangle();
      Vec3 a = node(m, m.triangles[npt * t + k]);
      Vec3 b = node(m, m.triangles[npt * t + (k + 1) % 3]);
      s += std::sqrt((a[0] - b[0]) * (a[0] - b[0]) + (a[1] - b[1]) * (a[1] - b[1])
                     + (a[2] - b[2]) * (a[2] - b[2]));
    }
  return s / (3.0 * m.num_triangles()); // every edge counted twice over 3 N_E slots
}

SurfaceMesh disjoint_union(const std::vector<SurfaceMesh>& parts)
{
  if (parts.empty())
    throw MeshError("disjoint_union: no surfaces");
  SurfaceMesh u;
  u.order = parts.front().order;
  u.source = "union of " + std::to_string(parts.size()) + " surfaces";
  for (const auto& p : parts)
  {
    if (p.order != u.order)
      throw MeshError("disjoint_union: surfaces of element orders " + std::to_string(u.order)
                      + " and " + std::to_string(p.order));
    const auto offset = static_cast<std::int32_t>(u.num_nodes());
    u.x.insert(u.x.end(), p.x.begin(), p.x.end());
    for (auto t : p.triangles)
      u.triangles.push_back(t + offset);
  }
  return u;
}

} // namespace capsule::mesh
