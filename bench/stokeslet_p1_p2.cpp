// Work against precision of the Stokeslet single layer, flat P1 against curved P2
// triangles, on the analytic sphere eigenpairs of tests/test_stokeslet_p2.cpp (uniform
// density: v = -2a/3 q; toroidal l = 2, q = x x grad(xz): v = -a/5 q; mu = 1, a = 1).
//   build/bench/stokeslet_p1_p2 [max_level_p1 [max_level_p2 [singular_points
//                                [near_factor]]]]                 (default 5 4 8 2)
// Prints CSV: element,N_E,nodes,far_rule,correction_factor,dx,err_uniform,
//             err_toroidal2,time_s (one production call, best of 3, this machine)
#include "fluid/stokeslet.h"
#include "fluid/stokeslet_p2.h"
#include "mesh/sphere_mesh.h"

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <cstdlib>
#include <vector>

using namespace capsule;

namespace
{
double run(const mesh::SurfaceMesh& m, int which, const fluid::StokesletOptions& o, double& t)
{
  const std::size_t n = m.num_nodes();
  std::vector<double> q(3 * n), v(3 * n);
  for (std::size_t i = 0; i < n; ++i)
  {
    const double* x = &m.x[3 * i];
    std::array<double, 3> f = which == 0 ? std::array<double, 3>{1.0, 0.3, -0.2}
                                         : std::array<double, 3>{x[0] * x[1],
                                                                 x[2] * x[2] - x[0] * x[0],
                                                                 -x[1] * x[2]};
    for (int d = 0; d < 3; ++d)
      q[3 * i + d] = f[d];
  }
  const double lambda = which == 0 ? -2.0 / 3 : -1.0 / 5;
  t = 1e300;
  for (int r = 0; r < 3; ++r)
  {
    auto t0 = std::chrono::steady_clock::now();
    if (m.order == 2)
      fluid::stokeslet_velocity_p2(m.x, m.triangles, q, 1.0, v, o);
    else
      fluid::stokeslet_velocity(m.x, m.triangles, q, 1.0, v, o);
    t = std::min(t, std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  double err = 0, scale = 0;
  for (std::size_t k = 0; k < 3 * n; ++k)
  {
    err = std::max(err, std::abs(v[k] - lambda * q[k]));
    scale = std::max(scale, std::abs(lambda * q[k]));
  }
  return err / scale;
}
} // namespace

int main(int argc, char** argv)
{
  for (int a = 1; a < argc; ++a)
    if (std::string(argv[a]) == "-h" || std::string(argv[a]) == "--help")
    {
      std::printf("usage: stokeslet_p1_p2 [max_level_p1 [max_level_p2 [singular_points [near_factor]]]]   (default 5 4 8 2)\nWork against precision of the single layer, P1 against P2, on the sphere eigenpairs; CSV on stdout.\n");
      return 0;
    }
  const int max1 = argc > 1 ? std::atoi(argv[1]) : 5, max2 = argc > 2 ? std::atoi(argv[2]) : 4;
  const int singular_points = argc > 3 ? std::atoi(argv[3]) : 8;
  const double near_factor = argc > 4 ? std::atof(argv[4]) : 2.0;
  std::printf("element,N_E,nodes,far_rule,correction_factor,dx,err_uniform,err_toroidal2,time_s\n");
  for (int order : {1, 2})
    for (int level = order == 1 ? 2 : 1; level <= (order == 1 ? max1 : max2); ++level)
    {
      auto flat = mesh::icosphere(level, 1.0);
      const double dx = mesh::table1_mesh_size(flat);
      auto m = order == 2 ? mesh::quadratic_sphere(flat, 1.0) : flat;
      std::vector<std::pair<fluid::FarRule, double>> rules;
      if (order == 1)
        rules = {{fluid::FarRule::dunavant3, 2.0}};
      else
        rules = {{fluid::FarRule::dunavant3, 2.0}, {fluid::FarRule::dunavant6, 1.5},
                 {fluid::FarRule::dunavant6, 2.0}, {fluid::FarRule::dunavant6, 3.0},
                 {fluid::FarRule::dunavant7, 3.0}};
      for (auto [rule, cf] : rules)
      {
        fluid::StokesletOptions o;
        o.far_rule = rule;
        o.correction_factor = cf;
        o.singular_points = singular_points;
        o.near_factor = near_factor;
        double t0, t1;
        const double eu = run(m, 0, o, t0), et = run(m, 1, o, t1);
        std::printf("P%d,%zu,%zu,%s,%g,%.4f,%.3e,%.3e,%.4e\n", order, m.num_triangles(),
                    m.num_nodes(), fluid::to_string(rule).c_str(), cf, dx, eu, et,
                    std::min(t0, t1));
        std::fflush(stdout);
      }
    }
}
