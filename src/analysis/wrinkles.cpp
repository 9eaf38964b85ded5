#include "analysis/wrinkles.h"

#include "geometry/plane_section.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numeric>
#include <sstream>
#include <stdexcept>

namespace capsule::analysis
{

std::vector<std::array<double, 4>> read_profile_csv(const std::string& path)
{
  std::ifstream f(path);
  if (!f)
    throw std::runtime_error("cannot read the profile '" + path + "'");
  std::string line;
  std::getline(f, line); // header
  std::vector<std::array<double, 4>> out;
  for (int no = 2; std::getline(f, line); ++no)
  {
    if (line.empty())
      continue;
    std::array<double, 4> r{};
    std::stringstream ss(line);
    std::string cell;
    for (int k = 0; k < 4; ++k)
    {
      if (!std::getline(ss, cell, ','))
        throw std::runtime_error(path + ":" + std::to_string(no) + ": expected 4 values");
      try
      {
        r[k] = std::stod(cell);
      }
      catch (const std::exception&)
      {
        throw std::runtime_error(path + ":" + std::to_string(no) + ": '" + cell
                                 + "' is not a number");
      }
    }
    out.push_back(r);
  }
  return out;
}

namespace
{
/// Unique points of the segments, sorted by angle about their polygon's centroid.
struct Polygon
{
  std::vector<double> y, z, angle;
  double cy = 0, cz = 0;
};

Polygon polygon_of(const std::vector<std::array<double, 4>>& seg)
{
  std::vector<std::array<double, 2>> pts;
  double scale = 0;
  for (const auto& s : seg)
  {
    pts.push_back({s[0], s[1]});
    pts.push_back({s[2], s[3]});
    scale = std::max({scale, std::abs(s[0]), std::abs(s[1])});
  }
  if (pts.size() < 6)
    throw std::runtime_error("a section profile needs at least 3 segments");
  // Rough centre, angles, sort, merge coincident ends.
  double my = 0, mz = 0;
  for (auto& p : pts)
    my += p[0], mz += p[1];
  my /= double(pts.size()), mz /= double(pts.size());
  std::sort(pts.begin(), pts.end(), [&](const auto& a, const auto& b)
            { return std::atan2(a[1] - mz, a[0] - my) < std::atan2(b[1] - mz, b[0] - my); });
  std::vector<std::array<double, 2>> u;
  for (const auto& p : pts)
    if (u.empty() || std::hypot(p[0] - u.back()[0], p[1] - u.back()[1]) > 1e-9 * scale)
      u.push_back(p);
  if (u.size() > 1 && std::hypot(u[0][0] - u.back()[0], u[0][1] - u.back()[1]) <= 1e-9 * scale)
    u.pop_back();
  // Area centroid of the closed polygon (unbiased by uneven sampling).
  double A = 0, cy = 0, cz = 0;
  for (std::size_t i = 0; i < u.size(); ++i)
  {
    const auto& a = u[i];
    const auto& b = u[(i + 1) % u.size()];
    const double c = a[0] * b[1] - b[0] * a[1];
    A += c, cy += (a[0] + b[0]) * c, cz += (a[1] + b[1]) * c;
  }
  Polygon P;
  P.cy = cy / (3 * A), P.cz = cz / (3 * A);
  for (const auto& p : u)
  {
    P.y.push_back(p[0]), P.z.push_back(p[1]);
    P.angle.push_back(std::atan2(p[1] - P.cz, p[0] - P.cy));
  }
  // Re-sort about the true centroid.
  std::vector<std::size_t> idx(P.y.size());
  std::iota(idx.begin(), idx.end(), 0);
  std::sort(idx.begin(), idx.end(), [&](auto a, auto b) { return P.angle[a] < P.angle[b]; });
  Polygon Q;
  Q.cy = P.cy, Q.cz = P.cz;
  for (auto i : idx)
    Q.y.push_back(P.y[i]), Q.z.push_back(P.z[i]), Q.angle.push_back(P.angle[i]);
  return Q;
}
} // namespace

SectionProfile section_profile(const std::vector<std::array<double, 4>>& segments, double L1,
                               double L2, double L3, double theta)
{
  const Polygon P = polygon_of(segments);
  // Section of the inertia ellipsoid by x = x_c: semi-axes b along y, L3 along z.
  const double b = 1 / std::sqrt(std::pow(std::sin(theta) / L1, 2) + std::pow(std::cos(theta) / L2, 2));
  SectionProfile out;
  const std::size_t n = P.y.size();
  for (std::size_t i = 0; i < n; ++i)
  {
    const double dy = P.y[i] - P.cy, dz = P.z[i] - P.cz, a = P.angle[i];
    const double re = 1 / std::sqrt(std::pow(std::cos(a) / b, 2) + std::pow(std::sin(a) / L3, 2));
    out.theta.push_back(a);
    out.delta_rho.push_back(std::hypot(dy, dz) - re);
  }
  // s: the arc length of the reference ellipse between the rays theta = 0 and theta_i
  // (so the wrinkles' own slope does not stretch it, and mesh noise does not enter),
  // by the trapezoidal rule on a fine grid.
  const int m = 20000;
  std::vector<double> E(2 * m + 1, 0.0); // E at theta = -pi + k pi / m
  auto point = [&](double t)
  {
    const double r = 1 / std::sqrt(std::pow(std::cos(t) / b, 2) + std::pow(std::sin(t) / L3, 2));
    return std::array<double, 2>{r * std::cos(t), r * std::sin(t)};
  };
  for (int k = 1; k <= 2 * m; ++k)
  {
    const auto p0 = point(-M_PI + (k - 1) * M_PI / m), p1 = point(-M_PI + k * M_PI / m);
    E[k] = E[k - 1] + std::hypot(p1[0] - p0[0], p1[1] - p0[1]);
  }
  const double E0 = E[m]; // theta = 0
  for (std::size_t i = 0; i < n; ++i)
  {
    const double x = (out.theta[i] + M_PI) / (M_PI / m);
    const int k = std::clamp(int(std::floor(x)), 0, 2 * m - 1);
    out.s.push_back(E[k] + (x - k) * (E[k + 1] - E[k]) - E0);
  }
  out.perimeter = E[2 * m];
  return out;
}

double faceting_floor(const std::vector<std::array<double, 4>>& segments, double radius)
{
  const SectionProfile p = section_profile(segments, radius, radius, radius, 0.0);
  const auto [lo, hi] = std::minmax_element(p.delta_rho.begin(), p.delta_rho.end());
  return *hi - *lo;
}

double mesh_noise_floor(const std::vector<double>& x, const std::vector<std::int32_t>& triangles,
                        double radius)
{
  // A fixed rotation in general position (Euler angles 0.3, 0.7, 1.1 rad) about the
  // centroid, then the section by x = 0.
  const std::size_t nn = x.size() / 3;
  double c[3] = {0, 0, 0};
  for (std::size_t i = 0; i < nn; ++i)
    for (int d = 0; d < 3; ++d)
      c[d] += x[3 * i + d] / double(nn);
  const double a = 0.3, b = 0.7, g = 1.1;
  const double R[3][3] = {
      {std::cos(a) * std::cos(b), std::cos(a) * std::sin(b) * std::sin(g) - std::sin(a) * std::cos(g),
       std::cos(a) * std::sin(b) * std::cos(g) + std::sin(a) * std::sin(g)},
      {std::sin(a) * std::cos(b), std::sin(a) * std::sin(b) * std::sin(g) + std::cos(a) * std::cos(g),
       std::sin(a) * std::sin(b) * std::cos(g) - std::cos(a) * std::sin(g)},
      {-std::sin(b), std::cos(b) * std::sin(g), std::cos(b) * std::cos(g)}};
  std::vector<double> y(x.size());
  for (std::size_t i = 0; i < nn; ++i)
    for (int r = 0; r < 3; ++r)
    {
      y[3 * i + r] = 0;
      for (int d = 0; d < 3; ++d)
        y[3 * i + r] += R[r][d] * (x[3 * i + d] - c[d]);
    }
  const auto seg = geometry::plane_section(y, triangles, 0, 0.0);
  return 2 * faceting_floor(seg, radius);
}

WrinkleMeasure measure_wrinkles(const SectionProfile& p, double window, double floor)
{
  WrinkleMeasure w;
  // Samples in the window, ordered by s.
  std::vector<std::pair<double, double>> v;
  for (std::size_t i = 0; i < p.s.size(); ++i)
    if (std::abs(p.s[i]) <= window)
      v.push_back({p.s[i], p.delta_rho[i]});
  std::sort(v.begin(), v.end());
  if (v.size() < 5)
  {
    w.reason = "fewer than 5 profile points in the window";
    return w;
  }
  // Hysteresis extrema (peak detection with threshold floor).
  struct Ext
  {
    std::size_t i;
    bool max;
  };
  std::vector<Ext> ext;
  std::size_t imax = 0, imin = 0;
  int looking = 0; // 0: either, 1: for a maximum, -1: for a minimum
  for (std::size_t i = 1; i < v.size(); ++i)
  {
    if (v[i].second > v[imax].second)
      imax = i;
    if (v[i].second < v[imin].second)
      imin = i;
    if (looking >= 0 && v[i].second < v[imax].second - floor)
    {
      if (looking == 1 || imax > 0) // an interior maximum (or after a minimum)
        ext.push_back({imax, true});
      looking = -1;
      imin = i;
    }
    else if (looking <= 0 && v[i].second > v[imin].second + floor)
    {
      if (looking == -1 || imin > 0)
        ext.push_back({imin, false});
      looking = 1;
      imax = i;
    }
  }
  // Drop extrema at the window's ends (not true extrema) and refine the others by the
  // parabola through three samples.
  std::vector<std::pair<double, double>> refined; // (s, value)
  std::vector<bool> is_max;
  for (const auto& e : ext)
  {
    if (e.i == 0 || e.i + 1 >= v.size())
      continue;
    const double s0 = v[e.i - 1].first, s1 = v[e.i].first, s2 = v[e.i + 1].first;
    const double f0 = v[e.i - 1].second, f1 = v[e.i].second, f2 = v[e.i + 1].second;
    // Parabola through (s0,f0), (s1,f1), (s2,f2) in Newton form
    // f = f0 + d01 (s - s0) + a (s - s0)(s - s1); its vertex, kept within [s0, s2].
    const double d01 = (f1 - f0) / (s1 - s0), d12 = (f2 - f1) / (s2 - s1);
    const double a = (d12 - d01) / (s2 - s0);
    double sv = s1, fv = f1;
    if (a != 0 && std::isfinite(a))
    {
      sv = std::clamp((s0 + s1) / 2 - d01 / (2 * a), s0, s2);
      fv = f0 + d01 * (sv - s0) + a * (sv - s0) * (sv - s1);
    }
    refined.push_back({sv, fv});
    is_max.push_back(e.max);
  }
  for (std::size_t k = 0; k < refined.size(); ++k)
    (is_max[k] ? w.maxima : w.minima).push_back(refined[k].first);
  if (refined.size() < 3)
  {
    w.reason = floor > 0 ? "no wrinkles: fewer than 3 extrema rise above the noise floor"
                         : "no wrinkles: fewer than 3 extrema";
    return w;
  }
  for (const auto* e : {&w.maxima, &w.minima})
    for (std::size_t k = 1; k < e->size(); ++k)
      w.gaps.push_back((*e)[k] - (*e)[k - 1]);
  if (w.gaps.empty())
  {
    w.reason = "no wrinkles: no two extrema of the same kind";
    return w;
  }
  w.wrinkled = true;
  const double m = std::accumulate(w.gaps.begin(), w.gaps.end(), 0.0) / double(w.gaps.size());
  double var = 0;
  for (double g : w.gaps)
    var += (g - m) * (g - m);
  w.wavelength = m;
  w.wavelength_std = std::sqrt(var / double(w.gaps.size()));
  // Amplitude: the consecutive pair of extrema (one max, one min) enclosing s = 0, or the
  // pair nearest to it.
  std::size_t best = 0;
  double bd = INFINITY;
  for (std::size_t k = 0; k + 1 < refined.size(); ++k)
  {
    const double a = refined[k].first, b = refined[k + 1].first;
    const double d = (a <= 0 && 0 <= b) ? 0 : std::min(std::abs(a), std::abs(b));
    if (d < bd)
      bd = d, best = k;
  }
  w.amplitude = std::abs(refined[best + 1].second - refined[best].second) / 2;
  w.points_per_wavelength = double(v.size()) / ((v.back().first - v.front().first) / m);
  if (w.points_per_wavelength < 6)
    w.reason = "only " + std::to_string(w.points_per_wavelength).substr(0, 4)
               + " profile points per wavelength (fewer than 6): the wavelength is set by "
                 "the mesh, refine it";
  return w;
}

} // namespace capsule::analysis
