// A progress bar on a terminal (stderr); silent when stderr is not a terminal.
#pragma once

#include <chrono>
#include <string>

namespace capsule::io
{

/// Progress of a run of @p total steps.
class ProgressBar
{
public:
  /// @p enabled: draw at all (also requires stderr to be a terminal).
  ProgressBar(std::size_t total, bool enabled = true);
  /// Show step @p done with a short status text (redrawn at most 10 times a second).
  void update(std::size_t done, const std::string& status);
  /// Clear the bar line.
  void finish();

private:
  std::size_t _total;
  bool _on;
  std::chrono::steady_clock::time_point _start, _last;
};

} // namespace capsule::io
