#include "driver/run_state.h"

#include <filesystem>
#include <fmt/format.h>

namespace capsule::driver
{
namespace
{
/// The scalar metadata of a checkpoint, each key once: @p f(key, value, required) for
/// pack and unpack alike. Optional keys keep their value when a checkpoint lacks them.
template <class State, class Velocity, class F>
void scalars(State& st, Velocity& v, F&& f)
{
  f("t", st.t, true);
  f("step", st.step, true);
  f("h_next", st.h_next, true);
  f("have_v0", st.have_v0, true);
  f("evaluations", v.evaluations, true);
  f("seconds_wall_model", v.t_wall, true);
  f("seconds_fluid", v.t_fluid, true);
  f("first_saddle_t", st.first_saddle_t, false);
  f("min_wall_gap", st.min_wall_gap, false);
  f("min_pair_gap", st.min_pair_gap, false);
  f("contact_pairs_max", v.contact_pairs_max, false);
  f("law_unstable_first_t", st.law_stability.first_t, false);
  f("law_unstable_area_fraction", st.law_stability.area_fraction, false);
  f("law_unstable_lambda1", st.law_stability.lambda1, false);
  f("law_unstable_lambda2", st.law_stability.lambda2, false);
}
} // namespace

io::CheckpointData make_checkpoint(const RunState& st, RunSetup& s, const nlohmann::json& identity,
                                   nlohmann::json output, double seconds_loop, double seconds_run)
{
  io::CheckpointData d;
  d.meta["identity"] = identity;
  d.meta["scene_file"] = s.sc.file.empty() ? std::string()
                                           : std::filesystem::absolute(s.sc.file).string();
  d.meta["overrides"] = s.sc.overrides;
  d.meta["planned"] = s.sc.planned;
  scalars(st, s.velocity, [&](const char* k, const auto& value, bool) { d.meta[k] = value; });
  d.meta["output"] = std::move(output);
  d.meta["output"]["t"] = st.t;
  d.meta["seconds_loop"] = seconds_loop;
  d.meta["seconds_run"] = seconds_run;
  d.arrays["driver_x"] = st.x;
  for (const auto& r : st.recent)
    d.arrays["driver_recent"].insert(d.arrays["driver_recent"].end(), r.begin(), r.end());
  d.arrays["driver_q"] = s.velocity.q;
  if (st.have_v0)
    d.arrays["driver_v0"] = st.v0;
  for (auto& [k, v] : s.integrator->state())
    d.arrays[k] = std::move(v);
  for (auto& [k, v] : s.wall->state())
    d.arrays[k] = std::move(v);
  if (s.linearization)
  {
    // The linearization's counters (its state is rebuilt at every step, but for the
    // positions of J's single-layer operator, kept for several steps).
    const auto& l = *s.linearization;
    d.meta["linearization"] = {{"applications", l.applications},
                               {"factorizations", l.factorizations},
                               {"seconds_tangent", l.t_tangent},
                               {"seconds_fluid", l.t_fluid},
                               {"seconds_preconditioner", l.t_preconditioner},
                               {"operator_builds", l.operator_builds},
                               {"seconds_operator", l.t_operator},
                               {"preconditioner_c", l.current_preconditioner_c()}};
    if (!l.operator_positions().empty())
      d.arrays["linearization_operator_x"] = l.operator_positions();
    if (l.current_preconditioner_c() > 0)
      for (const auto& [k, v] : l.preconditioner_wall_state())
        d.arrays["linearization_preconditioner_wall:" + k] = v;
  }
  if (s.contrast)
  {
    // The GMRES first guess's basis: with it a resumed run solves from the same guesses.
    d.meta["contrast_previous"] = s.contrast->previous_solutions.size();
    for (std::size_t k = 0; k < s.contrast->previous_solutions.size(); ++k)
    {
      d.arrays[fmt::format("contrast_previous_solution_{}", k)] = s.contrast->previous_solutions[k];
      d.arrays[fmt::format("contrast_previous_rhs_{}", k)] = s.contrast->previous_rhs[k];
    }
    d.meta["contrast_solves"] = s.contrast->solves;
    d.meta["contrast_iterations"] = s.contrast->iterations;
    d.meta["contrast_iterations_max"] = s.contrast->iterations_max;
    d.meta["contrast_residual_last"] = s.contrast->residual_last;
    d.meta["contrast_seconds"] = s.contrast->seconds;
  }
  return d;
}

void restore_checkpoint(RunState& st, RunSetup& s, const io::CheckpointData& ck,
                        const std::string& dir)
{
  const std::size_t nn = s.num_nodes();
  const auto& md = ck.meta;
  auto arr = [&](const std::string& k) -> const std::vector<double>&
  {
    auto it = ck.arrays.find(k);
    if (it == ck.arrays.end() || it->second.size() != 3 * nn)
      throw io::CheckpointError("the checkpoint in '" + dir + "' has no valid '" + k + "'");
    return it->second;
  };
  st.x = arr("driver_x");
  scalars(st, s.velocity, [&](const char* k, auto& value, bool required)
          {
            using T = std::decay_t<decltype(value)>;
            value = required ? md.at(k).get<T>() : md.value(k, value);
          });
  if (st.have_v0)
    st.v0 = arr("driver_v0");
  s.velocity.q = arr("driver_q");
  // The last evaluation was f(x) when the run holds it (the wall's state is that of x):
  // a linearly implicit step then linearizes without loading the wall again, as the run
  // that never stopped did.
  if (st.have_v0)
    s.velocity.x_last = st.x;
  // Timings of the parts before: a resumed run's summary adds them up (issue 20).
  st.seconds_before_loop = md.value("seconds_loop", 0.0);
  st.seconds_before_run = md.value("seconds_run", 0.0);
  s.integrator->restore_state(ck.arrays);
  s.wall->restore_state(ck.arrays);
  if (s.linearization)
  {
    if (!md.contains("linearization"))
      throw io::CheckpointError("the checkpoint in '" + dir + "' holds no linearization state "
                                "(was it written by another time.scheme?)");
    const auto& j = md.at("linearization");
    auto& l = *s.linearization;
    l.applications = j.at("applications").get<long>();
    l.factorizations = j.at("factorizations").get<long>();
    l.t_tangent = j.at("seconds_tangent").get<double>();
    l.t_fluid = j.at("seconds_fluid").get<double>();
    l.t_preconditioner = j.at("seconds_preconditioner").get<double>();
    l.operator_builds = j.value("operator_builds", 0L);
    l.t_operator = j.value("seconds_operator", 0.0);
    if (ck.arrays.count("linearization_operator_x"))
      l.rebuild_operator_at(arr("linearization_operator_x"));
    if (const double c = j.value("preconditioner_c", 0.0); c > 0)
    {
      l.rebuild_preconditioner_for(c);
      CapsuleLinearization::WallState st;
      const std::string prefix = "linearization_preconditioner_wall:";
      for (const auto& [k, v] : ck.arrays)
        if (k.rfind(prefix, 0) == 0)
          st[k.substr(prefix.size())] = v;
      l.preconditioner_wall_state_for(std::move(st));
    }  }
  if (s.contrast)
  {
    s.contrast->previous_solutions.clear();
    s.contrast->previous_rhs.clear();
    const std::size_t np = md.value("contrast_previous", std::size_t(0));
    for (std::size_t k = 0; k < np; ++k)
    {
      s.contrast->previous_solutions.push_back(arr(fmt::format("contrast_previous_solution_{}", k)));
      s.contrast->previous_rhs.push_back(arr(fmt::format("contrast_previous_rhs_{}", k)));
    }
    s.contrast->solves = md.value("contrast_solves", 0L);
    s.contrast->iterations = md.value("contrast_iterations", 0L);
    s.contrast->iterations_max = md.value("contrast_iterations_max", 0);
    s.contrast->residual_last = md.value("contrast_residual_last", 0.0);
    s.contrast->seconds = md.value("contrast_seconds", 0.0);
  }
  st.recent.clear();
  if (auto it = ck.arrays.find("driver_recent"); it != ck.arrays.end())
    for (std::size_t k = 0; k + 2 < it->second.size(); k += 3)
      st.recent.push_back({it->second[k], it->second[k + 1], it->second[k + 2]});
}

} // namespace capsule::driver
