// The split error of the production Stokeslet kernel: for each far rule and
// correction radius, the max difference to the reference (accurate rule on every
// element), relative to max |v|, and the production time, side by side.
//   build/bench/far_rule_error [level...]    (icosphere levels, default 3 4)
// Prints CSV: N_E,far_rule,correction_factor,rel_error,time_s,reference_time_s
#include "fluid/stokeslet.h"
#include "mesh/sphere_mesh.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <string>
#include <cstdlib>
#include <vector>

using namespace capsule;

int main(int argc, char** argv)
{
  for (int a = 1; a < argc; ++a)
    if (std::string(argv[a]) == "-h" || std::string(argv[a]) == "--help")
    {
      std::printf("usage: far_rule_error [level...]   (icosphere levels, default 3 4)\nThe split error of the production Stokeslet kernel for each far rule and correction radius; CSV on stdout.\n");
      return 0;
    }
  std::vector<int> levels;
  for (int k = 1; k < argc; ++k)
    levels.push_back(std::atoi(argv[k]));
  if (levels.empty())
    levels = {3, 4};
  using clock = std::chrono::steady_clock;
  std::printf("N_E,far_rule,correction_factor,rel_error,time_s,reference_time_s\n");
  for (int level : levels)
  {
    auto m = mesh::icosphere(level, 1.0);
    const std::size_t n = m.num_nodes();
    std::vector<double> q(3 * n), vr(3 * n), v(3 * n);
    // A smooth, non-trivial load (the bench's).
    for (std::size_t i = 0; i < n; ++i)
    {
      q[3 * i] = std::sin(3 * m.x[3 * i + 1]);
      q[3 * i + 1] = m.x[3 * i] * m.x[3 * i + 2];
      q[3 * i + 2] = 1 + m.x[3 * i];
    }
    auto t0 = clock::now();
    fluid::stokeslet_velocity_reference(m.x, m.triangles, q, 1.0, vr);
    const double tref = std::chrono::duration<double>(clock::now() - t0).count();
    double scale = 0;
    for (double c : vr)
      scale = std::max(scale, std::abs(c));
    for (auto rule : {fluid::FarRule::vertex, fluid::FarRule::centroid,
                      fluid::FarRule::dunavant3, fluid::FarRule::dunavant7})
      for (double cf : {2.0, 3.0, 4.0, 6.0, 8.0})
      {
        fluid::StokesletOptions o;
        o.far_rule = rule;
        o.correction_factor = cf;
        fluid::stokeslet_velocity(m.x, m.triangles, q, 1.0, v, o); // warm up
        t0 = clock::now();
        const int reps = 3;
        for (int r = 0; r < reps; ++r)
          fluid::stokeslet_velocity(m.x, m.triangles, q, 1.0, v, o);
        const double t = std::chrono::duration<double>(clock::now() - t0).count() / reps;
        double err = 0;
        for (std::size_t k = 0; k < v.size(); ++k)
          err = std::max(err, std::abs(v[k] - vr[k]));
        std::printf("%zu,%s,%g,%.3e,%.4e,%.4e\n", m.num_triangles(),
                    fluid::to_string(rule).c_str(), cf, err / scale, t, tref);
        std::fflush(stdout);
      }
  }
}
