// Registry of membrane constitutive laws compiled from forms/laws/*.py.
#pragma once

#include <string>
#include <utility>
#include <vector>

struct ufcx_form;
struct ufcx_expression;
struct ufcx_function_space;

namespace capsule::wall
{

/// One membrane law: the FFCx-generated forms of a file forms/laws/NAME.py.
struct MembraneLawInfo
{
  std::string name;        ///< file name without .py, the scene's capsule.law
  std::string description; ///< first line of the file's docstring
  ufcx_form* (*residual)(); ///< R_s = dW/du_s (Eq. 22-23, right side)
  ufcx_form* (*mass)();     ///< mass matrix on the deformed surface (Eq. 22)
  ufcx_expression* (*tensions)(); ///< principal Cauchy tensions (Eq. 8)
  ufcx_function_space* (*function_space)(const char*); ///< P1 vector space
  std::vector<std::pair<std::string, double>> parameters; ///< constants, defaults
  /// Open interval (lowest, highest) of each parameter, in the order of parameters.
  std::vector<std::pair<double, double>> parameter_ranges;
  /// The same forms on curved six-node triangles (P2 geometry and displacement).
  ufcx_form* (*residual_p2)();
  ufcx_form* (*mass_p2)();
  ufcx_expression* (*tensions_p2)();
  ufcx_function_space* (*function_space_p2)(const char*);
  /// The load's tangent K_s = d/du_s [R_s - int q.v dS] (M dq = K_s du_s; coefficients u
  /// and q_load), P1 and P2: membrane_tangent in forms/membrane_kinematics.py.
  ufcx_form* (*tangent)();
  ufcx_form* (*tangent_p2)();
};

/// All laws found in forms/laws/ at build time, sorted by name.
const std::vector<MembraneLawInfo>& membrane_laws();

/// The law called @p name; throws std::invalid_argument listing the available ones.
const MembraneLawInfo& find_membrane_law(const std::string& name);

} // namespace capsule::wall
