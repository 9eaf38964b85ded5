// Wall models, one load() per time step: membrane (Hooke) against the MITC3 shell
// (alpha = 0.01) on the same meshes, side by side in one run (Google Benchmark).
// Each iteration applies the next frame of a slowly growing shear deformation
// (x -> x + s y e_x, s += 1e-3 per call), as a time step does, so the shell's Newton
// (warm start, reused factorization) does its usual work.
//   build/bench/bench_wall [--benchmark_filter=...] [--benchmark_format=csv]
// Counters: newton = mean Newton iterations per load, factorizations = per load.
#include "bench_meshes.h"
#include "wall/membrane_wall.h"
#include "wall/shell_wall.h"

#include <benchmark/benchmark.h>
#include <dolfinx/common/log.h>
#include <petscsys.h>

using namespace capsule;
using capsule::bench::mesh_with;

namespace
{

void sheared(const mesh::SurfaceMesh& m, double s, std::vector<double>& x)
{
  x = m.x;
  for (std::size_t i = 0; i < m.num_nodes(); ++i)
    x[3 * i] += s * m.x[3 * i + 1];
}

template <typename Wall>
void run(benchmark::State& state, Wall& w, const mesh::SurfaceMesh& m)
{
  std::vector<double> x, q(m.x.size());
  double s = 0;
  sheared(m, s, x);
  w.load(x, q); // first call: set-up and first factorization
  w.accept();
  for (auto _ : state)
  {
    s += 1e-3;
    sheared(m, s, x);
    w.load(x, q);
    w.accept();
  }
  state.counters["N_E"] = double(m.num_triangles());
}

void BM_membrane(benchmark::State& state)
{
  auto m = mesh_with(static_cast<int>(state.range(0)));
  wall::MembraneWall w(m, "hooke", 1.0);
  run(state, w, m);
  // (The same counters as the shell's: the CSV reporter wants them in every row.)
  state.counters["newton"] = 0;
  state.counters["factorizations_per_load"] = 0;
}

void BM_shell(benchmark::State& state)
{
  auto m = mesh_with(static_cast<int>(state.range(0)));
  const double alpha = 0.01;
  wall::ShellWall w(m, 1.0 / alpha, alpha);
  run(state, w, m);
  auto d = w.diagnostics();
  state.counters["newton"] = d["newton_iterations_mean"];
  state.counters["factorizations_per_load"] = d["shell_factorizations"] / d["wall_solves"];
}
} // namespace

BENCHMARK(BM_membrane)->Arg(1280)->Arg(5120)->Arg(8192)->Arg(20480)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_shell)->Arg(1280)->Arg(5120)->Arg(8192)->Arg(20480)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(2.0);

int main(int argc, char** argv)
{
  loguru::g_stderr_verbosity = loguru::Verbosity_WARNING;
  ::benchmark::Initialize(&argc, argv);
  int pargc = 0;
  char** pargv = nullptr;
  PetscInitialize(&pargc, &pargv, nullptr, nullptr);
  ::benchmark::RunSpecifiedBenchmarks();
  ::benchmark::Shutdown();
  PetscFinalize();
  return 0;
}
