#include "wall/membrane_law_registry.h"

#include <stdexcept>

namespace capsule::wall
{

const MembraneLawInfo& find_membrane_law(const std::string& name)
{
  std::string names;
  for (const auto& law : membrane_laws())
  {
    if (law.name == name)
      return law;
    names += (names.empty() ? "" : ", ") + law.name;
  }
  throw std::invalid_argument("unknown membrane law '" + name + "' (available: " + names
                              + ")");
}

} // namespace capsule::wall
