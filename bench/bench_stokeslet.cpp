// Stokeslet velocity (Eq. 14): production kernel against the plain reference loop,
// side by side in one run (Google Benchmark), and this machine's measured
// double-precision FMA peak, so that ratios, not wall clocks, are reported.
//   build/bench/bench_stokeslet [--benchmark_filter=...]
//   bench/stokeslet_report      (runs it, writes docs/bench_stokeslet.csv)
// Counters: far_pairs_per_s = targets x far-rule source points per second (the work
// of the vectorized loop); ref_pairs_per_s = targets x 7 N_E per second (the
// reference's work, the same for both kernels: "equivalent" pairs); gflops =
// 38 flops per far pair (count of the AVX-512 loop body, rsqrt14 counted as one).
#include "fluid/stokeslet.h"
#include "bench_meshes.h"

#include <benchmark/benchmark.h>
#include <cmath>
#include <immintrin.h>
#include <omp.h>

using namespace capsule;
using capsule::bench::mesh_with;

namespace
{
/// The meshes of the issue: N_E = 1280, 5120, 20480 (icosphere), 8192 (octasphere).

struct Case
{
  mesh::SurfaceMesh m;
  std::vector<double> q, v;
  explicit Case(int ne) : m(mesh_with(ne))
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

constexpr double flops_per_pair = 38;

void report(benchmark::State& state, const Case& c, double far_points_per_element)
{
  const double nt = double(c.m.num_nodes()), ne = double(c.m.num_triangles());
  state.counters["N_E"] = ne;
  state.counters["threads"] = omp_get_max_threads();
  state.counters["ref_pairs_per_s"]
      = benchmark::Counter(nt * 7 * ne, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["far_pairs_per_s"] = benchmark::Counter(
      nt * far_points_per_element * ne, benchmark::Counter::kIsIterationInvariantRate);
  state.counters["gflops"] = benchmark::Counter(
      1e-9 * flops_per_pair * nt * far_points_per_element * ne,
      benchmark::Counter::kIsIterationInvariantRate);
}

void BM_production(benchmark::State& state)
{
  Case c(static_cast<int>(state.range(0)));
  for (auto _ : state)
    fluid::stokeslet_velocity(c.m.x, c.m.triangles, c.q, 1.0, c.v);
  report(state, c, 3); // default far rule: dunavant3
  // Agreement with the reference (max |difference| / max |v|), measured here for
  // the meshes where the reference runs in seconds.
  if (c.m.num_triangles() <= 8192)
  {
    std::vector<double> vr(c.v.size());
    fluid::stokeslet_velocity_reference(c.m.x, c.m.triangles, c.q, 1.0, vr);
    double d = 0, s = 0;
    for (std::size_t k = 0; k < vr.size(); ++k)
      d = std::max(d, std::abs(vr[k] - c.v[k])), s = std::max(s, std::abs(vr[k]));
    state.counters["rel_diff_vs_reference"] = d / s;
  }
}

void BM_production_dunavant7(benchmark::State& state)
{
  // The reference's own far rule: the speed-up from layout, SIMD and threads only.
  Case c(static_cast<int>(state.range(0)));
  fluid::StokesletOptions o;
  o.far_rule = fluid::FarRule::dunavant7;
  for (auto _ : state)
    fluid::stokeslet_velocity(c.m.x, c.m.triangles, c.q, 1.0, c.v, o);
  report(state, c, 7);
}

void BM_reference(benchmark::State& state)
{
  Case c(static_cast<int>(state.range(0)));
  for (auto _ : state)
    fluid::stokeslet_velocity_reference(c.m.x, c.m.triangles, c.q, 1.0, c.v);
  report(state, c, 7);
}

/// Double-precision FMA throughput of this machine: 12 independent 512-bit FMA
/// chains per thread, on every OpenMP thread (the estimate of "peak").
void BM_fma_peak(benchmark::State& state)
{
  const long iters = 1 << 22;
  double sink = 0;
  for (auto _ : state)
  {
#pragma omp parallel reduction(+ : sink)
    {
#if defined(__AVX512F__)
      __m512d a[12];
      for (int k = 0; k < 12; ++k)
        a[k] = _mm512_set1_pd(1.0 + 1e-3 * k + 1e-6 * omp_get_thread_num());
      const __m512d b = _mm512_set1_pd(0.999999), cc = _mm512_set1_pd(1e-7);
      for (long i = 0; i < iters; ++i)
        for (int k = 0; k < 12; ++k)
          a[k] = _mm512_fmadd_pd(a[k], b, cc);
      alignas(64) double out[8];
      for (int k = 0; k < 12; ++k)
      {
        _mm512_store_pd(out, a[k]);
        sink += out[0];
      }
#else
      double a[12][8];
      for (int k = 0; k < 12; ++k)
        for (int l = 0; l < 8; ++l)
          a[k][l] = 1.0 + 1e-3 * k;
      for (long i = 0; i < iters; ++i)
        for (int k = 0; k < 12; ++k)
#pragma omp simd
          for (int l = 0; l < 8; ++l)
            a[k][l] = a[k][l] * 0.999999 + 1e-7;
      sink += a[0][0];
#endif
    }
  }
  benchmark::DoNotOptimize(sink);
  state.counters["threads"] = omp_get_max_threads();
  state.counters["gflops"] = benchmark::Counter(
      1e-9 * 2.0 * 8 * 12 * double(iters) * omp_get_max_threads(),
      benchmark::Counter::kIsIterationInvariantRate);
}
} // namespace

BENCHMARK(BM_fma_peak)->Unit(benchmark::kMillisecond)->UseRealTime();
/// The issue's meshes, N_E = 1280, 5120, 8192, 20480, timed in wall-clock ms.
void issue_meshes(benchmark::internal::Benchmark* b)
{
  for (int ne : {1280, 5120, 8192, 20480})
    b->Arg(ne);
  b->Unit(benchmark::kMillisecond)->UseRealTime();
}
BENCHMARK(BM_production)->Apply(issue_meshes);
BENCHMARK(BM_production_dunavant7)->Apply(issue_meshes);
// The reference is single-threaded; 20480 would take ~15 s an evaluation.
BENCHMARK(BM_reference)->Arg(1280)->Arg(5120)->Arg(8192)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
