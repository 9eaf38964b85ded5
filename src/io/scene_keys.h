// The key table of `capsule run` scenes: every key of io::Scene once, from which the
// reader (load_scene), --help (scene_keys_help) and the run identity (scene_settings)
// are generated.
#pragma once

#include "io/key_table.h"
#include "io/scene.h"

#include <vector>

namespace capsule::io
{

/// Every scene key in reading order (a key's checks may use the keys before it). Adding
/// a key: a field in io::Scene and one entry here.
const std::vector<Key<Scene>>& scene_keys();

} // namespace capsule::io
