#include "fluid/far_field_choice.h"

#include "fluid/single_layer.h"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>
#include <stdexcept>
#include <vector>

namespace capsule::fluid
{

double far_points_per_triangle(FarRule rule)
{
  return rule == FarRule::vertex ? 0.5 : double(interior_rule(rule).weights.size());
}

double single_layer_discretization_error(std::size_t triangles, int order)
{
  const double ne = static_cast<double>(std::max<std::size_t>(triangles, 1));
  // docs/accuracy.md, uniform density on the unit icosphere (v = -2/3 q): P1 max nodal
  // error 1.07e-3 at 5120 elements (order 2 in dx, i.e. 1 in N_E); P2 6.06e-6 at 1280
  // (order 4 in dx).
  if (order == 2)
    return 6.06e-6 / (2.0 / 3.0) * std::pow(1280.0 / ne, 2.0);
  return 1.07e-3 / (2.0 / 3.0) * (5120.0 / ne);
}

double treecode_error_at_degree(int n)
{
  // bench/treecode_cost on icosphere 1280-327680 (P1, theta 0.6, leaf 256, batch 32):
  // the largest relative max-norm error over the ladder (docs/far_field/ladder_error.csv,
  // cost.csv; degrees 2, 3, 7, 8 measured to 81920 only; degree 1 not measured: a
  // conservative 1e-2).
  static const double table[] = {1, 1e-2, 1.4e-3, 2.4e-4, 2.4e-5, 2.5e-6, 4.0e-7, 9e-8, 1.5e-8};
  if (n < 1)
    return 1;
  if (n <= 8)
    return table[n];
  return table[8] * std::pow(0.15, n - 8);
}

FarFieldChoice choose_far_field(const std::string& method, std::optional<int> degree,
                                double theta, std::size_t nodes, std::size_t triangles,
                                int order, double points_per_triangle,
                                double crossover_pairs)
{
  if (method != "auto" && method != "direct" && method != "treecode")
    throw std::invalid_argument("unknown far-field method '" + method
                                + "' (auto, direct, treecode)");
  FarFieldChoice c;
  c.theta = theta;
  c.discretization_error = single_layer_discretization_error(triangles, order);
  const double pairs = double(nodes) * double(triangles) * points_per_triangle;
  const bool tree = method == "treecode" || (method == "auto" && pairs >= crossover_pairs);
  if (!tree)
  {
    c.method = FarField::direct;
    c.reason = method == "direct" ? "direct sum (fluid.far_field = \"direct\")"
                                  : fmt::format("direct sum: {:.2g} target-source pairs, below "
                                                "the treecode's crossover {:.2g}",
                                                pairs, crossover_pairs);
    return c;
  }
  c.method = FarField::treecode;
  if (degree)
  {
    c.degree = *degree;
    c.reason = fmt::format("treecode of degree {} (fluid.treecode_degree)", c.degree);
  }
  else
  {
    c.degree = 1;
    while (c.degree < 12 && treecode_error_at_degree(c.degree) > 0.1 * c.discretization_error)
      ++c.degree;
    c.reason = fmt::format("treecode of degree {}: its measured error {:.1e} is at most a tenth "
                           "of the mesh's estimated discretization error {:.1e}{}",
                           c.degree, treecode_error_at_degree(c.degree), c.discretization_error,
                           theta == 0.6 ? "" : " (the errors were measured at theta = 0.6)");
  }
  c.expected_error = treecode_error_at_degree(c.degree);
  return c;
}

double sampled_far_field_error(std::size_t nodes_per_triangle, std::span<const double> x,
                               std::span<const std::int32_t> tri, const StokesletOptions& opt,
                               std::size_t samples)
{
  const std::size_t n = x.size() / 3;
  std::vector<double> q(3 * n), v(3 * n), vd(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    q[3 * i] = std::sin(3 * x[3 * i + 1]);
    q[3 * i + 1] = x[3 * i] * x[3 * i + 2];
    q[3 * i + 2] = 1 + x[3 * i];
  }
  StokesletOptions direct = opt;
  direct.far_field = FarField::direct;
  const std::size_t block = std::max<std::size_t>(1, samples / 4);
  double emax = 0, vmax = 0;
  for (int b = 0; b < 4; ++b)
  {
    const std::size_t i0 = std::min(n, n * b / 4), i1 = std::min(n, i0 + block);
    StokesletOptions o = opt, od = direct;
    o.target_begin = od.target_begin = i0;
    o.target_end = od.target_end = i1;
    single_layer_velocity(nodes_per_triangle, x, tri, q, 1.0, v, o);
    single_layer_velocity(nodes_per_triangle, x, tri, q, 1.0, vd, od);
    for (std::size_t k = 3 * i0; k < 3 * i1; ++k)
      emax = std::max(emax, std::abs(v[k] - vd[k])), vmax = std::max(vmax, std::abs(vd[k]));
  }
  return vmax > 0 ? emax / vmax : 0.0;
}

} // namespace capsule::fluid
