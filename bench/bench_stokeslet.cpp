// Stokeslet velocity (Eq. 14): production kernel against the plain reference loop,
// side by side in one run (Google Benchmark). Reports target-source pairs per second
// (pairs = targets x far-rule source points) and the agreement of the two kernels.
//   build/bench/bench_stokeslet [--benchmark_filter=...]
#include "fluid/stokeslet.h"
#include "mesh/sphere_mesh.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <omp.h>

using namespace capsule;

namespace
{
struct Case
{
  mesh::SurfaceMesh m;
  std::vector<double> q, v;
  explicit Case(int level) : m(mesh::icosphere(level))
  {
    const std::size_t n = m.num_nodes();
    q.resize(3 * n);
    v.resize(3 * n);
    for (std::size_t i = 0; i < n; ++i)
    {
      q[3 * i] = std::sin(3 * m.x[3 * i + 1]);
      q[3 * i + 1] = m.x[3 * i] * m.x[3 * i + 2];
      q[3 * i + 2] = 1 + m.x[3 * i];
    }
  }
};

void report(benchmark::State& state, const Case& c)
{
  const double pairs = double(c.m.num_nodes()) * 7.0 * double(c.m.num_triangles());
  state.counters["N_E"] = double(c.m.num_triangles());
  state.counters["pairs_per_s"]
      = benchmark::Counter(pairs, benchmark::Counter::kIsIterationInvariantRate);
}

void BM_production(benchmark::State& state)
{
  Case c(static_cast<int>(state.range(0)));
  for (auto _ : state)
    fluid::stokeslet_velocity(c.m.x, c.m.triangles, c.q, 1.0, c.v);
  report(state, c);
  state.counters["threads"] = omp_get_max_threads();
}

void BM_reference(benchmark::State& state)
{
  Case c(static_cast<int>(state.range(0)));
  for (auto _ : state)
    fluid::stokeslet_velocity_reference(c.m.x, c.m.triangles, c.q, 1.0, c.v);
  report(state, c);
  // Agreement with the production kernel (max |difference| / max |v|).
  std::vector<double> vp(c.v.size());
  fluid::stokeslet_velocity(c.m.x, c.m.triangles, c.q, 1.0, vp);
  double d = 0, s = 0;
  for (std::size_t k = 0; k < vp.size(); ++k)
    d = std::max(d, std::abs(vp[k] - c.v[k])), s = std::max(s, std::abs(c.v[k]));
  state.counters["rel_diff_vs_production"] = d / s;
}
} // namespace

// icosphere levels 3, 4, 5: N_E = 1280, 5120, 20480.
BENCHMARK(BM_production)->Arg(3)->Arg(4)->Arg(5)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_reference)->Arg(3)->Arg(4)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
