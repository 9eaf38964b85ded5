// `capsule characterize` and `capsule wrinkles` as functions of their command-line
// arguments: the options (CLI11), the checks and the run. main() and the command-line
// fuzz target (tests/fuzz/fuzz_cli.cpp) call the same code. No DOLFINx, no PETSc.
#pragma once

#include <CLI/CLI.hpp>

#include <iosfwd>
#include <string>
#include <vector>

namespace capsule::analysis
{

/// A CLI11 check that a number is finite and within [@p lo, @p hi] (CLI::Range lets NaN
/// through: every comparison with it is false; issue 36).
CLI::Validator finite_range(double lo, double hi);

/// The arguments of `capsule characterize`, as text (ranges lo:hi allowed).
struct CharacterizeArgs
{
  std::string radius, viscosity, shear_rate, d12, axes, gs, wavelength;
  std::string poisson = "0.5";
  std::string law = "fit";
  bool json = false;
};

/// Declare the options of `capsule characterize` on @p sub, bound to @p a.
void add_characterize_options(CLI::App& sub, CharacterizeArgs& a);

/// Run `capsule characterize` on @p a with the shipped D12 curve and wavelength law:
/// the table or JSON to @p out, a refusal (naming the input) to @p err. Returns 0, or 1
/// for bad input. Throws nothing for any input.
int run_characterize(const CharacterizeArgs& a, std::ostream& out, std::ostream& err);

/// The arguments of `capsule wrinkles`.
struct WrinklesArgs
{
  std::string dir;
  std::string times = "3,3.5,4,4.5";
  double window = 1.28;
  double surface = -1;
};

/// Declare the options of `capsule wrinkles` on @p sub, bound to @p a.
void add_wrinkles_options(CLI::App& sub, WrinklesArgs& a);

/// The times of --times "t1,t2,...": non-negative finite numbers, at least one. Throws
/// std::invalid_argument naming the bad item.
std::vector<double> parse_times(const std::string& text);

/// Run `capsule wrinkles` on @p a: the report to @p out (DIR/wrinkles.json and, with
/// --surface, DIR/surface_tT.csv written), a refusal to @p err ("capsule: error: ...").
/// Returns 0, or 1 for bad input or an unreadable run directory. Throws nothing.
int run_wrinkles(const WrinklesArgs& a, std::ostream& out, std::ostream& err);

/// The arguments of `capsule motion`.
struct MotionArgs
{
  std::string dir;
  double from = -1;        ///< start of the window (negative: the second half of the run)
  double tolerance = 2e-3; ///< Theta/pi (and D12) steady within this
};

/// Declare the options of `capsule motion` on @p sub, bound to @p a.
void add_motion_options(CLI::App& sub, MotionArgs& a);

/// Run `capsule motion` on @p a: the report to @p out (DIR/motion.json written), a
/// refusal to @p err ("capsule: error: ..."). Returns 0, or 1 for bad input or an
/// unreadable run directory. Throws nothing.
int run_motion(const MotionArgs& a, std::ostream& out, std::ostream& err);

/// The arguments of `capsule render` (passed on to scripts/capsule_render.py).
struct RenderArgs
{
  std::string dir, field = "tension1_over_Gs", view = "oblique", out, movie, range;
  double time = -1; ///< the frame nearest this time (negative: the last frame)
  int dpi = 150;
};

/// Declare the options of `capsule render` on @p sub, bound to @p a.
void add_render_options(CLI::App& sub, RenderArgs& a);

/// Run `capsule render` on @p a: the renderer (render_tool.h: the Python with numpy,
/// h5py and matplotlib found at configure time, and scripts/capsule_render.py) as a
/// child process; its exit code (0, or 1 with its message on stderr). A missing Python or
/// script is reported on @p err (exit 1). Throws nothing.
int run_render(const RenderArgs& a, std::ostream& err);

} // namespace capsule::analysis
