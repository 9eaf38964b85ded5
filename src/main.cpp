// capsule: elastic capsules in Stokes shear flow (Dupont et al., Phys. Fluids 2015).
#include "analysis/wrinkles_report.h"
#include "driver/capsule_run.h"
#include "driver/static_run.h"
#include "io/checkpoint.h"
#include "io/scene.h"
#include "mesh/mesh_source.h"
#include "wall/membrane_law_registry.h"

#include <CLI/CLI.hpp>
#include <dolfinx/common/log.h>
#include <fmt/format.h>
#include <iostream>
#include <omp.h>
#include <petscsys.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace
{
/// PETSc/MPI for the lifetime of main.
struct PetscSession
{
  PetscSession()
  {
    int argc = 0;
    char** argv = nullptr;
    PetscInitialize(&argc, &argv, nullptr, nullptr);
    // Ranks share the cores: unless OMP_NUM_THREADS says otherwise, each rank gets
    // cores / ranks OpenMP threads.
    int size = 1;
    MPI_Comm_size(MPI_COMM_WORLD, &size);
    if (size > 1 && !std::getenv("OMP_NUM_THREADS"))
      omp_set_num_threads(std::max(1, omp_get_num_procs() / size));
  }
  ~PetscSession() { PetscFinalize(); }
};

int list_laws()
{
  for (const auto& law : capsule::wall::membrane_laws())
  {
    std::string params;
    for (const auto& [k, v] : law.parameters)
      params += fmt::format("{}{} = {}", params.empty() ? "" : ", ", k, v);
    std::cout << fmt::format("{:<14} {}\n", law.name, law.description);
    if (!params.empty())
      std::cout << fmt::format("{:<14} parameters (capsule.law_parameters): {}\n", "", params);
  }
  return 0;
}

int mesh_info(const std::string& spec, double radius)
{
  auto m = capsule::mesh::load_surface_mesh(spec, radius);
  std::cout << fmt::format(
      "{}: N_E = {}, N_N = {}, dx/ell = {:.4f} (Table I: sqrt(4 A / (sqrt(3) N_E))), "
      "mean edge/ell = {:.4f}, area = {:.6f}, volume = {:.6f}\n",
      m.source, m.num_triangles(), m.num_nodes(), capsule::mesh::table1_mesh_size(m) / radius,
      capsule::mesh::mean_edge_length(m) / radius, capsule::mesh::surface_area(m),
      capsule::mesh::enclosed_volume(m));
  return 0;
}
} // namespace

int main(int argc, char** argv)
{
  loguru::g_stderr_verbosity = loguru::Verbosity_WARNING;
  CLI::App app{"capsule: an elastic capsule (drop in a thin elastic wall) in a linear "
               "Stokes flow (simple shear,\nplanar extension, u = L x), boundary integral fluid (Eq. 14) + DOLFINx wall "
               "(Dupont et al., Phys. Fluids 27, 2015)."};
  app.require_subcommand(1);

  auto* run = app.add_subcommand("run", "Run a scene; writes history.csv, summary.json, "
                                        "fields.xdmf/.h5, profiles into the output directory "
                                        "(the files of an earlier run there are replaced; "
                                        "one run at a time per directory).\nExit 0 ok, 1 bad "
                                        "input (also command-line errors), 3 unstable, 4 output error (disk full), 130/143 "
                                        "stopped by SIGINT/SIGTERM "
                                        "after the current step.");
  std::string scene_path, out_dir;
  std::vector<std::string> sets;
  bool quiet = false;
  run->add_option("scene", scene_path, "Scene file (TOML)")->required();
  run->add_option("--set", sets, "Override a scene key: section.key=value (repeatable)");
  run->add_option("--out", out_dir, "Output directory (overrides output.dir)");
  run->add_flag("--no-progress", quiet, "No progress bar");
  bool resume = false;
  run->add_flag("--resume", resume,
                "Continue the run from the checkpoint in the output directory (written "
                "every output.checkpoint_minutes, output.checkpoint_interval and on "
                "SIGINT/SIGTERM): the same results as a run that never stopped. Refused "
                "if the scene, mesh or build differ");
  run->footer(capsule::io::scene_keys_help());

  auto* res = app.add_subcommand("resume", "Continue a stopped run from the checkpoint in "
                                           "its output directory, with the scene file and "
                                           "--set values it was started with (same as "
                                           "capsule run SCENE --out DIR --resume)");
  std::string resume_dir;
  bool resume_quiet = false;
  res->add_option("dir", resume_dir, "Output directory of the stopped run")->required();
  res->add_flag("--no-progress", resume_quiet, "No progress bar");

  auto* stat = app.add_subcommand("static", "Static shell solve (MITC3 or untied) of a "
                                            "scene with constraints, loads and probes");
  std::string static_path, static_out;
  std::vector<std::string> static_sets;
  stat->add_option("scene", static_path, "Static scene file (TOML)")->required();
  stat->add_option("--set", static_sets, "Override a scene key: section.key=value");
  stat->add_option("--out", static_out, "Output directory (overrides output.dir)");
  stat->footer(capsule::driver::static_scene_help());

  auto* wr = app.add_subcommand("wrinkles", "Wrinkle wavelength and amplitude of a run "
                                            "(Sec. IV D, Fig. 8): the yz section minus the "
                                            "inertia ellipse, extrema within |s/ell| <= "
                                            "window; per instant and pooled. Writes "
                                            "DIR/wrinkles.json");
  std::string wr_dir;
  std::string wr_times = "3,3.5,4,4.5";
  double wr_window = 1.28;
  wr->add_option("dir", wr_dir, "Output directory of a run (with field frames)")->required();
  wr->add_option("--times", wr_times, "Instants to pool (frame times), comma-separated")
      ->capture_default_str();
  wr->add_option("--window", wr_window, "Half-width of the window in s/ell")
      ->capture_default_str()
      ->check(CLI::Range(0.01, 3.2));

  auto* laws = app.add_subcommand("laws", "List the membrane laws compiled from forms/laws/");
  auto* minfo = app.add_subcommand("mesh", "Check a mesh and print N_E, N_N and dx/ell "
                                           "(Table I)");
  std::string spec;
  double radius = 1.0;
  minfo->add_option("spec", spec, "icosphere:N_E, octasphere:N_E or a .geo/.msh file")
      ->required();
  minfo->add_option("--radius", radius, "Sphere radius ell (1e-6 .. 1e6)")
      ->check(CLI::Range(1e-6, 1e6));

  try
  {
    app.parse(argc, argv);
  }
  catch (const CLI::ParseError& e)
  {
    // --help and --version exit 0; every command-line error is bad input: exit 1 (not
    // CLI11's own codes 105-114), with CLI11's message.
    const int code = app.exit(e);
    return code == 0 ? 0 : capsule::driver::ExitCode::bad_input;
  }
  try
  {
    if (laws->parsed())
      return list_laws();
    if (wr->parsed())
    {
      std::vector<double> times;
      std::stringstream ss(wr_times);
      for (std::string t; std::getline(ss, t, ',');)
      {
        char* end = nullptr;
        const double v = std::strtod(t.c_str(), &end);
        if (t.empty() || *end != 0 || !std::isfinite(v) || v < 0)
          throw std::runtime_error("--times: '" + t + "' is not a time (e.g. --times 3,3.5,4,4.5)");
        times.push_back(v);
      }
      capsule::analysis::report_wrinkles(wr_dir, times, wr_window, std::cout);
      return 0;
    }
    if (minfo->parsed())
      return mesh_info(spec, radius);
    if (stat->parsed())
    {
      PetscSession petsc;
      int size = 1;
      MPI_Comm_size(MPI_COMM_WORLD, &size);
      if (size > 1)
        throw std::runtime_error("'capsule static' runs on one MPI rank only; run it "
                                 "without mpirun");
      return capsule::driver::run_static(static_path, static_sets, static_out, std::cout);
    }
    if (res->parsed())
    {
      // The scene file and --set values are those recorded in the checkpoint.
      PetscSession petsc;
      const auto ck = capsule::io::read_checkpoint(resume_dir);
      const auto file = ck.meta.value("scene_file", std::string());
      const auto ov = ck.meta.value("overrides", std::vector<std::string>());
      capsule::io::Scene scene = capsule::io::load_scene(file, ov);
      return capsule::driver::run_capsule(scene, resume_dir, std::cout, !resume_quiet, true);
    }
    capsule::io::Scene scene = capsule::io::load_scene(scene_path, sets);
    PetscSession petsc;
    return capsule::driver::run_capsule(scene, out_dir.empty() ? scene.out_dir : out_dir,
                                      std::cout, !quiet, resume);
  }
  catch (const std::exception& e)
  {
    // Under mpirun every rank fails alike: rank 0 (or a run without MPI) reports.
    const char* r = std::getenv("OMPI_COMM_WORLD_RANK");
    if (!r || std::string(r) == "0")
      std::cerr << "capsule: error: " << e.what() << "\n";
    return capsule::driver::ExitCode::bad_input;
  }
}
