// Fault-injection hooks for the test suite (tests/cli_checks.py): places where a run
// waits, so that a test's signal or a second run lands at a known moment whatever the
// machine's speed (issue 36: a signal sent at a history row raced the run, which on a
// fast machine could end first). Unset, they change nothing.
#pragma once

#include <functional>

namespace capsule::io::fault
{

/// Waits up to @p seconds (in 10 ms slices). First creates the file named by
/// CAPSULE_FAULT_MARKER (if set), so that a test knows the run is waiting; ends early
/// when the file named by CAPSULE_FAULT_RELEASE_FILE exists or @p stop returns true
/// (@p stop may be empty).
void wait(double seconds, const std::function<bool()>& stop = {});

/// The integer value of environment variable @p name, -1 if unset or not a number.
long env_step(const char* name);

} // namespace capsule::io::fault
