// The single layer as an operator (fluid::SingleLayerOperator, issue 37) against the
// production kernel it factors, side by side in one run: the seconds of one kernel
// evaluation, of building the operator, and of one application, with the run's far rule
// and with the vertex far rule that the linearly implicit schemes' J uses on P1, for the
// direct far field and the treecode; and the operator's relative difference from the
// kernel (rounding with the same far rule; the vertex rule's far-field error otherwise).
//   build/bench/single_layer_operator_cost [--meshes 1280,5120,20480] > docs/implicit/operator_cost.csv
// Report ratios (apply / evaluation, build / evaluation), not seconds across machines.
#include "bench_meshes.h"
#include "fluid/single_layer.h"
#include "fluid/single_layer_operator.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <memory>
#include <omp.h>
#include <sstream>
#include <string>
#include <vector>

using namespace capsule;

namespace
{
double now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

/// Mean seconds of @p reps calls of @p f.
template <class F>
double seconds(int reps, F&& f)
{
  const double t0 = now();
  for (int k = 0; k < reps; ++k)
    f();
  return (now() - t0) / reps;
}
} // namespace

int main(int argc, char** argv)
{
  std::vector<int> meshes{1280, 5120, 20480};
  for (int a = 1; a < argc; ++a)
    if (std::strcmp(argv[a], "--meshes") == 0 && a + 1 < argc)
    {
      meshes.clear();
      std::stringstream ss(argv[++a]);
      for (std::string t; std::getline(ss, t, ',');)
        meshes.push_back(std::stoi(t));
    }
    else
    {
      std::fprintf(stderr, "usage: single_layer_operator_cost [--meshes 1280,5120,20480]\n");
      return 2;
    }
  std::printf("N_E,threads,far_field,operator_far_rule,evaluation_s,build_s,apply_s,"
              "apply_over_evaluation,build_over_evaluation,near_blocks,relative_difference\n");
  for (int ne : meshes)
  {
    const auto m = bench::mesh_with(ne);
    const std::size_t n = m.num_nodes();
    std::vector<double> q(3 * n), v(3 * n), w(3 * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      q[3 * i] = std::sin(3 * m.x[3 * i + 1]);
      q[3 * i + 1] = m.x[3 * i] * m.x[3 * i + 2];
      q[3 * i + 2] = 1 + m.x[3 * i];
    }
    const int reps = ne <= 5120 ? 5 : 2;
    for (auto ff : {fluid::FarField::direct, fluid::FarField::treecode})
      for (auto rule : {fluid::FarRule::dunavant3, fluid::FarRule::vertex})
      {
        // The run's defaults for a linearly implicit scheme (correction blend 0.5).
        fluid::StokesletOptions o;
        o.correction_blend = 0.5;
        o.far_field = ff;
        const double t_eval
            = seconds(reps, [&] { fluid::single_layer_velocity(3, m.x, m.triangles, q, 1.0, v, o); });
        auto oj = o;
        oj.far_rule = rule;
        std::unique_ptr<fluid::SingleLayerOperator> M;
        const double t_build = seconds(1, [&]
            { M = std::make_unique<fluid::SingleLayerOperator>(3, m.x, m.triangles, 1.0, oj); });
        const double t_apply = seconds(5 * reps, [&] { M->apply(q, w); });
        double d = 0, s = 0;
        for (std::size_t k = 0; k < w.size(); ++k)
          d = std::max(d, std::abs(w[k] - v[k])), s = std::max(s, std::abs(v[k]));
        std::printf("%d,%d,%s,%s,%.4g,%.4g,%.4g,%.3f,%.2f,%zu,%.2e\n", ne, omp_get_max_threads(),
                    fluid::to_string(ff).c_str(), fluid::to_string(rule).c_str(), t_eval, t_build,
                    t_apply, t_apply / t_eval, t_build / t_eval, M->near_blocks(), d / s);
        std::fflush(stdout);
      }
  }
}
