// `capsule static`: a static shell problem from a TOML scene (benchmarks, checks).
#pragma once

#include "driver/static_scene.h"

#include <iosfwd>
#include <string>
#include <vector>

namespace capsule::driver
{

/// Read the static scene @p path with @p overrides, solve, write OUT/summary.json
/// (probes: value, reference, ratio) and OUT/fields.xdmf. Throws io::SceneError or
/// mesh::MeshError on bad input before writing anything. Returns 0.
int run_static(const std::string& path, const std::vector<std::string>& overrides,
               const std::string& out_dir_override, std::ostream& log);

} // namespace capsule::driver
