// A rigid sphere near a no-slip plane wall (fluid/plane_wall.h, issue 38): its drag from
// the single layer with Blake's image against the exact series of Brenner (1961) for motion
// normal to the wall and Faxen's reflection series for motion parallel to it (accurate to
// ~1e-4 for h/a >= 3.76), over a mesh sequence, with the GMRES iterations of the
// first-kind equation and the seconds of one solve.
//   build/bench/plane_wall_sphere_drag [--levels 2,3,4] [--image-rule dunavant3]
//     [--near-wall-factor 1] [--max-levels 6]
//     > docs/plane_wall/sphere_drag.csv
#include "mesh/sphere_mesh.h"
#include "sphere_drag_references.h"

#include <chrono>
#include <cstdio>
#include <cstring>
#include <sstream>
#include <string>
#include <vector>

using namespace capsule;

int main(int argc, char** argv)
{
  std::vector<int> levels = {2, 3, 4};
  fluid::PlaneWallOptions image;
  for (int k = 1; k < argc; ++k)
  {
    if (std::strcmp(argv[k], "--levels") == 0 && k + 1 < argc)
    {
      levels.clear();
      std::stringstream ss(argv[++k]);
      for (std::string t; std::getline(ss, t, ',');)
        levels.push_back(std::stoi(t));
    }
    else if (std::strcmp(argv[k], "--image-rule") == 0 && k + 1 < argc)
      image.rule = fluid::far_rule_from_string(argv[++k]);
    else if (std::strcmp(argv[k], "--near-wall-factor") == 0 && k + 1 < argc)
      image.near_wall_factor = std::stod(argv[++k]);
    else if (std::strcmp(argv[k], "--max-levels") == 0 && k + 1 < argc)
      image.max_levels = std::stoi(argv[++k]);
    else
    {
      std::fprintf(stderr, "usage: plane_wall_sphere_drag [--levels 2,3,4] [--image-rule "
                           "centroid|dunavant3|dunavant6|dunavant7] [--near-wall-factor F] "
                           "[--max-levels L]\n");
      return 1;
    }
  }
  std::printf("mesh,nodes,h_over_a,gap_over_edge,motion,lambda,reference,reference_value,"
              "relative_error,gmres_iterations,seconds,image_rule,near_wall_factor,max_levels\n");
  struct Case
  {
    double h;
    bool normal;
  };
  const std::vector<Case> cases = {{1.1276, true}, {1.5431, true}, {2.3524, true},
                                   {3.7622, true}, {10.068, true}, {3.7622, false},
                                   {10.068, false}};
  for (int level : levels)
  {
    const auto m = mesh::icosphere(level);
    // The mean edge length of the unit icosphere.
    double edge = 0;
    for (std::size_t e = 0; e < m.num_triangles(); ++e)
    {
      const std::int32_t* t = &m.triangles[3 * e];
      for (int c = 0; c < 3; ++c)
      {
        double d2 = 0;
        for (int d = 0; d < 3; ++d)
          d2 += std::pow(m.x[3 * t[c] + d] - m.x[3 * t[(c + 1) % 3] + d], 2);
        edge += std::sqrt(d2) / (3.0 * m.num_triangles());
      }
    }
    for (const auto& c : cases)
    {
      const auto t0 = std::chrono::steady_clock::now();
      const auto r = reference::sphere_drag(m, c.h, c.normal ? numerics::Vec3{0, 1, 0}
                                                             : numerics::Vec3{1, 0, 0},
                                        image);
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double ref = c.normal ? reference::brenner_normal_drag(c.h)
                                  : reference::faxen_parallel_drag(c.h);
      std::printf("icosphere:%zu,%zu,%.4f,%.3f,%s,%.6f,%s,%.6f,%.3e,%d,%.3f,%s,%g,%d\n", m.num_triangles(),
                  m.num_nodes(), c.h, (c.h - 1) / edge, c.normal ? "normal" : "parallel", r.lambda,
                  c.normal ? "Brenner 1961" : "Faxen series", ref, r.lambda / ref - 1,
                  r.gmres_iterations, s, fluid::to_string(image.rule).c_str(),
                  image.near_wall_factor, image.max_levels);
      std::fflush(stdout);
      if (!r.converged)
        std::fprintf(stderr, "plane_wall_sphere_drag: GMRES did not converge (level %d, h/a %g)\n",
                     level, c.h);
    }
  }
}
