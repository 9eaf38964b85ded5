#include "driver/time_loop.h"
#include "driver/run_report.h"

#include "io/checkpoint.h"
#include "io/fault_hooks.h"
#include "io/progress.h"

#include <csignal>
#include <filesystem>
#include <fmt/format.h>
#include <functional>
#include <mpi.h>
#include <signal.h>
#include <unistd.h>

namespace capsule::driver
{
namespace
{
/// The signal (SIGINT, SIGTERM) received during a run, 0 if none.
volatile std::sig_atomic_t received_signal = 0;
/// The first signal stops the run after the current step; a second one stops it at once
/// (issue 20: one step on a huge mesh can take many minutes). Everything on disk is
/// whole at any instant (atomic renames, whole history rows), so the last checkpoint
/// resumes the run.
extern "C" void on_stop_signal(int sig)
{
  if (received_signal != 0)
  {
    static const char msg[] = "\ncapsule: second stop signal: stopping now, within the step; "
                              "the last checkpoint (if any) is kept: capsule resume DIR\n";
    [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
    ::_exit(128 + sig);
  }
  received_signal = sig;
  static const char msg[] = "\ncapsule: stop signal received: stopping after the current "
                            "step (send it again to stop at once)\n";
  [[maybe_unused]] auto n = ::write(2, msg, sizeof msg - 1);
}

/// SIGINT and SIGTERM handlers for the lifetime of a run (restored afterwards).
struct StopSignals
{
  struct sigaction old_int{}, old_term{};
  StopSignals()
  {
    received_signal = 0;
    struct sigaction sa{};
    sa.sa_handler = on_stop_signal;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_int);
    sigaction(SIGTERM, &sa, &old_term);
  }
  ~StopSignals()
  {
    sigaction(SIGINT, &old_int, nullptr);
    sigaction(SIGTERM, &old_term, nullptr);
  }
};

/// The fault hooks of the time loop (io/fault_hooks.h), read once per run:
/// - CAPSULE_FAULT_HOLD_AFTER_STEP=N: after step N (its history row written, before its
///   checkpoint and the stop test) the run waits until a stop signal arrives (or the
///   release file exists; 10 minutes at most), then goes on as it would have: a test's
///   signal lands mid-run, at step N.
/// - CAPSULE_FAULT_SLOW_STEP=N: step N + 1 waits 10 minutes before its work (a first stop
///   signal does not shorten it; the release file does): a step longer than any signal's
///   latency, for the second-signal test.
/// - CAPSULE_FAULT_HOLD_DIR=DIR: both apply only to the run writing into DIR (not to a
///   planned run's pilots).
/// No result changes: the hold sits between two steps, the slow step before its work.
struct FaultHooks
{
  long hold_after_step = -1, slow_step = -1;

  explicit FaultHooks(const std::string& out_dir)
  {
    if (const char* d = std::getenv("CAPSULE_FAULT_HOLD_DIR"))
    {
      std::error_code e1, e2;
      if (std::filesystem::weakly_canonical(d, e1)
          != std::filesystem::weakly_canonical(out_dir, e2))
        return;
    }
    hold_after_step = io::fault::env_step("CAPSULE_FAULT_HOLD_AFTER_STEP");
    slow_step = io::fault::env_step("CAPSULE_FAULT_SLOW_STEP");
  }
  /// The hold after step @p step.
  void after_step(long step) const
  {
    if (step == hold_after_step)
      io::fault::wait(600, [] { return received_signal != 0; });
  }
  /// The slow step: called before step @p step + 1 does its work.
  void before_step(long step) const
  {
    if (step == slow_step)
      io::fault::wait(600);
  }
};

using clock = std::chrono::steady_clock;
double seconds_since(clock::time_point t0)
{
  return std::chrono::duration<double>(clock::now() - t0).count();
}
} // namespace

LoopOutcome run_time_loop(RunSetup& s, RunState& st, geometry::ShapeMeasures& shape,
                          const geometry::ShapeMeasures& shape0, io::OutputMonitor& monitor,
                          OutputGuard& guarded, const nlohmann::json& identity,
                          const std::string& out_dir, bool progress, clock::time_point t_start)
{
  const io::Scene& sc = s.sc;
  const mesh::SurfaceMesh& m = s.m;
  wall::WallModel& wall = *s.wall;
  CapsuleVelocity& velocity = s.velocity;
  const bool adaptive = s.adaptive();
  const std::size_t nsteps = s.step.nsteps, nn = s.num_nodes();
  std::vector<double> xn(3 * nn), vn(3 * nn);
  LoopOutcome o;
  // Checkpoints: every output.checkpoint_interval of flow time, every
  // output.checkpoint_minutes of wall-clock time, and on SIGINT/SIGTERM.
  double t_last_checkpoint = st.t;
  auto clock_last_checkpoint = clock::now();
  auto t_loop0 = clock::now();
  auto write_checkpoint = [&]
  {
    io::write_checkpoint(out_dir, static_cast<long>(st.step),
                         make_checkpoint(st, s, identity, monitor.state(),
                                         st.seconds_before_loop + seconds_since(t_loop0),
                                         st.seconds_before_run + seconds_since(t_start)));
    t_last_checkpoint = st.t;
    clock_last_checkpoint = clock::now();
    ++o.checkpoints_written;
  };
  StopSignals signals;
  const FaultHooks faults(out_dir);
  io::ProgressBar bar(1000, progress && s.root());
  t_loop0 = clock::now();
  for (;;)
  {
    if (adaptive ? st.t >= sc.t_end * (1 - 1e-12) : st.step >= nsteps)
      break;
    velocity.reset();
    time::StepResult res;
    double h = 0;
    try
    {
      if (!st.have_v0)
        velocity(st.x, st.v0);
      if (monitor.frame_due(st.t))
      {
        const auto tensions = wall.principal_tensions(); // collective
        guarded([&] { monitor.frame(st.t, st.x, velocity.q, tensions, shape); });
      }
      if (adaptive)
      {
        // Land on t_end and on the field-frame times.
        h = std::min(st.h_next, sc.t_end - st.t);
        const double tf = monitor.next_frame_time() - st.t;
        if (tf > 1e-12 * sc.t_end)
          h = std::min(h, tf);
      }
      else
        h = std::min(s.step.dt, sc.t_end - st.t);
      faults.before_step(static_cast<long>(st.step));
      res = s.integrator->step(h, st.x, st.v0, xn, vn, std::ref(velocity));
    }
    catch (const time::EvaluationFailure& e)
    {
      o.verdict.failure = e.what();
      break;
    }
    auto sn = geometry::inertia_ellipsoid(xn, s.capsule_triangles(0), m.order);
    o.verdict = check_step(sn, shape, shape0, velocity, *s.flow, s.ell, s.dx, sc);
    if (!o.verdict.failure.empty())
      break;
    wall.accept();
    st.x.swap(xn);
    st.t += res.h;
    if (st.first_saddle_t < 0 && wall.health().saddle_factorizations > 0)
      st.first_saddle_t = st.t;
    if (s.law_watch)
      s.law_watch->observe(st.t, st.x, st.law_stability);
    shape = sn;
    ++st.step;
    st.have_v0 = res.end_velocity;
    if (st.have_v0)
      st.v0.swap(vn);
    if (adaptive)
    {
      // A step shortened to land on a frame or t_end keeps the controller's proposal.
      const bool clipped = h < st.h_next, reduced = res.h < h;
      st.h_next = clipped && !reduced ? std::max(res.h_next, st.h_next) : res.h_next;
    }
    guarded([&] { monitor.history(st.t, shape, extra_history_values(s, st, st.x, shape)); });
    monitor.started(); // the earlier run's files set aside are deleted after the first step
    o.stopped_steady = record_and_test_steady(st.recent, st.t, shape, sc);
    if (!o.stopped_steady && sc.periodic_tolerance && test_periodic(st.recent, st.t, sc).periodic)
      o.stopped_steady = o.stopped_periodic = true;
    bar.update(static_cast<std::size_t>(1000 * std::min(1.0, st.t / sc.t_end)),
               fmt::format("t={:.3f} D12={:.4f}", st.t, shape.D12));
    faults.after_step(static_cast<long>(st.step));
    // A stop signal or a failed write ends the run after this step, on every rank at
    // the same step.
    const bool clock_due = sc.checkpoint_minutes > 0
                           && seconds_since(clock_last_checkpoint) >= 60 * sc.checkpoint_minutes;
    int flags[3] = {static_cast<int>(received_signal), guarded.error.empty() ? 0 : 1,
                    clock_due ? 1 : 0};
    if (s.nranks > 1)
      MPI_Allreduce(MPI_IN_PLACE, flags, 3, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
    o.stop_signal = flags[0];
    o.output_failed = flags[1] != 0;
    const bool finished = adaptive ? st.t >= sc.t_end * (1 - 1e-12) : st.step >= nsteps;
    if (!o.output_failed && !finished
        && (o.stop_signal || flags[2]
            || (sc.checkpoint_interval
                && st.t >= t_last_checkpoint + *sc.checkpoint_interval - 1e-12)))
    {
      guarded(write_checkpoint);
      int f = guarded.error.empty() ? 0 : 1;
      if (s.nranks > 1)
        MPI_Allreduce(MPI_IN_PLACE, &f, 1, MPI_INT, MPI_MAX, MPI_COMM_WORLD);
      o.output_failed = f != 0;
    }
    if (o.stop_signal || o.output_failed || o.stopped_steady)
      break;
  }
  bar.finish();
  o.loop_seconds = seconds_since(t_loop0);
  return o;
}

} // namespace capsule::driver
