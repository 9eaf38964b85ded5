// The files of an earlier run in an output directory, set aside rather than deleted
// while a new run starts there (issue 36: a full disk or an OpenMP start failure at the
// start deleted the earlier run's results, and the new run never ran).
#pragma once

#include <string>

namespace capsule::io
{

/// The folder of DIR that holds the earlier run's files while a new run starts.
inline constexpr const char* replaced_folder = ".replaced";

/// Moves the earlier run's files of @p dir (history.csv, summary.json, fields.xdmf/.h5,
/// profile_xy/yz.csv, profiles/profile_*.csv, checkpoint/) into DIR/.replaced by renames
/// (no space needed; a rename is atomic, so every file is at all times in DIR or in
/// DIR/.replaced). Other files stay. Throws OutputError if DIR/.replaced cannot be made.
void set_aside_earlier_run(const std::string& dir);

/// Puts the files of DIR/.replaced back into @p dir (over the files a start that failed
/// or died left with those names) and removes DIR/.replaced; nothing if it is absent.
/// Returns true if it put anything back.
bool restore_earlier_run(const std::string& dir);

/// Deletes DIR/.replaced: the new run has started (its first step is done, or it ended).
void drop_earlier_run(const std::string& dir);

} // namespace capsule::io
