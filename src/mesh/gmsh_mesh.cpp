#include "mesh/gmsh_mesh.h"

#include <cerrno>
#include <cstdlib>
#include <fmt/format.h>
#include <fstream>
#include <regex>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <sys/wait.h>
#include <fcntl.h>
#include <csignal>
#include <sys/prctl.h>
#include <unistd.h>
#include <gmsh.h>
#include <unordered_map>

namespace capsule::mesh
{
namespace
{
/// gmsh's logged errors and warnings (gmsh::logger::start), as "; gmsh says: ...".
std::string gmsh_errors()
{
  std::vector<std::string> log;
  try
  {
    gmsh::logger::get(log);
  }
  catch (...)
  {
    return "";
  }
  std::string out;
  for (const auto& l : log)
    if (l.rfind("Error", 0) == 0 || l.rfind("Warning", 0) == 0)
      out += (out.empty() ? "; gmsh says: " : " | ") + l.substr(0, 200);
  return out;
}
} // namespace

/// Read through the gmsh API in this process.
/// A .geo file is a program: gmsh's System, SystemCall and NonBlockingSystemCall run
/// shell commands, and a scene from elsewhere may name one (issue 36). Throws MeshError
/// naming the file, line and command when @p path (or a file it Includes, followed
/// relative to it, 8 deep at most) has one, unless the user allowed it with
/// CAPSULE_ALLOW_GEO_COMMANDS=1 in the environment (not a scene key: a scene cannot
/// allow itself).
static void refuse_geo_commands(const std::filesystem::path& path, int depth = 0)
{
  const char* allow = std::getenv("CAPSULE_ALLOW_GEO_COMMANDS");
  if ((allow && std::string(allow) == "1") || depth > 8)
    return;
  std::ifstream in(path);
  static const std::regex command(R"(\b(System|SystemCall|NonBlockingSystemCall|OnelabRun)\b)");
  static const std::regex include(R"re(\bInclude\s*"([^"]+)")re");
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
  {
    const std::string code = line.substr(0, line.find("//"));
    std::smatch mt;
    if (std::regex_search(code, mt, command))
      throw MeshError(fmt::format(
          "mesh file '{}' line {}: '{}' runs a shell command ({}): a .geo file is a program, "
          "and capsule runs one only if you allow it: check the file, then set "
          "CAPSULE_ALLOW_GEO_COMMANDS=1 in the environment",
          path.string(), n, mt[1].str(), line));
    if (std::regex_search(code, mt, include))
    {
      const std::filesystem::path inc = path.parent_path() / mt[1].str();
      if (std::filesystem::exists(inc))
        refuse_geo_commands(inc, depth + 1);
    }
  }
}

static SurfaceMesh read_gmsh_in_process(const std::string& path,
                                 const std::map<std::string, double>& parameters, int order)
{
  if (!std::filesystem::exists(path))
    throw MeshError("mesh file '" + path + "' does not exist");
  if (!std::filesystem::is_regular_file(path))
    throw MeshError("mesh file '" + path + "' is not a regular file (a directory?)");
  auto ext = std::filesystem::path(path).extension().string();
  if (ext != ".geo" && ext != ".msh")
    throw MeshError("mesh file '" + path + "': expected a .geo or .msh file");

  if (ext == ".geo")
    refuse_geo_commands(path);
  SurfaceMesh m;
  m.source = path;
  gmsh::initialize(0, nullptr, false);
  try
  {
    gmsh::option::setNumber("General.Terminal", 0);
    gmsh::option::setNumber("General.Verbosity", 1);
    gmsh::logger::start(); // keep gmsh's own messages for the error text
    for (const auto& [k, v] : parameters)
      gmsh::onelab::setNumber("Parameters/" + k, {v});
    gmsh::open(path);
    if (ext == ".geo")
    {
      gmsh::model::mesh::generate(2);
      if (order == 2)
        gmsh::model::mesh::setOrder(2); // mid-edge nodes placed on the CAD surface
    }
    std::vector<int> types;
    std::vector<std::vector<std::size_t>> tags, nodes;
    gmsh::model::mesh::getElements(types, tags, nodes, 2);
    std::vector<std::size_t> tri_nodes;
    // gmsh type 2: 3-node triangle; 9: 6-node triangle (v0, v1, v2, m01, m12, m20).
    const int wanted = order == 2 ? 9 : 2;
    for (std::size_t k = 0; k < types.size(); ++k)
    {
      if (types[k] == wanted)
        tri_nodes.insert(tri_nodes.end(), nodes[k].begin(), nodes[k].end());
      else if (types[k] == 2 && order == 2)
        throw MeshError("mesh file '" + path + "' has 3-node triangles and capsule.element "
                        "= \"p2\" asks for curved six-node ones: a .msh holds no surface to "
                        "place the mid-edge nodes on; give the .geo, or a .msh written with "
                        "Mesh.ElementOrder = 2");
      else if (types[k] == 9 && order == 1)
        throw MeshError("mesh file '" + path + "' has 6-node triangles (second order): set "
                        "capsule.element = \"p2\" to use them, or write the .msh with "
                        "Mesh.ElementOrder = 1");
      else
      {
        std::string name;
        int dim, order, nn, npv;
        std::vector<double> lc;
        gmsh::model::mesh::getElementProperties(types[k], name, dim, order, nn, lc, npv);
        throw MeshError("mesh file '" + path + "' has surface elements of type '" + name
                        + "'; Capsule needs 3-node triangles (Mesh.ElementOrder = 1) or, "
                          "with capsule.element = \"p2\", 6-node ones (no recombination)");
      }
    }
    if (tri_nodes.empty())
      throw MeshError("mesh file '" + path + "' contains no triangles");
    std::vector<std::size_t> node_tags;
    std::vector<double> coord, param;
    gmsh::model::mesh::getNodes(node_tags, coord, param, -1, -1, false, false);
    std::unordered_map<std::size_t, std::int32_t> index;
    for (std::size_t i = 0; i < node_tags.size(); ++i)
      index.emplace(node_tags[i], static_cast<std::int32_t>(i));
    m.x = coord;
    m.order = order;
    m.node_tags.assign(node_tags.begin(), node_tags.end());
    m.triangles.reserve(tri_nodes.size());
    for (auto t : tri_nodes)
    {
      auto it = index.find(t);
      if (it == index.end())
        throw MeshError("mesh file '" + path + "': triangle refers to unknown node "
                        + std::to_string(t));
      m.triangles.push_back(it->second);
    }
    gmsh::vectorpair groups;
    gmsh::model::getPhysicalGroups(groups);
    for (const auto& [dim, tag] : groups)
    {
      std::string name;
      gmsh::model::getPhysicalName(dim, tag, name);
      if (name.empty())
        name = std::to_string(dim) + ":" + std::to_string(tag);
      std::vector<std::size_t> gnodes;
      std::vector<double> gcoord;
      gmsh::model::mesh::getNodesForPhysicalGroup(dim, tag, gnodes, gcoord);
      auto& dst = m.node_groups[name];
      for (auto t : gnodes)
        if (auto it = index.find(t); it != index.end())
          dst.push_back(it->second);
    }
  }
  catch (const MeshError&)
  {
    gmsh::finalize();
    throw;
  }
  catch (const std::exception& e)
  {
    const std::string log = gmsh_errors();
    gmsh::finalize();
    throw MeshError("mesh file '" + path + "': gmsh failed: " + e.what() + log);
  }
  catch (...)
  {
    const std::string log = gmsh_errors();
    gmsh::finalize();
    throw MeshError("mesh file '" + path + "': gmsh could not read it" + log);
  }
  gmsh::finalize();
  return m;
}

namespace
{
/// Byte stream of a mesh (or an error message) from the reading child to the parent.
struct Packet
{
  std::string bytes;
  template <class T> void put(const T& v) { bytes.append(reinterpret_cast<const char*>(&v), sizeof v); }
  template <class T> void put_vector(const std::vector<T>& v)
  {
    put<std::uint64_t>(v.size());
    bytes.append(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T));
  }
  void put_string(const std::string& s) { put_vector(std::vector<char>(s.begin(), s.end())); }
};

struct Reader
{
  const std::string& bytes;
  std::size_t pos = 0;
  template <class T> T get()
  {
    if (pos + sizeof(T) > bytes.size())
      throw std::out_of_range("short packet");
    T v;
    std::memcpy(&v, bytes.data() + pos, sizeof v);
    pos += sizeof v;
    return v;
  }
  template <class T> std::vector<T> get_vector()
  {
    const auto n = get<std::uint64_t>();
    if (n > (bytes.size() - pos) / sizeof(T))
      throw std::out_of_range("short packet");
    std::vector<T> v(n);
    if (n > 0) // memcpy with the null data() of an empty vector is undefined
      std::memcpy(v.data(), bytes.data() + pos, n * sizeof(T));
    pos += n * sizeof(T);
    return v;
  }
  std::string get_string()
  {
    auto v = get_vector<char>();
    return std::string(v.begin(), v.end());
  }
};
} // namespace

SurfaceMesh read_gmsh_surface(const std::string& path,
                              const std::map<std::string, double>& parameters, int order)
{
  // gmsh 4.8 crashes (heap corruption, SIGSEGV) on some malformed .msh files (found by
  // tests/fuzz): the file is read in a child process, which sends the mesh back through
  // a pipe, so that a crash inside gmsh becomes a MeshError naming the file.
  int fd[2];
  if (::pipe(fd) != 0)
    return read_gmsh_in_process(path, parameters, order);
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0)
  {
    ::close(fd[0]), ::close(fd[1]);
    return read_gmsh_in_process(path, parameters, order);
  }
  if (pid == 0)
  {
    // The reader dies with its parent (issue 36: a SIGTERM during the read left gmsh
    // meshing on, 370 MB and growing); the parent may have died before this line.
    ::prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (::getppid() != parent)
      ::_exit(3);
    ::close(fd[0]);
    // A crash report of gmsh's (glibc's heap check) would reach the user's terminal as
    // noise: the parent reports it. gmsh's own messages go through its logger.
    if (int dn = ::open("/dev/null", O_WRONLY); dn >= 0)
      ::dup2(dn, 2), ::close(dn);
    Packet p;
    try
    {
      SurfaceMesh m = read_gmsh_in_process(path, parameters, order);
      p.put<char>(1);
      p.put_vector(m.x);
      p.put_vector(m.triangles);
      p.put_vector(m.node_tags);
      p.put<std::uint64_t>(m.node_groups.size());
      for (const auto& [name, nodes] : m.node_groups)
      {
        p.put_string(name);
        p.put_vector(nodes);
      }
    }
    catch (const std::exception& e)
    {
      p = Packet{};
      p.put<char>(0);
      p.put_string(e.what());
    }
    std::size_t done = 0;
    while (done < p.bytes.size())
    {
      const ssize_t w = ::write(fd[1], p.bytes.data() + done, p.bytes.size() - done);
      if (w < 0 && errno == EINTR)
        continue;
      if (w <= 0)
        break;
      done += std::size_t(w);
    }
    ::_exit(done == p.bytes.size() ? 0 : 2); // no atexit handlers, no MPI in the child
  }
  ::close(fd[1]);
  std::string bytes;
  char buf[65536];
  for (;;)
  {
    const ssize_t r = ::read(fd[0], buf, sizeof buf);
    if (r < 0 && errno == EINTR)
      continue;
    if (r <= 0)
      break;
    bytes.append(buf, std::size_t(r));
  }
  ::close(fd[0]);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR)
  {
  }
  if (WIFSIGNALED(status))
    throw MeshError("mesh file '" + path + "': gmsh crashed reading it (signal "
                    + std::to_string(WTERMSIG(status)) + ", " + ::strsignal(WTERMSIG(status))
                    + "): the file is malformed or not a mesh gmsh can read");
  try
  {
    Reader r{bytes};
    if (!(WIFEXITED(status) && WEXITSTATUS(status) == 0))
      throw std::out_of_range("child failed");
    if (r.get<char>() == 0)
      throw MeshError(r.get_string());
    SurfaceMesh m;
    m.source = path;
    m.order = order;
    m.x = r.get_vector<double>();
    m.triangles = r.get_vector<std::int32_t>();
    m.node_tags = r.get_vector<decltype(m.node_tags)::value_type>();
    const auto ng = r.get<std::uint64_t>();
    for (std::uint64_t k = 0; k < ng; ++k)
    {
      const std::string name = r.get_string();
      m.node_groups[name] = r.get_vector<std::int32_t>();
    }
    return m;
  }
  catch (const std::out_of_range&)
  {
    throw MeshError("mesh file '" + path + "': the gmsh reader process failed (exit "
                    + std::to_string(WIFEXITED(status) ? WEXITSTATUS(status) : -1) + ")");
  }
}

} // namespace capsule::mesh
