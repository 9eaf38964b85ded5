// The scene of `capsule static` (a static shell problem: benchmarks, checks), read
// through a key table (io/key_table.h) like the scenes of `capsule run`.
#pragma once

#include <array>
#include <map>
#include <optional>
#include <string>
#include <vector>

namespace capsule::driver
{

/// [[loads.point]]: a force at each node of a mesh group.
struct StaticPointLoad
{
  std::string key;   ///< "loads.point[i]", for messages
  std::string group; ///< physical group of the mesh
  std::array<double, 3> force{};
};

/// [[constraint]]: fixed components or a symmetry plane on a mesh group.
struct StaticConstraint
{
  std::string key, group;
  std::array<bool, 3> fix_u{false, false, false};
  bool fix_rotations = false;
  std::optional<int> symmetry_axis; ///< plane x_axis = const
};

/// [[probe]]: a displacement component reported (and compared with a reference).
struct StaticProbe
{
  std::string key, name, group;
  std::array<double, 3> direction{0, 0, 1};
  std::optional<double> reference;
};

/// Every key of a static scene (defaults as --help shows them).
struct StaticScene
{
  std::string file;  ///< scene path
  std::string where; ///< the path as messages name it (with "(with --set)")
  std::string mesh_file;                   ///< mesh.file (resolved against the scene's folder)
  std::map<std::string, double> mesh_parameters; ///< mesh.parameters
  bool closed = false;                     ///< mesh.closed
  std::string tying = "mitc3";             ///< shell.tying
  double thickness = 0;                    ///< shell.thickness (required)
  double E = 0;                            ///< shell.E (required)
  double nu = 0.3;                         ///< shell.nu
  double shear_factor = 5.0 / 6.0;         ///< shell.shear_factor (kappa)
  std::array<double, 3> area_force{};      ///< loads.area_force
  double pressure = 0;                     ///< loads.pressure
  std::vector<StaticPointLoad> point_loads; ///< [[loads.point]]
  std::vector<StaticConstraint> constraints; ///< [[constraint]]
  std::vector<StaticProbe> probes;         ///< [[probe]]
  int newton_iterations = 1;               ///< solver.newton_iterations
  std::string out_dir = "out/static";      ///< output.dir
};

/// Read the static scene @p path with the --set @p overrides; throws io::SceneError
/// naming the file and the key. The mesh groups named are checked by run_static.
StaticScene load_static_scene(const std::string& path, const std::vector<std::string>& overrides);

/// Keys of a static scene, for --help (generated from the key table).
std::string static_scene_help();

/// The static scene keys as a Markdown table (`capsule keys`).
std::string static_scene_markdown();

} // namespace capsule::driver
