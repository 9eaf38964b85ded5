#include "analysis/analysis_commands.h"

#include "analysis/characterize.h"
#include "analysis/motion_report.h"
#include "analysis/wrinkles_report.h"
#include "io/field_reader.h"
#include "io/output.h"
#include "render_tool.h"
#include "shipped_data.h"

#include <cmath>
#include <filesystem>
#include <csignal>
#include <cstdio>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>
#include <cstdlib>
#include <fmt/format.h>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <sstream>

namespace capsule::analysis
{

void add_characterize_options(CLI::App& chz, CharacterizeArgs& a)
{
  chz.add_option("--radius", a.radius, "Capsule radius ell [m]")->required();
  chz.add_option("--viscosity", a.viscosity, "Viscosity mu of the suspending liquid [Pa s]");
  chz.add_option("--shear-rate", a.shear_rate, "Shear rate gamma_dot [1/s]");
  chz.add_option("--D12", a.d12, "Steady Taylor parameter in the shear plane");
  chz.add_option("--axes", a.axes, "Steady semi-axes L1,L2 in the shear plane (any unit)");
  chz.add_option("--Gs", a.gs, "Surface shear modulus G_s [N/m], if known (instead of "
                               "--D12/--axes with --viscosity and --shear-rate)");
  chz.add_option("--wavelength", a.wavelength, "Measured fold wavelength lambda_e [m]");
  chz.add_option("--poisson", a.poisson, "Poisson ratio nu of the wall material")
      ->capture_default_str();
  chz.add_option("--wavelength-law", a.law, "fit (this project's wrinkle study, "
                                            "data/wrinkle_law.json) or eq28 (the paper's "
                                            "lambda_e/ell = 2.5 sqrt(alpha))")
      ->capture_default_str()
      ->check(CLI::IsMember({"fit", "eq28"}));
  chz.add_flag("--json", a.json, "Print JSON instead of a table");
}

int run_characterize(const CharacterizeArgs& a, std::ostream& out, std::ostream& err)
{
  CharacterizeInput in;
  try
  {
    in.radius = parse_range(a.radius, "--radius");
    const int given = !a.d12.empty() + !a.axes.empty() + !a.gs.empty();
    if (given != 1)
      throw std::invalid_argument("give exactly one of --D12, --axes L1,L2 or --Gs");
    if (a.gs.empty() && (a.viscosity.empty() || a.shear_rate.empty()))
      throw std::invalid_argument("--D12 and --axes need --viscosity and --shear-rate");
    in.viscosity = a.viscosity.empty() ? Range{1, 1, 1} : parse_range(a.viscosity, "--viscosity");
    in.shear_rate
        = a.shear_rate.empty() ? Range{1, 1, 1} : parse_range(a.shear_rate, "--shear-rate");
    if (!a.d12.empty())
      in.D12 = parse_range(a.d12, "--D12");
    if (!a.axes.empty())
    {
      const auto k = a.axes.find(',');
      if (k == std::string::npos)
        throw std::invalid_argument("--axes '" + a.axes + "': expected L1,L2");
      in.L1 = parse_range(a.axes.substr(0, k), "--axes L1");
      in.L2 = parse_range(a.axes.substr(k + 1), "--axes L2");
    }
    if (!a.gs.empty())
      in.G_s = parse_range(a.gs, "--Gs");
    if (!a.wavelength.empty())
      in.wavelength = parse_range(a.wavelength, "--wavelength");
    {
      // nu may be zero or negative: parse it without the positivity check.
      char* end = nullptr;
      const double v = std::strtod(a.poisson.c_str(), &end);
      if (a.poisson.empty() || *end != 0 || !std::isfinite(v))
        throw std::invalid_argument("--poisson '" + a.poisson + "': not a number");
      in.poisson = {v, v, v};
    }
  }
  catch (const std::invalid_argument& e)
  {
    err << "capsule characterize: " << e.what() << "\n";
    return 1;
  }
  std::optional<WavelengthLaw> law;
  nlohmann::json r;
  try
  {
    const D12Curve curve = std::string(shipped::d12_curve_csv).empty()
                               ? D12Curve{}
                               : parse_d12_curve(shipped::d12_curve_csv);
    if (a.law == "eq28")
      law = eq28_law();
    else if (!std::string(shipped::wrinkle_law_json).empty())
    {
      const auto j = nlohmann::json::parse(shipped::wrinkle_law_json);
      WavelengthLaw w;
      w.name = j.at("name").get<std::string>();
      w.c = j.at("c").get<double>(), w.c_se = j.at("c_se").get<double>();
      w.p = j.at("p").get<double>();
      w.alpha_min = j.at("alpha_min").get<double>(), w.alpha_max = j.at("alpha_max").get<double>();
      law = w;
    }
    else if (!a.wavelength.empty())
      throw std::invalid_argument("this build ships no fitted wavelength law "
                                  "(data/wrinkle_law.json); use --wavelength-law eq28");
    r = characterize(in, curve, law);
  }
  catch (const std::exception& e)
  {
    err << "capsule characterize: " << e.what() << "\n";
    return 1;
  }
  if (!a.gs.empty() && (a.viscosity.empty() || a.shear_rate.empty()))
    r.erase("Ca_s"); // G_s given without the flow: no capillary number
  if (a.json)
  {
    out << r.dump(2) << "\n";
    return 0;
  }
  out << fmt::format("{:<16} {:>12} {:>12} {:>12}  {}\n", "quantity", "value", "lo", "hi", "unit");
  for (const char* k : {"Ca_s", "G_s", "alpha", "thickness", "G", "E", "bending_modulus"})
    if (r.contains(k))
      out << fmt::format("{:<16} {:>12.4g} {:>12.4g} {:>12.4g}  {}\n", k,
                         r[k]["value"].get<double>(), r[k]["lo"].get<double>(),
                         r[k]["hi"].get<double>(), r[k]["unit"].get<std::string>());
  out << "D12 curve: " << r["D12_curve"].get<std::string>() << "\n";
  if (r.contains("wavelength_law"))
    out << "wavelength law: " << r["wavelength_law"].get<std::string>() << "\n";
  for (const auto& n : r["notes"])
    out << "note: " << n.get<std::string>() << "\n";
  return 0;
}

CLI::Validator finite_range(double lo, double hi)
{
  return CLI::Validator(
      [lo, hi](std::string& text)
      {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end == text.c_str() || *end != '\0' || !std::isfinite(v) || v < lo || v > hi)
          return fmt::format("Value {} not a finite number in [{} - {}]", text, lo, hi);
        return std::string();
      },
      fmt::format("NUMBER in [{} - {}]", lo, hi));
}

void add_wrinkles_options(CLI::App& wr, WrinklesArgs& a)
{
  wr.add_option("dir", a.dir, "Output directory of a run (with field frames)")->required();
  wr.add_option("--times", a.times, "Instants to pool (frame times), comma-separated; each "
                                    "takes the nearest frame within half a frame interval")
      ->capture_default_str();
  wr.add_option("--window", a.window, "Half-width of the window in s/ell")
      ->capture_default_str()
      ->check(finite_range(0.01, 3.2));
  wr.add_option("--surface", a.surface, "Also write DIR/surface_tT.csv (x,y,z,normal load "
                                        "q.n/G_s per node) of the frame nearest this time, "
                                        "for plots of the wrinkled shape (Fig. 7)")
      ->check(finite_range(0.0, 1e12));
}

std::vector<double> parse_times(const std::string& text)
{
  std::vector<double> times;
  std::stringstream ss(text);
  for (std::string t; std::getline(ss, t, ',');)
  {
    char* end = nullptr;
    const double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != 0 || !std::isfinite(v) || v < 0)
      throw std::invalid_argument("--times: '" + t + "' is not a time (e.g. --times 3,3.5,4,4.5)");
    times.push_back(v);
  }
  if (times.empty())
    throw std::invalid_argument("--times: no time given (e.g. --times 3,3.5,4,4.5)");
  return times;
}

int run_wrinkles(const WrinklesArgs& a, std::ostream& out, std::ostream& err)
{
  try
  {
    const auto times = parse_times(a.times);
    report_wrinkles(a.dir, times, a.window, out);
    if (a.surface >= 0)
    {
      const auto fr = io::read_field_frame(a.dir, a.surface);
      const auto it = fr.node_fields.find("normal_load_over_Gs");
      if (it == fr.node_fields.end() || it->second.size() * 3 != fr.position.size())
        throw std::runtime_error("the field frame at t = " + std::to_string(fr.t) + " in '"
                                 + a.dir + "' has no normal_load_over_Gs of one value per node");
      const auto& qn = it->second;
      std::ostringstream o;
      o << "x,y,z,normal_load_over_Gs\n";
      o.precision(7);
      for (std::size_t i = 0; i < qn.size(); ++i)
        o << fr.position[3 * i] << ',' << fr.position[3 * i + 1] << ',' << fr.position[3 * i + 2]
          << ',' << qn[i] << '\n';
      const std::string path = a.dir + fmt::format("/surface_t{:.4f}.csv", fr.t);
      io::write_file_atomically(path, o.str());
      out << "wrote " << path << "\n";
    }
    return 0;
  }
  catch (const std::exception& e)
  {
    err << "capsule: error: " << e.what() << "\n";
    return 1;
  }
}

void add_motion_options(CLI::App& sub, MotionArgs& a)
{
  sub.add_option("dir", a.dir, "Output directory of a run in shear (history.csv and field "
                               "frames, several per turn: output.fields_interval ~0.1)")
      ->required();
  sub.add_option("--from", a.from, "Start of the analysed window in flow time (default: the "
                                   "second half of the run)")
      ->check(finite_range(0.0, 1e9));
  sub.add_option("--tolerance", a.tolerance, "Theta/pi (and D12) count as steady when half "
                                             "their range in the window is at most this")
      ->capture_default_str()
      ->check(finite_range(1e-9, 0.5));
}

int run_motion(const MotionArgs& a, std::ostream& out, std::ostream& err)
{
  try
  {
    report_motion(a.dir, a.from, a.tolerance, out);
    return 0;
  }
  catch (const std::exception& e)
  {
    err << "capsule: error: " << e.what() << "\n";
    return 1;
  }
}

void add_render_options(CLI::App& sub, RenderArgs& a)
{
  sub.add_option("dir", a.dir, "Output directory of a run (with field frames)")->required();
  sub.add_option("--time", a.time, "The frame nearest this flow time (default: the last)")
      ->check(finite_range(0.0, 1e12));
  sub.add_option("--field", a.field, "Colour by: tension1_over_Gs, tension2_over_Gs (principal "
                                     "tensions / G_s), normal_load_over_Gs, displacement, load "
                                     "(magnitudes), offset (from the inertia ellipsoid, the "
                                     "wrinkles)")
      ->capture_default_str()
      ->check(CLI::IsMember({"tension1_over_Gs", "tension2_over_Gs", "normal_load_over_Gs",
                             "displacement", "load", "offset"}));
  sub.add_option("--view", a.view, "oblique (from above the shear plane), shear (the xy "
                                   "plane, flow arrows), side (along the flow: the yz plane)")
      ->capture_default_str()
      ->check(CLI::IsMember({"oblique", "shear", "side"}));
  sub.add_option("--out", a.out, "The PNG to write (default DIR/render_tT_FIELD_VIEW.png; a "
                                 ".json beside it says what was drawn)");
  sub.add_option("--movie", a.movie, "Also a GIF of every frame, one colour range (FILE.gif)");
  sub.add_option("--range", a.range, "Colour range lo:hi (default: the field's; a signed "
                                     "field spanning 0 is centred on 0)");
  sub.add_option("--dpi", a.dpi, "Resolution")->capture_default_str()->check(CLI::Range(30, 1200));
}

namespace
{
/// The renderer's PID while capsule waits for it (0 otherwise).
volatile pid_t renderer_pid = 0;
extern "C" void forward_to_renderer(int sig)
{
  if (renderer_pid > 0)
    ::kill(renderer_pid, sig);
}
} // namespace

int run_render(const RenderArgs& a, std::ostream& err)
{
  const std::string python = render_tool::python, script = render_tool::script;
  if (python.empty())
  {
    err << "capsule render: error: no Python with numpy, h5py and matplotlib was found when "
           "this build was configured; install python3-numpy python3-h5py python3-matplotlib "
           "(scripts/install-deps.sh does) and reconfigure (cmake -S . -B build)\n";
    return 1;
  }
  if (!std::filesystem::exists(script))
  {
    err << "capsule render: error: the renderer '" << script << "' of the source tree this "
           "binary was built from is gone; rebuild from the source tree\n";
    return 1;
  }
  std::vector<std::string> args{python, script, a.dir, "--field", a.field, "--view", a.view,
                                "--dpi", std::to_string(a.dpi)};
  if (a.time >= 0)
    args.insert(args.end(), {"--time", fmt::format("{:.17g}", a.time)});
  for (const auto& [flag, value] : {std::pair{"--out", a.out}, {"--movie", a.movie},
                                    {"--range", a.range}})
    if (!value.empty())
      args.push_back(std::string(flag) + "=" + value); // one token: "--range=-1:1" too
  std::vector<char*> argv;
  for (auto& s : args)
    argv.push_back(s.data());
  argv.push_back(nullptr);
  // The renderer dies with capsule (issue 36: SIGTERM to `capsule render --movie` left
  // capsule_render.py running): a stop signal is passed on to it, and it gets SIGTERM
  // if capsule dies first (PR_SET_PDEATHSIG).
  std::fflush(nullptr);
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0)
  {
    err << "capsule render: error: cannot start '" << python << "'\n";
    return 1;
  }
  if (pid == 0)
  {
    ::prctl(PR_SET_PDEATHSIG, SIGTERM);
    if (::getppid() != parent)
      ::_exit(127);
    ::execv(python.c_str(), argv.data());
    ::_exit(127);
  }
  renderer_pid = pid;
  struct sigaction sa{}, old_int{}, old_term{};
  sa.sa_handler = forward_to_renderer;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &old_int);
  sigaction(SIGTERM, &sa, &old_term);
  int status = 0;
  while (waitpid(pid, &status, 0) < 0 && errno == EINTR)
    ;
  sigaction(SIGINT, &old_int, nullptr);
  sigaction(SIGTERM, &old_term, nullptr);
  renderer_pid = 0;
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
  {
    err << "capsule render: error: cannot start '" << python << "'\n";
    return 1;
  }
  if (WIFSIGNALED(status))
    return 128 + WTERMSIG(status);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 4)
    return 4; // the renderer's output error (a full disk)
  return WIFEXITED(status) && WEXITSTATUS(status) == 0 ? 0 : 1;
}

} // namespace capsule::analysis
