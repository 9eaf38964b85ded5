// libFuzzer target: the command-line arguments of `capsule characterize`, `capsule
// wrinkles` (issue 20) and `capsule motion`, through the same functions as main() (analysis_commands.h). The
// input is one argument per line; the first line chooses the command. For `wrinkles` a
// small finished run is in ./fixture_run (made by run_fuzz.sh). Every input must give exit
// 0 or 1; exit 1 with a message on stderr; exit 0 with only finite numbers (characterize
// --json: every value positive, the wall thinner than the capsule, lo <= value <= hi).
// An exception escaping the command, a crash (ASan/UBSan), a hang or a broken invariant
// is a finding.
#include "analysis/analysis_commands.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

namespace
{
[[noreturn]] void finding(const std::string& what)
{
  std::fprintf(stderr, "fuzz_cli: %s\n", what.c_str());
  std::abort();
}

void check_json_numbers(const nlohmann::json& j)
{
  for (auto it = j.begin(); it != j.end(); ++it)
  {
    if (!it->is_object() || !it->contains("value"))
      continue;
    const double v = (*it)["value"].get<double>(), lo = (*it)["lo"].get<double>(),
                 hi = (*it)["hi"].get<double>();
    for (double x : {v, lo, hi})
      if (!std::isfinite(x) || !(x > 0))
        finding("characterize printed " + it.key() + " = " + std::to_string(x));
    if (!(lo <= v * (1 + 1e-12) && v <= hi * (1 + 1e-12)))
      finding("characterize: " + it.key() + " value outside [lo, hi]");
  }
  if (j.contains("alpha") && !(j["alpha"]["hi"].get<double>() < 1))
    finding("characterize: a wall thicker than the capsule");
}
} // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size)
{
  if (size > 4096)
    return 0;
  std::vector<std::string> args;
  {
    std::string text(reinterpret_cast<const char*>(data), size);
    std::stringstream ss(text);
    for (std::string a; std::getline(ss, a);)
      args.push_back(a);
  }
  if (args.empty())
    return 0;
  const std::string command = args.front();
  if (command != "characterize" && command != "wrinkles" && command != "motion")
    return 0;
  CLI::App app{"fuzz"};
  capsule::analysis::CharacterizeArgs ca;
  capsule::analysis::WrinklesArgs wa;
  auto* chz = app.add_subcommand("characterize");
  auto* wr = app.add_subcommand("wrinkles");
  capsule::analysis::MotionArgs ma;
  auto* mo = app.add_subcommand("motion");
  capsule::analysis::add_characterize_options(*chz, ca);
  capsule::analysis::add_wrinkles_options(*wr, wa);
  capsule::analysis::add_motion_options(*mo, ma);
  std::vector<std::string> rev(args.rbegin(), args.rend()); // CLI11 takes them reversed
  try
  {
    app.parse(rev);
  }
  catch (const CLI::ParseError&)
  {
    return 0; // main(): exit 1 with CLI11's message (or 0 for --help)
  }
  std::ostringstream out, err;
  int rc = 0;
  try
  {
    if ((wr->parsed() && wa.dir.rfind("fixture_run", 0) != 0)
        || (mo->parsed() && ma.dir.rfind("fixture_run", 0) != 0))
      return 0; // only the fixture is written to
    rc = chz->parsed()  ? capsule::analysis::run_characterize(ca, out, err)
         : wr->parsed() ? capsule::analysis::run_wrinkles(wa, out, err)
                        : capsule::analysis::run_motion(ma, out, err);
  }
  catch (const std::exception& e)
  {
    finding(command + ": an exception escaped: " + e.what());
  }
  if (rc != 0 && rc != 1)
    finding(command + ": exit " + std::to_string(rc));
  if (rc == 1 && err.str().rfind("capsule", 0) != 0)
    finding(command + ": exit 1 without a message");
  if (rc == 0)
  {
    const std::string o = out.str();
    for (const char* bad : {"inf", "nan", "-nan"})
      for (std::size_t k = o.find(bad); k != std::string::npos; k = o.find(bad, k + 1))
      {
        const bool word = (k == 0 || !std::isalpha(static_cast<unsigned char>(o[k - 1])))
                          && (k + std::strlen(bad) >= o.size()
                              || !std::isalpha(static_cast<unsigned char>(o[k + std::strlen(bad)])));
        if (word)
          finding(command + ": printed a non-finite number: " + o.substr(0, 300));
      }
    if (chz->parsed() && ca.json)
      check_json_numbers(nlohmann::json::parse(o));
  }
  return 0;
}
