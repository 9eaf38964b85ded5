// Wall models, one load() per time step: membrane (Hooke) against the MITC3 shell
// (alpha = 0.01) on the same meshes, side by side in one run (Google Benchmark).
// Each iteration applies the next frame of a slowly growing shear deformation
// (x -> x + s y e_x, s += 1e-3 per call), as a time step does, so the shell's Newton
// (warm start, reused factorization) does its usual work.
//   build/bench/bench_wall [--benchmark_filter=...] [--benchmark_format=csv]
// Counters: newton = mean Newton iterations per load, factorizations = per load;
// per load in ms: assembly_ms (membrane: R_s and M; shell: Newton residuals and
// Jacobians), factor_ms (shell: frame reduction + condensation + MUMPS), solve_ms
// (membrane: CG on M q = R_s; shell: condensed back-solves), load_ms (shell: R_s,
// M and CG after the Newton).
#include "bench_meshes.h"
#include "wall/membrane_wall.h"
#include "wall/shell_wall.h"

#include <benchmark/benchmark.h>
#include <dolfinx/common/log.h>
#include <petscsys.h>

#include <map>
#include <string>
#include <utility>
#include <vector>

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

/// Run the timed loads; @p timers maps a counter to a diagnostics() key in seconds,
/// reported in ms per timed load (summed when several keys share a counter).
template <typename Wall>
void run(benchmark::State& state, Wall& w, const mesh::SurfaceMesh& m,
         const std::vector<std::pair<std::string, std::string>>& timers)
{
  std::vector<double> x, q(m.x.size());
  double s = 0;
  sheared(m, s, x);
  w.load(x, q); // first call: set-up and first factorization
  w.accept();
  const auto d0 = w.diagnostics();
  long loads = 0;
  for (auto _ : state)
  {
    s += 1e-3;
    sheared(m, s, x);
    w.load(x, q);
    w.accept();
    ++loads;
  }
  const auto d1 = w.diagnostics();
  state.counters["N_E"] = double(m.num_triangles());
  // The same counters in every row (the CSV reporter needs them); 0 where a timer
  // does not apply to this wall.
  for (const char* c : {"assembly_ms", "factor_ms", "solve_ms", "load_ms"})
    state.counters[c] = 0;
  for (const auto& [counter, key] : timers)
    state.counters[counter] += 1e3 * (d1.at(key) - d0.at(key)) / double(loads);
}

void BM_membrane(benchmark::State& state)
{
  auto m = mesh_with(static_cast<int>(state.range(0)));
  wall::MembraneWall w(m, "hooke", 1.0);
  run(state, w, m,
      {{"assembly_ms", "membrane_seconds_assembly"}, {"solve_ms", "membrane_seconds_mass_solve"}});
  // (The same counters as the shell's: the CSV reporter wants them in every row.)
  state.counters["newton"] = 0;
  state.counters["factorizations_per_load"] = 0;
}

void BM_shell(benchmark::State& state)
{
  auto m = mesh_with(static_cast<int>(state.range(0)));
  const double alpha = 0.01;
  wall::ShellWall w(m, 1.0 / alpha, alpha);
  run(state, w, m,
      {{"assembly_ms", "shell_seconds_newton_assembly"},
       {"factor_ms", "shell_seconds_newton_factor"},
       {"factor_ms", "shell_seconds_newton_reduction"},
       {"solve_ms", "shell_seconds_newton_solve"},
       {"load_ms", "shell_seconds_load_and_mass"}});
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
