// libFuzzer target: the scene reader (issue 9). The input is a scene file's text,
// optionally followed by "\n%%set\n" and one --set string per line. Every input must
// either give a Scene whose values are in their documented ranges, or raise SceneError
// (what `capsule run` reports with exit 1): any other exception, a crash (ASan/UBSan)
// or a hang is a finding.
#include "io/scene.h"

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>
#include <unistd.h>
#include <vector>

namespace
{
[[noreturn]] void finding(const std::string& what)
{
  std::fprintf(stderr, "fuzz_scene: %s\n", what.c_str());
  std::abort();
}

/// The documented ranges of a valid scene (capsule run --help), checked independently
/// of the reader's own checks.
void check_valid(const capsule::io::Scene& s)
{
  auto finite_pos = [](double v) { return std::isfinite(v) && v > 0; };
  if (!finite_pos(s.radius) || s.radius < 1e-6 || s.radius > 1e6)
    finding("accepted capsule.radius out of range");
  if (!finite_pos(s.t_end) || !finite_pos(s.Ca_s) || !finite_pos(s.tolerance))
    finding("accepted a non-positive or non-finite t_end, Ca_s or tolerance");
  if (s.Ca_v && !finite_pos(*s.Ca_v))
    finding("accepted a non-positive flow.Ca_v");
  if (s.dt && (!finite_pos(*s.dt) || !(s.t_end / *s.dt <= s.max_steps)))
    finding("accepted a time.dt that overflows the step count");
  if (s.thickness && !(finite_pos(*s.thickness) && *s.thickness <= 0.5))
    finding("accepted capsule.thickness out of (0, 0.5]");
  if (s.wall != "membrane" && s.wall != "shell")
    finding("accepted capsule.wall = " + s.wall);
  if (s.scheme != "euler" && s.scheme != "heun" && s.scheme != "rkc")
    finding("accepted time.scheme = " + s.scheme);
  if (s.fields_interval && !finite_pos(*s.fields_interval))
    finding("accepted a non-positive output.fields_interval");
  if (s.checkpoint_interval && !finite_pos(*s.checkpoint_interval))
    finding("accepted a non-positive output.checkpoint_interval");
  for (double g : s.gradient)
    if (!std::isfinite(g))
      finding("accepted a non-finite flow.gradient");
  for (const auto& [k, v] : s.law_parameters)
    if (!std::isfinite(v))
      finding("accepted a non-finite law parameter " + k);
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  std::string in(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> sets;
  const std::string sep = "\n%%set\n";
  if (auto k = in.find(sep); k != std::string::npos)
  {
    std::string rest = in.substr(k + sep.size());
    in.resize(k);
    std::size_t p = 0;
    while (p <= rest.size() && sets.size() < 8)
    {
      auto e = rest.find('\n', p);
      sets.push_back(rest.substr(p, e == std::string::npos ? std::string::npos : e - p));
      if (e == std::string::npos)
        break;
      p = e + 1;
    }
  }
  static const std::string path = [] {
    // run_fuzz.sh gives each run a private directory: a fixed file name there keeps the
    // reader's messages (and so the coverage) the same from run to run.
    if (const char* own = std::getenv("CAPSULE_FUZZ_TMP"))
      return std::string(own) + "/fuzz_scene.toml";
    const char* d = std::getenv("TMPDIR");
    return std::string(d ? d : "/tmp") + "/fuzz_scene_" + std::to_string(::getpid()) + ".toml";
  }();
  {
    std::ofstream f(path, std::ios::binary | std::ios::trunc);
    f << in;
  }
  try
  {
    check_valid(capsule::io::load_scene(path, sets));
  }
  catch (const capsule::io::SceneError&)
  {
    // bad input, reported with a message: fine
  }
  catch (const std::exception& e)
  {
    finding(std::string("an exception that is not a SceneError: ") + e.what());
  }
  return 0;
}
