// `capsule characterize`: wall properties of a real capsule from a shear experiment
// (Dupont et al. 2015, Sec. V): Ca_s from the steady D12(Ca_s) curve, G_s from Eq. 17,
// the wall thickness from the wrinkle wavelength (this study's fit or Eq. 28), the
// moduli and the bending modulus of Eq. 13, each with the range that the input ranges
// and the fit's uncertainty give.
#pragma once

#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace capsule::analysis
{

/// A measured value with its uncertainty range (lo = hi = value for an exact input).
struct Range
{
  double value = 0, lo = 0, hi = 0;
};

/// Parse "x" or "lo:hi" (value = midpoint). Throws std::invalid_argument naming
/// @p name on a malformed, non-finite or non-positive number, or lo > hi.
Range parse_range(const std::string& text, const std::string& name);

/// A steady D12(Ca_s) curve (increasing), e.g. data/d12_curve.csv.
struct D12Curve
{
  std::vector<double> Ca_s, D12;
  std::string description;
};

/// Parse the CSV text of a D12 curve (columns Ca_s, D12, mesh, alpha, scheme ...).
D12Curve parse_d12_curve(const std::string& csv_text);

/// Ca_s with D12(Ca_s) = @p d: linear interpolation in the curve; below its first point
/// Eq. 29 (D12 = 25/12 Ca_s, the small-deformation limit) and @p note says so. Throws
/// std::out_of_range (with the curve's range in the message) above its last point.
double ca_s_from_d12(const D12Curve& c, double d, std::string* note = nullptr);

/// lambda_e / ell = c alpha^p with the standard error of c, and the alpha range of the
/// data it was fitted to.
struct WavelengthLaw
{
  std::string name;
  double c = 2.5, c_se = 0, p = 0.5, alpha_min = 0, alpha_max = 0;
};

/// The paper's Eq. 28: lambda_e / ell = 2.5 sqrt(alpha) (fitted to alpha in 0.0025..0.02).
WavelengthLaw eq28_law();

/// Inputs of characterize, SI units.
struct CharacterizeInput
{
  Range radius, viscosity, shear_rate;
  std::optional<Range> D12, L1, L2, G_s;
  std::optional<Range> wavelength;
  Range poisson{0.5, 0.5, 0.5};
};

/// Everything characterize computes: a JSON object with Ca_s, G_s, alpha, thickness, G,
/// E, bending_modulus (each {value, lo, hi, unit}), wavelength_law and notes. Throws
/// std::invalid_argument with a message naming the input on bad input.
nlohmann::json characterize(const CharacterizeInput& in, const D12Curve& curve,
                            const std::optional<WavelengthLaw>& law);

} // namespace capsule::analysis
