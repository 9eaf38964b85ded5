// libFuzzer target: the mesh reader (issue 9). The input is the bytes of a .msh file,
// read as `capsule.mesh = "FILE.msh"` is: gmsh reads it, then check_surface_mesh.
// Every input must either give a checked, closed, outward mesh, or raise MeshError
// (exit 1 with a message): any other exception, a crash or a hang is a finding.
#include "mesh/mesh_source.h"
#include "mesh/surface_mesh.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>

namespace
{
[[noreturn]] void finding(const std::string& what)
{
  std::fprintf(stderr, "fuzz_mesh: %s\n", what.c_str());
  std::abort();
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size > 200000)
    return 0; // a mesh file of the seed corpus' scale
  static const std::string path = [] {
    // run_fuzz.sh gives each run a private directory: a fixed file name there keeps the
    // reader's messages (and so the coverage) the same from run to run.
    if (const char* own = std::getenv("CAPSULE_FUZZ_TMP"))
      return std::string(own) + "/fuzz_mesh.msh";
    const char* d = std::getenv("TMPDIR");
    return std::string(d ? d : "/tmp") + "/fuzz_mesh_" + std::to_string(::getpid()) + ".msh";
  }();
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  }
  try
  {
    auto m = capsule::mesh::load_surface_mesh(path, 1.0);
    // Independent checks of what the reader promises.
    if (m.num_triangles() < 4 || m.num_nodes() < 4)
      finding("accepted a mesh of fewer than 4 triangles");
    for (double v : m.x)
      if (!std::isfinite(v))
        finding("accepted a non-finite coordinate");
    for (auto t : m.triangles)
      if (t < 0 || std::size_t(t) >= m.num_nodes())
        finding("accepted a triangle with a node index out of range");
    if (!(capsule::mesh::enclosed_volume(m) > 0))
      finding("accepted a mesh that encloses no volume");
  }
  catch (const capsule::mesh::MeshError&)
  {
  }
  catch (const std::exception& e)
  {
    finding(std::string("an exception that is not a MeshError: ") + e.what());
  }
  return 0;
}
