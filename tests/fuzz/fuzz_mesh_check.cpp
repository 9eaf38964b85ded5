// libFuzzer target: the surface-mesh checks (issue 9), in process and fast. The input
// bytes are a small mesh: byte 0 the node count (4..67), then per node three coordinates
// (one byte each, on a grid, or with a marker byte 255 an 8-byte raw double: NaN, inf,
// 1e300 ...), then triangles as three node bytes (mod the node count) until the input
// ends. check_surface_mesh must either accept it as a closed, connected, consistently
// and outward oriented manifold without degenerate triangles, or raise MeshError.
#include "mesh/surface_mesh.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <map>
#include <string>
#include <utility>

namespace
{
[[noreturn]] void finding(const std::string& what)
{
  std::fprintf(stderr, "fuzz_mesh_check: %s\n", what.c_str());
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* d, std::size_t n)
{
  if (n < 1)
    return 0;
  std::size_t p = 0;
  const std::size_t nn = 4 + d[p++] % 64;
  capsule::mesh::SurfaceMesh m;
  m.source = "fuzz";
  for (std::size_t i = 0; i < 3 * nn; ++i)
  {
    double v = 0;
    if (p < n && d[p] == 255 && p + 9 <= n)
    {
      std::memcpy(&v, d + p + 1, 8);
      p += 9;
    }
    else if (p < n)
      v = (double(d[p++]) - 127.0) / 32.0;
    m.x.push_back(v);
  }
  while (p + 3 <= n)
  {
    for (int k = 0; k < 3; ++k)
      m.triangles.push_back(static_cast<std::int32_t>(d[p + k] % nn));
    p += 3;
  }
  try
  {
    capsule::mesh::check_surface_mesh(m, true);
  }
  catch (const capsule::mesh::MeshError&)
  {
    return 0;
  }
  catch (const std::exception& e)
  {
    finding(std::string("an exception that is not a MeshError: ") + e.what());
  }
  // Accepted: verify the promises independently.
  const std::size_t nt = m.triangles.size() / 3, nv = m.x.size() / 3;
  if (nt < 4)
    finding("accepted fewer than 4 triangles");
  for (double v : m.x)
    if (!std::isfinite(v))
      finding("accepted a non-finite coordinate");
  std::map<std::pair<int, int>, int> directed;
  std::vector<int> used(nv, 0);
  for (std::size_t t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k)
    {
      const int a = m.triangles[3 * t + k], b = m.triangles[3 * t + (k + 1) % 3];
      if (a < 0 || b < 0 || std::size_t(a) >= nv || std::size_t(b) >= nv || a == b)
        finding("accepted a bad node index or a repeated node in a triangle");
      used[a] = 1;
      if (++directed[{a, b}] > 1)
        finding("accepted an inconsistently oriented or non-manifold edge");
    }
  for (const auto& [e, c] : directed)
    if (!directed.count({e.second, e.first}))
      finding("accepted a boundary edge");
  for (int u : used)
    if (!u)
      finding("kept an unused node");
  if (!(capsule::mesh::enclosed_volume(m) > 0))
    finding("accepted a mesh that does not enclose a positive volume");
  return 0;
}
