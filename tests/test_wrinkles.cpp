// Wrinkle analysis (Sec. IV D, Fig. 8) on synthetic sections with known answers
// (issue 10): an ellipse plus a sinusoid of known wavelength and amplitude, sampled
// unevenly as a mesh section is.
#include "analysis/wrinkles.h"
#include "mesh/mesh_source.h"
#include "mesh/surface_mesh.h"

#include <array>
#include <cmath>
#include <gtest/gtest.h>
#include <random>
#include <vector>

using namespace capsule::analysis;

namespace
{
/// Section of an ellipsoid (L1, L2 at angle th in the shear plane, L3 along z) by x = 0
/// with delta_rho = A cos(2 pi s / lambda) added along each ray, s the ellipse's arc
/// length from theta = 0, sampled with spacings uniform in [h0, h1] (in s), centred at
/// (yc, zc). Returns the segments of the closed polygon.
std::vector<std::array<double, 4>> synthetic(double L1, double L2, double L3, double th,
                                             double A, double lambda, double h0, double h1,
                                             unsigned seed, double yc = 0.3, double zc = -0.2)
{
  const double b = 1 / std::sqrt(std::pow(std::sin(th) / L1, 2) + std::pow(std::cos(th) / L2, 2));
  auto re = [&](double t)
  { return 1 / std::sqrt(std::pow(std::cos(t) / b, 2) + std::pow(std::sin(t) / L3, 2)); };
  // Ellipse arc length table from theta = 0.
  const int m = 40000;
  std::vector<double> T(2 * m + 1), S(2 * m + 1, 0.0);
  for (int k = 0; k <= 2 * m; ++k)
    T[k] = -M_PI + k * M_PI / m;
  for (int k = 1; k <= 2 * m; ++k)
    S[k] = S[k - 1] + std::hypot(re(T[k]) * std::cos(T[k]) - re(T[k - 1]) * std::cos(T[k - 1]),
                                 re(T[k]) * std::sin(T[k]) - re(T[k - 1]) * std::sin(T[k - 1]));
  const double P = S[2 * m], S0 = S[m];
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> step(h0, h1);
  std::vector<std::array<double, 2>> pts;
  for (double s = -P / 2 + 0.37 * h0; s < P / 2 - h0; s += step(rng))
  {
    // theta of arc length s (table lookup).
    const double target = s + S0;
    const auto it = std::lower_bound(S.begin(), S.end(), target);
    const int k = std::clamp(int(it - S.begin()), 1, 2 * m);
    const double t = T[k - 1] + (target - S[k - 1]) / (S[k] - S[k - 1]) * (T[k] - T[k - 1]);
    const double r = re(t) + A * std::cos(2 * M_PI * s / lambda);
    pts.push_back({yc + r * std::cos(t), zc + r * std::sin(t)});
  }
  std::vector<std::array<double, 4>> seg;
  for (std::size_t i = 0; i < pts.size(); ++i)
  {
    const auto& a = pts[i];
    const auto& c = pts[(i + 1) % pts.size()];
    seg.push_back({a[0], a[1], c[0], c[1]});
  }
  std::shuffle(seg.begin(), seg.end(), rng); // a section comes in triangle order
  return seg;
}
} // namespace

TEST(Wrinkles, RecoversWavelengthAndAmplitudeOfUnevenlySampledSinusoid)
{
  // The paper's regime: lambda ~ 0.2, A ~ 0.005 on an ellipse of the steady capsule
  // (L1 1.17, L2 0.83, L3 1.03, Theta = 0.19 pi); 9 to 12 points per wavelength.
  for (unsigned seed = 1; seed <= 5; ++seed)
    for (double lambda : {0.15, 0.2, 0.3})
    {
      const double A = 0.005;
      auto seg = synthetic(1.17, 0.83, 1.03, 0.19 * M_PI, A, lambda, lambda / 12, lambda / 9, seed);
      auto p = section_profile(seg, 1.17, 0.83, 1.03, 0.19 * M_PI);
      auto w = measure_wrinkles(p, 1.28, 0.0005);
      ASSERT_TRUE(w.wrinkled) << w.reason;
      EXPECT_NEAR(w.wavelength / lambda, 1.0, 0.02) << "seed " << seed << " lambda " << lambda;
      EXPECT_NEAR(w.amplitude / A, 1.0, 0.05) << "seed " << seed << " lambda " << lambda;
      EXPECT_GE(w.points_per_wavelength, 9);
      EXPECT_LE(w.points_per_wavelength, 12.5);
      EXPECT_TRUE(w.reason.empty()) << w.reason;
    }
}

TEST(Wrinkles, SmoothEllipseHasNoWrinkles)
{
  // The ellipse itself, sampled as a mesh section: delta_rho ~ 0 up to rounding; with a
  // faceting floor from a sphere section of the same sampling: no wrinkles.
  auto seg = synthetic(1.17, 0.83, 1.03, 0.19 * M_PI, 0, 1, 0.04, 0.06, 7);
  auto p = section_profile(seg, 1.17, 0.83, 1.03, 0.19 * M_PI);
  auto sphere = synthetic(1, 1, 1, 0, 0, 1, 0.04, 0.06, 8, 0, 0);
  const double floor = faceting_floor(sphere, 1.0);
  EXPECT_GT(floor, 0);
  EXPECT_LT(floor, 2e-3); // polygon chords of 0.05: sagitta 0.05^2 / 8 = 3e-4
  auto w = measure_wrinkles(p, 1.28, floor);
  EXPECT_FALSE(w.wrinkled);
  EXPECT_NE(w.reason.find("no wrinkles"), std::string::npos) << w.reason;
  // A wrinkle of amplitude below the floor is not counted either.
  auto weak = synthetic(1.17, 0.83, 1.03, 0.19 * M_PI, floor / 4, 0.2, 0.018, 0.022, 9);
  EXPECT_FALSE(measure_wrinkles(section_profile(weak, 1.17, 0.83, 1.03, 0.19 * M_PI), 1.28,
                                floor)
                   .wrinkled);
}

TEST(Wrinkles, TooFewPointsPerWavelengthIsReported)
{
  // 3 to 4 points per wavelength: the extrema are found, but the result says that the
  // wavelength is set by the mesh.
  auto seg = synthetic(1.17, 0.83, 1.03, 0.19 * M_PI, 0.005, 0.2, 0.2 / 4, 0.2 / 3, 3);
  auto w = measure_wrinkles(section_profile(seg, 1.17, 0.83, 1.03, 0.19 * M_PI), 1.28, 0.0005);
  EXPECT_LT(w.points_per_wavelength, 6);
  EXPECT_NE(w.reason.find("points per wavelength"), std::string::npos) << w.reason;
}

TEST(Wrinkles, MeshNoiseFloorIsTheFacetingOfTheTriangles)
{
  // A section of a sphere mesh in general position lies on chords of the circle: its
  // peak-to-peak below the sphere is of the order of the sagitta dx^2 / (8 ell), and the
  // floor (twice it) shrinks by ~4 per refinement (Table I meshes).
  double prev = 0;
  for (int n : {1280, 5120, 20480})
  {
    auto m = capsule::mesh::load_surface_mesh("icosphere:" + std::to_string(n), 1.0);
    const double dx = capsule::mesh::table1_mesh_size(m);
    const double f = mesh_noise_floor(m.x, m.triangles, 1.0);
    EXPECT_GT(f, 0.5 * dx * dx / 8) << n;
    EXPECT_LT(f, 4 * dx * dx / 8) << n;
    if (prev > 0)
      EXPECT_NEAR(prev / f, 4.0, 1.0) << n;
    prev = f;
  }
}

TEST(Wrinkles, ArcLengthIsTheEllipsePerimeter)
{
  // Circle of radius 1 centred off the origin: perimeter 2 pi, s(theta) = theta.
  auto seg = synthetic(1, 1, 1, 0, 0, 1, 0.01, 0.02, 4);
  auto p = section_profile(seg, 1, 1, 1, 0);
  EXPECT_NEAR(p.perimeter, 2 * M_PI, 1e-6);
  for (std::size_t i = 0; i < p.s.size(); i += 50)
    EXPECT_NEAR(p.s[i], p.theta[i], 1e-6);
}
