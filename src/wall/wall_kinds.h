// The wall families a scene can name (capsule.wall), with what the rest of the code needs
// to know of each: one registry entry per family, like flow_kinds() and
// integrator_kinds(). DOLFINx-free (the scene reader and the run checks use it); the
// constructors are in wall_factory.cpp.
#pragma once

#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::wall
{

/// One wall family.
struct WallKind
{
  std::string name; ///< capsule.wall
  std::string help; ///< for --help
  /// Its strain energy is a membrane law of forms/laws/ (capsule.law, law_parameters),
  /// to which a Helfrich bending energy can be added (capsule.bending_modulus).
  bool membrane_law = false;
  /// A thin shell of thickness alpha ell (capsule.thickness required): it bends by its
  /// thickness, K_b of Eq. 18, and wrinkles with lambda_e ~ 2.5 sqrt(alpha) ell (Eq. 28).
  bool thickness = false;
  /// Curved six-node triangles (capsule.element = "p2") are built for it.
  bool p2 = false;
  /// Measured peak resident memory per node (bytes; docs/robustness.md): the memory
  /// forecast a run prints before it starts.
  double bytes_per_node = 0;
};

/// Every wall family, in the order --help lists them. Adding one is its WallModel in
/// src/wall/NAME.{h,cpp}, an entry here and its constructor in make_wall
/// (wall_factory.cpp); its planner family in data/plan_model.json if it is to be planned.
inline const std::vector<WallKind>& wall_kinds()
{
  static const std::vector<WallKind> kinds{
      {"membrane", "a membrane law (capsule.law), optionally with a Helfrich bending energy",
       true, false, true, 1.1e3},
      {"shell", "Reissner-Mindlin MITC3 thin shell of thickness capsule.thickness", false,
       true, false, 23.4e3}};
  return kinds;
}

/// The family named @p name ("auto" is resolved before any run: driver/model_choice.h);
/// throws std::invalid_argument for another name.
inline const WallKind& wall_kind(const std::string& name)
{
  for (const auto& k : wall_kinds())
    if (k.name == name)
      return k;
  throw std::invalid_argument("capsule.wall = \"" + name + "\": not a wall family");
}

} // namespace capsule::wall
