// Two rigid spheres along their line of centres (issue 38: the single layer over a list of
// surfaces): each sphere's drag from the first-kind equation on one mesh of two
// components, moving together against the exact series of Stimson & Jeffery (1926) and
// towards each other against Maude (1961) / Brenner (1961) (with lubrication in the gap),
// over a mesh sequence and gaps from 3 a down to a quarter of an element edge, with the run's quadrature (vertex far rule, blended near
// set). The near corrections between the surfaces use the same distance test as within one
// surface, subdividing the other sphere's elements close to a target.
//   build/bench/two_sphere_drag [--levels 2,3,4] [--near-factor 2] [--max-levels 6]
//     [--correction-factor 2] > docs/two_surfaces/two_sphere_drag.csv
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
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::vertex;
  o.correction_blend = 0.5;
  for (int k = 1; k < argc; ++k)
  {
    if (std::strcmp(argv[k], "--levels") == 0 && k + 1 < argc)
    {
      levels.clear();
      std::stringstream ss(argv[++k]);
      for (std::string t; std::getline(ss, t, ',');)
        levels.push_back(std::stoi(t));
    }
    else if (std::strcmp(argv[k], "--near-factor") == 0 && k + 1 < argc)
      o.near_factor = std::stod(argv[++k]);
    else if (std::strcmp(argv[k], "--max-levels") == 0 && k + 1 < argc)
      o.max_levels = std::stoi(argv[++k]);
    else if (std::strcmp(argv[k], "--correction-factor") == 0 && k + 1 < argc)
      o.correction_factor = std::stod(argv[++k]);
    else
    {
      std::fprintf(stderr, "usage: two_sphere_drag [--levels 2,3,4] [--near-factor F] "
                           "[--max-levels L] [--correction-factor C]\n");
      return 1;
    }
  }
  std::printf("mesh,nodes_per_sphere,edge,motion,d_over_a,gap_over_a,gap_over_edge,lambda,"
              "reference,reference_value,relative_error,asymmetry,gmres_iterations,seconds\n");
  for (int level : levels)
  {
    const auto m = mesh::icosphere(level);
    const double edge = mesh::mean_edge_length(m);
    std::vector<double> gaps = {3.0, 1.0876, 0.5, 0.255, edge, edge / 2, edge / 4};
    for (bool approaching : {false, true})
      for (double gap : gaps)
      {
        const double d = 1 + gap / 2;
        const auto t0 = std::chrono::steady_clock::now();
        double asym = 0;
        const auto r = reference::two_sphere_drag(m, d, o, &asym, approaching);
        const double s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        const double ref = approaching ? reference::approaching_spheres_drag(d)
                                       : reference::stimson_jeffery_drag(d);
        std::printf("icosphere:%zu,%zu,%.4f,%s,%.5f,%.5f,%.3f,%.6f,%s,%.6f,%.3e,%.1e,%d,%.3f\n",
                    m.num_triangles(), m.num_nodes(), edge, approaching ? "approaching" : "tandem",
                    d, gap, gap / edge, r.lambda,
                    approaching ? "Maude 1961 / Brenner 1961" : "Stimson & Jeffery 1926", ref,
                    r.lambda / ref - 1, asym, r.gmres_iterations, s);
        std::fflush(stdout);
        if (!r.converged)
          std::fprintf(stderr, "two_sphere_drag: GMRES did not converge (level %d, gap %g)\n",
                       level, gap);
      }
  }
}
