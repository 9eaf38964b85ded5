// The far field's cost and error, direct sum against the treecode, on the icosphere
// ladder (--levels: icosphere subdivisions, 3 = 1280 ... 7 = 327680 elements): one
// single-layer evaluation (P1, far rule dunavant3, the production kernel
// with its near corrections) of a smooth load, timed side by side in one run (the two
// alternate, best of --repeat), and the treecode's error against the direct sum.
// --degrees auto: the degree a run chooses for each mesh (fluid/far_field_choice.h).
//   build/bench/treecode_cost [--levels 3,4,5,6,7] [--degrees 4,6,8|auto] [--theta 0.6]
//                             [--leaf 256] [--batch 32] [--repeat 3] [--element p1|p2]
//                             [--direct-max 327680]
// Prints CSV: N_E, nodes, method, degree, theta, seconds, rel_l2, rel_max, proxy_pairs,
// direct_pairs (errors: |v - v_direct| over max |v_direct|, and the l2 ratio).
#include "fluid/far_field_choice.h"
#include "fluid/single_layer.h"
#include "mesh/sphere_mesh.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

using namespace capsule;

namespace
{
std::vector<double> list(const char* s)
{
  std::vector<double> v;
  std::stringstream ss(s);
  std::string t;
  while (std::getline(ss, t, ','))
    v.push_back(std::atof(t.c_str()));
  return v;
}

double seconds_of(const std::function<void()>& f)
{
  const auto t0 = std::chrono::steady_clock::now();
  f();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}
} // namespace

int main(int argc, char** argv)
{
  std::vector<double> levels{3, 4, 5, 6, 7}, degrees{4, 6, 8};
  double theta = 0.6, direct_max = 1e9;
  std::size_t leaf = fluid::TreecodeOptions{}.leaf_size, batch = fluid::TreecodeOptions{}.batch_size;
  int repeat = 3;
  std::string element = "p1";
  for (int a = 1; a < argc; ++a)
    if (std::string(argv[a]) == "-h" || std::string(argv[a]) == "--help")
    {
      std::printf("usage: treecode_cost [--levels 3,4,5,6,7] [--degrees 4,6,8|auto] [--theta 0.6]\n"
                  "                     [--leaf 256] [--batch 32] [--repeat 3] [--element p1|p2]\n"
                  "                     [--direct-max N_E]\n"
                  "One single-layer evaluation per icosphere level (3 = 1280 ... 7 = 327680\n"
                  "elements), direct sum and treecode side by side; CSV on stdout.\n");
      return 0;
    }
  if (argc % 2 == 0)
  {
    std::fprintf(stderr, "treecode_cost: every option takes a value (--help)\n");
    return 2;
  }
  for (int a = 1; a + 1 < argc; a += 2)
  {
    const std::string k = argv[a];
    if (k == "--degrees" && std::string(argv[a + 1]) == "auto")
      degrees = {0};
    else if (k == "--levels")
      levels = list(argv[a + 1]);
    else if (k == "--degrees")
      degrees = list(argv[a + 1]);
    else if (k == "--theta")
      theta = std::atof(argv[a + 1]);
    else if (k == "--leaf")
      leaf = std::strtoul(argv[a + 1], nullptr, 10);
    else if (k == "--batch")
      batch = std::strtoul(argv[a + 1], nullptr, 10);
    else if (k == "--repeat")
      repeat = std::atoi(argv[a + 1]);
    else if (k == "--element")
      element = argv[a + 1];
    else if (k == "--direct-max")
      direct_max = std::atof(argv[a + 1]);
    else
    {
      std::fprintf(stderr, "treecode_cost: unknown option %s\n", k.c_str());
      return 2;
    }
  }
  const bool p2 = element == "p2";
  std::printf("N_E,nodes,element,method,degree,theta,seconds,rel_l2,rel_max,proxy_pairs,"
              "direct_pairs\n");
  for (double lv : levels)
  {
    mesh::SurfaceMesh m = mesh::icosphere(static_cast<int>(lv));
    if (p2)
      m = mesh::quadratic_sphere(m);
    const std::size_t n = m.num_nodes(), ne = m.num_triangles();
    std::vector<double> q(3 * n), vd(3 * n), vt(3 * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      q[3 * i] = std::sin(3 * m.x[3 * i + 1]);
      q[3 * i + 1] = m.x[3 * i] * m.x[3 * i + 2];
      q[3 * i + 2] = 1 + m.x[3 * i];
    }
    const std::size_t npt = p2 ? 6 : 3;
    fluid::StokesletOptions od;
    if (p2)
      od.far_rule = fluid::FarRule::dunavant6, od.near_factor = 1.5;
    const bool run_direct = double(ne) <= direct_max;
    double td = 1e300;
    std::vector<double> best(degrees.size(), 1e300);
    std::vector<int> used(degrees.size());
    std::vector<std::vector<double>> vts(degrees.size(), std::vector<double>(3 * n));
    for (int r = 0; r < repeat; ++r)
    {
      if (run_direct)
        td = std::min(td, seconds_of([&] { fluid::single_layer_velocity(npt, m.x, m.triangles, q, 1.0, vd, od); }));
      for (std::size_t k = 0; k < degrees.size(); ++k)
      {
        fluid::StokesletOptions ot = od;
        ot.far_field = fluid::FarField::treecode;
        ot.treecode.degree = static_cast<int>(degrees[k]);
        if (ot.treecode.degree == 0) // --degrees auto: the run's choice for this mesh
          ot.treecode.degree = fluid::choose_far_field("treecode", std::nullopt, theta, n, ne,
                                                       p2 ? 2 : 1, double(npt))
                                   .degree;
        used[k] = ot.treecode.degree;
        ot.treecode.theta = theta;
        ot.treecode.leaf_size = leaf;
        ot.treecode.batch_size = batch;
        best[k] = std::min(best[k], seconds_of([&] { fluid::single_layer_velocity(npt, m.x, m.triangles, q, 1.0, vts[k], ot); }));
      }
    }
    double vmax = 0, vl2 = 0;
    for (double v : vd)
      vmax = std::max(vmax, std::abs(v)), vl2 += v * v;
    if (run_direct)
      std::printf("%zu,%zu,%s,direct,0,0,%.6g,0,0,0,%.6g\n", ne, n, element.c_str(), td,
                  double(n) * double(ne * (p2 ? 6 : 3)));
    for (std::size_t k = 0; k < degrees.size(); ++k)
    {
      double emax = 0, el2 = 0;
      for (std::size_t j = 0; j < vd.size(); ++j)
      {
        const double d = vts[k][j] - vd[j];
        emax = std::max(emax, std::abs(d)), el2 += d * d;
      }
      std::printf("%zu,%zu,%s,treecode,%d,%g,%.6g,%.3e,%.3e,-,-\n", ne, n, element.c_str(),
                  used[k], theta, best[k], run_direct ? std::sqrt(el2 / vl2) : NAN,
                  run_direct ? emax / vmax : NAN);
    }
    std::fflush(stdout);
  }
  return 0;
}
